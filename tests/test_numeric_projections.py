"""course.numeric's projections against the SymPy derivation, an exact reference and geometry.

Three independent witnesses:

* the derivation in course.symbolic, lambdified, on random float inputs;
* sympy.geometry (``Plane.projection``, ``Plane.intersection`` with ``Line3D``) on exact
  Rational inputs, a construction that shares no code with the workbook;
* geometric properties that any correct projection has (P₁ on the plane, P₁ − P along
  the normal, t ≤ l, …), checked by hypothesis.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from sympy.geometry import Line3D, Plane as GeometryPlane, Point3D

from course import numeric
from course import symbolic as sym
from course.numeric import (
    Plane,
    perpendicular_ray,
    perspective_project_point,
    perspective_project_segment,
    project_point_onto_plane,
    project_segment_onto_plane,
    vanishing_point,
)
from course.tolerances import EPS, TOL
from strategies import (
    integer_perspective_scenes,
    integer_planes,
    integer_points,
    lengths,
    planes,
    points,
    rational_unit_directions,
    segments_in_front,
    unit_vectors,
)

#: Orthogonal projections: a handful of roundings of size ε·(scene size), amplified at
#: most by |(A, B, C)|max/|(A, B, C)| ≤ 10/MIN_NORMAL_LENGTH = 10³ when the normal is
#: short and its components are rounded. 10⁶·ε leaves a factor 10³ of margin and is
#: still 10⁹ times finer than any formula mistake would be.
ORTHOGONAL_RTOL = 1e6 * EPS
#: Perspective: the divide by n·v̂ adds the factor 1/|n̂·v̂| ≤ 2·10³ for the scenes of
#: strategies.segments_in_front (sideways ≤ 100·√3, depth ≥ 0.1) on top of the above.
PERSPECTIVE_RTOL = 1e9 * EPS
#: Exact-reference checks use integer scenes (|coordinates| ≤ 20): only a few roundings.
EXACT_RTOL = 1e3 * EPS
#: Vanishing points are compared only for |n̂·û| above this: a direction closer to parallel
#: to the screen puts V more than 10³ screen distances away, where the divide by n̂·û makes
#: the relative tolerances above meaningless.
MIN_SCREEN_COSINE = 1e-3
#: In-plane directions are built as u − (u·n̂)n̂ and used only when at least this long, so
#: that rounding in the subtraction stays far below ORTHOGONAL_RTOL relative to it.
MIN_IN_PLANE_LENGTH = 1e-3


def scale_of(*values) -> float:
    """The size of a scene: its largest absolute number, at least 1."""
    return max(1.0, *(float(np.max(np.abs(np.asarray(v, dtype=float)))) for v in values))


def assert_close(actual, expected, rtol: float, *scene) -> None:
    """|actual − expected| ≤ rtol · (size of the scene and of the expected result)."""
    np.testing.assert_allclose(actual, expected, rtol=0,
                               atol=rtol * scale_of(expected, *scene))


# --------------------------------------------------------------------------------------
# Importing course.numeric loads NumPy only
# --------------------------------------------------------------------------------------


def test_import_numeric_does_not_import_sympy():
    code = "import sys, course.numeric; print('sympy' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True)
    assert result.stdout.strip() == "False"


# --------------------------------------------------------------------------------------
# Numeric agrees with the SymPy derivation, lambdified
# --------------------------------------------------------------------------------------

POINT_ARGS = (sym.x_0, sym.y_0, sym.z_0, sym.A, sym.B, sym.C, sym.D)
SEGMENT_ARGS = POINT_ARGS + (sym.u_x, sym.u_y, sym.u_z, sym.l)
PERSPECTIVE_ARGS = SEGMENT_ARGS + (sym.x_c, sym.y_c, sym.z_c)


@pytest.fixture(scope="module")
def lambdified():
    """The derivations' results as NumPy functions of the lecture's symbols."""
    point = sym.point_onto_plane()
    segment = sym.segment_onto_plane()
    perspective = sym.perspective_projection()
    return {
        "point_P1": sp.lambdify(POINT_ARGS, point.P1, "numpy"),
        "point_a": sp.lambdify(POINT_ARGS, point.a, "numpy"),
        "segment_Q1": sp.lambdify(SEGMENT_ARGS, segment.Q1, "numpy"),
        # Squared: l²·(1 − (û·n̂)²) has no square root to turn rounding below 0 into NaN.
        "segment_t_squared": sp.lambdify(SEGMENT_ARGS, segment.t_unit**2, "numpy"),
        "perspective_P1": sp.lambdify(PERSPECTIVE_ARGS, perspective.P1, "numpy"),
        "perspective_Q1": sp.lambdify(PERSPECTIVE_ARGS, perspective.Q1, "numpy"),
        "perspective_t": sp.lambdify(PERSPECTIVE_ARGS, perspective.t, "numpy"),
        "vanishing_point": sp.lambdify(PERSPECTIVE_ARGS, perspective.vanishing_point, "numpy"),
    }


@settings(max_examples=60, deadline=None)
@given(P=points(), plane=planes())
def test_point_projection_agrees_with_the_derivation(lambdified, P, plane):
    P1 = project_point_onto_plane(P, plane)
    derived = np.ravel(lambdified["point_P1"](*P, *plane))
    assert_close(P1, derived, ORTHOGONAL_RTOL, P, plane)


@settings(max_examples=60, deadline=None)
@given(P=points(), plane=planes())
def test_perpendicular_ray_agrees_with_the_sign_rule(lambdified, P, plane):
    v, a = perpendicular_ray(P, plane)
    a_plus = lambdified["point_a"](*P, *plane)
    unit_normal = Plane(*plane).unit_normal
    # The slide's rule: if a < 0 then use −v̂ (and a becomes −a).
    expected_v = unit_normal if a_plus >= 0 else -unit_normal
    assert_close(a, abs(a_plus), ORTHOGONAL_RTOL, P, plane)
    if abs(a_plus) > ORTHOGONAL_RTOL * scale_of(P, plane):
        np.testing.assert_array_equal(v, expected_v)


@settings(max_examples=60, deadline=None)
@given(P=points(), u=unit_vectors(), l=lengths(), plane=planes())
def test_segment_projection_agrees_with_the_derivation(lambdified, P, u, l, plane):
    P1, Q1, t = project_segment_onto_plane(P, u, l, plane)
    assert_close(P1, np.ravel(lambdified["point_P1"](*P, *plane)), ORTHOGONAL_RTOL, P, plane)
    assert_close(Q1, np.ravel(lambdified["segment_Q1"](*P, *plane, *u, l)),
                 ORTHOGONAL_RTOL, P, plane, l)
    # Compared squared: the slide's l·√(1 − (û·n̂)²) itself loses half its digits to the
    # cancellation in 1 − (û·n̂)² when û is nearly along the normal (t ≈ l·√ε, not 0).
    t_squared = lambdified["segment_t_squared"](*P, *plane, *u, l)
    assert_close(t**2, t_squared, ORTHOGONAL_RTOL, l**2)


@settings(max_examples=60, deadline=None)
@given(scene=segments_in_front())
def test_perspective_projection_agrees_with_the_derivation(lambdified, scene):
    P, u, l, camera, screen = scene
    args = (*P, *screen, *u, l, *camera)
    P1, Q1, t = perspective_project_segment(P, u, l, camera, screen)
    assert_close(P1, np.ravel(lambdified["perspective_P1"](*args)), PERSPECTIVE_RTOL,
                 P, camera, screen)
    assert_close(Q1, np.ravel(lambdified["perspective_Q1"](*args)), PERSPECTIVE_RTOL,
                 P, camera, screen, l)
    assert_close(t, lambdified["perspective_t"](*args), PERSPECTIVE_RTOL, P1, Q1)
    assert_close(perspective_project_point(P, camera, screen), P1, PERSPECTIVE_RTOL, P1)


@settings(max_examples=40, deadline=None)
@given(scene=segments_in_front())
def test_vanishing_point_agrees_with_the_derivation(lambdified, scene):
    P, u, l, camera, screen = scene
    normal = np.array(screen[:3])
    h = -(normal @ camera + screen[3])
    # Only directions that run away from the camera, not nearly parallel to the screen,
    # have a vanishing point near the picture.
    assume(h * (normal @ u) > MIN_SCREEN_COSINE * np.linalg.norm(normal) * abs(h))
    V = vanishing_point(u, camera, screen)
    derived = np.ravel(lambdified["vanishing_point"](*P, *screen, *u, l, *camera))
    assert_close(V, derived, PERSPECTIVE_RTOL, camera, screen, V)


# --------------------------------------------------------------------------------------
# Numeric agrees with an independent exact reference: sympy.geometry on Rationals
# --------------------------------------------------------------------------------------


def geometry_plane(plane) -> GeometryPlane:
    """sympy.geometry's Plane for A·x + B·y + C·z + D = 0, in exact numbers."""
    A, B, C, D = (sp.Rational(c) for c in plane)
    normal = sp.Matrix([A, B, C])
    on_plane = -D * normal / normal.dot(normal)
    return GeometryPlane(Point3D(*on_plane), normal_vector=(A, B, C))


