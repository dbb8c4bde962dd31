"""The picture does not depend on the scene's units: k·scene and scene + T look the same.

Every length of a scene (camera E, its screen's D and width, the light, the centres
(h, k, l) and radii r, the planes' D, the checker squares) is multiplied by k, or every
point moved by T; the picture must stay the same pixel for pixel. Before the shadow
offset followed the scene (an absolute 10⁻⁶), scaling the lecture scene by 10⁻⁶ changed
8,245 of the 199,292 pixels of the 640×360 picture that this test compares: shadow and
mirror rays started a visible distance off the surface.

**Which pixels are compared.** One ray per pixel (no supersampling) samples the checkerboard
at one point of the pixel. Where a checker line runs between the rays of two neighbouring
pixels, that pixel's colour depends on where exactly inside the pixel its ray passes: a
shift of the ray far below a pixel (the rounding of a scaled or moved scene) can move its
hit across the line. Towards the horizon, where a square is smaller than a pixel, that is
so at every pixel (aliasing, moiré). Such pixels are left out by this rule, computed from
the original scene alone:

    A pixel is left out when, for its primary ray or (on a mirror) its reflected ray, the
    hit lies on a checkered plane, the same ray of one of its 4 neighbours (left, right,
    up, down) hits that plane too, and their checker squares (⌊a/side⌋, ⌊b/side⌋), a and b
    the coordinates along the plane's two checker directions, differ.

The squares are compared as pairs, not by parity: crossing a line of each family flips
the parity twice. Every other pixel must agree to 10⁻⁶ in each of red, green, blue (an
8-bit image step is 1/255), and the rule must leave most of the picture in the comparison.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest

from course import raytrace as rt

#: A pixel is "the same" when each of red, green and blue agrees within this.
SAME_COLOUR = 1e-6

SCALES = [1e-6, 1e-3, 1e3, 1e6]
#: Near the limits the ray tracer accepts (SCENE_SIZE_LIMITS = 10⁻¹⁵⁰ … 10¹⁵⁰).
EXTREME_SCALES = [1e-140, 1e140]
#: A move by 10⁶ along every axis: an even number of checker squares (side 1), so the
#: checkerboard itself is unchanged.
SHIFT = (1e6, 1e6, 1e6)


def transformed(scene: rt.Scene, k: float = 1.0, shift=(0.0, 0.0, 0.0)) -> rt.Scene:
    """The scene under X ↦ k·X + T: every point, length and plane moved with it.

    A plane n·X + D = 0 becomes n·X′ + (k·D − n·T) = 0 for X′ = k·X + T.
    """
    T = np.asarray(shift, dtype=float)

    def point(X):
        return tuple(float(c) for c in k * np.asarray(X, dtype=float) + T)

    def plane(p):
        A, B, C, D = (float(c) for c in p)
        return (A, B, C, k * D - float(np.dot((A, B, C), T)))

    camera = rt.Camera(E=point(scene.camera.E), screen=plane(scene.camera.screen),
                       width=k * scene.camera.width, up=scene.camera.up)
    return dataclasses.replace(
        scene,
        camera=camera,
        light=rt.Light(point(scene.light.position), scene.light.intensity),
        spheres=[rt.Sphere(point(s.centre), k * s.r, s.colour, s.mirror) for s in scene.spheres],
        planes=[rt.PlaneSurface(plane(p.plane), p.colour, p.mirror,
                                None if p.checker is None else k * p.checker)
                for p in scene.planes],
    )


def random_scene(seed: int) -> rt.Scene:
    """Spheres of random sizes on a checkered mirror floor, a grey wall, a tilted camera."""
    rng = np.random.default_rng(seed)
    spheres = []
    for number in range(7):
        r = float(rng.uniform(0.2, 0.9))
        centre = (float(rng.uniform(-3, 3)), r + float(rng.uniform(0, 0.8)), float(rng.uniform(-4, 1)))
        spheres.append(rt.Sphere(centre, r, tuple(float(c) for c in rng.uniform(0.2, 0.95, 3)),
                                 mirror=0.7 if number % 3 == 0 else 0.0))
    return rt.Scene(
        camera=rt.Camera(E=(2.5, 2.2, 6.0), screen=(-0.35, -0.2, -1.0, 6.0), width=1.4),
        light=rt.Light(position=(-5.0, 7.0, 4.0)),
        spheres=spheres,
        planes=[rt.PlaneSurface((0.0, 1.0, 0.0, 0.0), (0.8, 0.75, 0.7), mirror=0.25, checker=0.5),
                rt.PlaneSurface((0.0, 0.0, 1.0, 7.0), (0.55, 0.6, 0.65))],
    )


SCENES = {
    "lecture": (rt.lecture_scene, (640, 360)),
    "many-spheres-30": (lambda: rt.many_spheres_scene(30, seed=7), (320, 180)),
    "random-floor-and-wall": (lambda: random_scene(3), (320, 180)),
}


def _checker_squares(scene: rt.Scene, points, index):
    """(⌊a/side⌋, ⌊b/side⌋) of each hit on a checkered plane, and which plane (−1 for none).

    a, b are the coordinates along two perpendicular unit vectors of the plane, built here
    as the ray tracer's documentation describes them (any such pair gives the same lines
    up to the choice of origin, which does not change where neighbouring squares differ).
    """
    squares = np.zeros(index.shape + (2,))
    plane_of = np.full(index.shape, -1)
    for number, surface in enumerate(scene.planes):
        if surface.checker is None:
            continue
        normal = np.asarray(surface.plane[:3], dtype=float)
        normal /= np.linalg.norm(normal)
        helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        first = helper - (helper @ normal) * normal
        first /= np.linalg.norm(first)
        second = np.cross(normal, first)
        on = index == len(scene.spheres) + number
        plane_of[on] = number
        squares[on, 0] = np.floor(points[on] @ first / surface.checker)
        squares[on, 1] = np.floor(points[on] @ second / surface.checker)
    return squares, plane_of


def _line_between_neighbours(squares, plane_of):
    """Pixels whose square differs from that of a 4-neighbour on the same checkered plane."""
    left_out = np.zeros(plane_of.shape, dtype=bool)
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(1, None), slice(None, -1)
        a, b = tuple(a), tuple(b)
        same_plane = (plane_of[a] == plane_of[b]) & (plane_of[a] >= 0)
        differ = same_plane & np.any(squares[a] != squares[b], axis=-1)
        left_out[a] |= differ
        left_out[b] |= differ
    return left_out


def excluded_pixels(scene: rt.Scene, width: int, height: int):
    """The pixels the rule of the module docstring leaves out, from the original scene."""
    hits = rt.trace(scene, width, height)
    squares, plane_of = _checker_squares(scene, hits.points, hits.index)
    left_out = _line_between_neighbours(squares, plane_of)
    # The reflected rays of the mirror pixels: r̂ = v̂ − 2(v̂·n̂)n̂ from just off the hit.
    surfaces = list(scene.spheres) + list(scene.planes)
    mirror = np.array([s.mirror for s in surfaces] + [0.0])[hits.index] > 0
    if mirror.any():
        P = hits.points[mirror]
        n = hits.normals[mirror]
        v = P - np.asarray(scene.camera.E, dtype=float)
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        reflected = v - 2.0 * np.einsum("ij,ij->i", v, n)[:, None] * n
        t, index = rt.nearest_hits(scene, P + 1e-9 * n, reflected)
        seen = np.full((height, width, 3), np.nan)
        seen[mirror] = P + 1e-9 * n + np.nan_to_num(t)[:, None] * reflected
        seen_index = np.full((height, width), -1)
        seen_index[mirror] = index
        squares, plane_of = _checker_squares(scene, seen, seen_index)
        left_out |= _line_between_neighbours(squares, plane_of)
    return left_out


def mismatches(scene: rt.Scene, other: rt.Scene, width: int, height: int, **options):
    """(pixels that differ outside the excluded ones, excluded pixels, all pixels)."""
    left_out = excluded_pixels(scene, width, height)
    first = rt.render(scene, width, height, **options)
    second = rt.render(other, width, height, **options)
    differ = np.max(np.abs(first - second), axis=-1) > SAME_COLOUR
    return int(np.count_nonzero(differ & ~left_out)), int(np.count_nonzero(left_out)), width * height


def _case(name):
    build, (width, height) = SCENES[name]
    return build(), width, height


@functools.lru_cache(maxsize=None)
def _reference(name):
    """The original scene's picture and excluded pixels, computed once per scene."""
    scene, width, height = _case(name)
    return rt.render(scene, width, height), excluded_pixels(scene, width, height)


