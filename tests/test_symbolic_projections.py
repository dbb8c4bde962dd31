"""The SymPy derivations of the projections (course.symbolic), checked exactly.

Every check is a difference that SymPy reduces to exactly zero, or an exact
comparison with an independent construction (sympy.geometry on Rational numbers).
The derivation's own ``proof`` fields are checked too, but never alone: each claim
is also re-proved here from the derived pieces by a different route.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
import sympy as sp
from sympy.geometry import Line3D, Plane, Point3D

from course import symbolic as sym
from course.symbolic import A, B, C, D, a, b, l, u_x, u_y, u_z, x_0, y_0, z_0, x_c, y_c, z_c

R = sp.Rational


def zero(expression) -> bool:
    """Exactly zero after cancelling: the differences here are rational functions."""
    if isinstance(expression, sp.MatrixBase):
        return all(zero(entry) for entry in expression)
    return sp.cancel(sp.together(expression)) == 0


def unit_u(p: sp.Symbol, q: sp.Symbol) -> dict:
    """û = (2p, 2q, 1 − p² − q²)/(1 + p² + q²): every unit vector but −ẑ, rational in p, q.

    Substituting it turns "for every unit û" into an identity of rational functions,
    which SymPy decides exactly.
    """
    denominator = 1 + p**2 + q**2
    return {u_x: 2 * p / denominator, u_y: 2 * q / denominator,
            u_z: (1 - p**2 - q**2) / denominator}


def geometry_plane(plane: tuple) -> Plane:
    """sympy.geometry's Plane for A·x + B·y + C·z + D = 0, through −D·n/(n·n)."""
    A_, B_, C_, D_ = (sp.nsimplify(c) for c in plane)
    normal = sp.Matrix([A_, B_, C_])
    on_plane = -D_ * normal / normal.dot(normal)
    return Plane(Point3D(*on_plane), normal_vector=(A_, B_, C_))


# One concrete scene, in exact numbers, used by several checks.
PLANE = (R(1), R(2), R(-2), R(3))
POINT = (R(4), R(-1), R(5))
SCREEN = (R(1), R(1), R(2), R(-9))
CAMERA = (R(0), R(-1), R(0))
U = (R(2, 7), R(3, 7), R(6, 7))  # |û| = 1


def numbers(*pairs) -> dict:
    values = {}
    for symbols, numbers_ in pairs:
        values.update(dict(zip(symbols, numbers_)))
    return values


POINT_AND_PLANE = numbers(((x_0, y_0, z_0), POINT), ((A, B, C, D), PLANE))
PERSPECTIVE_SCENE = numbers(((x_0, y_0, z_0), POINT), ((A, B, C, D), SCREEN),
                            ((x_c, y_c, z_c), CAMERA), ((u_x, u_y, u_z), U))


@pytest.fixture(scope="module")
def point():
    return sym.point_onto_plane()


@pytest.fixture(scope="module")
def segment():
    return sym.segment_onto_plane()


@pytest.fixture(scope="module")
def perspective():
    # About 3 s: derived once for the module.
    return sym.perspective_projection()


# --------------------------------------------------------------------------------------
# A point onto a plane
# --------------------------------------------------------------------------------------


def test_v_hat_is_a_unit_normal(point):
    assert sp.simplify(point.v_hat.dot(point.v_hat)) == 1
    assert zero(point.v_hat.cross(sym.n))


def test_a_solves_the_equation_of_the_slide(point):
    assert point.equation == sp.Eq(
        A * (x_0 + a * sym.v_x) + B * (y_0 + a * sym.v_y) + C * (z_0 + a * sym.v_z) + D, 0)
    assert zero(point.equation.lhs.subs(a, point.a_general))


def test_a_for_the_unit_normal(point):
    along_normal = dict(zip((sym.v_x, sym.v_y, sym.v_z), point.v_hat))
    assert sp.simplify(point.equation.lhs.subs(along_normal).subs(a, point.a)) == 0


def test_projected_point_lies_on_plane(point):
    assert zero(sym.plane_equation(point.P1))


def test_projection_moves_along_the_normal(point):
    assert zero((point.P1 - sym.P).cross(sym.n))


def test_sign_rule_flips_a_and_keeps_P1(point):
    assert zero(point.a_flipped + point.a)
    flipped_P1 = sym.P + point.a_flipped * (-point.v_hat)
    assert zero(sp.simplify(flipped_P1 - point.P1))