def as_floats(point: Point3D) -> np.ndarray:
    return np.array([float(c) for c in point], dtype=float)


def exact_distance(X: Point3D, Y: Point3D) -> float:
    return float(sp.sqrt(sum((x - y) ** 2 for x, y in zip(X, Y))))


@settings(max_examples=30, deadline=None)
@given(P=integer_points(), plane=integer_planes())
def test_point_projection_matches_plane_projection(P, plane):
    exact = geometry_plane(plane).projection(Point3D(*P))
    assert_close(project_point_onto_plane(P, plane), as_floats(exact), EXACT_RTOL, P, plane)


@settings(max_examples=15, deadline=None)  # sympy.geometry takes ~0.3 s an example
@given(P=integer_points(), direction=rational_unit_directions(),
       l=st.fractions(0, 20, max_denominator=7), plane=integer_planes())
def test_segment_projection_matches_plane_projection(P, direction, l, plane):
    u, u_length = direction
    u_hat = [sp.Rational(c, u_length) for c in u]
    Q = Point3D(*(p + sp.Rational(l) * c for p, c in zip(P, u_hat)))
    exact_plane = geometry_plane(plane)
    exact_P1 = exact_plane.projection(Point3D(*P))
    exact_Q1 = exact_plane.projection(Q)
    P1, Q1, t = project_segment_onto_plane(P, u, float(l), plane)
    assert_close(P1, as_floats(exact_P1), EXACT_RTOL, P, plane)
    assert_close(Q1, as_floats(exact_Q1), EXACT_RTOL, P, plane, float(l))
    assert_close(t, exact_distance(exact_P1, exact_Q1), EXACT_RTOL, float(l))