def _changed_pixels(name, other: rt.Scene):
    """(compared pixels that differ, excluded pixels, all pixels) for a transformed scene."""
    _, width, height = _case(name)
    image, left_out = _reference(name)
    differ = np.max(np.abs(rt.render(other, width, height) - image), axis=-1) > SAME_COLOUR
    return int(np.count_nonzero(differ & ~left_out)), int(np.count_nonzero(left_out)), width * height


@pytest.mark.parametrize("k", SCALES + EXTREME_SCALES, ids=lambda k: f"k={k:g}")
@pytest.mark.parametrize("name", list(SCENES))
def test_a_scaled_scene_gives_the_same_picture(name, k):
    scene, _, _ = _case(name)
    differ, left_out, pixels = _changed_pixels(name, transformed(scene, k=k))
    assert left_out < pixels / 3, "the exclusion rule must leave most of the picture compared"
    assert differ == 0, f"{differ} of {pixels - left_out} compared pixels differ at scale {k:g}"


@pytest.mark.parametrize("name", list(SCENES))
def test_a_moved_scene_gives_the_same_picture(name):
    scene, _, _ = _case(name)
    differ, left_out, pixels = _changed_pixels(name, transformed(scene, shift=SHIFT))
    assert left_out < pixels / 3
    assert differ == 0, f"{differ} of {pixels - left_out} compared pixels differ when moved by 10⁶"


