"""A battery of right, wrong and hostile answers to every exercise: every verdict is true.

For each of the 29 exercises: right answers in many forms must get ✓, plausible wrong
answers ✗, and hostile objects ✗ (never ✓, never a traceback, never an internal
error). Function exercises get right functions in several styles, at least five
plausible wrong functions each (the issue's named traps among them), and hostile
functions (endless loops, sleeps, exit(), vandals that change their inputs, ∞ and NaN
returns). Each test collects every false verdict of its group, so one run reports
them all.

The exercises' data is repeated here from exercises/source/ on purpose, and every
expected value is worked out by hand (exact fractions, √2, √3), not taken from
course.numeric.
"""

from __future__ import annotations

import decimal
import math
import sys
import threading
import time
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from course import checks
from course.symbolic import A, B, C, D, l, phi, theta, x_0, y_0, z_0

S2, S3 = math.sqrt(2), math.sqrt(3)
F32 = np.float32
UNIT = ((0, 0, 0), 1)
SCREEN = (0, 0, 1, -1)
FLOAT32_SPHERE = (np.zeros(3, F32), np.array([0, 0, 1], F32), np.array([0, 0.6, 5000], F32), F32(1))


def numbers_of(value):
    """One number in the forms a student may write it."""
    exact = sp.nsimplify(value) if isinstance(value, (int, Fraction)) else None
    forms = [float(value), np.float64(value), np.array(float(value)), sp.Float(float(value), 30)]
    if exact is not None:
        forms += [exact, Fraction(value), decimal.Decimal(str(float(value)))]
    if float(value) == int(value):
        forms += [int(value), np.int64(int(value)), sp.Integer(int(value))]
    return forms


def points_of(*coordinates):
    """One point as a list, a tuple, an array and a SymPy Matrix."""
    floats = [float(c) for c in coordinates]
    return [floats, tuple(floats), np.array(floats), sp.Matrix(floats),
            [sp.nsimplify(c) if isinstance(c, (int, Fraction)) else c for c in coordinates]]


# --------------------------------------------------------------------------------------
# The value exercises: (name, check with the exercise's data bound, right, wrong)
# --------------------------------------------------------------------------------------

FOOT = (Fraction(-2, 9), Fraction(26, 9), Fraction(16, 9))     # (4, 5, 6) − (19/9)·(2, 1, 2)
NORM = sp.sqrt(A**2 + B**2 + C**2)
PLANE_VALUE = A * x_0 + B * y_0 + C * z_0 + D
U_R = sp.Matrix([sp.sin(theta) * sp.cos(phi), sp.sin(theta) * sp.sin(phi), sp.cos(theta)])
U_THETA = [sp.cos(theta) * sp.cos(phi), sp.cos(theta) * sp.sin(phi), -sp.sin(theta)]
U_PHI = [-sp.sin(phi), sp.cos(phi), 0]
TANGENT = np.array([0, S3 / 2, 1 / 2, -(3.5 + S3)])            # û_r = (0, √3/2, 1/2), D = −û_r·P


def slide_formula_in_float32():
    """The trap of 5.6, worked out here: t = (−b − √(b² − 4c))/2 with every number float32."""
    E, v, centre, r = FLOAT32_SPHERE
    f = E - centre
    b, c = F32(2) * (v @ f), f @ f - r * r
    return float((-b - np.sqrt(max(b * b - F32(4) * c, F32(0)))) / F32(2))