@pytest.mark.parametrize("side, P_numbers", [("above", (R(4), R(-1), R(5))),
                                             ("below", (R(-4), R(1), R(-5)))])
def test_sign_rule_gives_the_distance_on_each_side(point, side, P_numbers):
    values = numbers(((x_0, y_0, z_0), P_numbers), ((A, B, C, D), PLANE))
    a_plus = point.a.subs(values)
    a_used = a_plus if a_plus >= 0 else point.a_flipped.subs(values)
    exact = geometry_plane(PLANE).distance(Point3D(*P_numbers))
    assert a_used == exact
    assert point.distance.subs(values) == exact


def test_P1_matches_sympy_geometry_projection(point):
    exact = geometry_plane(PLANE).projection(Point3D(*POINT))
    assert list(point.P1.subs(POINT_AND_PLANE)) == list(exact)


# --------------------------------------------------------------------------------------
# A segment onto a plane
# --------------------------------------------------------------------------------------


def test_Q_is_P_plus_l_u(segment):
    assert zero(segment.Q - (sym.P + l * sym.u))


def test_b_solves_its_equation(segment):
    assert zero(segment.equation_b.lhs.subs(b, segment.b))


def test_Q1_is_the_projection_of_Q(segment, point):
    Q_values = dict(zip((x_0, y_0, z_0), segment.Q))
    assert zero(segment.Q1 - point.P1.subs(Q_values, simultaneous=True))


def test_segment_proof_field_is_zero(segment):
    assert segment.proof == 0


def test_t_is_l_sqrt_one_minus_u_dot_n_squared(segment):
    """|Q₁ − P₁|² − (l·√(1 − (û·n̂)²))² = 0 for every unit û; both sides are ≥ 0."""
    p, q = sp.symbols("p q", real=True)
    t_squared = (segment.Q1 - segment.P1).dot(segment.Q1 - segment.P1)
    u_dot_n_hat = sym.u.dot(sym.n) / sym.norm(sym.n)
    lecture_t = l * sp.sqrt(1 - u_dot_n_hat**2)
    difference = (t_squared - lecture_t**2).subs(unit_u(p, q))
    assert zero(difference)
    assert zero((segment.t_unit**2 - lecture_t**2))


def test_t_does_not_depend_on_P(segment):
    assert all(sp.diff(segment.t_squared, symbol) == 0 for symbol in (x_0, y_0, z_0, D))


def test_t_equals_l_for_u_in_the_plane_and_zero_along_the_normal(segment):
    in_plane = numbers(((A, B, C), (R(0), R(0), R(1))), ((u_x, u_y, u_z), (R(3, 5), R(4, 5), R(0))))
    along_normal = numbers(((A, B, C), (R(0), R(0), R(1))), ((u_x, u_y, u_z), (R(0), R(0), R(-1))))
    assert sp.simplify(segment.t_unit.subs(in_plane) - l) == 0
    assert segment.t_unit.subs(along_normal) == 0


# --------------------------------------------------------------------------------------
# Perspective projection
# --------------------------------------------------------------------------------------


def test_perspective_a_and_b_solve_their_equations(perspective):
    v_hat = dict(zip((sym.v_x, sym.v_y, sym.v_z), perspective.v_hat))
    w_hat = dict(zip((sym.w_x, sym.w_y, sym.w_z), perspective.w_hat))
    scene = PERSPECTIVE_SCENE
    on_a = perspective.equation_a.lhs.subs(v_hat).subs(a, perspective.a).subs(scene)
    on_b = perspective.equation_b.lhs.subs(w_hat).subs(b, perspective.b).subs(scene)
    assert sp.simplify(on_a) == 0
    assert sp.simplify(on_b.subs(l, R(5, 2))) == 0


def test_w_hat_contains_l(perspective):
    assert l in perspective.w_hat.free_symbols
    assert l not in perspective.v_hat.free_symbols


def test_perspective_images_lie_on_the_screen(perspective):
    assert zero(sym.plane_equation(perspective.P1))
    assert zero(sym.plane_equation(perspective.Q1))


def test_perspective_images_lie_on_the_camera_rays(perspective):
    Q = sym.P + l * sym.u
    assert zero((perspective.P1 - sym.camera).cross(sym.P - sym.camera))
    assert zero((perspective.Q1 - sym.camera).cross(Q - sym.camera))


