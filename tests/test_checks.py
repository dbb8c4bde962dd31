"""The exercise checks accept correct answers in their equivalent forms, reject each trap
with its own hint, and never raise, whatever the student passes.

Expected values here are worked out by hand (exact fractions, textbook geometry), not
taken from course.numeric.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from course import checks
from course.symbolic import A, B, C, D, l, phi, theta, x_0, y_0, z_0

# The given data of the exercises in exercises/source/, repeated on purpose.
PLANE_Z2 = dict(P=(1, 2, 5), plane=(0, 0, 1, -2))
PLANE_LEN3 = dict(P=(4, 5, 6), plane=(2, 1, 2, -6))            # n·P + D = 19, |n| = 3
SIGN_RULE = dict(P=(2, 2, 2), plane=(1, 2, 2, -3))              # n·P + D = 7, |n| = 3
TILTED = dict(P=(1, 1, 3), u=(0.6, 0, 0.8), l=5, plane=(0, 0, 2, -2))
SCREEN = (0, 0, 1, -1)
SPHERE = dict(centre=(1, 2, 3), r=2, theta=math.pi / 3, phi=math.pi / 2)
SPHERE_X = [1, 2 + math.sqrt(3), 4]
UNIT = dict(centre=(0, 0, 0), r=1)
F32 = np.float32
FAR_SMALL = dict(E=np.zeros(3, F32), v=np.array([0, 0, 1], F32),
                 centre=np.array([0, 0.6, 5000], F32), r=F32(1))
FOOT = [4 - 38 / 9, 5 - 19 / 9, 6 - 38 / 9]                    # P − (19/9)·(2, 1, 2)


def assert_correct(feedback):
    assert feedback.status == "correct", repr(feedback)
    assert repr(feedback).startswith("✓")


def assert_wrong(feedback, *phrases):
    assert feedback.status == "wrong", repr(feedback)
    text = repr(feedback)
    assert text.startswith("✗")
    for phrase in phrases:
        assert phrase in text, text


# --------------------------------------------------------------------------------------
# Correct answers, in every equivalent form
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("answer", [19 / 3, sp.Rational(19, 3), np.float32(19 / 3), np.array(19 / 3)],
                         ids=["float", "sympy-rational", "float32", "0d-array"])
def test_distance_accepts_any_number_type(answer):
    assert_correct(checks.distance_to_plane(answer, **PLANE_LEN3))


@pytest.mark.parametrize("answer", [FOOT, tuple(FOOT), np.array(FOOT), sp.Matrix(FOOT),
                                    [sp.Rational(-2, 9), sp.Rational(26, 9), sp.Rational(16, 9)]],
                         ids=["list", "tuple", "array", "sympy-matrix", "exact-fractions"])
def test_foot_accepts_any_point_type(answer):
    assert_correct(checks.foot_of_perpendicular(answer, **PLANE_LEN3))


def test_a_expression_accepts_either_sign_of_v_and_other_forms():
    norm = sp.sqrt(A**2 + B**2 + C**2)
    value = A * x_0 + B * y_0 + C * z_0 + D
    assert_correct(checks.a_expression(-value / norm))
    assert_correct(checks.a_expression(value / norm))                       # −v̂
    assert_correct(checks.a_expression(-value * norm / (A**2 + B**2 + C**2)))  # rationalised
    assert_correct(checks.a_expression(sp.expand(-value) / norm))
    # The student's own symbols with the same names count as the course's.
    mine = sp.symbols("A B C D x_0 y_0 z_0")
    assert_correct(checks.a_expression(-(mine[0] * mine[4] + mine[1] * mine[5] + mine[2] * mine[6] + mine[3])
                                       / sp.sqrt(mine[0]**2 + mine[1]**2 + mine[2]**2)))
    assert_correct(checks.a_expression("-(A*x_0 + B*y_0 + C*z_0 + D)/sqrt(A**2 + B**2 + C**2)"))


def test_sign_rule_accepts_the_flipped_unit_normal_as_list_or_array():
    assert_correct(checks.sign_rule([-1 / 3, -2 / 3, -2 / 3], 7 / 3, **SIGN_RULE))
    assert_correct(checks.sign_rule(-np.array([1, 2, 2]) / 3, sp.Rational(7, 3), **SIGN_RULE))


def test_t_of_l_accepts_differently_simplified_forms():
    P, u, plane = TILTED["P"], TILTED["u"], TILTED["plane"]
    for answer in (3 * l / 5, 0.6 * l, l * sp.sqrt(1 - sp.Rational(4, 5) ** 2), sp.Symbol("l") * 3 / 5):
        assert_correct(checks.orthogonal_t_of_l(answer, P, u, plane))
    exact = l / (2 * (l + 2))
    for answer in (exact, sp.Rational(1, 2) - 1 / (2 + l), sp.apart(exact, l), "l/(2*l + 4)"):
        assert_correct(checks.perspective_t_of_l(answer, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN))


def test_basis_vectors_accept_lists_and_matrices():
    u_phi = [-sp.sin(phi), sp.cos(phi), 0]
    assert_correct(checks.spherical_basis_vector(u_phi, "phi"))
    assert_correct(checks.spherical_basis_vector(sp.Matrix(u_phi), "phi"))
    u_theta = [sp.cos(theta) * sp.cos(phi), sp.cos(theta) * sp.sin(phi), -sp.sin(theta)]
    assert_correct(checks.spherical_basis_vector(u_theta, "theta"))


def test_tangent_plane_accepts_any_non_zero_multiple():
    s = math.sqrt(3)
    plane = np.array([0, s / 2, 1 / 2, -(s / 2 * (2 + s) + 2)])  # û_r·(x − X) = 0
    for multiple in (1, 2, -1, -0.5):
        assert_correct(checks.tangent_plane(list(multiple * plane), **SPHERE))


def test_quadratic_accepts_the_exact_coefficients():
    assert_correct(checks.quadratic_coefficients((4, -20, 24), (0, 0, -5), (0, 0, 2), **UNIT))


@pytest.mark.parametrize("case, answer", [
    (dict(E=(0, 0, -5), v=(0, 0, 1), **UNIT), 4),
    (dict(E=(0, 0, -5), v=(0, 0, 2), **UNIT), 4),
    (dict(E=(0, 1, -5), v=(0, 0, 1), **UNIT), 5),
    (dict(E=(0, 0, 5), v=(0, 0, 1), **UNIT), None),
    (dict(E=(0, 0, 0), v=(1, 0, 0), centre=(0, 0, 0), r=2), 2),
    (FAR_SMALL, 5000 - math.sqrt(1 - float(F32(0.6)) ** 2)),
], ids=["two", "non-unit-v", "tangent", "sphere-behind", "eye-inside", "far-small-sphere"])
def test_visible_distance_accepts_the_geometric_answer(case, answer):
    assert_correct(checks.visible_distance(answer, **case))


# --------------------------------------------------------------------------------------
# Every trap of the issue, rejected with its own hint
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("feedback, phrases", [
    pytest.param(lambda: checks.distance_to_plane(19, **PLANE_LEN3),
                 ["is not a distance", "how long is (A, B, C)"], id="unnormalised-normal"),
    pytest.param(lambda: checks.distance_to_plane(-19 / 3, **PLANE_LEN3),
                 ["your a has the wrong sign", "P is on the other side of the plane",
                  "the lecture flips v̂"], id="negative-a"),
    pytest.param(lambda: checks.sign_rule(np.array([1, 2, 2]) / 3, -7 / 3, **SIGN_RULE),
                 ["your a has the wrong sign", "flips v̂"], id="sign-rule-not-applied"),
    pytest.param(lambda: checks.sign_rule([1, 2, 2], 7, **SIGN_RULE),
                 ["v̂ must be a unit vector"], id="sign-rule-unnormalised"),
    pytest.param(lambda: checks.foot_of_perpendicular([4 + 38 / 9, 5 + 19 / 9, 6 + 38 / 9], **PLANE_LEN3),
                 ["wrong side", "if a < 0 then use −v̂"], id="foot-wrong-side"),
    pytest.param(lambda: checks.foot_of_perpendicular([4 - 38 / 3, 5 - 19 / 3, 6 - 38 / 3], **PLANE_LEN3),
                 ["not a unit vector"], id="foot-unnormalised"),
    pytest.param(lambda: checks.a_expression(-(A * x_0 + B * y_0 + C * z_0 + D) / (A**2 + B**2 + C**2)),
                 ["not by its square root"], id="a-expression-no-sqrt"),
    pytest.param(lambda: checks.orthogonal_image_length(4, **TILTED),
                 ["cosine", "part of l·û in the plane"], id="orthogonal-cosine"),
    pytest.param(lambda: checks.orthogonal_t_of_l(l**2 / 5, TILTED["P"], TILTED["u"], TILTED["plane"]),
                 ["linear in l"], id="orthogonal-t-not-linear"),
    pytest.param(lambda: checks.perspective_t_of_l(l / 6, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN),
                 ["not linear in perspective", "ŵ contains l"], id="perspective-t-linear"),
    pytest.param(lambda: checks.perspective_t_of_l(l / 4, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN),
                 ["not linear in perspective"], id="perspective-t-tangent-line"),
    pytest.param(lambda: checks.perspective_point([-0.5, -1, 1], (2, 4, -4), (0, 0, 0), SCREEN),
                 ["a < 0", "behind the camera"], id="behind-camera-bogus-point"),
    pytest.param(lambda: checks.perspective_image_length(1.5, (1, 0, 2), (0, 0, -1), 3, (0, 0, 0), SCREEN),
                 ["crosses the camera's plane", "bogus"], id="segment-crosses-camera-plane"),
    pytest.param(lambda: checks.perspective_point([0, 0, 1], (2, 4, 4), (0, 0, 1), SCREEN),
                 ["camera lies on its screen", "a = 0"], id="camera-on-screen"),
    pytest.param(lambda: checks.perspective_point([2, 4, 1], (2, 4, 4), (0, 0, 0), SCREEN),
                 ["orthogonal projection"], id="perspective-as-orthogonal"),
    pytest.param(lambda: checks.sphere_point([2, 2 + math.sqrt(3), 3], **SPHERE),
                 ["swapped θ and φ", "left-handed"], id="theta-phi-swapped"),
    pytest.param(lambda: checks.spherical_basis_vector([sp.sin(phi), -sp.cos(phi), 0], "phi"),
                 ["left-handed"], id="basis-left-handed"),
    pytest.param(lambda: checks.spherical_basis_vector(
                     [sp.cos(phi) * sp.cos(theta), sp.cos(phi) * sp.sin(theta), -sp.sin(phi)], "phi"),
                 ["swapped θ and φ"], id="basis-theta-phi-swapped"),
    pytest.param(lambda: checks.outward_normal([0, math.sqrt(3), 1], SPHERE_X, SPHERE["centre"], 2),
                 ["unit vector", "divide"], id="normal-not-unit"),
    pytest.param(lambda: checks.quadratic_coefficients((4, -10, 24), (0, 0, -5), (0, 0, 2), **UNIT),
                 ["factor 2"], id="quadratic-b-without-2"),
    pytest.param(lambda: checks.visible_distance(None, (0, 1, -5), (0, 0, 1), **UNIT),
                 ["tangent ray", "not a miss"], id="tangent-as-miss"),
    pytest.param(lambda: checks.visible_distance(-4, (0, 0, 5), (0, 0, 1), **UNIT),
                 ["both roots are negative", "behind the eye"], id="sphere-behind-eye"),
    pytest.param(lambda: checks.visible_distance(4, (0, 0, 5), (0, 0, 1), **UNIT),
                 ["behind the eye"], id="sphere-behind-eye-abs"),
    pytest.param(lambda: checks.visible_distance(-2, (0, 0, 0), (1, 0, 0), (0, 0, 0), 2),
                 ["eye is inside the sphere", "Which root lies in front"], id="eye-inside"),
    pytest.param(lambda: checks.visible_distance(2, (0, 0, -5), (0, 0, 2), **UNIT),
                 ["|v| = 2", "distance only along a unit v̂"], id="non-unit-direction"),
    pytest.param(lambda: checks.visible_distance(5000.0, **FAR_SMALL),
                 ["float32", "far, small sphere"], id="far-small-sphere-float32"),
])
def test_each_trap_gets_its_hint(feedback, phrases):
    assert_wrong(feedback(), *phrases)


def test_rounded_number_is_called_close():
    assert_wrong(checks.distance_to_plane(6.33, **PLANE_LEN3), "close")


def test_a_number_where_nothing_is_visible_is_rejected():
    assert_wrong(checks.perspective_point([0.5, 1, 1], (2, 4, -4), (0, 0, 0), SCREEN),
                 "whether the camera can see P at all")
    assert_wrong(checks.visible_distance(3, (0, 0, 5), (0, 0, 1), **UNIT), "only t > 0")
    assert_wrong(checks.visible_distance(None, (0, 0, -5), (0, 0, 1), **UNIT),
                 "None is only for when there is nothing")


# --------------------------------------------------------------------------------------
# Student functions on hidden cases
# --------------------------------------------------------------------------------------


def project_point_right(P, plane):
    P = np.asarray(P, dtype=float)
    n = np.asarray(plane[:3], dtype=float)
    return P - (n @ P + plane[3]) / (n @ n) * n


def project_point_unnormalised(P, plane):
    P = np.asarray(P, dtype=float)
    n = np.asarray(plane[:3], dtype=float)
    return P - (n @ P + plane[3]) / np.linalg.norm(n) * n  # v̂ = n, not n/|n|


def perspective_naive(P, camera, screen):
    P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
    n = np.asarray(screen[:3], dtype=float)
    v = P - camera
    with np.errstate(all="ignore"):
        return camera + (-(n @ camera + screen[3]) / (n @ v)) * v


def visible_slide_formula_float32(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=np.float32) for x in (E, v, centre))
    v = v / np.sqrt(v @ v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - np.float32(r) ** 2
    disc = b * b - 4 * c
    if disc < 0:
        return None
    for t in ((-b - np.sqrt(disc)) / 2, (-b + np.sqrt(disc)) / 2):
        if t > 0:
            return float(t)
    return None


def visible_strict_discriminant(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    v = v / np.linalg.norm(v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - r * r
    disc = b * b - 4 * c
    if disc <= 0:  # the trap: a tangent ray treated as a miss
        return None
    return next((float(t) for t in ((-b - math.sqrt(disc)) / 2, (-b + math.sqrt(disc)) / 2) if t > 0), None)


def sphere_swapped(centre, r, theta, phi):
    return np.asarray(centre, dtype=float) + r * np.array(
        [math.sin(phi) * math.cos(theta), math.sin(phi) * math.sin(theta), math.cos(phi)])


def test_correct_function_passes():
    assert_correct(checks.project_point_function(project_point_right))


@pytest.mark.parametrize("check, function, phrases", [
    (checks.project_point_function, project_point_unnormalised, ["not a unit vector"]),
    (checks.perspective_point_function, perspective_naive, ["behind the camera", "can the camera see it"]),
    (checks.visible_distance_function, visible_slide_formula_float32, ["float32"]),
    (checks.visible_distance_function, visible_strict_discriminant, ["tangent ray"]),
    (checks.sphere_point_function, sphere_swapped, ["swapped θ and φ"]),
], ids=["unnormalised", "behind-camera", "float32", "tangent-miss", "swapped"])
def test_wrong_function_gets_the_trap_hint(check, function, phrases):
    assert_wrong(check(function), *phrases)


def test_function_that_raises_is_reported_not_raised():
    def broken(P, plane):
        raise ValueError("the plane needs four numbers")

    assert_wrong(checks.project_point_function(broken),
                 "your function raised ValueError: the plane needs four numbers")


def test_function_that_raises_where_none_is_expected_is_told_about_none():
    def refuses(P, camera, screen):
        P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
        n = np.asarray(screen[:3], dtype=float)
        with np.errstate(all="ignore"):
            a = -(n @ camera + screen[3]) / (n @ (P - camera))
        if not a > 0:
            raise ValueError("the camera cannot see P")
        return camera + a * (P - camera)

    assert_wrong(checks.perspective_point_function(refuses), "raised ValueError", "Return None")


def test_placeholder_functions_are_not_answered_yet():
    def placeholder(*arguments):
        ...

    for check in (checks.project_point_function, checks.image_length_function,
                  checks.perspective_point_function, checks.sphere_point_function,
                  checks.visible_distance_function):
        assert check(placeholder).status == "unanswered"
        assert "not answered yet" in repr(check(placeholder))


def test_student_function_cannot_change_the_hidden_cases():
    def vandal(P, plane):
        P[:] = 0  # mutates the argument it was given
        return project_point_right(P, plane)

    checks.project_point_function(vandal)
    assert_correct(checks.project_point_function(project_point_right))


def test_a_non_function_is_explained():
    assert_wrong(checks.project_point_function(project_point_right((1, 2, 3), (0, 0, 1, 0))),
                 "pass your function itself")


# --------------------------------------------------------------------------------------
# Never a traceback, always deterministic text
# --------------------------------------------------------------------------------------


class Hostile:
    """An answer whose every conversion raises."""

    def __float__(self):
        raise RuntimeError("no")

    def __len__(self):
        raise RuntimeError("no")

    def __iter__(self):
        raise RuntimeError("no")

    def __repr__(self):
        return "Hostile()"


ALL_VALUE_CHECKS = [
    lambda answer: checks.distance_to_plane(answer, **PLANE_LEN3),
    lambda answer: checks.sign_rule(answer, answer, **SIGN_RULE),
    lambda answer: checks.foot_of_perpendicular(answer, **PLANE_LEN3),
    lambda answer: checks.a_expression(answer),
    lambda answer: checks.orthogonal_image_length(answer, **TILTED),
    lambda answer: checks.orthogonal_t_of_l(answer, TILTED["P"], TILTED["u"], TILTED["plane"]),
    lambda answer: checks.perspective_point(answer, (2, 4, 4), (0, 0, 0), SCREEN),
    lambda answer: checks.perspective_t_of_l(answer, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN),
    lambda answer: checks.perspective_image_length(answer, (1, 0, 2), (0, 0, -1), 3, (0, 0, 0), SCREEN),
    lambda answer: checks.sphere_point(answer, **SPHERE),
    lambda answer: checks.outward_normal(answer, SPHERE_X, SPHERE["centre"], 2),
    lambda answer: checks.spherical_basis_vector(answer, "phi"),
    lambda answer: checks.tangent_plane(answer, **SPHERE),
    lambda answer: checks.quadratic_coefficients(answer, (0, 0, -5), (0, 0, 2), **UNIT),
    lambda answer: checks.visible_distance(answer, (0, 0, -5), (0, 0, 1), **UNIT),
]
ALL_FUNCTION_CHECKS = [checks.project_point_function, checks.image_length_function,
                       checks.perspective_point_function, checks.sphere_point_function,
                       checks.visible_distance_function]

ODD_ANSWERS = [None, "six", "", [], [1, 2], [1, 2, 3, 4], [[1, 2, 3]], {"a": 1}, True, math.nan,
               math.inf, 1j, sp.Symbol("q"), sp.sqrt(-1), sp.oo, sp.Matrix([1, 2]), np.array([]),
               np.array(["a", "b", "c"]), ["x", "y", "z"], Hostile(), object, print, 10**400]


@pytest.mark.parametrize("check", range(len(ALL_VALUE_CHECKS)))
def test_value_checks_never_raise_and_answer_unanswered(check):
    run = ALL_VALUE_CHECKS[check]
    assert run(...).status == "unanswered"
    for answer in ODD_ANSWERS:
        feedback = run(answer)
        assert isinstance(feedback, checks.Feedback)
        assert feedback.status in ("correct", "wrong")
        assert "0x" not in repr(feedback) and "Traceback" not in repr(feedback)


@settings(max_examples=40, deadline=None)
@given(st.recursive(st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
                    lambda children: st.lists(children, max_size=4), max_leaves=8))
def test_value_checks_never_raise_on_random_junk(answer):
    for run in ALL_VALUE_CHECKS:
        assert isinstance(run(answer), checks.Feedback)


@pytest.mark.parametrize("returned", [None, "P1", [1, 2], math.nan, Hostile(), {"x": 1}, [None] * 3],
                         ids=["none", "text", "two", "nan", "hostile", "dict", "nones"])
def test_function_checks_never_raise_on_odd_return_values(returned):
    for check in ALL_FUNCTION_CHECKS:
        feedback = check(lambda *arguments: returned)
        assert isinstance(feedback, checks.Feedback)
        assert "0x" not in repr(feedback)


def test_function_checks_survive_every_exception_type():
    for error in (ZeroDivisionError("division by zero"), IndexError("index 3"), TypeError("bad"),
                  np.linalg.LinAlgError("singular"), RecursionError("deep")):
        def raising(*arguments, error=error):
            raise error
        for check in ALL_FUNCTION_CHECKS:
            assert_wrong(check(raising), f"your function raised {type(error).__name__}")


def test_feedback_text_is_deterministic_and_html_escaped():
    first = repr(checks.foot_of_perpendicular([0, 0, 0], **PLANE_LEN3))
    second = repr(checks.foot_of_perpendicular([0, 0, 0], **PLANE_LEN3))
    assert first == second
    html = checks.Feedback("wrong", "a < b & c")._repr_html_()
    assert "a &lt; b &amp; c" in html and "✗" in html


def test_edited_given_data_is_reported_not_raised():
    assert_wrong(checks.distance_to_plane(3, P=(1, 2), plane=(0, 0, 1, -2)), "given data cannot be used",
                 "P has shape (2,)")
    assert_wrong(checks.foot_of_perpendicular([0, 0, 0], P=(1, 2, 3), plane=(0, 0, 0, 1)),
                 "given data cannot be used")
    assert checks.sign_rule([1, 0, 0], ..., **SIGN_RULE).status == "unanswered"


def test_a_expression_tells_the_distance_from_a_signed_a():
    value = A * x_0 + B * y_0 + C * z_0 + D
    norm = sp.sqrt(A**2 + B**2 + C**2)
    assert_wrong(checks.a_expression(sp.Abs(value) / norm), "the distance |a|, not a")
    assert_wrong(checks.a_expression(-value), "divide by √(A² + B² + C²)")


def test_quadratic_multiple_is_recognised():
    assert_wrong(checks.quadratic_coefficients((-4, 20, -24), (0, 0, -5), (0, 0, 2), **UNIT),
                 "-1 times the lecture's (a, b, c)")


coordinates = st.integers(-9, 9)


@settings(max_examples=60, deadline=None)
@given(st.tuples(coordinates, coordinates, coordinates),
       st.tuples(coordinates, coordinates, coordinates).filter(any), coordinates)
def test_distance_check_agrees_with_the_textbook_formula(P, normal, D):
    # |n·P + D| / |n|, the point-plane distance of any textbook, exact in integers.
    value = sum(p * c for p, c in zip(P, normal)) + D
    distance = sp.Abs(value) / sp.sqrt(sum(c * c for c in normal))
    plane = (*normal, D)
    assert_correct(checks.distance_to_plane(distance, P, plane))
    if value != 0:
        assert_wrong(checks.distance_to_plane(-distance, P, plane), "wrong sign")