def test_an_absolute_offset_of_one_millionth_breaks_the_picture_of_a_tiny_scene():
    """The comparison has teeth: the old default, a fixed 10⁻⁶, fails it at k = 10⁻⁶.

    A number given as the offset keeps its meaning, a fixed distance in scene units; in a
    scene 10⁻⁶ across, 10⁻⁶ is as large as the spheres, and shadows vanish or move.
    """
    scene, width, height = _case("lecture")
    differ, left_out, pixels = mismatches(scene, transformed(scene, k=1e-6), width, height,
                                          shadow_offset=1e-6)
    assert differ > 0.01 * pixels


def test_an_absolute_offset_scaled_with_the_scene_gives_the_same_picture():
    """shadow_offset = k·10⁻⁶ in k·scene is the same fixed step, measured in the new units."""
    scene, width, height = _case("lecture")
    small = transformed(scene, k=1e-3)
    left_out = excluded_pixels(scene, width, height)
    first = rt.render(scene, width, height, shadow_offset=1e-6)
    second = rt.render(small, width, height, shadow_offset=1e-9)
    differ = np.max(np.abs(first - second), axis=-1) > SAME_COLOUR
    assert np.count_nonzero(differ & ~left_out) == 0


def test_the_automatic_offset_still_removes_the_acne_that_zero_shows():
    """At every scale: with 0 the floor shadows itself, with the default it does not."""
    for k in (1e-6, 1.0, 1e6):
        scene = transformed(rt.lecture_scene(), k=k)
        scene.spheres = []
        hits = rt.trace(scene, 64, 48)
        floor = hits.index == 0
        points, normals = hits.points[floor], hits.normals[floor]
        assert rt.shadow_rays_blocked(scene, points, normals, offset=0.0).any()
        assert not rt.shadow_rays_blocked(scene, points, normals).any()


def test_the_transform_itself_keeps_the_lecture_scene_the_same_scene():
    """k = 1, T = 0 is the identity (a check of the test's helper)."""
    scene = rt.lecture_scene()
    same = transformed(scene)
    assert np.array_equal(rt.render(scene, 64, 36), rt.render(same, 64, 36))
