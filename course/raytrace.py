"""A small ray tracer built from the lecture's own formulas.

Used in notebook 07 (ray tracing the lecture scene).

The camera sits at E and looks through a screen A·x + B·y + C·z + D = 0, as in the
perspective projection of the lecture: every pixel is a point P₁ on the screen, and
the primary ray E + t·v̂ with v̂ = (P₁ − E)/|P₁ − E| goes through it. The ray meets
spheres (the quadratic a·t² + b·t + c = 0 of the lecture, solved in the Ray Tracing
Gems form by :func:`course.numeric.ray_sphere_roots`) and planes (the a of
A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0, solved by
:func:`course.numeric.ray_plane_parameter`). The nearest hit with t > 0 (the
workbook's one visibility rule, as in ``numeric.intersect_ray_sphere(...).t_visible``) is
what the pixel shows; its brightness follows Lambert's law with the normal û_r at the hit; a
shadow ray from the hit towards the light decides whether the light is blocked; a
mirror surface adds one bounce.

Everything is vectorised over the pixels with NumPy in float64 and computed tile by
tile (a few rows of the image at a time), so memory stays bounded for any image size.

A scene is plain data (:class:`Scene` with :class:`Sphere`, :class:`PlaneSurface`,
:class:`Camera` and :class:`Light`) that a student can edit:

>>> scene = lecture_scene()
>>> image = render(scene, 64, 36)
>>> image.shape, bool(image.min() >= 0.0), bool(image.max() <= 1.0)
((36, 64, 3), True, True)
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from course import validate
from course.culling import (PixelRectangles, SphereHierarchy, candidate_pairs, pairs_in_hierarchy,
                            sphere_hierarchy)
from course.numeric import as_plane, ray_plane_parameter, ray_sphere_roots
from course.tolerances import EPS, TOL

__all__ = [
    "Sphere",
    "PlaneSurface",
    "Camera",
    "Light",
    "Scene",
    "lecture_scene",
    "many_spheres_scene",
    "check_scene",
    "ScreenFrame",
    "screen_frame",
    "pixel_centres",
    "primary_rays",
    "Hits",
    "nearest_hits",
    "trace",
    "shadow_rays_blocked",
    "render",
    "subpixel_positions",
    "MAX_SAMPLES",
    "SPAWN_OFFSET_ULPS",
    "MAX_SCENE_SPHERES",
]

Colour = tuple[float, float, float]


# --------------------------------------------------------------------------------------
# The scene: plain data
# --------------------------------------------------------------------------------------


@dataclasses.dataclass
class Sphere:
    """The sphere (x − h)² + (y − k)² + (z − l)² = r².

    Attributes
    ----------
    centre : (h, k, l)
    r : float
        The radius, r > 0.
    colour : (red, green, blue), each in [0, 1]
    mirror : float
        The fraction of light the surface reflects like a mirror, in [0, 1]; the
        rest is diffuse (Lambert).
    """

    centre: Sequence[float]
    r: float
    colour: Colour = (0.8, 0.8, 0.8)
    mirror: float = 0.0


@dataclasses.dataclass
class PlaneSurface:
    """The plane A·x + B·y + C·z + D = 0 as a surface of the scene.

    Attributes
    ----------
    plane : (A, B, C, D)
    colour : (red, green, blue), each in [0, 1]
    mirror : float
        As for :class:`Sphere`.
    checker : float or None
        The side of the squares of a checkerboard drawn on the plane (the dark squares
        have half the colour), or None for a plain colour.
    """

    plane: Sequence[float]
    colour: Colour = (0.8, 0.8, 0.8)
    mirror: float = 0.0
    checker: float | None = None


@dataclasses.dataclass
class Camera:
    """The camera at E looking through its screen A·x + B·y + C·z + D = 0.

    The screen is the rectangle on that plane centred on the foot of the perpendicular
    from E (the point of the screen straight ahead), ``width`` wide, as high as the
    image's aspect ratio makes it (square pixels), and upright: its vertical side is
    ``up`` projected onto the screen.

    Attributes
    ----------
    E : (x_c, y_c, z_c)
        The camera, the eye of the primary rays.
    screen : (A, B, C, D)
    width : float
        The width of the screen rectangle, in scene units.
    up : (3,) float
        Which way is up in the picture; must not be perpendicular to the screen.
    """

    E: Sequence[float]
    screen: Sequence[float]
    width: float
    up: Sequence[float] = (0.0, 1.0, 0.0)


@dataclasses.dataclass
class Light:
    """A point light at ``position`` with brightness ``intensity`` (no fall-off)."""

    position: Sequence[float]
    intensity: float = 1.0


@dataclasses.dataclass
class Scene:
    """Everything :func:`render` needs.

    Attributes
    ----------
    camera : Camera
    light : Light
    spheres : list of Sphere
    planes : list of PlaneSurface
    ambient : float
        The brightness of a surface that the light does not reach, in [0, 1], so that
        shadows are dark but not black.
    background : (red, green, blue)
        The colour of a ray that hits nothing.
    shadow_offset : float or None
        How far a shadow ray or a mirror ray starts off the surface, along the normal
        n̂ at the hit P. A hit point computed in float64 lies off its surface by
        rounding, a few ulp of the numbers it was computed from; a ray started exactly
        at P can hit its own surface at t ≈ 0 and shadow it ("shadow acne").
        None (the default) picks the step for each hit from those numbers:
        :data:`SPAWN_OFFSET_ULPS` times EPS times their size, far above the rounding
        and far below anything visible at every scale the ray tracer accepts
        (:data:`SCENE_SIZE_LIMITS`), so that the picture of k·scene is the picture of
        scene. A fixed step cannot do both: 10⁻⁶, the old default, is a visible gap in
        a scene 10⁻⁶ across, and no larger than the rounding in a scene 10⁹ across. A
        number is such a fixed distance in scene units, the same for every hit; 0 shows
        the acne.
    """

    camera: Camera
    light: Light
    spheres: list[Sphere] = dataclasses.field(default_factory=list)
    planes: list[PlaneSurface] = dataclasses.field(default_factory=list)
    ambient: float = 0.15
    background: Colour = (0.62, 0.75, 0.92)
    shadow_offset: float | None = None


def lecture_scene() -> Scene:
    """Three spheres (one a mirror) on a checkered ground plane y = 0, and one light.

    The camera at E = (0, 1.6, 6) looks along −z through the screen z = 5 (the plane
    0·x + 0·y + 1·z − 5 = 0), so that +x is to the right and +y is up in the picture.

    >>> scene = lecture_scene()
    >>> len(scene.spheres), len(scene.planes)
    (3, 1)
    """
    return Scene(
        camera=Camera(E=(0.0, 1.6, 6.0), screen=(0.0, 0.0, 1.0, -5.0), width=1.6),
        light=Light(position=(-4.0, 6.0, 5.0)),
        spheres=[
            Sphere(centre=(0.0, 1.0, 0.0), r=1.0, colour=(0.85, 0.25, 0.2)),
            Sphere(centre=(-2.3, 0.7, -1.2), r=0.7, colour=(0.2, 0.45, 0.85)),
            Sphere(centre=(2.1, 0.9, -1.0), r=0.9, colour=(0.9, 0.9, 0.9), mirror=0.6),
        ],
        planes=[PlaneSurface(plane=(0.0, 1.0, 0.0, 0.0), colour=(0.85, 0.8, 0.7), checker=1.0)],
    )


#: The most spheres :func:`many_spheres_scene` makes. Each Sphere is a Python object of about
#: half a kilobyte (50 MB for the limit) and takes seconds per hundred thousand to make and
#: to pack for the tracer; far beyond it the scene no longer fits in a laptop's memory.
MAX_SCENE_SPHERES = 100_000


def many_spheres_scene(count: int, seed: int = 0) -> Scene:
    """The lecture's camera, light and ground, with ``count`` random spheres of radius 0.6/√count.

    The spheres stand on or float above the ground y = 0 in the box −3 ≤ x ≤ 3,
    −4 ≤ z ≤ 1, up to y = 2.5, in front of the camera; together they cover about the
    same area whatever their number. Every fifth is a mirror. The same ``seed`` gives
    the same scene.

    >>> scene = many_spheres_scene(100)
    >>> len(scene.spheres), scene.spheres[0].r
    (100, 0.06)
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise ValueError(f"count is the number of spheres: a whole number ≥ 1, got {count!r}")
    if count > MAX_SCENE_SPHERES:
        raise ValueError(f"count = {count:,} spheres is more than the limit of {MAX_SCENE_SPHERES:,}: "
                         "each sphere is a Python object of about half a kilobyte, and far beyond "
                         "the limit the scene would not fit in a laptop's memory")
    seed = validate.count(seed, "seed", minimum=0)
    rng = np.random.default_rng(seed)
    r = 0.6 / np.sqrt(count)
    x = rng.uniform(-3.0, 3.0, count)
    y = rng.uniform(r, 2.5, count)
    z = rng.uniform(-4.0, 1.0, count)
    colours = rng.uniform(0.2, 0.95, (count, 3))
    base = lecture_scene()
    spheres = [Sphere(centre=(float(x[i]), float(y[i]), float(z[i])), r=float(r),
                      colour=tuple(float(c) for c in colours[i]), mirror=0.6 if i % 5 == 4 else 0.0)
               for i in range(count)]
    return Scene(camera=base.camera, light=base.light, spheres=spheres, planes=base.planes)