@settings(max_examples=30, deadline=None)
@given(scene=integer_perspective_scenes())
def test_perspective_point_matches_line_plane_intersection(scene):
    P, camera, screen = scene
    (exact,) = geometry_plane(screen).intersection(Line3D(Point3D(*camera), Point3D(*P)))
    P1 = perspective_project_point(P, camera, screen)
    assert_close(P1, as_floats(exact), PERSPECTIVE_RTOL, P, camera, screen)


@settings(max_examples=15, deadline=None)  # sympy.geometry takes ~0.3 s an example
@given(scene=integer_perspective_scenes(), direction=rational_unit_directions(),
       l=st.fractions(0, 20, max_denominator=7))
def test_perspective_segment_matches_line_plane_intersection(scene, direction, l):
    P, camera, screen = scene
    u, u_length = direction
    Q = [p + sp.Rational(l) * sp.Rational(c, u_length) for p, c in zip(P, u)]
    normal = screen[:3]
    h = -(sum(n * c for n, c in zip(normal, camera)) + screen[3])
    depth_Q = sum(n * (q - c) for n, q, c in zip(normal, Q, camera))
    assume(depth_Q * h > 0)  # Q in front of the camera too: PQ does not cross its plane
    exact_screen = geometry_plane(screen)
    (exact_P1,) = exact_screen.intersection(Line3D(Point3D(*camera), Point3D(*P)))
    (exact_Q1,) = exact_screen.intersection(Line3D(Point3D(*camera), Point3D(*Q)))
    P1, Q1, t = perspective_project_segment(P, u, float(l), camera, screen)
    assert_close(P1, as_floats(exact_P1), PERSPECTIVE_RTOL, P, camera, screen)
    assert_close(Q1, as_floats(exact_Q1), PERSPECTIVE_RTOL, Q, camera, screen, as_floats(exact_Q1))
    assert_close(t, exact_distance(exact_P1, exact_Q1), PERSPECTIVE_RTOL, P1, Q1)


