"""The checks of exercise set 01, a point onto a plane: the distance a, the sign rule, the foot
of the perpendicular P₁, a as an expression, and the function that projects P.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from course import numeric
from course import symbolic as sym
from course.checks.engine import (
    Feedback, NOT_ANSWERED, RELATIVE, _Case, _Trap, _Unusable, _check_function, _close, _closeness, _correct,
    _exercise, _flipped, _fmt, _fmt_point, _judge, _plane_numbers, _random_case, _same_expression,
    _same_number, _same_point, _to_expression, _to_float, _to_vector, _wrong)

__all__ = [
    "distance_to_plane", "sign_rule", "foot_of_perpendicular", "a_expression", "project_point_function",
]


@_exercise
def distance_to_plane(a: Any, P: Any, plane: Any) -> Feedback:
    """Exercise: a, the distance from P to the plane (the lecture's a with its sign rule).

    Traps: an unnormalised normal (then a is not a distance) and a negative a (the
    sign rule flips v̂ so that a ≥ 0).
    """
    _, expected = numeric.perpendicular_ray(P, plane)
    n, D = _plane_numbers(plane)
    value = float(n @ np.asarray(P, dtype=float) + D)
    length = float(np.linalg.norm(n))
    traps = [
        _Trap(-expected, "your a has the wrong sign: P is on the other side of the plane; "
                         "the lecture flips v̂ (if a < 0 then use −v̂), and then a ≥ 0 is the distance."),
        _Trap(abs(value), f"you did not divide by √(A² + B² + C²) = {_fmt(length)}: with an "
                          "unnormalised normal a is not a distance; v̂ = (A, B, C)/√(A² + B² + C²)."),
        _Trap(-abs(value), f"two slips: divide by √(A² + B² + C²) = {_fmt(length)} (v̂ must be a "
                           "unit vector), and mind the sign rule (if a < 0 use −v̂)."),
    ]
    return _judge(a, lambda v: _to_float(v, "a"), expected, _same_number,
                  f"a = {_fmt(expected)} is the distance from P to the plane (v̂ is the unit normal).",
                  traps, _closeness(expected),
                  otherwise="that is not a: solve A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0 "
                            "for a with the unit v̂ = ±(A, B, C)/√(A² + B² + C²).")


@_exercise
def sign_rule(v: Any, a: Any, P: Any, plane: Any) -> Feedback:
    """Exercise: the v̂ and a the lecture uses for this P (after the rule "if a < 0 use −v̂")."""
    if v is Ellipsis or a is Ellipsis:
        return NOT_ANSWERED
    expected_v, expected_a = numeric.perpendicular_ray(P, plane)
    try:
        v_value = _to_vector(v, "v̂")
        a_value = _to_float(a, "a")
    except _Unusable as problem:
        return _wrong(f"{problem}.")
    except Exception as problem:
        return _wrong(f"your answer could not be read: {type(problem).__name__}: {problem}")
    length = float(np.linalg.norm(v_value))
    if not _close(length, 1.0):
        return _wrong(f"your v̂ has length {_fmt(length)}: v̂ must be a unit vector, "
                      "±(A, B, C)/√(A² + B² + C²), so that a is a distance.")
    if _same_point(v_value, -expected_v) and _close(a_value, -expected_a):
        return _wrong("your a has the wrong sign: P is on the other side of the plane; the "
                      "lecture flips v̂ (if a < 0 then use −v̂ instead of v̂), which makes a positive.")
    if _same_point(v_value, expected_v) and _close(a_value, expected_a):
        return _correct(f"v̂ = {_fmt_point(expected_v)} points from P to the plane and "
                        f"a = {_fmt(expected_a)} ≥ 0 is the distance.")
    if _same_point(np.abs(v_value), np.abs(expected_v)) and _close(abs(a_value), expected_a):
        return _wrong("P + a·v̂ is not on the plane: with this v̂ the ray goes away from the plane. "
                      "Solve A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0 for a, "
                      "and if a < 0 use −v̂.")
    if not _same_point(np.abs(v_value), np.abs(expected_v)):
        return _wrong("your v̂ is not ⊥ to the plane: v̂ = ±(A, B, C)/√(A² + B² + C²).")
    return _wrong("your v̂ is right but a is not: solve "
                  "A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0 for a.")


def _foot_traps(P: Any, plane: Any) -> list[_Trap]:
    n, D = _plane_numbers(plane)
    point = np.asarray(P, dtype=float)
    value = float(n @ point + D)
    length = float(np.linalg.norm(n))
    return [
        _Trap(point + value / length**2 * n,
              "your P₁ is on the wrong side: you moved P away from the plane, as far as it is "
              "from it. Solve for a; if a < 0 then use −v̂."),
        _Trap(point - value / length * n,
              f"your v̂ was not a unit vector: P₁ = P + a·v̂ needs v̂ = (A, B, C)/√(A² + B² + C²); "
              f"here √(A² + B² + C²) = {_fmt(length)}."),
        _Trap(point - value * n,
              "you used (A, B, C) as v̂ and A·x₀ + B·y₀ + C·z₀ + D as a: divide both by "
              "√(A² + B² + C²), so that v̂ is a unit vector and a a distance."),
    ]


def _foot_diagnosis(P: Any, plane: Any) -> Callable[[Any], str | None]:
    checked = numeric.as_plane(plane)

    def diagnose(P1: np.ndarray) -> str | None:
        height = float(checked.signed_distance(P1))
        scale = max(1.0, float(np.max(np.abs(P1))))
        if abs(height) > RELATIVE * scale:
            return (f"your P₁ is not on the plane: it lies {_fmt(height)} from it. P₁ = P + a·v̂ "
                    "with a solved from A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0.")
        offset = P1 - np.asarray(P, dtype=float)
        along = np.cross(offset, checked.unit_normal)
        if np.linalg.norm(along) > RELATIVE * scale:
            return ("your P₁ is on the plane, but PP₁ is not ⊥ to it: the ray from P must go "
                    "along v̂ = ±(A, B, C)/√(A² + B² + C²).")
        return None
    return diagnose


@_exercise
def foot_of_perpendicular(P1: Any, P: Any, plane: Any) -> Feedback:
    """Exercise: P₁, where the ray from P ⊥ to the plane meets it (either sign of v̂)."""
    expected = numeric.project_point_onto_plane(P, plane)
    return _judge(P1, lambda v: _to_vector(v, "P₁"), expected, _same_point,
                  f"P₁ = {_fmt_point(expected)}: on the plane, straight below (or above) P.",
                  _foot_traps(P, plane), _foot_diagnosis(P, plane))


_A_SYMBOLS = (sym.x_0, sym.y_0, sym.z_0, sym.A, sym.B, sym.C, sym.D)


@_exercise
def a_expression(answer: Any) -> Feedback:
    """Exercise: a as a SymPy expression in x₀, y₀, z₀, A, B, C, D (either sign of v̂)."""
    derivation = sym.point_onto_plane()
    plane_value = sym.plane_equation(sym.P)
    normal_squared = sym.A**2 + sym.B**2 + sym.C**2
    try:
        value = _to_expression(answer, "a", _A_SYMBOLS)
    except _Unusable as problem:
        return _wrong(f"{problem}.")
    except Exception as problem:
        return _wrong(f"your answer could not be read: {type(problem).__name__}: {problem}")
    try:
        if _same_expression(value, derivation.a, _A_SYMBOLS):
            return _correct("a = −(A·x₀ + B·y₀ + C·z₀ + D)/√(A² + B² + C²), for v̂ = +(A, B, C)/√(A² + B² + C²).")
        if _same_expression(value, derivation.a_flipped, _A_SYMBOLS):
            return _correct("a = (A·x₀ + B·y₀ + C·z₀ + D)/√(A² + B² + C²), for v̂ = −(A, B, C)/√(A² + B² + C²) "
                            "(the lecture allows either sign of v̂).")
        traps = [
            (-plane_value / normal_squared, "you divided by A² + B² + C², not by its square root: "
             "with the unit v̂ = (A, B, C)/√(A² + B² + C²), n·v̂ = √(A² + B² + C²)."),
            (plane_value / normal_squared, "you divided by A² + B² + C², not by its square root: "
             "with the unit v̂ = ±(A, B, C)/√(A² + B² + C²), n·v̂ = ±√(A² + B² + C²)."),
            (-plane_value, "that is the a for v̂ = (A, B, C), which is a unit vector only when "
             "A² + B² + C² = 1: divide by √(A² + B² + C²) so that a is a distance."),
            (plane_value, "that is the a for v̂ = −(A, B, C), which is a unit vector only when "
             "A² + B² + C² = 1: divide by √(A² + B² + C²) so that a is a distance."),
            (derivation.distance, "that is the distance |a|, not a: the sign of a says on which "
             "side of the plane P lies; give a for one choice of v̂ (no absolute value)."),
        ]
        for wrong, hint in traps:
            if _same_expression(value, wrong, _A_SYMBOLS):
                return _wrong(hint)
    except Exception as problem:
        return _wrong(f"your expression could not be compared: {type(problem).__name__}: {problem}")
    return _wrong("that is not a: substitute the ray x = x₀ + a·v_x, … into A·x + B·y + C·z + D = 0 "
                  "with v̂ = (A, B, C)/√(A² + B² + C²), and solve for a.")


_PROJECT_POINT_CASES = (
    _Case((np.array([1.0, 2.0, 3.0]), (0.0, 0.0, 1.0, 0.0)), "P = (1, 2, 3) above the plane z = 0"),
    _Case((np.array([1.0, 2.0, -3.0]), (0.0, 0.0, 1.0, 0.0)), "P = (1, 2, −3) below the plane z = 0"),
    _Case((np.array([4.0, 5.0, 6.0]), (2.0, 1.0, 2.0, -6.0)),
          "P = (4, 5, 6) and the plane 2x + y + 2z − 6 = 0 (normal of length 3)"),
    _Case((np.array([-1.0, 0.5, 2.0]), np.array([0.0, -3.0, 4.0, 10.0])),
          "P = (−1, 0.5, 2) and the plane −3y + 4z + 10 = 0"),
    _Case((np.array([3.0, 0.0, 0.0]), (1.0, 1.0, 1.0, -3.0)), "P = (3, 0, 0), which lies on the plane x + y + z = 3"),
    _Case(([10.0, -20.0, 30.0], [0.0, 5.0, 0.0, 0.0]),
          "P = [10, −20, 30] and the plane [0, 5, 0, 0] given as lists"),
)


def _project_point_cases() -> list[_Case]:
    """The named cases, each plane also with its coefficients negated, and randomised cases."""
    cases = list(_PROJECT_POINT_CASES)
    cases += [_Case((P, _flipped(plane)), f"{description}, written with every coefficient negated")
              for (P, plane), description, _ in ((c.arguments, c.description, c.rtol)
                                                 for c in _PROJECT_POINT_CASES)]
    rng = np.random.default_rng(1_06)
    for index in range(8):
        normal = rng.integers(-4, 5, 3).astype(float)
        if not normal.any():
            normal[index % 3] = 2.0
        P = rng.uniform(-6, 6, 3).round(2)
        plane = (*normal, round(float(rng.uniform(-6, 6)), 2))
        kind = (list, tuple, np.array)[index % 3]
        cases.append(_random_case(("P", "plane"), (kind(P), kind(plane))))
    return cases


@_exercise
def project_point_function(function: Any) -> Feedback:
    """Exercise: ``project_point(P, plane)`` returning P₁, on hidden cases."""
    return _check_function(
        function, _project_point_cases(),
        lambda P, plane: numeric.project_point_onto_plane(P, plane),
        lambda v: _to_vector(v, "P₁"), _same_point, _foot_traps,
        "the foot of the perpendicular P₁", "project_point")