# --------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------


#: The largest |coordinate|, radius or screen width a scene may have, and the smallest
#: scene size: the squares |f|² and r² of the ray–sphere quadratic must stay inside float64
#: (10³⁰⁸), so a scene of size beyond 10¹⁵⁰ (or entirely below 10⁻¹⁵⁰) cannot be traced
#: right. Scale such a scene instead: within the limits the picture of k·scene is the
#: picture of scene (the default shadow offset follows the scale: SPAWN_OFFSET_ULPS), except
#: where the checkerboard is finer than a pixel (tests/test_raytrace_scale.py).
SCENE_SIZE_LIMITS = (1e-150, 1e150)


def _check_scene_size(scene: Scene, spheres: "_SphereArrays | None" = None) -> None:
    sizes = [float(np.max(np.abs(np.asarray(scene.camera.E, dtype=float)))),
             float(scene.camera.width),
             float(np.max(np.abs(np.asarray(scene.light.position, dtype=float))))]
    if spheres is not None:
        if len(spheres.radii):
            sizes += [float(np.max(np.abs(spheres.centres))), float(np.max(spheres.radii))]
    else:
        for sphere in scene.spheres:
            sizes.append(float(np.max(np.abs(np.asarray(sphere.centre, dtype=float)))))
            sizes.append(float(sphere.r))
    for surface in list(scene.planes) + [PlaneSurface(scene.camera.screen)]:
        plane = as_plane(surface.plane)
        sizes.append(abs(plane.D) / float(np.linalg.norm(plane.normal)))
    low, high = SCENE_SIZE_LIMITS
    largest = max(sizes)
    if largest > high:
        raise ValueError(
            f"the scene reaches {largest:.3g} from the origin (a coordinate, radius, width or "
            f"plane distance), beyond the ray tracer's limit of {high:g}: the squares in the "
            "ray–sphere quadratic would overflow float64; scale the scene down"
        )
    if largest < low:
        raise ValueError(
            f"the whole scene is smaller than {low:g} (its largest size is {largest:.3g}): the "
            "squares in the ray–sphere quadratic would underflow float64; scale the scene up"
        )


class _SphereArrays(NamedTuple):
    """The spheres of a scene as arrays, checked."""

    centres: NDArray[np.float64]   # (S, 3)
    radii: NDArray[np.float64]     # (S,)
    colours: NDArray[np.float64]   # (S, 3)
    mirrors: NDArray[np.float64]   # (S,)


#: The kinds of number a "plain" sphere holds (see _plain_spheres); bool is not among them.
_PLAIN_NUMBERS = frozenset({float, int, np.float64, np.float32, np.int64, np.int32})
_PLAIN_TRIPLES = frozenset({tuple, list})


def _plain_spheres(spheres) -> _SphereArrays | None:
    """The spheres as arrays when every one is plain and valid, else None.

    Plain: a :class:`Sphere` whose centre and colour are tuples or lists of three numbers
    of a kind in :data:`_PLAIN_NUMBERS` and whose r and mirror are such numbers. Valid:
    what the checks of :func:`check_scene` ask (finite centres, r > 0, colours and mirror
    in [0, 1]). The kinds are looked at once per list (sets of types, no Python loop per
    sphere) and the values once per array, so 10,000 spheres take milliseconds instead of
    the half second of one check per sphere. Anything else (another kind of number, an
    array as a centre, a value out of range) gives None, and the checks then run sphere
    by sphere and say what is wrong, as before.
    """
    if not spheres or set(map(type, spheres)) != {Sphere}:
        return None
    centres = [sphere.centre for sphere in spheres]
    colours = [sphere.colour for sphere in spheres]
    radii = [sphere.r for sphere in spheres]
    mirrors = [sphere.mirror for sphere in spheres]
    for triples in (centres, colours):
        if not set(map(type, triples)) <= _PLAIN_TRIPLES or set(map(len, triples)) != {3}:
            return None
        if not set(map(type, itertools.chain.from_iterable(triples))) <= _PLAIN_NUMBERS:
            return None
    if not (set(map(type, radii)) | set(map(type, mirrors))) <= _PLAIN_NUMBERS:
        return None
    try:
        arrays = _SphereArrays(np.array(centres, dtype=float), np.array(radii, dtype=float),
                               np.array(colours, dtype=float), np.array(mirrors, dtype=float))
    except (OverflowError, TypeError, ValueError):
        return None
    with np.errstate(invalid="ignore"):
        valid = (np.all(np.isfinite(arrays.centres)) and np.all(np.isfinite(arrays.radii))
                 and np.all(arrays.radii > 0)
                 and np.all((arrays.colours >= 0) & (arrays.colours <= 1))
                 and np.all((arrays.mirrors >= 0) & (arrays.mirrors <= 1)))
    return arrays if valid else None