def test_perspective_example_by_hand():
    """Camera at the origin, screen z = 1: P₁ = P/z₀ (similar triangles)."""
    P1, Q1, t = perspective_project_segment([2.0, 4.0, 4.0], [0, 0, 1], 4.0, [0, 0, 0], (0, 0, 1, -1))
    np.testing.assert_allclose(P1, [0.5, 1.0, 1.0], rtol=0, atol=EXACT_RTOL)
    np.testing.assert_allclose(Q1, [0.25, 0.5, 1.0], rtol=0, atol=EXACT_RTOL)
    assert t == pytest.approx(np.hypot(0.25, 0.5), rel=EXACT_RTOL)


# --------------------------------------------------------------------------------------
# Geometric properties
# --------------------------------------------------------------------------------------


@settings(max_examples=100, deadline=None)
@given(P=points(), plane=planes())
def test_projected_point_lies_on_plane(P, plane):
    P1 = project_point_onto_plane(P, plane)
    assert abs(Plane(*plane).signed_distance(P1)) <= ORTHOGONAL_RTOL * scale_of(P, plane)


@settings(max_examples=100, deadline=None)
@given(P=points(), plane=planes())
def test_projection_moves_along_the_normal(P, plane):
    P1 = project_point_onto_plane(P, plane)
    sideways = np.cross(P1 - P, Plane(*plane).unit_normal)
    assert np.max(np.abs(sideways)) <= ORTHOGONAL_RTOL * scale_of(P, plane)


@settings(max_examples=100, deadline=None)
@given(P=points(), plane=planes())
def test_projection_is_the_nearest_point_of_the_plane(P, plane):
    """|P − P₁| is the distance |A·x₀ + B·y₀ + C·z₀ + D|/√(A² + B² + C²), the a of the slides."""
    P1 = project_point_onto_plane(P, plane)
    _, a = perpendicular_ray(P, plane)
    distance = abs(np.dot(plane[:3], P) + plane[3]) / np.linalg.norm(plane[:3])
    assert a >= 0
    assert_close(np.linalg.norm(P1 - P), distance, ORTHOGONAL_RTOL, P, plane)
    assert_close(a, distance, ORTHOGONAL_RTOL, P, plane)


@settings(max_examples=100, deadline=None)
@given(P=points(), plane=planes())
def test_projecting_twice_changes_nothing(P, plane):
    P1 = project_point_onto_plane(P, plane)
    assert_close(project_point_onto_plane(P1, plane), P1, ORTHOGONAL_RTOL, P, plane)


@pytest.mark.parametrize("side", [+1.0, -1.0], ids=["above", "below"])
def test_sign_rule_ray_points_towards_the_plane(side):
    plane = (1.0, 2.0, 2.0, -3.0)  # |n| = 3
    P = np.array([1.0, 1.0, 0.0]) + side * 6.0 * np.array([1.0, 2.0, 2.0]) / 3.0
    v, a = perpendicular_ray(P, plane)
    assert a == pytest.approx(6.0, rel=EXACT_RTOL)
    np.testing.assert_allclose(v, -side * np.array([1.0, 2.0, 2.0]) / 3.0, rtol=0, atol=EXACT_RTOL)
    np.testing.assert_allclose(P + a * v, [1.0, 1.0, 0.0], rtol=0, atol=10 * EXACT_RTOL)


def test_distance_of_a_point_on_the_plane_is_plus_zero():
    """a = 0 for P on the plane, printed as 0.0 and not -0.0 (it is a distance)."""
    _, a = perpendicular_ray([1.0, 2.0, 0.0], (0, 0, 1, 0))
    assert a == 0 and not np.signbit(a)


@settings(max_examples=100, deadline=None)
@given(P=points(), u=unit_vectors(), l=lengths(), plane=planes())
def test_projected_length_is_at_most_l(P, u, l, plane):
    _, _, t = project_segment_onto_plane(P, u, l, plane)
    assert 0 <= t <= l * (1 + ORTHOGONAL_RTOL)


@settings(max_examples=100, deadline=None)
@given(P=points(), u=unit_vectors(), l=lengths(), plane=planes())
def test_projected_length_is_the_distance_between_the_images(P, u, l, plane):
    P1, Q1, t = project_segment_onto_plane(P, u, l, plane)
    assert_close(np.linalg.norm(Q1 - P1), t, ORTHOGONAL_RTOL, P, plane, l)
    assert_close(Q1, project_point_onto_plane(P + l * u, plane), ORTHOGONAL_RTOL, P, plane, l)