VALUE_EXERCISES = [
    ("1.1", lambda a: checks.distance_to_plane(a, (1, 2, 5), (0, 0, 1, -2)),
     numbers_of(3), [-3, 5, 2, 3.01, 0, 7, None, "3"]),
    ("1.2", lambda a: checks.distance_to_plane(a, (4, 5, 6), (2, 1, 2, -6)),
     numbers_of(Fraction(19, 3)) + [sp.sqrt(361) / 3, np.float32(19 / 3), 6.333333333],
     [19, -19 / 3, 6.33, 19 / 9, 6, -19, None]),
    ("1.3", lambda va: checks.sign_rule(*(va if isinstance(va, tuple) and len(va) == 2 else (va, va)),
                                        (2, 2, 2), (1, 2, 2, -3)),
     [([-1 / 3, -2 / 3, -2 / 3], 7 / 3), (-np.array([1, 2, 2]) / 3, Fraction(7, 3)),
      (-sp.Matrix([1, 2, 2]) / 3, sp.Rational(7, 3)), ((-1 / 3, -2 / 3, -2 / 3), np.float64(7 / 3))],
     [(np.array([1, 2, 2]) / 3, -7 / 3), (np.array([1, 2, 2]) / 3, 7 / 3), ([-1, -2, -2], 7),
      (-np.array([1, 2, 2]) / 3, 7), (-np.array([1, 2, 2]) / 3, -7 / 3), ([0, 0, -1], 7 / 3),
      ([-1 / 3, -2 / 3, -2 / 3], sp.oo), ([sp.nan] * 3, 7 / 3)]),
    ("1.4", lambda P1: checks.foot_of_perpendicular(P1, (4, 5, 6), (2, 1, 2, -6)),
     points_of(*FOOT),
     [[4 + 38 / 9, 5 + 19 / 9, 6 + 38 / 9], [4 - 38 / 3, 5 - 19 / 3, 6 - 38 / 3], [-34, -14, -32],
      [4, 5, 6], [0, 0, 3], [sp.oo, 0, 0], [sp.nan] * 3, None]),
    ("1.5", checks.a_expression,
     [-PLANE_VALUE / NORM, PLANE_VALUE / NORM, -PLANE_VALUE * NORM / NORM**2, sp.expand(-PLANE_VALUE) / NORM,
      "-(A*x_0 + B*y_0 + C*z_0 + D)/sqrt(A**2 + B**2 + C**2)"],
     [-PLANE_VALUE / NORM**2, -PLANE_VALUE, PLANE_VALUE, sp.Abs(PLANE_VALUE) / NORM, x_0, sp.Integer(0),
      sp.oo * A, -PLANE_VALUE / NORM + 1]),
    ("2.1", lambda t: checks.orthogonal_image_length(t, (0, 0, 3), (1, 0, 0), 2, (0, 0, 1, 0)),
     numbers_of(2), [0, 3, -2, 2.5, 1e-9, None]),
    ("2.2", lambda t: checks.orthogonal_image_length(t, (1, 1, 3), (0.6, 0, 0.8), 5, (0, 0, 2, -2)),
     numbers_of(3) + [5 * math.sqrt(1 - 0.8**2), sp.sqrt(9)], [4, 5, 3.01, -3, 1.8, 0, sp.oo]),
    ("2.3", lambda t: checks.orthogonal_t_of_l(t, (1, 1, 3), (0.6, 0, 0.8), (0, 0, 2, -2)),
     [3 * l / 5, 0.6 * l, l * sp.sqrt(1 - sp.Rational(4, 5) ** 2), "3*l/5", sp.Symbol("l") * 3 / 5,
      3 * sp.Abs(l) / 5],
     [4 * l / 5, l, 3 * l**2 / 5, sp.Rational(3, 5), sp.oo * l, 3 * l / 5 + 1, -3 * l / 5]),
    ("3.1", lambda P1: checks.perspective_point(P1, (2, 4, 4), (0, 0, 0), SCREEN),
     points_of(Fraction(1, 2), 1, 1),
     [[2, 4, 1], [-0.5, -1, 1], [1, 2, 2], [0.5, 1, 0], None, [0.25, 0.5, 1], [sp.oo, 1, 1]]),
    ("3.2", lambda P1: checks.perspective_point(P1, (2, 4, -4), (0, 0, 0), SCREEN),
     [None], [[-0.5, -1, 1], [0.5, 1, 1], [2, 4, 1], [0, 0, 0], 0]),
    ("3.3", lambda P1: checks.perspective_point(P1, (2, 4, 4), (0, 0, 1), SCREEN),
     [None], [[0, 0, 1], [2, 4, 1], [0.5, 1, 1], [math.nan] * 3]),
    ("3.4", lambda t: checks.perspective_t_of_l(t, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN),
     [l / (2 * (l + 2)), sp.Rational(1, 2) - 1 / (2 + l), sp.apart(l / (2 * l + 4), l), "l/(2*l + 4)",
      0.5 - 1 / (2.0 + l)],
     [l / 6, l / 4, l / 2, sp.Rational(1, 2), l / (2 + l), sp.oo * l, l / (2 * (l + 2)) + sp.Rational(1, 9)]),
    ("3.5", lambda t: checks.perspective_image_length(t, (1, 0, 2), (0, 0, -1), 3, (0, 0, 0), SCREEN),
     [None], [1.5, 0, 3, 0.5, math.inf]),
    ("4.1", lambda X: checks.sphere_point(X, (1, 2, 3), 2, math.pi / 3, math.pi / 2),
     points_of(1, 2 + S3, 4) + [sp.Matrix([1, 2 + sp.sqrt(3), 4])],
     [[2, 2 + S3, 3], [1, 2 + S3 / 2, 3.5], [0, S3, 1], [1, 2, 3], [1, 2 + S3, 2], None]),
    ("4.2", lambda n: checks.outward_normal(n, (1 + S2, 2 + S2, 3), (1, 2, 3), 2),
     points_of(1 / S2, 1 / S2, 0) + [sp.Matrix([sp.sqrt(2) / 2, sp.sqrt(2) / 2, 0])],
     [[S2, S2, 0], [-1 / S2, -1 / S2, 0], [1, 1, 0], [0, 0, 1], [1 / S2, 1 / S2, 0.1]]),
    ("4.3θ", lambda u: checks.spherical_basis_vector(u, "theta"),
     [U_THETA, sp.Matrix(U_THETA), list(U_R.diff(theta).normalized()),
      [sp.cos(sp.Symbol("theta")) * sp.cos(sp.Symbol("phi")), sp.cos(sp.Symbol("theta")) * sp.sin(sp.Symbol("phi")),
       -sp.sin(sp.Symbol("theta"))],
      [sp.sin(sp.pi / 2 - theta) * sp.cos(phi), sp.cos(theta) * sp.sin(phi), -sp.sin(theta)]],
     [[-c for c in U_THETA], [sp.cos(phi) * sp.cos(theta), sp.cos(phi) * sp.sin(theta), -sp.sin(phi)],
      [sp.cos(theta) * sp.cos(phi), sp.cos(theta) * sp.sin(phi), sp.sin(theta)], [0, 0, 1], U_PHI]),
    ("4.3φ", lambda u: checks.spherical_basis_vector(u, "phi"),
     [U_PHI, sp.Matrix(U_PHI), list(U_R.diff(phi).normalized()), tuple(U_PHI),
      [-sp.sin(phi) * sp.Abs(sp.sin(theta)) / sp.sin(theta), sp.cos(phi), 0]],
     [[sp.sin(phi), -sp.cos(phi), 0], list(U_R.diff(phi)), [sp.cos(phi), sp.sin(phi), 0],
      [sp.cos(phi) * sp.cos(theta), sp.cos(phi) * sp.sin(theta), -sp.sin(phi)], U_THETA]),
    ("4.4", lambda plane: checks.tangent_plane(plane, (1, 2, 3), 2, math.pi / 3, math.pi / 2),
     [list(k * TANGENT) for k in (1, 2, -1, -0.5, 1e-9, -1e-9, 1e9)] + [tuple(TANGENT), TANGENT,
                                                                     sp.Matrix(list(TANGENT))],
     [[0, S3 / 2, 1 / 2, 3.5 + S3], [0, S3 / 2, 1 / 2, -(1.5 + S3)], [0, 0, 1, -4], [0, 0, 0, 1],
      [0, 0, 0, 0], list(1e-9 * np.array([0, S3 / 2, 1 / 2, -4.0])), [0, S3 / 2, 1 / 2, sp.oo]]),
    ("5.1", lambda abc: checks.quadratic_coefficients(abc, (0, 0, -5), (0, 0, 2), *UNIT),
     points_of(4, -20, 24),
     [[1, -10, 24], [4, -10, 24], [4, 20, 24], [4, -20, 26], [1, -20, 24], [-4, 20, -24], [2, -10, 12],
      [sp.oo, -20, 24]]),
    ("5.2", lambda t: checks.visible_distance(t, (0, 0, -5), (0, 0, 2), *UNIT),
     numbers_of(4), [2, 6, -4, None, 4.5, 3]),
    ("5.3", lambda t: checks.visible_distance(t, (0, 1, -5), (0, 0, 1), *UNIT),
     numbers_of(5), [None, 4, 6, -5]),
    ("5.4", lambda t: checks.visible_distance(t, (0, 0, 5), (0, 0, 1), *UNIT),
     [None], [-4, -6, 4, 6, 0, math.nan]),
    ("5.5", lambda t: checks.visible_distance(t, (0, 0, 0), (1, 0, 0), (0, 0, 0), 2),
     numbers_of(2), [-2, 0, 4, None]),
    ("5.6", lambda t: checks.visible_distance(t, *FLOAT32_SPHERE),
     [4999.2, 5000 - math.sqrt(1 - 0.6**2), Fraction(49992, 10), np.float64(4999.2)],
     [5000, 4999, 5000.8, None, slide_formula_in_float32()]),
]