def check_scene(scene: Scene) -> None:
    """Raise ValueError, in the lecture's words, for anything :func:`render` cannot draw.

    Checked: every sphere has a finite centre (h, k, l) and r > 0; every plane is a
    plane (A, B, C) ≠ 0; colours lie in [0, 1]; the camera is not on its screen, the
    screen has a positive width and ``up`` is not perpendicular to the screen; the
    light is a finite point with intensity ≥ 0.
    """
    _check_scene(scene)


def _check_scene(scene: Scene) -> _SphereArrays:
    """check_scene, returning the spheres as arrays."""
    validate.instance(scene, Scene, "scene", "a Scene (see lecture_scene())")
    validate.instance(scene.camera, Camera, "scene.camera", "a Camera")
    validate.instance(scene.light, Light, "scene.light", "a Light")
    for field in ("spheres", "planes"):
        validate.instance(getattr(scene, field), (list, tuple), f"scene.{field}", "a list")
    arrays = _plain_spheres(scene.spheres)
    for index, sphere in enumerate(scene.spheres if arrays is None else ()):
        name = f"spheres[{index}]"
        validate.instance(sphere, Sphere, name, "a Sphere")
        validate.point(sphere.centre, f"{name}.centre", what="the centre (h, k, l)")
        validate.sphere(sphere.centre, sphere.r, f"{name}.centre", f"{name}.r")
        validate.colour(sphere.colour, f"{name}.colour")
        validate.fraction(sphere.mirror, f"{name}.mirror")
    for index, surface in enumerate(scene.planes):
        name = f"planes[{index}]"
        validate.instance(surface, PlaneSurface, name, "a PlaneSurface")
        as_plane(surface.plane, f"{name}.plane")
        validate.colour(surface.colour, f"{name}.colour")
        validate.fraction(surface.mirror, f"{name}.mirror")
        if surface.checker is not None:
            validate.positive(surface.checker, f"{name}.checker", " (the side of a square, or None)")
    validate.point(scene.light.position, "light.position")
    validate.non_negative(scene.light.intensity, "light.intensity")
    validate.fraction(scene.ambient, "ambient")
    validate.colour(scene.background, "background")
    if scene.shadow_offset is not None:
        validate.non_negative(scene.shadow_offset, "shadow_offset", " (it is a distance, or None)")
    # The camera is checked too, but only after the scene's size: a camera ~10⁻²⁰⁰ from
    # its screen in a scene of size 10⁻²⁰⁰ is not "on" it, and the limit is the reason.
    validate.point(scene.camera.E, "camera.E", what="the camera (x_c, y_c, z_c)")
    as_plane(scene.camera.screen, "camera.screen")
    validate.positive(scene.camera.width, "camera.width", " (the width of the screen)")
    if arrays is None:
        spheres = scene.spheres
        arrays = _SphereArrays(np.array([s.centre for s in spheres], dtype=float).reshape(-1, 3),
                               np.array([s.r for s in spheres], dtype=float),
                               np.array([s.colour for s in spheres], dtype=float).reshape(-1, 3),
                               np.array([s.mirror for s in spheres], dtype=float))
    _check_scene_size(scene, arrays)
    screen_frame(scene.camera, 1, 1)
    return arrays


# --------------------------------------------------------------------------------------
# The camera and its screen
# --------------------------------------------------------------------------------------


class ScreenFrame(NamedTuple):
    """Where the screen rectangle lies.

    Attributes
    ----------
    E : (3,) float
        The camera.
    centre : (3,) float
        The foot of the perpendicular from E onto the screen: the middle of the picture.
    right, up : (3,) float
        Unit vectors along the screen's horizontal and vertical sides; right = forward × up.
    forward : (3,) float
        The unit normal of the screen that points from E towards it.
    width, height : float
        The size of the screen rectangle in scene units.
    """

    E: NDArray[np.float64]
    centre: NDArray[np.float64]
    right: NDArray[np.float64]
    up: NDArray[np.float64]
    forward: NDArray[np.float64]
    width: float
    height: float


def screen_frame(camera: Camera, width: int, height: int) -> ScreenFrame:
    """The screen rectangle of ``camera`` for an image of width × height pixels.

    Examples
    --------
    The lecture scene's camera at z = 6 looks along −z at the screen z = 5:

    >>> frame = screen_frame(lecture_scene().camera, 640, 360)
    >>> frame.centre.tolist(), frame.forward.tolist(), frame.right.tolist()
    ([0.0, 1.6, 5.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0])
    """
    validate.instance(camera, Camera, "camera", "a Camera")
    pixels_wide, pixels_high = validate.image_size(width, height)
    screen = as_plane(camera.screen, "camera.screen")
    E = validate.point(camera.E, "camera.E", what="the camera (x_c, y_c, z_c)")
    up_wanted = validate.point(camera.up, "camera.up", what="a direction")
    screen_width = validate.positive(camera.width, "camera.width", " (the width of the screen)")
    normal = screen.normal
    # d_s: how far the screen is in front of the camera, times |n| (as in notebook 03).
    d_s = -(normal @ E + screen.D)
    # The size of this camera's scene, with no floor: a scene 10⁻¹⁰⁰ across is as good as
    # one 1 across (the ray tracer's limits are SCENE_SIZE_LIMITS).
    scale = max(float(np.max(np.abs(E))), abs(screen.D) / np.linalg.norm(normal), screen_width)
    if abs(d_s) / np.linalg.norm(normal) <= TOL.on_plane * scale:
        raise ValueError(
            "the camera lies on its screen A·x + B·y + C·z + D = 0: every ray from it meets "
            "the screen at the camera itself; move the camera off the screen"
        )
    forward = np.sign(d_s) * screen.unit_normal
    centre = E + (d_s / (normal @ normal)) * normal
    up_in_screen = up_wanted - (up_wanted @ forward) * forward
    up_length = np.linalg.norm(up_in_screen)
    if up_length <= TOL.degenerate * max(1.0, float(np.linalg.norm(up_wanted))):
        raise ValueError(
            "camera.up is perpendicular to the screen (or zero): it gives no direction on the "
            "screen for 'up'; choose an up that lies (partly) in the screen"
        )
    up = up_in_screen / up_length
    right = np.cross(forward, up)
    # + 0.0 turns −0.0 into 0.0 so that printed frames read naturally.
    return ScreenFrame(E, centre + 0.0, right + 0.0, up + 0.0, forward + 0.0,
                       screen_width, screen_width * pixels_high / pixels_wide)


def _pixel_offsets(frame: ScreenFrame, width: int, height: int,
                   within: tuple[float, float] = (0.5, 0.5)):
    """Horizontal offsets of the pixel columns and vertical offsets of the rows from the centre.

    ``within`` is where in each pixel the ray passes, as fractions of the pixel from its
    left and top edges: (0.5, 0.5) is the pixel's centre.
    """
    across = ((np.arange(width) + within[0]) / width - 0.5) * frame.width
    down = (0.5 - (np.arange(height) + within[1]) / height) * frame.height
    return across, down