@settings(max_examples=100, deadline=None)
@given(P=points(), u=unit_vectors(), l=lengths(), plane=planes())
def test_projected_length_is_l_when_u_lies_in_the_plane(P, u, l, plane):
    unit_normal = Plane(*plane).unit_normal
    in_plane = u - (u @ unit_normal) * unit_normal
    assume(np.linalg.norm(in_plane) > MIN_IN_PLANE_LENGTH)
    _, _, t = project_segment_onto_plane(P, in_plane, l, plane)
    assert t == pytest.approx(l, rel=ORTHOGONAL_RTOL, abs=0)


@settings(max_examples=100, deadline=None)
@given(P=points(), l=lengths(), plane=planes(), sign=st.sampled_from([-1.0, 1.0]))
def test_projected_length_is_zero_when_u_is_along_the_normal(P, l, plane, sign):
    u = sign * np.array(plane[:3])
    P1, Q1, t = project_segment_onto_plane(P, u, l, plane)
    assert t <= ORTHOGONAL_RTOL * max(1.0, l)
    assert_close(Q1, P1, ORTHOGONAL_RTOL, P, plane, l)


@settings(max_examples=60, deadline=None)
@given(P=points(), u=unit_vectors(), l=lengths(), plane=planes(),
       stretch=st.floats(1e-3, 1e3))
def test_u_is_normalised_so_that_l_is_a_length(P, u, l, plane, stretch):
    _, Q1, t = project_segment_onto_plane(P, u, l, plane)
    _, Q1_stretched, t_stretched = project_segment_onto_plane(P, stretch * u, l, plane)
    assert_close(Q1_stretched, Q1, ORTHOGONAL_RTOL, P, plane, l)
    assert t_stretched == pytest.approx(t, rel=ORTHOGONAL_RTOL, abs=ORTHOGONAL_RTOL)


@settings(max_examples=100, deadline=None)
@given(scene=segments_in_front())
def test_perspective_images_lie_on_the_screen(scene):
    P, u, l, camera, screen = scene
    P1, Q1, _ = perspective_project_segment(P, u, l, camera, screen)
    tolerance = PERSPECTIVE_RTOL * scale_of(P1, Q1, camera, screen)
    assert abs(Plane(*screen).signed_distance(P1)) <= tolerance
    assert abs(Plane(*screen).signed_distance(Q1)) <= tolerance


@settings(max_examples=100, deadline=None)
@given(scene=segments_in_front())
def test_perspective_images_lie_on_the_camera_rays(scene):
    P, u, l, camera, screen = scene
    P1, Q1, _ = perspective_project_segment(P, u, l, camera, screen)
    Q = P + l * u
    for X, X1 in ((P, P1), (Q, Q1)):
        ray = (X - camera) / np.linalg.norm(X - camera)
        sideways = np.cross(X1 - camera, ray)
        assert np.max(np.abs(sideways)) <= PERSPECTIVE_RTOL * scale_of(X1, camera)
        assert (X1 - camera) @ ray > 0  # in front of the camera, not behind it


@settings(max_examples=100, deadline=None)
@given(scene=segments_in_front())
def test_perspective_length_is_the_distance_between_the_images(scene):
    P, u, l, camera, screen = scene
    P1, Q1, t = perspective_project_segment(P, u, l, camera, screen)
    assert_close(t, np.linalg.norm(Q1 - P1), PERSPECTIVE_RTOL, P1, Q1)


def test_perspective_length_tends_to_the_vanishing_point():
    """t(l) grows ever slower and tends to |V − P₁|: not linear, unlike the orthogonal case."""
    P, u, camera, screen = [1.0, 0.5, 3.0], [0.6, 0.0, 0.8], [0.0, 0.0, 0.0], (0, 0, 1, -1)
    l = np.array([1.0, 2.0, 4.0, 1e3, 1e6, 1e9])
    P1, Q1, t = perspective_project_segment(np.tile(P, (len(l), 1)), u, l, camera, screen)
    V = vanishing_point(u, camera, screen)
    np.testing.assert_allclose(V, [0.75, 0.0, 1.0], rtol=0, atol=EXACT_RTOL)
    limit = np.linalg.norm(V - P1[0])
    assert np.all(np.diff(t) > 0) and np.all(t < limit)
    assert np.all(np.diff(t[:3]) < np.diff(l[:3]) * t[0] / l[0])  # concave: not linear
    # t(l) = limit·l/(l + s/m) here, so |t − limit|/limit = (s/m)/(l + s/m) ≈ 4·10⁻⁹ at l = 10⁹.
    assert t[-1] == pytest.approx(limit, rel=1e-8)