class Hostile:
    """An answer whose every conversion raises."""

    def __float__(self):
        raise RuntimeError("no")

    def __len__(self):
        raise RuntimeError("no")

    def __iter__(self):
        raise RuntimeError("no")

    def __eq__(self, other):
        raise RuntimeError("no")

    __hash__ = object.__hash__

    def __repr__(self):
        return "Hostile()"


class HostileFloat(float):
    def __float__(self):
        raise RuntimeError("no")


class HostileList(list):
    def __len__(self):
        raise RuntimeError("no")


class BadArray:
    def __array__(self, *arguments, **named):
        raise RuntimeError("no")


HOSTILE = [
    "six", "", b"3", [], [1, 2], [1, 2, 3, 4], [[1, 2, 3]], {"a": 1}, set(), True, False,
    math.nan, math.inf, -math.inf, np.nan, np.float64("inf"), np.array(np.nan), 1j, 2 + 0.5j,
    sp.Symbol("q"), sp.sqrt(-1), sp.oo, -sp.oo, sp.zoo, sp.nan, sp.Integer(10) ** 400,
    sp.Float("1e400"), 10**400, -(10**400), decimal.Decimal("NaN"), decimal.Decimal("Infinity"),
    [sp.oo, 0, 0], [sp.nan] * 3, [10**400, 0, 0], [sp.Float("1e400"), 1, 1], np.array([np.inf, 0, 0]),
    [math.nan, 1, 2, 3], sp.Matrix([1, 2]), sp.Matrix([[1, 2], [3, 4]]), np.array([]),
    np.array(["a", "b", "c"]), ["x", "y", "z"], Hostile(), HostileFloat(1.0), HostileList([1, 2, 3]),
    BadArray(), object, print, lambda: 1, sp.oo * l, sp.Interval(0, 1), sp.Eq(l, 1),
    sp.Function("f")(l), sp.Function("g")(theta), [sp.Symbol("q")] * 3, [[1], [2], [3]], [Hostile()] * 3,
    (x for x in (1, 2, 3)), range(3), np.zeros((3, 3)), np.array([1, 2, 3], dtype=object),
    [None] * 3, [1e308, 1e308, 1e308], "1/0", "oo", "l**", "__import__('os')",
]