def subpixel_positions(samples: int) -> list[tuple[float, float]]:
    """Where the rays of one pixel pass when it takes ``samples`` rays: a k × k grid, k² = samples.

    Each position is (across, down) in the pixel as fractions of its width and height,
    the centres of k × k equal cells (a regular grid: the same image on every run).

    Examples
    --------
    >>> subpixel_positions(1)
    [(0.5, 0.5)]
    >>> subpixel_positions(4)
    [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75)]
    """
    count = validate.count(samples, "samples", minimum=1, maximum=MAX_SAMPLES)
    side = int(round(count ** 0.5))
    if side * side != count:
        raise ValueError(f"samples must be a square number (1, 4, 9, 16, …): the rays of a "
                         f"pixel lie on a k × k grid; got {count}")
    cells = [(index + 0.5) / side for index in range(side)]
    return [(across, down) for down in cells for across in cells]


def pixel_centres(camera: Camera, width: int, height: int) -> NDArray[np.float64]:
    """P₁ for every pixel: the centres of the pixels on the screen, shape (height, width, 3).

    Row 0 is the top of the picture, column 0 its left side, as in an image array.
    """
    frame = screen_frame(camera, width, height)
    across, down = _pixel_offsets(frame, width, height)
    return (frame.centre + across[None, :, None] * frame.right
            + down[:, None, None] * frame.up)


def primary_rays(camera: Camera, width: int, height: int) -> NDArray[np.float64]:
    """v̂ = (P₁ − E)/|P₁ − E| for every pixel, shape (height, width, 3)."""
    offsets = pixel_centres(camera, width, height) - validate.point(camera.E, "camera.E")
    return offsets / np.linalg.norm(offsets, axis=-1, keepdims=True)


# --------------------------------------------------------------------------------------
# The scene packed into arrays, once per render
# --------------------------------------------------------------------------------------


class _Packed(NamedTuple):
    """The scene as arrays; object k < n_spheres is a sphere, the rest are planes."""

    centres: NDArray[np.float64]        # (S, 3)
    radii: NDArray[np.float64]          # (S,)
    plane_normals: NDArray[np.float64]  # (P, 3), (A, B, C) as given
    plane_D: NDArray[np.float64]        # (P,)
    plane_unit_normals: NDArray[np.float64]  # (P, 3)
    # Per object k (spheres, then planes), and one extra entry for "no hit" (index −1),
    # so that np.take(table, index) looks them up for every ray at once.
    colours: NDArray[np.float64]        # (3, K + 1)
    mirrors: NDArray[np.float64]        # (K + 1,)
    normal_centres: NDArray[np.float64]  # (3, K + 1): (h, k, l) of a sphere, 0 for a plane
    normal_scales: NDArray[np.float64]   # (K + 1,): 1/r of a sphere, 0 for a plane
    flat_normals: NDArray[np.float64]    # (3, K + 1): 0 for a sphere, n̂ of a plane
    checkers: list[tuple[int, float, NDArray[np.float64], NDArray[np.float64]]]
    light: NDArray[np.float64]
    intensity: float
    ambient: float
    background: NDArray[np.float64]
    offset: float | None             # Scene.shadow_offset: None = per hit (_spawn_offsets)
    hierarchy: SphereHierarchy | None  # boxes inside boxes around the spheres, for mirror rays
    # Per object k (and 0 for "no hit"): the size of the numbers its intersection test
    # works with, max|h|, |k|, |l| + r for a sphere and |D|/|n| for a plane (_spawn_offsets).
    surface_sizes: NDArray[np.float64]  # (K + 1,)


def _pack(scene: Scene, many_origins: bool | str = True) -> _Packed:
    """The scene as arrays, with the sphere index of rays that do not share an origin
    (mirror rays) when ``many_origins`` is True, or is "mirrors" and a surface is a mirror;
    False skips it (a trace of primary rays, shadow rays, a render without a bounce)."""
    spheres = _check_scene(scene)
    centres, radii = spheres.centres, spheres.radii
    planes = [as_plane(p.plane) for p in scene.planes]
    plane_normals = np.array([p.normal for p in planes], dtype=float).reshape(-1, 3)
    plane_D = np.array([p.D for p in planes], dtype=float)
    plane_unit_normals = np.array([p.unit_normal for p in planes], dtype=float).reshape(-1, 3)
    surfaces = list(scene.spheres) + list(scene.planes)
    colours = np.concatenate([spheres.colours,
                              np.array([s.colour for s in scene.planes], dtype=float).reshape(-1, 3),
                              np.array([scene.background], dtype=float)]).T.copy()
    mirrors = np.concatenate([spheres.mirrors, np.array([s.mirror for s in scene.planes] + [0.0], dtype=float)])
    count = len(surfaces) + 1
    normal_centres = np.zeros((3, count))
    normal_centres[:, :len(radii)] = centres.T
    normal_scales = np.zeros(count)
    normal_scales[:len(radii)] = 1.0 / radii
    flat_normals = np.zeros((3, count))
    flat_normals[:, len(radii):len(surfaces)] = plane_unit_normals.T
    checkers = []
    for index, surface in enumerate(scene.planes):
        if surface.checker is not None:
            first, second = _plane_basis(plane_unit_normals[index])
            checkers.append((len(scene.spheres) + index, float(surface.checker), first, second))
    return _Packed(centres, radii, plane_normals, plane_D, plane_unit_normals, colours, mirrors,
                   normal_centres, normal_scales, flat_normals, checkers, np.asarray(scene.light.position, dtype=float),
                   float(scene.light.intensity), float(scene.ambient),
                   np.asarray(scene.background, dtype=float),
                   None if scene.shadow_offset is None else float(scene.shadow_offset),
                   (sphere_hierarchy(centres, radii)
                    if len(radii) >= CULL_FROM_SPHERES and (many_origins is True or (
                        many_origins == "mirrors" and bool(np.any(mirrors > 0)))) else None),
                   _surface_sizes(centres, radii, plane_normals, plane_D))


def _surface_sizes(centres, radii, plane_normals, plane_D) -> NDArray[np.float64]:
    """max(|h|, |k|, |l|) + r per sphere, |D|/|n| per plane, then 0 for "no hit"."""
    sphere_sizes = np.max(np.abs(centres), axis=1, initial=0.0) + radii
    # hypot, not the square root of a sum of squares: (A, B, C) may be 10²⁰⁰ long.
    plane_sizes = np.abs(plane_D) / np.hypot(np.hypot(plane_normals[:, 0], plane_normals[:, 1]),
                                             plane_normals[:, 2])
    return np.concatenate([sphere_sizes, plane_sizes, [0.0]])