def test_perspective_P1_matches_sympy_geometry_intersection(perspective):
    ray = Line3D(Point3D(*CAMERA), Point3D(*POINT))
    (exact,) = geometry_plane(SCREEN).intersection(ray)
    assert list(perspective.P1.subs(PERSPECTIVE_SCENE)) == list(exact)


def test_perspective_Q1_matches_sympy_geometry_intersection(perspective):
    length = R(7, 3)
    Q = [p + length * c for p, c in zip(POINT, U)]
    (exact,) = geometry_plane(SCREEN).intersection(Line3D(Point3D(*CAMERA), Point3D(*Q)))
    derived = perspective.Q1.subs(PERSPECTIVE_SCENE).subs(l, length)
    assert [sp.nsimplify(c) for c in derived] == list(exact)


def test_perspective_proof_field_is_zero(perspective):
    assert perspective.proof == sp.zeros(3, 1)


def test_perspective_t_is_the_closed_form(perspective):
    """t² as derived (from P₁ and Q₁) equals the square of the closed form, in a scene."""
    scene_t_squared = perspective.t_squared.subs(PERSPECTIVE_SCENE)
    scene_t = perspective.t.subs(PERSPECTIVE_SCENE)
    for length in (R(0), R(1, 3), R(2), R(40)):
        assert sp.simplify(scene_t_squared.subs(l, length) - scene_t.subs(l, length) ** 2) == 0


def test_perspective_t_is_not_linear_in_l(perspective):
    t_of_l = sp.simplify(perspective.t.subs(PERSPECTIVE_SCENE))
    assert sp.simplify(sp.diff(t_of_l, l, 2)) != 0
    # For the lecture's case of a scene in front of the camera, t is concave in l.
    assert sp.diff(t_of_l, l, 2).subs(l, 1) < 0


def test_perspective_t_is_linear_when_u_is_parallel_to_the_screen(perspective):
    parallel = dict(PERSPECTIVE_SCENE)
    parallel.update({u_x: 1 / sp.sqrt(2), u_y: -1 / sp.sqrt(2), u_z: R(0)})
    assert SCREEN[0] * parallel[u_x] + SCREEN[1] * parallel[u_y] + SCREEN[2] * parallel[u_z] == 0
    t_of_l = perspective.t.subs(parallel)
    assert sp.simplify(sp.diff(t_of_l, l, 2)) == 0


def test_vanishing_point_is_the_limit_of_Q1(perspective):
    V = perspective.vanishing_point.subs(PERSPECTIVE_SCENE)
    Q1 = perspective.Q1.subs(PERSPECTIVE_SCENE)
    assert [sp.limit(c, l, sp.oo) for c in Q1] == list(V)
    assert sym.plane_equation(V).subs(PERSPECTIVE_SCENE) == 0


def test_t_tends_to_the_distance_from_P1_to_the_vanishing_point(perspective):
    P1 = perspective.P1.subs(PERSPECTIVE_SCENE)
    V = perspective.vanishing_point.subs(PERSPECTIVE_SCENE)
    limit = sp.limit(perspective.t.subs(PERSPECTIVE_SCENE), l, sp.oo)
    assert sp.simplify(limit - sym.norm(V - P1)) == 0
    assert sp.simplify(perspective.t_limit.subs(PERSPECTIVE_SCENE) - limit) == 0


def test_second_derivative_field_agrees_with_differentiating_t(perspective):
    t_of_l = perspective.t.subs(PERSPECTIVE_SCENE)
    for length in (R(1, 2), R(3)):
        expected = sp.diff(t_of_l, l, 2).subs(l, length)
        derived = perspective.second_derivative.subs(PERSPECTIVE_SCENE).subs(l, length)
        assert sp.simplify(derived - expected) == 0