def _false_verdicts(run, answers, wanted):
    """Every answer whose verdict is not `wanted`, with what the check said."""
    false = []
    for answer in answers:
        feedback = run(answer)
        text = repr(feedback)
        if not isinstance(feedback, checks.Feedback) or feedback.status != wanted or "0x" in text:
            false.append(f"{answer!r:.80}: {text}")
    return false


@pytest.mark.parametrize("name, run, right, wrong", VALUE_EXERCISES, ids=[e[0] for e in VALUE_EXERCISES])
def test_right_answers_in_every_form_are_right(name, run, right, wrong):
    assert _false_verdicts(run, right, "correct") == []


@pytest.mark.parametrize("name, run, right, wrong", VALUE_EXERCISES, ids=[e[0] for e in VALUE_EXERCISES])
def test_plausible_wrong_answers_are_wrong(name, run, right, wrong):
    assert _false_verdicts(run, wrong, "wrong") == []


@pytest.mark.parametrize("name, run, right, wrong", VALUE_EXERCISES, ids=[e[0] for e in VALUE_EXERCISES])
def test_hostile_answers_are_wrong_never_a_traceback(name, run, right, wrong):
    assert _false_verdicts(run, HOSTILE, "wrong") == []


@pytest.mark.parametrize("name, run, right, wrong", VALUE_EXERCISES, ids=[e[0] for e in VALUE_EXERCISES])
def test_the_placeholder_is_not_answered_yet(name, run, right, wrong):
    if name == "1.3":
        assert run((..., ...)).status == "unanswered"
    else:
        assert run(...).status == "unanswered"


# --------------------------------------------------------------------------------------
# §2 of the issue: only finite numbers can be right
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("answer", [sp.oo, -sp.oo, sp.Integer(10) ** 400, sp.Float("1e400"), 10**400,
                                    math.inf, np.float64("-inf"), decimal.Decimal("Infinity")],
                         ids=["oo", "-oo", "Integer-10**400", "Float-1e400", "int-10**400", "inf",
                              "numpy-inf", "decimal-inf"])
def test_non_finite_numbers_are_not_finite(answer):
    feedback = checks.distance_to_plane(answer, (1, 2, 5), (0, 0, 1, -2))
    assert feedback.status == "wrong" and "not a finite number" in repr(feedback), repr(feedback)
    assert "OverflowError" not in repr(feedback)


@pytest.mark.parametrize("answer", [[sp.oo, 1, 1], [sp.nan] * 3, [10**400, 0, 0], np.array([np.nan] * 3)],
                         ids=["oo-inside", "nan-list", "huge-int-inside", "nan-array"])
def test_non_finite_numbers_inside_a_point_are_not_finite(answer):
    feedback = checks.perspective_point(answer, (2, 4, 4), (0, 0, 0), SCREEN)
    assert feedback.status == "wrong" and "not a finite number" in repr(feedback), repr(feedback)
    assert "contains NaN" not in repr(feedback)


def test_infinity_times_l_is_not_a_t_of_l():
    feedback = checks.perspective_t_of_l(sp.oo * l, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN)
    assert feedback.status == "wrong" and "not a finite number" in repr(feedback)


@pytest.mark.parametrize("returned", [sp.oo, math.inf, [sp.oo] * 3, [math.nan] * 3, 10**400],
                         ids=["oo", "inf", "oo-point", "nan-point", "huge-int"])
def test_functions_returning_infinity_fail(returned):
    for check in FUNCTION_CHECKS.values():
        assert check(lambda *arguments: returned).status == "wrong"


# --------------------------------------------------------------------------------------
# The function exercises: right, wrong and hostile functions
# --------------------------------------------------------------------------------------


def project_point(P, plane):
    P = np.asarray(P, dtype=float)
    n = np.asarray(plane[:3], dtype=float)
    return P - (n @ P + plane[3]) / (n @ n) * n


def project_point_lists(P, plane):
    A, B, C, D = plane
    value = (A * P[0] + B * P[1] + C * P[2] + D) / (A * A + B * B + C * C)
    return [P[0] - value * A, P[1] - value * B, P[2] - value * C]


def project_point_unnormalised(P, plane):
    P, n = np.asarray(P, dtype=float), np.asarray(plane[:3], dtype=float)
    return P - (n @ P + plane[3]) / np.linalg.norm(n) * n