def _plane_basis(unit_normal: NDArray[np.float64]):
    """Two unit vectors in the plane, perpendicular to each other and to n̂."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(unit_normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    first = helper - (helper @ unit_normal) * unit_normal
    first /= np.linalg.norm(first)
    return first, np.cross(unit_normal, first)


# --------------------------------------------------------------------------------------
# Rays against the scene. Rays are stored as component arrays of shape (3, n), so that
# x, y and z are each contiguous; the kernels take the (n, 3) view ``.T`` of them.
# An origin shared by all rays has shape (3, 1) and broadcasts.
# --------------------------------------------------------------------------------------


def _columns(rays: NDArray[np.float64], rows: NDArray[np.intp]) -> NDArray[np.float64]:
    """The rays ``rows`` of a (3, n) array (np.take is several times faster than [:, rows])."""
    return np.take(rays, rows, axis=1)


def _cone_candidates(apex: NDArray[np.float64], directions: NDArray[np.float64],
                     centre: NDArray[np.float64], r: float, sign: float = 1.0):
    """Indices of the rays from ``apex`` (along sign·d̂) that can meet the sphere, or None for all.

    Seen from the apex, the sphere fills a cone of half-angle α with sin α = r/|f|;
    only rays inside it can hit. This is a cheap filter before the exact intersection,
    widened by the tangent band and by rounding so that it never drops a hit.
    """
    towards = centre - apex
    distance = float(np.sqrt(towards @ towards))
    widened = r * (1.0 + TOL.tangent)
    if distance <= widened:
        return None
    cos_limit = np.sqrt(1.0 - (widened / distance) ** 2) - TOL.rounding
    cosine = towards @ directions
    if sign < 0:
        cosine = -cosine
    return np.flatnonzero(cosine >= cos_limit * distance)


def _sphere_entry(origins, directions, centre, r, t_min):
    """The smallest t > t_min where each ray meets the sphere, NaN where none."""
    f = (origins - centre[:, None]).T
    _, t1, t2, _ = ray_sphere_roots(f, directions.T, r)
    with np.errstate(invalid="ignore"):
        t = np.where(t1 > t_min, t1, t2)
        return np.where(t > t_min, t, np.nan)


def nearest_hits(scene: Scene, origins, directions, t_min: float = 0.0):
    """The nearest object each ray meets beyond t_min: (t, index), index −1 for none.

    Parameters
    ----------
    scene : Scene
    origins : (3,) or (N, 3) float
        One origin for every ray, or one per ray.
    directions : (3,) or (N, 3) float
        Any non-zero length: normalised here, so that t is a distance.
    t_min : float
        Hits at t ≤ t_min are ignored. The default 0 is the workbook's one visibility
        rule, the first t > 0, also used by :func:`course.numeric.intersect_ray_sphere`
        (``t_visible``): an eye on a sphere's surface sees its far side when it looks
        in, and nothing of that sphere when it looks out or along the tangent plane.

    Returns
    -------
    t : (N,) float
        The distance to the nearest hit, NaN where the ray hits nothing.
    index : (N,) int
        Which object was hit: 0 … S − 1 the spheres, S … S + P − 1 the planes, −1 nothing.
    """
    packed = _pack(scene)
    origin_rows = validate.points(origins, "origins", what="a ray origin")
    direction_rows = validate.directions(directions, "directions")
    count, _ = validate.common_count(origins=origin_rows, directions=direction_rows)
    t_min = validate.finite(t_min, "t_min")
    origins = origin_rows.values
    origins = origins.reshape(3, 1) if origin_rows.single else np.ascontiguousarray(origins.T)
    directions = np.ascontiguousarray(direction_rows.broadcast(count).T)
    return _nearest(packed, origins, directions, t_min)


#: From this many spheres on, rays that share an apex are culled with
#: :func:`course.culling.candidate_pairs` (one grid per tile); below it, a cone test per
#: sphere over all rays is cheaper than building the grid.
CULL_FROM_SPHERES = 8


def _scale(*arrays) -> float:
    """The largest absolute coordinate involved, at least 1 (for rounding margins)."""
    return max([1.0] + [float(np.max(np.abs(array))) for array in arrays if array.size])


def _nearest(packed: _Packed, origins, directions, t_min: float, accelerate: bool = True,
             pairs=None, every_ray=()):
    """(t, index) of the nearest hit of each ray; ``pairs`` = culled (ray, sphere) pairs
    made by the caller (the primary rays of a tile, culling.PixelRectangles), or None;
    ``every_ray``: spheres to test against every ray besides the pairs, one at a time."""
    count = directions.shape[1]
    best_t = np.full(count, np.inf)
    best_index = np.full(count, -1, dtype=np.intp)
    shared_origin = origins.shape[1] == 1
    if not accelerate:
        pairs = None
    elif pairs is None and t_min >= 0 and len(packed.radii) >= CULL_FROM_SPHERES:
        scale = _scale(origins, packed.centres)
        if shared_origin:
            pairs = candidate_pairs(origins[:, 0], directions, packed.centres, packed.radii, scale)
        else:
            pairs = pairs_in_hierarchy(origins, directions, packed.hierarchy, scale)
    if pairs is not None:
        _nearest_of_pairs(packed, origins, directions, t_min, pairs, best_t, best_index)
        # A sphere around or beside E (the RTIOW ground) would be paired with every ray:
        # one pass over the rays' contiguous arrays costs less than a gather per pair.
        # Its index decides a tie, as in the loop over spheres in order.
        for k in every_ray:
            t = _sphere_entry(origins, directions, packed.centres[k], packed.radii[k], t_min)
            closer = (t < best_t) | ((t == best_t) & (k < best_index))
            best_t[closer] = t[closer]
            best_index[closer] = k
    else:
        for k, (centre, r) in enumerate(zip(packed.centres, packed.radii)):
            rows = (_cone_candidates(origins[:, 0], directions, centre, r)
                    if shared_origin and accelerate else None)
            if rows is None:
                t = _sphere_entry(origins, directions, centre, r, t_min)
                closer = t < best_t
                best_t[closer] = t[closer]
                best_index[closer] = k
            elif rows.size:
                t = _sphere_entry(origins, _columns(directions, rows), centre, r, t_min)
                closer = t < best_t[rows]
                best_t[rows[closer]] = t[closer]
                best_index[rows[closer]] = k
    first_plane = len(packed.radii)
    for k, (normal, D) in enumerate(zip(packed.plane_normals, packed.plane_D)):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ray_plane_parameter(origins.T, directions.T, normal, D)
            closer = (t > t_min) & (t < best_t)
        best_t[closer] = t[closer]
        best_index[closer] = first_plane + k
    best_t[best_index < 0] = np.nan
    return best_t, best_index


def _nearest_of_pairs(packed: _Packed, origins, directions, t_min, pairs, best_t, best_index):
    """The nearest sphere of each ray among its culled (ray, sphere) pairs, in place.

    The same answer as testing the spheres one after another with ``t < best_t``: the
    smallest t, and of equal t the sphere that comes first.
    """
    rays, spheres = pairs
    if rays.size == 0:
        return
    # The same arithmetic, element by element, as _sphere_entry for one sphere at a time.
    if origins.shape[1] == 1:
        f = origins[:, 0] - packed.centres[spheres]
    else:
        f = np.take(origins, rays, axis=1).T - packed.centres[spheres]
    _, t1, t2, _ = ray_sphere_roots(f, np.take(directions, rays, axis=1).T, packed.radii[spheres])
    with np.errstate(invalid="ignore"):
        t = np.where(t1 > t_min, t1, t2)
        hit = t > t_min
    rays, spheres, t = rays[hit], spheres[hit], t[hit]
    np.minimum.at(best_t, rays, t)
    nearest = t == best_t[rays]
    first = np.full(len(best_t), len(packed.radii), dtype=np.intp)
    np.minimum.at(first, rays[nearest], spheres[nearest])
    found = first < len(packed.radii)
    best_index[found] = first[found]


def _blocked(packed: _Packed, origins, directions, distances, accelerate: bool = True):
    """Whether something lies between each origin and the light (0 < t < distance)."""
    blocked = np.zeros(directions.shape[1], dtype=bool)
    pairs = None
    if accelerate and len(packed.radii) >= CULL_FROM_SPHERES:
        # Walked backwards, every shadow ray leaves the light along −d̂: one apex.
        pairs = candidate_pairs(packed.light, -directions, packed.centres, packed.radii,
                                _scale(origins, packed.light, packed.centres))
    if pairs is not None:
        rays, spheres = pairs
        if rays.size:
            f = np.take(origins, rays, axis=1).T - packed.centres[spheres]
            _, t1, t2, _ = ray_sphere_roots(f, np.take(directions, rays, axis=1).T,
                                            packed.radii[spheres])
            with np.errstate(invalid="ignore"):
                blocked[rays[(t2 > 0) & (t1 < distances[rays])]] = True
    else:
        for centre, r in zip(packed.centres, packed.radii):
            # The shadow ray, walked backwards, starts at the light: the same cone filter.
            rows = (_cone_candidates(packed.light, directions, centre, r, sign=-1.0)
                    if accelerate else None)
            if rows is None:
                rows = np.arange(directions.shape[1])
            if rows.size == 0:
                continue
            f = (_columns(origins, rows) - centre[:, None]).T
            _, t1, t2, _ = ray_sphere_roots(f, _columns(directions, rows).T, r)
            with np.errstate(invalid="ignore"):
                # The segment (0, distance) overlaps the interval [t1, t2] inside the sphere.
                blocked[rows] |= (t2 > 0) & (t1 < distances[rows])
    for normal, D in zip(packed.plane_normals, packed.plane_D):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ray_plane_parameter(origins.T, directions.T, normal, D)
            blocked |= (t > 0) & (t < distances)
    return blocked


#: The automatic shadow offset (``Scene.shadow_offset = None``), in units of EPS = 2⁻⁵²:
#: a shadow or mirror ray from the hit P = o + t·v̂ on object k starts at P + ε·n̂ with
#:
#:     ε = SPAWN_OFFSET_ULPS · EPS · (max|o| + t + s_k),
#:
#: s_k = max(|h|, |k|, |l|) + r for a sphere and |D|/|n| for a plane. Why these numbers:
#: rounding puts P off its surface by a few EPS times max|o| + t (the multiply and the add
#: of o + t·v̂; the error of t itself moves P mostly along the ray, its part off the
#: surface is again about EPS·t), and the new ray's own test against that surface,
#: |f| − r with f = P − (h, k, l) or n·P + D, errs by a few EPS times max|P| + s_k ≤
#: max|o| + t + s_k. Measured on the three scenes of tests/test_raytrace_scale.py, scaled
#: by 10⁻¹⁴⁰, 10⁻⁶, 1 and 10⁶ and moved by 10⁶: a factor of 1 still left acne at a few
#: pixels, 2 none; 32 leaves a 16-fold margin. The step is then 7·10⁻¹⁵ of the numbers
#: involved, far below a pixel at every scale the ray tracer accepts (unless a pixel is
#: itself as small as 10⁻¹⁴ of those numbers), so k·scene gives the picture of scene. A
#: larger factor is not safer: with 1024, reflections in a scene moved by 10⁶ already
#: changed colour by more than 10⁻⁶.
#: pbrt-v4 bounds the same rounding per coordinate (an error box around P) and starts
#: the ray outside it; one bound per hit is the same idea, a little wider.
SPAWN_OFFSET_ULPS = 32.0


def _spawn_offsets(packed: _Packed, origins, t, index):
    """ε of SPAWN_OFFSET_ULPS for each hit P = origin + t·v̂ on object ``index``, shape (n,)."""
    origin_size = np.max(np.abs(origins), axis=0)
    return (SPAWN_OFFSET_ULPS * EPS) * (origin_size + np.abs(t) + np.take(packed.surface_sizes, index))


def shadow_rays_blocked(scene: Scene, points, normals=None, offset: float | None = None):
    """Whether the light is hidden from each point: the shadow ray test.

    A shadow ray starts at P + ε·n̂ (P the hit point, n̂ the normal facing the
    light) and goes towards the light; the point is in shadow when the ray meets an
    object before the light. With ε = 0 the ray can meet its own surface at
    t ≈ 0 because P is off the surface by rounding: shadow acne.

    Parameters
    ----------
    scene : Scene
    points : (3,) or (N, 3) float
    normals : (3,) or (N, 3) float or None
        The normals (normalised here); None starts the rays at the points themselves.
    offset : float or None
        A fixed distance in scene units; None uses ``scene.shadow_offset``, and where that
        is None too, ε = SPAWN_OFFSET_ULPS·EPS·(max|P| + s) for each point P, s the largest
        surface size of the scene (max(|h|, |k|, |l|) + r of a sphere, |D|/|n| of a plane):
        the rule of :data:`SPAWN_OFFSET_ULPS` for a ray from P itself (o = P, t = 0) and,
        since the surface P lies on is not known here, the largest surface.

    Returns
    -------
    blocked : (N,) bool
    """
    packed = _pack(scene, many_origins=False)
    point_rows = validate.points(points, "points", what="a hit point")
    origins = np.ascontiguousarray(point_rows.values.T)
    if offset is not None:
        offset = validate.non_negative(offset, "offset", " (it is a distance)")
    if normals is not None:
        normal_rows = validate.directions(normals, "normals")
        count, _ = validate.common_count(points=point_rows, normals=normal_rows)
        if point_rows.single and not normal_rows.single:
            origins = np.broadcast_to(origins, (3, count))
        step = packed.offset if offset is None else offset
        if step is None:
            step = (SPAWN_OFFSET_ULPS * EPS) * (np.max(np.abs(origins), axis=0)
                                                + float(np.max(packed.surface_sizes)))
        origins = origins + step * normal_rows.broadcast(count).T
    to_light = packed.light[:, None] - origins
    distances = np.sqrt(np.einsum("ij,ij->j", to_light, to_light))
    return _blocked(packed, origins, to_light / distances, distances)


# --------------------------------------------------------------------------------------
# Hits, normals and shading for one tile of rays
# --------------------------------------------------------------------------------------


def _surface(packed: _Packed, origins, directions, t, index):
    """Hit points P = E + t·v̂ and unit normals n̂ there (û_r on a sphere), facing the ray."""
    points = origins + t * directions
    # One expression for every object, looked up per ray: n̂ = (P − c)·s + m, which is
    # û_r = (P − (h, k, l))/r on a sphere (c = (h, k, l), s = 1/r, m = 0) and the
    # plane's n̂ on a plane (s = 0, m = n̂). Lookups beat a loop of masks per object.
    scales = np.take(packed.normal_scales, index)
    normals = np.empty_like(points)
    for axis in range(3):
        centre = np.take(packed.normal_centres[axis], index)
        normals[axis] = (points[axis] - centre) * scales + np.take(packed.flat_normals[axis], index)
    # The side of the surface the ray sees: a plane from below, a sphere from inside.
    facing = np.einsum("ij,ij->j", normals, directions)
    normals *= np.where(facing > 0, -1.0, 1.0)
    return points, normals


def _albedo(packed: _Packed, points, index):
    """The colour of the surface at each hit, with the checkerboards drawn in."""
    colours = np.empty_like(points)
    for axis in range(3):
        colours[axis] = np.take(packed.colours[axis], index)
    for k, side, first, second in packed.checkers:
        squares = np.floor(first @ points / side) + np.floor(second @ points / side)
        # An odd number of squares from the origin: s − 2⌊s/2⌋ = 1 (float % is slow).
        dark = (index == k) & (squares - 2.0 * np.floor(0.5 * squares) == 1.0)
        colours *= np.where(dark, 0.5, 1.0)
    return colours


def _shade(packed: _Packed, points, normals, index, shadows: bool, offset,
           accelerate: bool = True):
    """Lambert: colour·(ambient + (1 − ambient)·intensity·max(0, n̂·l̂)), 0 in shadow.

    ``offset`` is the step ε off the surface: one distance, or one per ray (n,).
    """
    to_light = packed.light[:, None] - points
    distances = np.sqrt(np.einsum("ij,ij->j", to_light, to_light))
    to_light /= distances
    cosine = np.einsum("ij,ij->j", normals, to_light)
    hit = index >= 0
    brightness = np.where(hit & (cosine > 0), cosine, 0.0)
    lit = np.flatnonzero(brightness > 0)
    if shadows and lit.size:
        step = offset if np.ndim(offset) == 0 else np.take(offset, lit)
        origins = _columns(points, lit) + step * _columns(normals, lit)
        shadow_to_light = packed.light[:, None] - origins
        shadow_distances = np.sqrt(np.einsum("ij,ij->j", shadow_to_light, shadow_to_light))
        blocked = _blocked(packed, origins, shadow_to_light / shadow_distances, shadow_distances,
                           accelerate)
        brightness[lit[blocked]] = 0.0
    light = packed.ambient + (1.0 - packed.ambient) * packed.intensity * brightness
    shaded = _albedo(packed, points, index) * light
    return np.where(hit, shaded, packed.background[:, None])


def _render_rays(packed: _Packed, origins, directions, shadows: bool, bounce: bool,
                 offset: float | None, accelerate: bool = True, pairs=None, every_ray=()):
    """The colour seen along each ray, shape (3, n); offset None = ε per hit (SPAWN_OFFSET_ULPS).

    ``pairs``, ``every_ray``: the culled (ray, sphere) pairs of these rays and the spheres
    to test against all of them, or None and () (see _nearest)."""
    t, index = _nearest(packed, origins, directions, 0.0, accelerate, pairs, every_ray)
    t_hit = np.where(index >= 0, t, 0.0)
    points, normals = _surface(packed, origins, directions, t_hit, index)
    step = _spawn_offsets(packed, origins, t_hit, index) if offset is None else offset
    colour = _shade(packed, points, normals, index, shadows, step, accelerate)
    if bounce:
        mirror = packed.mirrors[index]
        rows = np.flatnonzero(mirror > 0)
        if rows.size:
            # The mirror direction r̂ = v̂ − 2(v̂·n̂)n̂, started off the surface like a shadow ray.
            d = _columns(directions, rows)
            n = _columns(normals, rows)
            reflected = d - 2.0 * np.einsum("ij,ij->j", d, n) * n
            start = _columns(points, rows) + (step if offset is not None else step[rows]) * n
            seen = _render_rays(packed, start, reflected, shadows, False, offset, accelerate)
            weight = mirror[rows]
            for axis in range(3):
                colour[axis, rows] = (1.0 - weight) * colour[axis, rows] + weight * seen[axis]
    return colour


# --------------------------------------------------------------------------------------
# The public entry points: whole images, tile by tile
# --------------------------------------------------------------------------------------


#: The most rays per pixel render(samples=...) takes (an 8 × 8 grid).
MAX_SAMPLES = 64

#: Rays per tile. 2¹⁶ rays keep each (n,) temporary at 512 KB, in the cache, and the
#: whole working set of a tile near 30 MB whatever the image size.
TILE_RAYS = 1 << 16


def _tiles(frame: ScreenFrame, width: int, height: int, tile_rays: int,
           within: tuple[float, float] = (0.5, 0.5)):
    """Yield (row slice, (3, n) unit directions of the primary rays through those rows)."""
    across, down = _pixel_offsets(frame, width, height, within)
    rows_per_tile = max(1, tile_rays // width)
    towards_centre = frame.centre - frame.E
    for top in range(0, height, rows_per_tile):
        rows = slice(top, min(height, top + rows_per_tile))
        directions = np.empty((3, (rows.stop - rows.start) * width))
        for axis in range(3):
            component = (towards_centre[axis] + frame.right[axis] * across[None, :]
                         + frame.up[axis] * down[rows, None])
            directions[axis] = component.ravel()
        directions /= np.sqrt(np.einsum("ij,ij->j", directions, directions))
        yield rows, directions


def _tile_pairs(rectangles: PixelRectangles | None, rows: slice):
    """(pairs, spheres for every ray) of one tile's primary rays, for _nearest; (None, ()) unculled."""
    if rectangles is None:
        return None, ()
    return rectangles.pairs(rows, everywhere=False), rectangles.everywhere