# --------------------------------------------------------------------------------------
# Vectorised: N rows give row by row what N single calls give
# --------------------------------------------------------------------------------------

ROWS = 7


@pytest.fixture
def rng():
    return np.random.default_rng(20240415)


def test_many_points_onto_a_plane_give_single_results(rng):
    P = rng.uniform(-10, 10, (ROWS, 3))
    plane = [0.3, -1.2, 2.0, 4.0]  # a plain list works as a plane
    P1 = project_point_onto_plane(P, plane)
    assert P1.shape == (ROWS, 3)
    for row in range(ROWS):
        np.testing.assert_array_equal(P1[row], project_point_onto_plane(P[row], plane))


def test_many_segments_onto_a_plane_give_single_results(rng):
    P = rng.uniform(-10, 10, (ROWS, 3))
    u = rng.normal(size=(ROWS, 3))
    l = rng.uniform(0, 5, ROWS)
    plane = np.array([0.3, -1.2, 2.0, 4.0])
    P1, Q1, t = project_segment_onto_plane(P, u, l, plane)
    assert (P1.shape, Q1.shape, t.shape) == ((ROWS, 3), (ROWS, 3), (ROWS,))
    for row in range(ROWS):
        single = project_segment_onto_plane(P[row], u[row], l[row], plane)
        np.testing.assert_allclose(P1[row], single[0], rtol=0, atol=EXACT_RTOL)
        np.testing.assert_allclose(Q1[row], single[1], rtol=0, atol=EXACT_RTOL)
        assert t[row] == pytest.approx(single[2], rel=EXACT_RTOL, abs=EXACT_RTOL)


def perspective_rows(rng):
    camera = np.array([0.5, -1.0, 2.0])
    screen = (0.0, 0.0, 2.0, -10.0)  # z = 5, three in front of the camera
    P = np.column_stack([rng.uniform(-5, 5, (ROWS, 2)), rng.uniform(6, 20, ROWS)])
    u = rng.normal(size=(ROWS, 3))
    u[:, 2] = np.abs(u[:, 2])  # away from the camera: PQ stays in front of it
    l = rng.uniform(0, 5, ROWS)
    return P, u, l, camera, screen


def test_many_points_in_perspective_give_single_results(rng):
    P, _, _, camera, screen = perspective_rows(rng)
    P1 = perspective_project_point(P, camera, list(screen))
    assert P1.shape == (ROWS, 3)
    for row in range(ROWS):
        np.testing.assert_allclose(P1[row], perspective_project_point(P[row], camera, screen),
                                   rtol=0, atol=EXACT_RTOL)


def test_many_segments_in_perspective_give_single_results(rng):
    P, u, l, camera, screen = perspective_rows(rng)
    P1, Q1, t = perspective_project_segment(P, u, l, camera, screen)
    assert (P1.shape, Q1.shape, t.shape) == ((ROWS, 3), (ROWS, 3), (ROWS,))
    for row in range(ROWS):
        single = perspective_project_segment(P[row], u[row], l[row], camera, screen)
        np.testing.assert_allclose(P1[row], single[0], rtol=0, atol=10 * EXACT_RTOL)
        np.testing.assert_allclose(Q1[row], single[1], rtol=0, atol=10 * EXACT_RTOL)
        assert t[row] == pytest.approx(single[2], rel=EXACT_RTOL, abs=EXACT_RTOL)


@pytest.mark.parametrize("plane", [(1, 2, 2, -3), [1, 2, 2, -3], np.array([1.0, 2.0, 2.0, -3.0]),
                                   Plane(1, 2, 2, -3)], ids=["tuple", "list", "array", "Plane"])
def test_plane_may_be_any_sequence(plane):
    np.testing.assert_array_equal(project_point_onto_plane([4, 5, 6], plane),
                                  project_point_onto_plane([4, 5, 6], Plane(1.0, 2.0, 2.0, -3.0)))


# --------------------------------------------------------------------------------------
# Bad input: ValueError in the lecture's words
# --------------------------------------------------------------------------------------

GOOD_P = [1.0, 2.0, 3.0]
GOOD_U = [0.0, 1.0, 1.0]
PLANE_Z0 = (0.0, 0.0, 1.0, 0.0)
CAMERA = [0.0, 0.0, 0.0]
SCREEN_Z1 = (0.0, 0.0, 1.0, -1.0)  # z = 1, in front of a camera at the origin looking along +z