def project_point_wrong_side(P, plane):
    P, n = np.asarray(P, dtype=float), np.asarray(plane[:3], dtype=float)
    return P + (n @ P + plane[3]) / (n @ n) * n


def project_point_without_D(P, plane):
    P, n = np.asarray(P, dtype=float), np.asarray(plane[:3], dtype=float)
    return P - (n @ P) / (n @ n) * n


def project_point_absolute_a(P, plane):  # always moves against n: right only above the plane
    P, n = np.asarray(P, dtype=float), np.asarray(plane[:3], dtype=float)
    return P - abs(n @ P + plane[3]) / (n @ n) * n


def project_point_unit_normal_assumed(P, plane):
    P, n = np.asarray(P, dtype=float), np.asarray(plane[:3], dtype=float)
    return P - (n @ P + plane[3]) * n


def project_point_plus_D(P, plane):
    P, n = np.asarray(P, dtype=float), np.asarray(plane[:3], dtype=float)
    return P - (n @ P - plane[3]) / (n @ n) * n


def image_length(P, u, l, plane):
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    n = np.asarray(plane[:3], dtype=float) / np.linalg.norm(plane[:3])
    return l * math.sqrt(max(0.0, 1 - (u @ n) ** 2))


def image_length_by_projection(P, u, l, plane):
    Q = np.asarray(P, dtype=float) + l * np.asarray(u, dtype=float) / np.linalg.norm(u)
    return float(np.linalg.norm(project_point(Q, plane) - project_point(P, plane)))


def image_length_cosine(P, u, l, plane):
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    n = np.asarray(plane[:3], dtype=float) / np.linalg.norm(plane[:3])
    return l * abs(u @ n)


def image_length_l(P, u, l, plane):
    return l


def image_length_u_not_normalised(P, u, l, plane):
    u = np.asarray(u, dtype=float)
    n = np.asarray(plane[:3], dtype=float) / np.linalg.norm(plane[:3])
    return l * float(np.linalg.norm(u - (u @ n) * n))


def image_length_n_not_normalised(P, u, l, plane):
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    n = np.asarray(plane[:3], dtype=float)
    return l * math.sqrt(abs(1 - (u @ n) ** 2))


def image_length_missing_square(P, u, l, plane):
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    n = np.asarray(plane[:3], dtype=float) / np.linalg.norm(plane[:3])
    return l * math.sqrt(abs(1 - abs(u @ n)))


def project_from_camera(P, camera, screen):
    P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
    n, D = np.asarray(screen[:3], dtype=float), screen[3]
    h = -(n @ camera + D)
    if abs(h) < 1e-12 or abs(n @ (P - camera)) < 1e-12:
        return None
    a = h / (n @ (P - camera))
    return None if a <= 0 else camera + a * (P - camera)


def project_from_camera_in_front_by_normal(P, camera, screen):
    """The issue's trap: "P is in front when (P − camera)·n > 0" (right only for one orientation)."""
    P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
    n, D = np.asarray(screen[:3], dtype=float), screen[3]
    if abs(n @ camera + D) < 1e-12 or (P - camera) @ n <= 0:
        return None
    return camera + (-(n @ camera + D) / (n @ (P - camera))) * (P - camera)


def project_from_camera_no_sign_test(P, camera, screen):
    P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
    n, D = np.asarray(screen[:3], dtype=float), screen[3]
    if abs(n @ camera + D) < 1e-12 or abs(n @ (P - camera)) < 1e-12:
        return None
    return camera + (-(n @ camera + D) / (n @ (P - camera))) * (P - camera)


def project_from_camera_orthogonal(P, camera, screen):
    return project_point(P, screen)


def project_from_camera_no_camera_test(P, camera, screen):
    P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
    n, D = np.asarray(screen[:3], dtype=float), screen[3]
    if abs(n @ (P - camera)) < 1e-12:
        return None
    a = -(n @ camera + D) / (n @ (P - camera))
    return None if a < 0 else camera + a * (P - camera)


def project_from_camera_along_normal(P, camera, screen):
    P, camera = np.asarray(P, dtype=float), np.asarray(camera, dtype=float)
    n, D = np.asarray(screen[:3], dtype=float), screen[3]
    h = -(n @ camera + D)
    if abs(h) < 1e-12 or abs(n @ (P - camera)) < 1e-12 or h / (n @ (P - camera)) <= 0:
        return None
    v = (P - camera) / np.linalg.norm(P - camera)
    return camera + abs(h) / np.linalg.norm(n) * v


def project_from_camera_not_between(P, camera, screen):
    """Refuses a P between the camera and the screen (it is visible)."""
    P1 = project_from_camera(P, camera, screen)
    camera = np.asarray(camera, dtype=float)
    if P1 is not None and np.linalg.norm(np.asarray(P, dtype=float) - camera) < np.linalg.norm(P1 - camera):
        return None
    return P1


def sphere_point(centre, r, theta, phi):
    return np.asarray(centre, dtype=float) + r * np.array(
        [math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])