def _primary_pairs(packed: _Packed, frame: ScreenFrame, width: int, height: int,
                   within: tuple[float, float] = (0.5, 0.5), accelerate: bool = True):
    """The PixelRectangles of the primary rays, or None where they are not used."""
    if accelerate and len(packed.radii) >= CULL_FROM_SPHERES:
        return PixelRectangles(packed.centres, packed.radii, frame, width, height, within,
                               _scale(frame.E.reshape(3, 1), packed.centres))
    return None


#: One allocation of this size, made and dropped before the first tile (see _keep_tile_memory).
_ALLOCATOR_HINT_BYTES = 31 << 20


def _keep_tile_memory() -> None:
    """Let the C allocator keep one tile's memory for the next tile, instead of returning it.

    Each tile allocates and frees some 25 MB of NumPy temporaries. glibc's malloc (Linux)
    gives freed memory at the top of its heap back to the system as soon as more than
    twice its "mmap threshold" is free, so the next tile touches fresh pages again: a
    1920×1080 render then takes ~100,000 page faults, about 40 % of its time, in a fresh
    process and in a warm one alike. The threshold rises to the size of the largest block
    glibc has mapped and freed, up to 32 MB; one untouched 31 MB array, created and
    dropped, lifts it above a tile's working set, and the faults drop to a few hundred.
    Elsewhere (Windows, macOS) it is one allocation that touches no page.
    """
    np.empty(_ALLOCATOR_HINT_BYTES, dtype=np.uint8)


