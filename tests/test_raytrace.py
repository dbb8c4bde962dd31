"""Tests of course.raytrace: pixels worked out by hand, agreement with the one-ray-at-a-time
functions of course.numeric and with a plain per-pixel Python tracer, and a stored image.

The stored image is regenerated (after a deliberate change of the picture) with

    python tests/test_raytrace.py --write-reference
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from course import numeric
from course import raytrace as rt
from course.tolerances import EPS

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "reference_images" / "raytrace_lecture_scene_160x90.png"
REFERENCE_SIZE = (160, 90)


def _load_benchmark():
    """The benchmark script, for its pure-Python per-pixel tracer (an independent reference)."""
    spec = importlib.util.spec_from_file_location("raytrace_benchmark", ROOT / "benchmarks" / "raytrace.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _plain(colour=(0.5, 0.5, 0.5)):
    return dict(colour=colour)


def one_sphere_scene(E, screen, centre, r, light=(0.0, 50.0, 0.0)) -> rt.Scene:
    return rt.Scene(camera=rt.Camera(E=E, screen=screen, width=0.5),
                    light=rt.Light(position=light),
                    spheres=[rt.Sphere(centre=centre, r=r, **_plain())])


# --------------------------------------------------------------------------------------
# Pixels worked out by hand
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "E, screen, centre, r, t_expected, normal_expected",
    [
        # Along −z: the camera 10 from the centre, the screen z = 9.
        ((0.0, 0.0, 10.0), (0.0, 0.0, 1.0, -9.0), (0.0, 0.0, 0.0), 2.0, 8.0, (0.0, 0.0, 1.0)),
        # Along a diagonal: |(3, 4, 12)| = 13, the screen 1 in front of E, perpendicular
        # to the view: n = (3, 4, 12), D = −(n·E − |n|) = −(169 − 13).
        ((3.0, 4.0, 12.0), (3.0, 4.0, 12.0, -156.0), (0.0, 0.0, 0.0), 5.0, 8.0,
         (3 / 13, 4 / 13, 12 / 13)),
        # A sphere away from the origin, seen along +x.
        ((-7.0, 2.0, 1.0), (1.0, 0.0, 0.0, 6.0), (3.0, 2.0, 1.0), 0.25, 9.75, (-1.0, 0.0, 0.0)),
    ],
    ids=["along-z", "diagonal", "along-x-off-origin"],
)
def test_centre_pixel_sees_sphere_straight_ahead_at_distance_minus_r(
        E, screen, centre, r, t_expected, normal_expected):
    scene = one_sphere_scene(E, screen, centre, r)
    hits = rt.trace(scene, 5, 3)  # odd sizes: the middle pixel (1, 2) looks straight ahead
    assert hits.index[1, 2] == 0
    assert hits.t[1, 2] == pytest.approx(t_expected, rel=16 * EPS)
    np.testing.assert_allclose(hits.normals[1, 2], normal_expected, atol=16 * EPS)
    # The normal faces the camera: it points back along the ray.
    towards_camera = np.asarray(E) - hits.points[1, 2]
    assert hits.normals[1, 2] @ towards_camera == pytest.approx(np.linalg.norm(towards_camera))


def test_pixel_centres_lie_on_the_screen_in_a_grid_of_square_pixels():
    camera = rt.Camera(E=(1.0, 2.0, 3.0), screen=(1.0, 1.0, 1.0, 2.0), width=3.0, up=(0, 0, 1))
    centres = rt.pixel_centres(camera, 8, 6)
    screen = numeric.Plane(*camera.screen)
    np.testing.assert_allclose(screen.signed_distance(centres.reshape(-1, 3)), 0.0, atol=1e-14)
    step_right = centres[:, 1:] - centres[:, :-1]
    step_down = centres[1:, :] - centres[:-1, :]
    np.testing.assert_allclose(np.linalg.norm(step_right, axis=-1), 3.0 / 8)
    np.testing.assert_allclose(np.linalg.norm(step_down, axis=-1), 3.0 / 8)
    np.testing.assert_allclose(np.einsum("hwc,c->hw", step_right[:-1], step_down[0, 0]), 0.0,
                               atol=1e-14)
    # The middle of the picture is the foot of the perpendicular from the camera.
    middle = centres.reshape(-1, 3).mean(axis=0)
    np.testing.assert_allclose(middle, numeric.project_point_onto_plane(camera.E, screen))


def test_lecture_camera_puts_plus_x_right_and_plus_y_up():
    centres = rt.pixel_centres(rt.lecture_scene().camera, 4, 2)
    assert centres[0, -1, 0] > centres[0, 0, 0]  # the right column has the larger x
    assert centres[0, 0, 1] > centres[-1, 0, 1]  # the top row has the larger y


# --------------------------------------------------------------------------------------
# Shadows
# --------------------------------------------------------------------------------------


def shadow_scene(**changes) -> rt.Scene:
    """A grey floor y = 0, a sphere of radius 1 at height 1.5 and the light straight above."""
    scene = rt.Scene(
        camera=rt.Camera(E=(0.0, 4.0, 6.0), screen=(0.0, 4.0, 6.0, -(52.0 - math.sqrt(52.0))),
                         width=1.5),
        light=rt.Light(position=(0.0, 6.0, 0.0)),
        spheres=[rt.Sphere(centre=(0.0, 1.5, 0.0), r=1.0, colour=(0.9, 0.2, 0.2))],
        planes=[rt.PlaneSurface(plane=(0.0, 1.0, 0.0, 0.0), colour=(0.6, 0.6, 0.6))],
        ambient=0.2,
    )
    return dataclasses.replace(scene, **changes)


def segment_passes_sphere(X, L, centre, r):
    """Distance from the centre to the segment XL, by the closest point of the segment."""
    along = L - X
    s = np.clip(np.einsum("ij,ij->i", centre - X, along) / np.einsum("ij,ij->i", along, along), 0, 1)
    return np.linalg.norm(X + s[:, None] * along - centre, axis=1)


def test_floor_pixels_are_lit_by_lambert_or_dark_in_the_spheres_shadow():
    scene = shadow_scene()
    width, height = 48, 36
    hits = rt.trace(scene, width, height)
    image = rt.render(scene, width, height)
    on_floor = hits.index == 1
    X = hits.points[on_floor]
    L = np.array(scene.light.position)
    miss = segment_passes_sphere(X, np.broadcast_to(L, X.shape), np.array([0.0, 1.5, 0.0]), 1.0)
    clear = np.abs(miss - 1.0) > 0.02  # away from the edge of the shadow
    in_shadow = (miss < 1.0) & clear
    lit = (miss > 1.0) & clear
    assert in_shadow.sum() > 10 and lit.sum() > 100
    floor_colour = np.array([0.6, 0.6, 0.6])
    colours = image[on_floor]
    np.testing.assert_allclose(colours[in_shadow], np.broadcast_to(0.2 * floor_colour, (in_shadow.sum(), 3)))
    to_light = L - X[lit]
    cosine = to_light[:, 1] / np.linalg.norm(to_light, axis=1)  # n̂ = (0, 1, 0)
    expected = floor_colour * (0.2 + 0.8 * cosine)[:, None]
    np.testing.assert_allclose(colours[lit], expected, rtol=1e-12)


def test_a_point_in_the_shadow_is_darker_than_the_same_plane_lit():
    scene = shadow_scene()
    points = np.array([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0]])  # under the sphere, and beside it
    normals = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    assert rt.shadow_rays_blocked(scene, points, normals).tolist() == [True, False]
    with_shadows = rt.render(scene, 48, 36)
    without = rt.render(scene, 48, 36, shadows=False)
    hits = rt.trace(scene, 48, 36)
    floor = hits.index == 1
    darker = with_shadows[floor].sum(axis=1) < without[floor].sum(axis=1) - 1e-12
    assert darker.any()
    assert np.all(with_shadows <= without + 1e-15)


def test_shadow_acne_appears_without_the_offset_and_goes_with_it():
    # Nothing can cast a shadow. (The camera height 1.6 is no power of 2: from a camera at
    # y = 4 the rounded hit points happen never to fall below the floor.)
    scene = rt.lecture_scene()
    scene.spheres = []
    hits = rt.trace(scene, 64, 48)
    floor = hits.index == 0
    points, normals = hits.points[floor], hits.normals[floor]
    acne = rt.shadow_rays_blocked(scene, points, normals, offset=0.0)
    assert 0.05 < acne.mean() < 0.95  # the floor shadows itself at random pixels
    assert not rt.shadow_rays_blocked(scene, points, normals).any()
    acne_image = rt.render(scene, 64, 48, shadow_offset=0.0)
    clean_image = rt.render(scene, 64, 48)
    assert np.any(acne_image[floor] < clean_image[floor] - 0.1)


# --------------------------------------------------------------------------------------
# The mirror bounce
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("mirror", [1.0, 0.5])
def test_mirror_floor_under_an_empty_sky_shows_the_sky(mirror):
    scene = shadow_scene(spheres=[], planes=[rt.PlaneSurface((0, 1, 0, 0), (0.6, 0.6, 0.6), mirror)])
    hits = rt.trace(scene, 32, 24)
    floor = hits.index == 0
    image = rt.render(scene, 32, 24)
    matte = rt.render(scene, 32, 24, bounce=False)
    sky = np.array(scene.background)
    np.testing.assert_allclose(image[floor], (1 - mirror) * matte[floor] + mirror * sky, rtol=1e-12)


def test_mirror_sphere_straight_ahead_reflects_the_camera_ray_back():
    # A mirror sphere alone: the middle ray comes back along itself, out into the sky.
    scene = one_sphere_scene((0.0, 0.0, 10.0), (0.0, 0.0, 1.0, -9.0), (0.0, 0.0, 0.0), 2.0,
                             light=(0.0, 0.0, 20.0))
    scene.spheres[0].mirror = 1.0
    image = rt.render(scene, 5, 3)
    np.testing.assert_allclose(image[1, 2], scene.background)


# --------------------------------------------------------------------------------------
# Shape, range, tiles
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("width, height", [(640, 360), (1, 1), (7, 3), (3, 7)],
                         ids=["640x360", "1x1", "7x3", "3x7"])
def test_render_gives_height_by_width_rgb_in_unit_range(width, height):
    image = rt.render(rt.lecture_scene(), width, height)
    assert image.shape == (height, width, 3)
    assert image.dtype == np.float64
    assert image.min() >= 0.0 and image.max() <= 1.0


def test_tiles_and_threads_do_not_change_the_image():
    scene = rt.lecture_scene()
    whole = rt.render(scene, 96, 54, tile_rays=96 * 54)
    np.testing.assert_allclose(rt.render(scene, 96, 54, tile_rays=100), whole, rtol=0, atol=1e-15)
    np.testing.assert_allclose(rt.render(scene, 96, 54, tile_rays=500, workers=2), whole,
                               rtol=0, atol=1e-15)


# --------------------------------------------------------------------------------------
# Agreement with one ray at a time
# --------------------------------------------------------------------------------------


def per_pixel_nearest(scene, width, height):
    """Depth and object of every pixel from single calls of course.numeric's public functions.

    The pixel centres are built from the lecture scene's description: the screen
    z = 5 is centred on the foot of the perpendicular from E, +x is right, +y is up.
    """
    E = np.array(scene.camera.E)
    screen = numeric.Plane(*scene.camera.screen)
    middle = numeric.project_point_onto_plane(E, screen)
    screen_height = scene.camera.width * height / width
    t = np.full((height, width), np.nan)
    index = np.full((height, width), -1)
    for row in range(height):
        for col in range(width):
            x = ((col + 0.5) / width - 0.5) * scene.camera.width
            y = (0.5 - (row + 0.5) / height) * screen_height
            P1 = middle + np.array([x, y, 0.0])
            v = P1 - E
            candidates = []
            for k, sphere in enumerate(scene.spheres):
                hit = numeric.intersect_ray_sphere(E, v, sphere.centre, sphere.r)
                if hit.t_visible > 0:
                    candidates.append((hit.t_visible, k))
            for k, surface in enumerate(scene.planes):
                try:
                    # The ray from E through E + v meets the plane at distance a.
                    _, a = numeric.perspective_ray(E + v, E, surface.plane)
                except ValueError:  # parallel to the plane, or meeting it behind E
                    continue
                candidates.append((a, len(scene.spheres) + k))
            if candidates:
                t[row, col], index[row, col] = min(candidates)
    return t, index


def test_depth_agrees_with_single_ray_calls_of_course_numeric():
    scene = rt.lecture_scene()
    width, height = 32, 18
    expected_t, expected_index = per_pixel_nearest(scene, width, height)
    hits = rt.trace(scene, width, height)
    np.testing.assert_array_equal(hits.index, expected_index)
    np.testing.assert_allclose(hits.t, expected_t, rtol=1e-12, equal_nan=True)


def test_colours_agree_with_a_per_pixel_pure_python_tracer():
    scene = rt.lecture_scene()
    width, height = 48, 27
    tracer = _load_benchmark().PurePythonTracer(scene, width, height)
    expected = np.array([[tracer.pixel(row, col) for col in range(width)] for row in range(height)])
    image = rt.render(scene, width, height)
    # Where a hit lies on a checker line, rounding may pick either square: skip those.
    hits = rt.trace(scene, width, height)
    on_line = np.zeros((height, width), dtype=bool)
    floor = hits.index == len(scene.spheres)
    for coordinate in (hits.points[..., 0], hits.points[..., 2]):
        on_line |= floor & (np.abs(coordinate - np.round(coordinate)) < 1e-9)
    np.testing.assert_allclose(image[~on_line], expected[~on_line], rtol=0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(origin=st.tuples(*[st.floats(-4, 4)] * 3),
       direction=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda d: np.linalg.norm(d) > 0.1))
def test_nearest_hit_is_the_smallest_positive_t_of_single_calls(origin, direction):
    scene = rt.lecture_scene()
    d = np.asarray(direction) / np.linalg.norm(direction)
    # Away from the knife edges where "hit" depends on the last digits, on which the
    # tracer (Δ ≥ 0) and intersect_ray_sphere (a documented tangent band) may differ:
    # an origin on a surface, a ray grazing a sphere.
    A, B, C, D = scene.planes[0].plane
    assume(abs(B * origin[1] + D) > 1e-6)
    for sphere in scene.spheres:
        f = np.asarray(origin) - sphere.centre
        miss = np.linalg.norm(f - (f @ d) * d)
        assume(abs(np.linalg.norm(f) - sphere.r) > 1e-6 and abs(miss - sphere.r) > 1e-6)
    t, index = rt.nearest_hits(scene, np.asarray(origin, dtype=float)[None, :], d[None, :])
    candidates = []
    for k, sphere in enumerate(scene.spheres):
        hit = numeric.intersect_ray_sphere(origin, d, sphere.centre, sphere.r)
        positive = [t for t in (hit.t1, hit.t2) if t > 0]  # NaN is never > 0
        if positive:
            candidates.append((min(positive), k))
    facing = B * d[1]
    # A direction that all but grazes the floor (d_y ≈ 1e-311) meets it beyond any
    # float: that is no hit, for the reference as for the tracer.
    with np.errstate(over="ignore", divide="ignore"):
        plane_t = -(B * origin[1] + D) / facing if facing != 0 else np.inf
    if np.isfinite(plane_t) and plane_t > 0:
        candidates.append((plane_t, len(scene.spheres)))
    if not candidates:
        assert index[0] == -1 and np.isnan(t[0])
    else:
        expected_t, expected_index = min(candidates)
        # A tie (the ray leaves the lower sphere where it touches the floor) may go
        # either way in the last digit: any object hit at the nearest t is right.
        nearest = {k for t_k, k in candidates if t_k == pytest.approx(expected_t, rel=1e-12, abs=1e-12)}
        assert index[0] in nearest
        assert t[0] == pytest.approx(expected_t, rel=1e-12, abs=1e-12)


# --------------------------------------------------------------------------------------
# The stored picture
# --------------------------------------------------------------------------------------


def _to_bytes(image):
    return np.round(image * 255).astype(np.uint8)


def test_lecture_scene_matches_the_stored_picture():
    from PIL import Image

    assert REFERENCE.is_file(), f"missing {REFERENCE.name}: run python tests/test_raytrace.py --write-reference"
    stored = np.asarray(Image.open(REFERENCE).convert("RGB")).astype(int)
    fresh = _to_bytes(rt.render(rt.lecture_scene(), *REFERENCE_SIZE)).astype(int)
    difference = np.abs(fresh - stored).max(axis=2)
    # Rounding may flip a pixel on a checker line or a shadow edge on another machine,
    # never more than a few of the 14 400.
    assert np.count_nonzero(difference > 2) <= 20
    assert difference.mean() < 0.5


# --------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------


if __name__ == "__main__":
    if "--write-reference" in sys.argv:
        from PIL import Image

        REFERENCE.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(_to_bytes(rt.render(rt.lecture_scene(), *REFERENCE_SIZE))).save(REFERENCE)
        print(f"wrote {REFERENCE.relative_to(ROOT)}")


# --------------------------------------------------------------------------------------
# Supersampling
# --------------------------------------------------------------------------------------


def test_one_sample_is_the_plain_render():
    scene = rt.lecture_scene()
    assert np.array_equal(rt.render(scene, 32, 18, samples=1), rt.render(scene, 32, 18))


def test_four_samples_average_the_rays_of_an_image_twice_as_fine():
    """The 2 × 2 sub-pixel grid of a W × H image is exactly the pixel centres of a 2W × 2H
    image of the same screen: pixel (i, j) at samples=4 is the mean of that image's block
    (2i..2i+1, 2j..2j+1)."""
    scene = rt.lecture_scene()
    width, height = 32, 18
    fine = rt.render(scene, 2 * width, 2 * height)
    blocks = fine.reshape(height, 2, width, 2, 3).mean(axis=(1, 3))
    np.testing.assert_allclose(rt.render(scene, width, height, samples=4), blocks, atol=1e-9)


def test_supersampling_smooths_the_checkerboard_towards_the_horizon():
    """Towards the horizon the squares get smaller than a pixel; one ray per pixel then
    jumps between the two colours from pixel to pixel, several rays mix them."""
    scene = rt.lecture_scene()
    width, height = 160, 90
    plain = rt.render(scene, width, height, shadows=False, bounce=False)
    smooth = rt.render(scene, width, height, shadows=False, bounce=False, samples=16)
    hits = rt.trace(scene, width, height)
    ground = hits.index == len(scene.spheres)
    far = ground & (hits.t > 8.0)
    assert far.sum() > 100
    jumps = lambda image: np.abs(np.diff(image, axis=1))[far[:, 1:] & far[:, :-1]].mean()  # noqa: E731
    assert jumps(smooth) < 0.7 * jumps(plain)


@pytest.mark.parametrize("samples", [0, 2, 3, 65, 2.5, "4"])
def test_samples_must_be_a_square_count(samples):
    with pytest.raises((ValueError, TypeError), match="samples"):
        rt.render(rt.lecture_scene(), 8, 6, samples=samples)