def sphere_point_sympy(centre, r, theta, phi):
    t, p = sp.Float(theta, 30), sp.Float(phi, 30)
    return [centre[0] + r * sp.sin(t) * sp.cos(p), centre[1] + r * sp.sin(t) * sp.sin(p),
            centre[2] + r * sp.cos(t)]


def sphere_point_swapped(centre, r, theta, phi):
    return sphere_point(centre, r, phi, theta)


def sphere_point_degrees(centre, r, theta, phi):
    return sphere_point(centre, r, math.radians(theta), math.radians(phi))


def sphere_point_without_r(centre, r, theta, phi):
    return sphere_point(centre, 1, theta, phi)


def sphere_point_without_centre(centre, r, theta, phi):
    return sphere_point((0, 0, 0), r, theta, phi)


def sphere_point_latitude(centre, r, theta, phi):  # θ from the equator
    return np.asarray(centre, dtype=float) + r * np.array(
        [math.cos(theta) * math.cos(phi), math.cos(theta) * math.sin(phi), math.sin(theta)])


def sphere_point_x_y_swapped(centre, r, theta, phi):
    return np.asarray(centre, dtype=float) + r * np.array(
        [math.sin(theta) * math.sin(phi), math.sin(theta) * math.cos(phi), math.cos(theta)])


def visible_distance(E, v, centre, r):
    E, v = np.asarray(E, dtype=float), np.asarray(v, dtype=float)
    d = v / np.linalg.norm(v)
    f = E - np.asarray(centre, dtype=float)
    closest = f - (f @ d) * d
    delta = float(r) ** 2 - closest @ closest
    if delta < 0:
        return None
    return next((float(t) for t in (-(f @ d) - math.sqrt(delta), -(f @ d) + math.sqrt(delta)) if t >= 0), None)


