"""Hypothesis strategies for the workbook's tests, in the lecture's notation.

The ranges are bounded on purpose: coordinates within ±COORDINATE_BOUND and
normals no shorter than MIN_NORMAL_LENGTH, so that a property that holds in exact
arithmetic also holds in float64 within a tolerance that is stated once, here.
Near-degenerate inputs (a plane whose normal is almost zero, a camera almost on
its screen) are the subject of the error tests, not of the property tests.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

__all__ = [
    "COORDINATE_BOUND",
    "MIN_NORMAL_LENGTH",
    "MIN_DEPTH",
    "coordinates",
    "points",
    "directions",
    "unit_vectors",
    "lengths",
    "planes",
    "small_integers",
    "integer_points",
    "integer_planes",
    "integer_directions",
    "cameras_and_screens",
    "points_in_front",
    "segments_in_front",
    "PYTHAGOREAN_QUADRUPLES",
    "rational_unit_directions",
    "integer_perspective_scenes",
    "radii",
    "spheres",
    "rays_and_spheres",
    "integer_ray_sphere_scenes",
]

#: |x|, |y|, |z| and |D| stay below this: large enough for scenes far from the origin,
#: small enough that rounding (≈ 10³·ε absolute) stays far below the test tolerances.
COORDINATE_BOUND = 1e3
#: |(A, B, C)| is at least this, and each coefficient at most 10 in size: a plane whose
#: normal is nearly zero is rejected by the code (an error test), not projected.
MIN_NORMAL_LENGTH = 1e-2
#: The smallest distance from the camera to its screen, and from the camera's plane to
#: P or Q: closer than this, the perspective divide amplifies rounding beyond the
#: tolerances the tests use.
MIN_DEPTH = 1e-1


def coordinates(bound: float = COORDINATE_BOUND) -> st.SearchStrategy[float]:
    """A finite float in [−bound, bound]."""
    return st.floats(-bound, bound, allow_nan=False, allow_infinity=False)


def points(bound: float = COORDINATE_BOUND) -> st.SearchStrategy[np.ndarray]:
    """A point P = (x₀, y₀, z₀) with every coordinate in [−bound, bound]."""
    return st.tuples(coordinates(bound), coordinates(bound), coordinates(bound)).map(
        lambda xyz: np.array(xyz, dtype=float))


def directions(min_length: float = 1e-1) -> st.SearchStrategy[np.ndarray]:
    """A direction u of any length in [min_length, √3], not normalised."""
    component = st.floats(-1.0, 1.0, allow_nan=False)
    return (st.tuples(component, component, component)
            .map(lambda xyz: np.array(xyz, dtype=float))
            .filter(lambda u: np.linalg.norm(u) >= min_length))


def unit_vectors() -> st.SearchStrategy[np.ndarray]:
    """A unit vector û (|û| = 1 up to rounding)."""
    return directions().map(lambda u: u / np.linalg.norm(u))


def lengths(bound: float = COORDINATE_BOUND) -> st.SearchStrategy[float]:
    """A segment length l in [0, bound]."""
    return st.floats(0.0, bound, allow_nan=False, allow_infinity=False)


@st.composite
def planes(draw, bound: float = COORDINATE_BOUND) -> tuple[float, float, float, float]:
    """A plane (A, B, C, D) with |A|, |B|, |C| ≤ 10, |(A, B, C)| ≥ MIN_NORMAL_LENGTH, |D| ≤ bound."""
    normal = draw(st.tuples(*[st.floats(-10.0, 10.0, allow_nan=False)] * 3))
    assume(np.linalg.norm(normal) >= MIN_NORMAL_LENGTH)
    D = draw(coordinates(bound))
    return (*normal, D)


# Integer inputs: exact in float64 and in sympy.Rational, so an exact reference
# computed from them describes exactly the input the float code saw.

def small_integers(bound: int = 20) -> st.SearchStrategy[int]:
    return st.integers(-bound, bound)


def integer_points(bound: int = 20) -> st.SearchStrategy[tuple[int, int, int]]:
    """A point with integer coordinates in [−bound, bound]."""
    return st.tuples(small_integers(bound), small_integers(bound), small_integers(bound))


def integer_directions(bound: int = 5) -> st.SearchStrategy[tuple[int, int, int]]:
    """A non-zero direction with integer components in [−bound, bound]."""
    return integer_points(bound).filter(lambda u: any(u))


def integer_planes(bound: int = 20) -> st.SearchStrategy[tuple[int, int, int, int]]:
    """A plane (A, B, C, D) with integer coefficients, (A, B, C) ≠ 0."""
    return st.tuples(integer_directions(5), small_integers(bound)).map(
        lambda pair: (*pair[0], pair[1]))


# Perspective scenes: a camera, a screen in front of it, and points in front of the camera.

@st.composite
def cameras_and_screens(draw, bound: float = 100.0):
    """(camera, screen, n̂): a camera and a screen A·x + B·y + C·z + D = 0 in front of it.

    The screen's normal n = (A, B, C) is a positive multiple of n̂ and points from the
    camera towards the screen; the screen is between MIN_DEPTH and 10 away.
    """
    camera = draw(points(bound))
    unit_normal = draw(unit_vectors())
    distance = draw(st.floats(MIN_DEPTH, 10.0))
    scale = draw(st.floats(0.1, 10.0))
    normal = scale * unit_normal
    on_screen = camera + distance * unit_normal
    screen = (*normal, -float(normal @ on_screen))
    return camera, screen, unit_normal


@st.composite
def points_in_front(draw, camera: np.ndarray, unit_normal: np.ndarray, bound: float = 100.0):
    """A point P in front of the camera: depth (P − camera)·n̂ in [MIN_DEPTH, bound]."""
    depth = draw(st.floats(MIN_DEPTH, bound))
    sideways = draw(points(bound))
    sideways = sideways - (sideways @ unit_normal) * unit_normal
    return camera + depth * unit_normal + sideways


@st.composite
def segments_in_front(draw, bound: float = 100.0):
    """(P, û, l, camera, screen): a perspective scene whose whole segment PQ is in front.

    Q = P + l·û is kept at depth ≥ MIN_DEPTH in front of the camera, so neither P nor Q
    is behind the camera and PQ does not cross the camera's plane.
    """
    camera, screen, unit_normal = draw(cameras_and_screens(bound))
    P = draw(points_in_front(camera, unit_normal, bound))
    u = draw(unit_vectors())
    l = draw(lengths(bound))
    depth_Q = (P + l * u - camera) @ unit_normal
    assume(depth_Q >= MIN_DEPTH)
    return P, u, l, camera, screen


#: Integer (a, b, c) with a² + b² + c² = d²: (a, b, c)/d is a unit vector with rational
#: components, so û and Q = P + l·û are exact in sympy.Rational.
PYTHAGOREAN_QUADRUPLES = [(1, 2, 2, 3), (0, 3, 4, 5), (2, 3, 6, 7), (1, 4, 8, 9), (4, 4, 7, 9),
                          (2, 6, 9, 11), (6, 6, 7, 11), (3, 4, 12, 13), (0, 0, 1, 1)]


@st.composite
def rational_unit_directions(draw) -> tuple[tuple[int, int, int], int]:
    """(u, d): an integer direction u whose length d = |u| is an integer, so û = u/d is rational.

    The components of one Pythagorean quadruple, permuted and with random signs.
    """
    *components, length = draw(st.sampled_from(PYTHAGOREAN_QUADRUPLES))
    components = draw(st.permutations(components))
    signs = draw(st.tuples(*[st.sampled_from((-1, 1))] * 3))
    return tuple(s * c for s, c in zip(signs, components)), length


@st.composite
def integer_perspective_scenes(draw, bound: int = 20):
    """(P, camera, screen): integers, the camera off its screen and P in front of it.

    "In front" means a > 0 for the ray from the camera through P: P is on the screen's
    side of the camera's plane (the plane through the camera parallel to the screen).
    """
    camera = draw(integer_points(bound))
    screen = draw(integer_planes(bound))
    P = draw(integer_points(bound))
    normal = screen[:3]
    h = -(sum(n * c for n, c in zip(normal, camera)) + screen[3])
    depth = sum(n * (p - c) for n, p, c in zip(normal, P, camera))
    assume(h != 0 and depth * h > 0)
    return P, camera, screen


# Spheres and rays: centre (h, k, l), radius r, eye E, direction v.

def radii(low: float = 1e-2, high: float = 1e2) -> st.SearchStrategy[float]:
    """A radius r in [low, high]."""
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


def spheres(bound: float = 100.0) -> st.SearchStrategy[tuple[np.ndarray, float]]:
    """(centre, r): a centre (h, k, l) within ±bound and a radius in [1e-2, 1e2]."""
    return st.tuples(points(bound), radii())


@st.composite
def rays_and_spheres(draw, bound: float = 100.0):
    """(E, v, centre, r): any eye within ±bound, any direction, any sphere.

    Half of the rays are aimed at a point near the sphere (so that hits, grazes and near
    misses are common); the others point anywhere.
    """
    centre, r = draw(spheres(bound))
    E = draw(points(bound))
    if draw(st.booleans()):
        offset = draw(unit_vectors()) * r * draw(st.floats(0.0, 1.5))
        v = centre + offset - E
        assume(np.linalg.norm(v) >= 1e-3 * max(1.0, r))
    else:
        v = draw(directions())
    return E, v, centre, r


@st.composite
def integer_ray_sphere_scenes(draw, bound: int = 20):
    """(E, u, d, centre, r): integers, with v̂ = u/d rational (see rational_unit_directions).

    Every input is exact in float64 and in sympy.Rational, so exact SymPy roots describe
    exactly the ray the float code saw.
    """
    E = draw(integer_points(bound))
    u, d = draw(rational_unit_directions())
    centre = draw(integer_points(bound))
    r = draw(st.integers(1, bound))
    return E, u, d, centre, r