def _for_each_tile(work, frame, width, height, tile_rays, workers, within=(0.5, 0.5)):
    _keep_tile_memory()
    tiles = _tiles(frame, width, height, tile_rays, within)
    if workers <= 1:
        for rows, directions in tiles:
            work(rows, directions)
        return
    # NumPy releases the GIL inside its loops, so tiles can run side by side on threads.
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for future in [pool.submit(work, rows, directions) for rows, directions in tiles]:
            future.result()


class Hits(NamedTuple):
    """What each primary ray sees first.

    Attributes
    ----------
    t : (H, W) float
        The distance from E to the hit along v̂ (the depth), NaN where nothing is hit.
    index : (H, W) int
        The object hit: 0 … S − 1 the spheres, S … S + P − 1 the planes, −1 none.
    points : (H, W, 3) float
        The hit points E + t·v̂, NaN where nothing is hit.
    normals : (H, W, 3) float
        The unit normals at the hits (û_r on a sphere), turned towards the camera;
        0 where nothing is hit.
    """

    t: NDArray[np.float64]
    index: NDArray[np.intp]
    points: NDArray[np.float64]
    normals: NDArray[np.float64]


def trace(scene: Scene, width: int, height: int, *, tile_rays: int = TILE_RAYS,
          accelerate: bool = True) -> Hits:
    """Shoot one primary ray per pixel and return what each sees first (depth, normals).

    Examples
    --------
    The middle pixel looks straight ahead from E = (0, 1.6, 6) along −z and passes the
    centre (0, 1, 0) of sphere 0 at 0.6, so it meets it at t = 6 − √(1 − 0.6²) = 5.2:

    >>> hits = trace(lecture_scene(), 63, 35)
    >>> round(float(hits.t[17, 31]), 12), int(hits.index[17, 31])
    (5.2, 0)
    """
    packed = _pack(scene, many_origins=False)
    width, height = validate.image_size(width, height)
    tile_rays = validate.count(tile_rays, "tile_rays", minimum=1)
    frame = screen_frame(scene.camera, width, height)
    t_image = np.empty((height, width))
    index_image = np.empty((height, width), dtype=np.intp)
    points_image = np.empty((height, width, 3))
    normals_image = np.empty((height, width, 3))
    origin = frame.E.reshape(3, 1)
    rectangles = _primary_pairs(packed, frame, width, height, accelerate=accelerate)

    def work(rows, directions):
        pairs, every_ray = _tile_pairs(rectangles, rows)
        t, index = _nearest(packed, origin, directions, 0.0, accelerate, pairs, every_ray)
        _, normals = _surface(packed, origin, directions, np.where(index >= 0, t, 0.0), index)
        t_image[rows] = t.reshape(-1, width)
        index_image[rows] = index.reshape(-1, width)
        # Written straight into the (n, 3) rows of the images (views), axis by axis.
        point_rows = points_image[rows].reshape(-1, 3)
        normal_rows = normals_image[rows].reshape(-1, 3)
        for axis in range(3):
            # E + t·v̂ as in _surface, with t = NaN where nothing is hit: NaN points there.
            np.multiply(t, directions[axis], out=point_rows[:, axis])
            point_rows[:, axis] += origin[axis]
            normal_rows[:, axis] = normals[axis]

    _for_each_tile(work, frame, width, height, tile_rays, 1)
    return Hits(t_image, index_image, points_image, normals_image)