def visible_distance_quadratic_float64(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    v = v / np.linalg.norm(v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - float(r) ** 2
    disc = b * b - 4 * c
    if disc < 0:
        return None
    roots = sorted(((-b - math.sqrt(disc)) / 2, (-b + math.sqrt(disc)) / 2))
    return next((t for t in roots if t >= 0), None)


def visible_distance_absolute_t1(E, v, centre, r):
    """The issue's trap: "return |t1| when t1 < 0" (right only with the eye at the centre)."""
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    v = v / np.linalg.norm(v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - float(r) ** 2
    disc = b * b - 4 * c
    if disc < 0:
        return None
    t1, t2 = (-b - math.sqrt(disc)) / 2, (-b + math.sqrt(disc)) / 2
    if t2 < 0:
        return None
    return abs(t1)


def visible_distance_not_normalised(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    f = E - centre
    a, b, c = v @ v, 2 * (v @ f), f @ f - float(r) ** 2
    disc = b * b - 4 * a * c
    if disc < 0:
        return None
    return next((t for t in ((-b - math.sqrt(disc)) / (2 * a), (-b + math.sqrt(disc)) / (2 * a)) if t >= 0), None)


def visible_distance_tangent_is_miss(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    v = v / np.linalg.norm(v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - float(r) ** 2
    disc = b * b - 4 * c
    if disc <= 0:
        return None
    return next((t for t in ((-b - math.sqrt(disc)) / 2, (-b + math.sqrt(disc)) / 2) if t >= 0), None)


def visible_distance_always_t1(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    v = v / np.linalg.norm(v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - float(r) ** 2
    disc = b * b - 4 * c
    return None if disc < 0 else (-b - math.sqrt(disc)) / 2


def visible_distance_smallest_absolute(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
    v = v / np.linalg.norm(v)
    f = E - centre
    b, c = 2 * (v @ f), f @ f - float(r) ** 2
    disc = b * b - 4 * c
    if disc < 0:
        return None
    return min(abs((-b - math.sqrt(disc)) / 2), abs((-b + math.sqrt(disc)) / 2))


def visible_distance_float32(E, v, centre, r):
    E, v, centre = (np.asarray(x, dtype=np.float32) for x in (E, v, centre))
    v = v / np.sqrt(v @ v)
    f = E - centre
    b, c = F32(2) * (v @ f), f @ f - F32(r) ** 2
    disc = b * b - F32(4) * c
    if disc < 0:
        return None
    return next((float(t) for t in ((-b - np.sqrt(disc)) / 2, (-b + np.sqrt(disc)) / 2) if t >= 0), None)


def visible_distance_nan_on_miss(E, v, centre, r):
    t = visible_distance(E, v, centre, r)
    return math.nan if t is None else t


FUNCTION_CHECKS = {
    "1.6": checks.project_point_function, "2.4": checks.image_length_function,
    "3.6": checks.perspective_point_function, "4.5": checks.sphere_point_function,
    "5.7": checks.visible_distance_function,
}
RIGHT_FUNCTIONS = {
    "1.6": [project_point, project_point_lists],
    "2.4": [image_length, image_length_by_projection],
    "3.6": [project_from_camera],
    "4.5": [sphere_point, sphere_point_sympy],
    "5.7": [visible_distance, visible_distance_quadratic_float64],
}
WRONG_FUNCTIONS = {
    "1.6": [project_point_unnormalised, project_point_wrong_side, project_point_without_D,
            project_point_absolute_a, project_point_unit_normal_assumed, project_point_plus_D],
    "2.4": [image_length_cosine, image_length_l, image_length_u_not_normalised,
            image_length_n_not_normalised, image_length_missing_square],
    "3.6": [project_from_camera_in_front_by_normal, project_from_camera_no_sign_test,
            project_from_camera_orthogonal, project_from_camera_no_camera_test,
            project_from_camera_along_normal, project_from_camera_not_between],
    "4.5": [sphere_point_swapped, sphere_point_degrees, sphere_point_without_r,
            sphere_point_without_centre, sphere_point_latitude, sphere_point_x_y_swapped],
    "5.7": [visible_distance_absolute_t1, visible_distance_not_normalised, visible_distance_tangent_is_miss,
            visible_distance_always_t1, visible_distance_smallest_absolute, visible_distance_float32,
            visible_distance_nan_on_miss],
}


@pytest.mark.parametrize("exercise", FUNCTION_CHECKS)
def test_right_functions_pass(exercise):
    assert _false_verdicts(FUNCTION_CHECKS[exercise], RIGHT_FUNCTIONS[exercise], "correct") == []


@pytest.mark.parametrize("exercise", FUNCTION_CHECKS)
def test_plausible_wrong_functions_fail(exercise):
    assert len(WRONG_FUNCTIONS[exercise]) >= 5
    assert _false_verdicts(FUNCTION_CHECKS[exercise], WRONG_FUNCTIONS[exercise], "wrong") == []


def test_the_issues_named_wrong_functions_are_caught_where_the_issue_says():
    # 5.7: |t1| for E = (0.5, 0, 0), v = (1, 0, 0), r = 2 is 2.5 where the eye sees 1.5.
    assert visible_distance_absolute_t1((0.5, 0, 0), (1, 0, 0), (0, 0, 0), 2) == 2.5
    assert visible_distance((0.5, 0, 0), (1, 0, 0), (0, 0, 0), 2) == 1.5
    feedback = checks.visible_distance_function(visible_distance_absolute_t1)
    assert feedback.status == "wrong" and "eye" in repr(feedback)
    # 3.6: with the screen z = 1 written (0, 0, −1, 1), the trap sees nothing of P = (2, 4, 4).
    assert project_from_camera_in_front_by_normal((2, 4, 4), (0, 0, 0), (0, 0, -1, 1)) is None
    assert checks.perspective_point_function(project_from_camera_in_front_by_normal).status == "wrong"


def test_nan_for_a_miss_is_told_that_a_miss_is_none():
    feedback = checks.visible_distance_function(visible_distance_nan_on_miss)
    assert feedback.status == "wrong"
    assert "returned nan" in repr(feedback) and "None, not NaN" in repr(feedback)
    assert "should be a finite number" not in repr(feedback)


@pytest.fixture
def short_time_limit(monkeypatch):
    monkeypatch.setattr(checks, "TIME_LIMIT", 0.2)


def _sleeps(*arguments):
    time.sleep(30)


def _loops(*arguments):
    while True:
        pass


def _calls_exit(*arguments):
    exit()


def _calls_sys_exit(*arguments):
    sys.exit(3)


def _raises_system_exit(*arguments):
    raise SystemExit


def _recurses(*arguments):
    return _recurses(*arguments)


def _raises_keyboard_interrupt(*arguments):  # raised by the function, not by Ctrl-C
    raise KeyboardInterrupt


HOSTILE_FUNCTIONS = [
    _sleeps, _loops, _calls_exit, _calls_sys_exit, _raises_system_exit, _recurses,
    _raises_keyboard_interrupt, lambda *arguments: Hostile(), lambda *arguments: [Hostile()] * 3,
    lambda *arguments: "P1", lambda *arguments: print, lambda *arguments: (x for x in (1, 2, 3)),
    lambda *arguments: sp.oo, lambda *arguments: [sp.nan] * 3, lambda *arguments: 10**400,
    lambda *arguments: sp.Symbol("t"), lambda *arguments: np.zeros((3, 3)), lambda: 1,
    lambda *arguments, **named: [math.inf, 0, 0], lambda *arguments: BadArray(),
]


# A RecursionError can also hit a weakref callback that Python runs during the deep
# recursion of _recurses; Python prints "Exception ignored" for it, which is not the check's.
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.parametrize("exercise", FUNCTION_CHECKS)
def test_hostile_functions_are_wrong_never_a_traceback_or_a_hang(exercise, short_time_limit):
    assert _false_verdicts(FUNCTION_CHECKS[exercise], HOSTILE_FUNCTIONS, "wrong") == []


def test_a_function_past_the_time_limit_is_told_so_without_a_hang(short_time_limit):
    start = time.monotonic()
    feedback = checks.visible_distance_function(_sleeps)
    assert time.monotonic() - start < 10  # not 30 s: the check stops waiting after 0.2 s
    assert feedback.status == "wrong"
    assert "your function took longer than 0.2 s on" in repr(feedback)
    assert "is there an endless loop?" in repr(feedback)


def test_an_endless_loop_is_stopped_and_reported(short_time_limit):
    before = threading.active_count()
    feedback = checks.project_point_function(_loops)
    assert "took longer than 0.2 s" in repr(feedback)
    deadline = time.monotonic() + 5
    while threading.active_count() > before and time.monotonic() < deadline:
        time.sleep(0.02)
    assert threading.active_count() == before  # the looping thread was stopped


def test_the_default_time_limit_is_about_two_seconds():
    assert checks.TIME_LIMIT == 2.0


@pytest.mark.parametrize("function", [_calls_exit, _calls_sys_exit, _raises_system_exit],
                         ids=["exit", "sys.exit", "SystemExit"])
def test_exit_is_reported_with_the_case(function):
    feedback = checks.sphere_point_function(function)
    assert feedback.status == "wrong"
    assert repr(feedback).startswith("✗ for the unit sphere, θ = π/2, φ = 0, your function called exit()")


def test_a_function_that_zeroes_its_list_inputs_cannot_spoil_the_hidden_cases():
    def vandal(P, plane):
        for container in (P, plane):
            if isinstance(container, (list, np.ndarray)):
                container[:] = [0] * len(container)
        return [0, 0, 0]

    assert checks.project_point_function(vandal).status == "wrong"
    # The hidden planes survived the vandal: the right function still gets ✓ on every case.
    assert checks.project_point_function(project_point).status == "correct"
    assert checks.project_point_function(vandal).status == "wrong"
    assert checks.project_point_function(project_point).status == "correct"


def test_keyboard_interrupt_stops_a_check(monkeypatch):
    # Ctrl-C in a kernel raises KeyboardInterrupt in the thread that waits for the student's
    # function; simulated here by a wait that is interrupted.
    monkeypatch.setattr(checks, "TIME_LIMIT", 30.0)
    original_join = threading.Thread.join

    def interrupted_join(self, timeout=None):
        if self.name.startswith("student function"):
            raise KeyboardInterrupt
        return original_join(self, timeout)

    monkeypatch.setattr(threading.Thread, "join", interrupted_join)
    with pytest.raises(KeyboardInterrupt):
        checks.visible_distance_function(_loops)


# --------------------------------------------------------------------------------------
# A bug in a check is the check's, never the given data's; edited data is named
# --------------------------------------------------------------------------------------


def test_a_bug_in_a_check_is_an_internal_error_naming_the_check(monkeypatch):
    def broken(*arguments):
        return undefined_name  # noqa: F821 - the bug

    from course.checks import planes  # the module of set 01's checks

    monkeypatch.setattr(planes, "_foot_traps", broken)
    feedback = checks.foot_of_perpendicular([0, 0, 0], (4, 5, 6), (2, 1, 2, -6))
    assert feedback.status == "error"
    assert "internal error in the check checks.foot_of_perpendicular: NameError" in repr(feedback)
    assert "given data" not in repr(feedback)


@pytest.mark.parametrize("run", [
    lambda: checks.distance_to_plane(3, (1, 2), (0, 0, 1, -2)),
    lambda: checks.foot_of_perpendicular([0, 0, 0], (1, 2, 3), (0, 0, 0, 1)),
    lambda: checks.visible_distance(1, (0, 0, 0), (0, 0, 0), (0, 0, 0), 1),
    lambda: checks.visible_distance(1, (0, 0, 0), (0, 0, 1), (0, 0, 0), -1),
    lambda: checks.perspective_image_length(1, (1, 0, 2), (0, 0, 1), math.nan, (0, 0, 0), SCREEN),
    lambda: checks.perspective_t_of_l(l, (1, 0, 2), (0, 0, 1), (0, 0, 1), SCREEN),
], ids=["short-P", "zero-normal", "zero-v", "negative-r", "nan-length", "camera-on-screen"])
def test_unusable_given_data_is_named_as_such(run):
    feedback = run()
    assert feedback.status == "wrong" and "given data cannot be used" in repr(feedback), repr(feedback)


# --------------------------------------------------------------------------------------
# §5 of the issue: feedback that teaches
# --------------------------------------------------------------------------------------


def test_the_normalised_v_quadratic_has_its_own_hint():
    feedback = checks.quadratic_coefficients((1, -10, 24), (0, 0, -5), (0, 0, 2), *UNIT)
    assert "you normalised v" in repr(feedback)
    assert "that is not (a, b, c)" not in repr(feedback)


def _every_wrong_message():
    for _, run, _, wrong in VALUE_EXERCISES:
        for answer in wrong:
            yield repr(run(answer))
    for exercise, functions in WRONG_FUNCTIONS.items():
        for function in functions:
            yield repr(FUNCTION_CHECKS[exercise](function))


def test_no_hint_states_the_answer():
    for message in _every_wrong_message():
        assert message.startswith("✗"), message
        lowered = message.lower()
        assert "the answer is" not in lowered and "(none)" not in lowered, message
        assert "which is not none" not in lowered, message