# The table of bad inputs is in tests/test_validate.py.


def test_camera_on_screen_is_found_in_one_row_of_many():
    cameras = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 1.0]])
    with pytest.raises(ValueError, match=r"camera lies on its screen .*\(row 1\)"):
        perspective_project_point(np.array([[0.0, 0.0, 2.0]] * 2), cameras, SCREEN_Z1)


# --------------------------------------------------------------------------------------
# The thresholds of course.tolerances, seen from outside
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("factor, accepted", [(0.5, False), (1e3, True)], ids=["inside", "outside"])
def test_camera_on_screen_threshold_is_TOL_on_plane(factor, accepted):
    """A camera counts as on its screen when closer than TOL.on_plane × the scene size.

    The size is that of the camera and the screen (1 here: the camera is at x = 1);
    P₁ = camera + d·(P − camera) for the screen z = d and P at depth 1.
    """
    distance = factor * TOL.on_plane
    camera = [1.0, 0.0, 0.0]
    call = lambda: perspective_project_point([0.5, 0.5, 1.0], camera, (0.0, 0.0, 1.0, -distance))
    if accepted:
        np.testing.assert_allclose(call(), [1.0 - 0.5 * distance, 0.5 * distance, distance],
                                   rtol=EXACT_RTOL)
    else:
        with pytest.raises(ValueError, match="camera lies on its screen"):
            call()


@pytest.mark.parametrize("factor, accepted", [(0.5, False), (1e3, True)], ids=["inside", "outside"])
def test_parallel_ray_threshold_is_TOL_parallel(factor, accepted):
    """A ray counts as parallel to the screen when |n̂·v̂| < TOL.parallel."""
    cosine = factor * TOL.parallel
    P = np.array([np.sqrt(1.0 - cosine**2), 0.0, cosine])
    call = lambda: perspective_project_point(P, CAMERA, SCREEN_Z1)
    if accepted:
        # Similar triangles: P₁ = P/z₀ on the screen z = 1.
        np.testing.assert_allclose(call(), P / cosine, rtol=1e-6)  # P/z₀ is itself rounded in z₀
    else:
        with pytest.raises(ValueError, match="parallel to the screen"):
            call()


# --------------------------------------------------------------------------------------
# Scale: a plane times any factor is the same plane, u times any factor the same direction
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("factor", [1e-100, 1e-20, 1.0, 1e20, 1e200],
                         ids=["1e-100", "1e-20", "1", "1e20", "1e200"])
def test_plane_times_any_factor_is_the_same_plane(factor):
    """(k·A, k·B, k·C, k·D) is the plane x = 1 for every k ≠ 0: P₁ = (1, 2, 3) for P = (4, 2, 3)."""
    plane = tuple(factor * c for c in (1.0, 0.0, 0.0, -1.0))
    np.testing.assert_allclose(project_point_onto_plane([4.0, 2.0, 3.0], plane), [1.0, 2.0, 3.0],
                               rtol=0, atol=EXACT_RTOL)


@pytest.mark.parametrize("factor", [1e-200, 1e-20, 1.0, 1e20, 1e200],
                         ids=["1e-200", "1e-20", "1", "1e20", "1e200"])
def test_u_times_any_factor_is_the_same_direction(factor):
    """u is normalised, so l stays the length: t = l for u = factor·(1, 0, 0) in the plane z = 0."""
    _, Q1, t = project_segment_onto_plane([0.0, 0.0, 1.0], [factor, 0.0, 0.0], 2.0, PLANE_Z0)
    np.testing.assert_allclose(Q1, [2.0, 0.0, 0.0], rtol=0, atol=EXACT_RTOL)
    assert t == pytest.approx(2.0, rel=EXACT_RTOL)


def test_far_point_in_perspective_keeps_its_direction():
    """P = (10²⁰⁰, 0, 10²⁰⁰) is seen along (1, 0, 1): on the screen z = 1 at P₁ = (1, 0, 1)."""
    P1 = perspective_project_point([1e200, 0.0, 1e200], CAMERA, SCREEN_Z1)
    np.testing.assert_allclose(P1, [1.0, 0.0, 1.0], rtol=0, atol=EXACT_RTOL)


def test_numeric_names_its_public_api():
    for name in ("project_point_onto_plane", "project_segment_onto_plane",
                 "perspective_project_point", "perspective_project_segment"):
        assert name in numeric.__all__