def render(scene: Scene, width: int, height: int, *, shadows: bool = True, bounce: bool = True,
           shadow_offset: float | None = None, tile_rays: int = TILE_RAYS,
           workers: int = 1, accelerate: bool = True, samples: int = 1) -> NDArray[np.float64]:
    """Ray-trace the scene: an image of shape (height, width, 3), floats in [0, 1].

    Parameters
    ----------
    scene : Scene
    width, height : int
        The image size in pixels, at most :data:`course.validate.MAX_IMAGE_PIXELS`
        (2²⁴ = 4096 × 4096) in all: beyond that the image alone takes more than 400 MB.
    shadows : bool
        Cast a shadow ray from every lit hit towards the light.
    bounce : bool
        Follow one mirror bounce from surfaces with ``mirror > 0``.
    shadow_offset : float or None
        A fixed distance in scene units that overrides ``scene.shadow_offset`` for every
        hit (0 shows shadow acne); None takes ``scene.shadow_offset``, whose default None
        picks the step per hit from the scene's own numbers (:data:`SPAWN_OFFSET_ULPS`).
    tile_rays : int
        About how many rays are traced at once; bounds the memory used.
    workers : int
        Threads that trace tiles side by side (the image is the same for any number).
    accelerate : bool
        Cull before testing: each ray is tested only against the spheres it can meet
        (:mod:`course.culling`). False tests every ray against every sphere; the
        image is the same to the last bit, only slower.
    samples : int
        Rays per pixel, a square number k² (1, 4, 9, 16, … up to :data:`MAX_SAMPLES`):
        supersampling. With 1 each pixel shows what the ray through its centre sees, so
        detail smaller than a pixel (the checkerboard towards the horizon) turns into
        moiré; with k² the pixel is the mean of the rays through a k × k grid in it
        (:func:`subpixel_positions`), which smooths it. The time grows k²-fold.

    Returns
    -------
    image : (height, width, 3) float
        Row 0 is the top of the picture.
    """
    packed = _pack(scene, many_origins="mirrors" if bounce is True or bounce is np.True_ else False)
    width, height = validate.image_size(width, height)
    offset = (packed.offset if shadow_offset is None
              else validate.non_negative(shadow_offset, "shadow_offset", " (it is a distance, or None)"))
    validate.instance(shadows, (bool, np.bool_), "shadows", "True or False")
    validate.instance(bounce, (bool, np.bool_), "bounce", "True or False")
    tile_rays = validate.count(tile_rays, "tile_rays", minimum=1)
    workers = validate.count(workers, "workers", minimum=1, maximum=64)
    positions = subpixel_positions(samples)
    frame = screen_frame(scene.camera, width, height)
    image = np.empty((height, width, 3))
    total = np.zeros((height, width, 3)) if len(positions) > 1 else image
    origin = frame.E.reshape(3, 1)

    rectangles = None

    def work(rows, directions):
        pairs, every_ray = _tile_pairs(rectangles, rows)
        colour = _render_rays(packed, origin, directions, shadows, bounce, offset, accelerate, pairs,
                              every_ray)
        image[rows] = colour.T.reshape(-1, width, 3)

    for within in positions:
        rectangles = _primary_pairs(packed, frame, width, height, within, accelerate)
        _for_each_tile(work, frame, width, height, tile_rays, workers, within)
        if total is not image:
            # Each sample's colour is clipped to [0, 1] as a pixel shows it, then averaged.
            total += np.clip(image, 0.0, 1.0)
    if total is not image:
        return np.divide(total, len(positions), out=total)
    return np.clip(image, 0.0, 1.0, out=image)