def test_importing_symbolic_derives_nothing():
    """The derivations run when called, not at import: a fresh import leaves every cache empty."""
    code = ("import course.symbolic as s; "
            "print(sum(f.cache_info().currsize for f in "
            "(s.point_onto_plane, s.segment_onto_plane, s.perspective_projection)))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "0"


# --------------------------------------------------------------------------------------
# Receding and approaching segments: t_limit and second_derivative for both signs of μ·s
# --------------------------------------------------------------------------------------

# Camera at the origin, screen z = 2 (A, B, C, D) = (0, 0, 1, −2). By similar triangles
# (worked by hand, independent of course.symbolic) a point X in front of the camera images
# at 2·X / X_z, so t(l) = |2·Q/Q_z − 2·P/P_z| with Q = P + l·û.
HAND_SCREEN = {x_c: 0, y_c: 0, z_c: 0, A: 0, B: 0, C: 1, D: -2}
RECEDING = {x_0: 2, y_0: -1, z_0: 3, u_x: 0, u_y: R(3, 5), u_z: R(4, 5)}     # μ·s = 12/5 > 0
APPROACHING = {x_0: 2, y_0: -1, z_0: 6, u_x: 0, u_y: R(3, 5), u_z: R(-4, 5)}  # μ·s = −24/5 < 0


def hand_t(scene: dict) -> sp.Expr:
    """t(l) from the similar-triangles image 2·X/X_z, for the camera at 0 and screen z = 2."""
    P_ = sp.Matrix([scene[x_0], scene[y_0], scene[z_0]])
    Q_ = P_ + l * sp.Matrix([scene[u_x], scene[u_y], scene[u_z]])
    image = 2 * Q_ / Q_[2] - 2 * P_ / P_[2]
    return sp.sqrt(sp.simplify(image.dot(image)))


@pytest.mark.parametrize("scene, lengths", [(RECEDING, (R(1, 2), R(3), R(40))),
                                            (APPROACHING, (R(1), R(7), R(37, 5)))],
                         ids=["receding", "approaching"])
def test_second_derivative_matches_a_hand_worked_t_for_both_signs(perspective, scene, lengths):
    full = {**HAND_SCREEN, **scene}
    expected_t = hand_t(scene)
    for length in lengths:
        expected = sp.diff(expected_t, l, 2).subs(l, length)
        derived = perspective.second_derivative.subs(full).subs(l, length)
        assert sp.simplify(derived - expected) == 0


def test_approaching_segment_matches_the_issues_hand_worked_numbers(perspective):
    """P = (2, −1, 6), û = (0, .6, −.8): t = √65·l/(3(15 − 2l)), t'' (1) = +20√65/2197."""
    full = {**HAND_SCREEN, **APPROACHING}
    t_of_l = sp.sqrt(65) * l / (3 * (15 - 2 * l))
    for length in (R(0), R(1), R(7), R(37, 5)):
        assert sp.simplify(perspective.t.subs(full).subs(l, length) - t_of_l.subs(l, length)) == 0
    assert sp.simplify(perspective.second_derivative.subs(full).subs(l, 1)
                       - 20 * sp.sqrt(65) / 2197) == 0
    # Convex, and unbounded where Q reaches the camera's plane z = 0 (l = 7.5).
    assert perspective.second_derivative.subs(full).subs(l, 1) > 0
    assert perspective.blow_up_length.subs(full) == R(15, 2)
    assert sp.limit(perspective.t.subs(full), l, R(15, 2), dir="-") == sp.oo
    assert perspective.limit_condition.subs(full) == sp.false


def test_receding_segment_is_concave_and_t_limit_is_its_limit(perspective):
    full = {**HAND_SCREEN, **RECEDING}
    expected_t = hand_t(RECEDING)
    assert perspective.limit_condition.subs(full) == sp.true
    assert perspective.second_derivative.subs(full).subs(l, 1) < 0
    assert sp.simplify(perspective.t_limit.subs(full) - sp.limit(expected_t, l, sp.oo)) == 0


@pytest.mark.parametrize("flip", [1, -1], ids=["n", "minus-n"])
def test_t_in_front_is_t_under_the_in_front_condition(perspective, flip):
    """Flipping n flips s, μ and d_s; t and the condition s·(s + l·μ) > 0 do not change."""
    full = {**HAND_SCREEN, **APPROACHING, C: flip, D: -2 * flip}
    for length in (R(0), R(3), R(7)):
        assert perspective.in_front_condition.subs(full).subs(l, length) == sp.true
        assert sp.simplify((perspective.t_in_front - perspective.t).subs(full).subs(l, length)) == 0
    # Past the camera's plane the condition fails: there t_in_front is not a length.
    assert perspective.in_front_condition.subs(full).subs(l, 8) == sp.false


def test_perspective_helpers_are_the_compact_forms_of_a_and_P1(perspective):
    """a = d_s·|p|/s and P₁ = camera + (d_s/s)·p, as the docstring states."""
    compact_a = perspective.screen_depth * sym.norm(perspective.p) / perspective.s
    assert sp.simplify(perspective.a - compact_a) == 0
    assert zero(perspective.P1 - (sym.camera + perspective.screen_depth / perspective.s * perspective.p))
