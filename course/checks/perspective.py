"""The checks of exercise set 03, perspective: the image P₁ of a point on the screen, t(l) and
the image's length of a segment, and the function that projects a point.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import sympy as sp

from course import numeric
from course import symbolic as sym
from course.checks.engine import (
    Feedback, RELATIVE, _Case, _Trap, _check_function, _closeness, _exercise, _flipped, _fmt, _fmt_point,
    _is_linear_in_l, _judge, _judge_t_of_l, _optional, _plane_numbers, _random_case, _same_number,
    _same_point, _to_float, _to_vector, _unit)

__all__ = [
    "perspective_point", "perspective_t_of_l", "perspective_image_length", "perspective_point_function",
]


def _perspective_or_none(P: Any, camera: Any, screen: Any) -> np.ndarray | None:
    """P₁, or None when the camera cannot see P (numeric refuses with a ValueError)."""
    try:
        return numeric.perspective_project_point(P, camera, screen)
    except ValueError:
        return None


def _perspective_traps(P: Any, camera: Any, screen: Any) -> list[_Trap]:
    n, D = _plane_numbers(screen)
    point = np.asarray(P, dtype=float)
    eye = np.asarray(camera, dtype=float)
    h = -(n @ eye + D)
    traps = []
    offset = point - eye
    if abs(h) <= 1e-12 * max(1.0, float(np.max(np.abs(eye)))):
        traps.append(_Trap(eye, "the camera lies on its screen: a = 0 for every P, so every ray "
                                "from it meets the screen at the camera itself. Can such a camera "
                                "project anything?"))
        return traps
    if np.linalg.norm(offset) > 0 and abs(offset @ n) > 0:
        v = offset / np.linalg.norm(offset)
        a = h / (v @ n)
        if a < 0:
            traps.append(_Trap(eye + a * v, "that point is on the screen, but a < 0: the ray from the "
                                            "camera meets the screen behind the camera. Look at where "
                                            "P is: can the camera see it?"))
        traps.append(_Trap(eye + v * abs(h) / np.linalg.norm(n),
                           "a is measured along v̂, not along the normal: solve "
                           "A(x_c + a·v_x) + B(y_c + a·v_y) + C(z_c + a·v_z) + D = 0 for a."))
    foot = point - (n @ point + D) / (n @ n) * n
    traps.append(_Trap(foot, "that is the orthogonal projection of P; in perspective the ray goes "
                             "from the camera through P: v̂ = (P − camera)/|P − camera|."))
    return traps


def _perspective_diagnosis(P: Any, camera: Any, screen: Any, expected: Any) -> Callable[[Any], str | None]:
    checked = numeric.as_plane(screen)

    def diagnose(P1: np.ndarray | None) -> str | None:
        if expected is None:
            return None if P1 is None else ("that is not the image: first check whether the "
                                            "camera can see P at all (the sign of a, and where the "
                                            "camera is).")
        if P1 is None:
            return "the camera does see P here (a > 0): give P₁."
        height = float(checked.signed_distance(P1))
        if abs(height) > RELATIVE * max(1.0, float(np.max(np.abs(P1)))):
            return (f"your P₁ is not on the screen: it lies {_fmt(height)} from it. "
                    "P₁ = camera + a·v̂ with A(x_c + a·v_x) + B(y_c + a·v_y) + C(z_c + a·v_z) + D = 0.")
        eye = np.asarray(camera, dtype=float)
        # P₁ is on the ray from the camera through P when P₁ − camera ∥ P − camera.
        off_ray = np.cross(P1 - eye, np.asarray(P, dtype=float) - eye)
        if np.linalg.norm(off_ray) > RELATIVE * max(1.0, float(np.max(np.abs(P1)))) ** 2:
            return ("your P₁ is on the screen but not on the ray from the camera through P: "
                    "v̂ = (P − camera)/|P − camera|.")
        return None
    return diagnose


@_exercise
def perspective_point(P1: Any, P: Any, camera: Any, screen: Any) -> Feedback:
    """Exercise: P₁ seen from the camera on the screen, or None when the camera cannot see P."""
    expected = _perspective_or_none(P, camera, screen)
    success = (f"P₁ = {_fmt_point(expected)}: camera + a·v̂ with a > 0." if expected is not None else
               "None: the camera cannot see P here, so there is no image P₁.")
    return _judge(P1, _optional(lambda v: _to_vector(v, "P₁")), expected, _same_point, success,
                  _perspective_traps(P, camera, screen), _perspective_diagnosis(P, camera, screen, expected),
                  otherwise="that is not P₁: P₁ = camera + a·v̂ with v̂ = (P − camera)/|P − camera| "
                            "and a from A(x_c + a·v_x) + B(y_c + a·v_y) + C(z_c + a·v_z) + D = 0.")


@_exercise
def perspective_t_of_l(answer: Any, P: Any, u: Any, camera: Any, screen: Any) -> Feedback:
    """Exercise: t(l) in perspective, a SymPy expression in l; the trap is a linear t(l).

    Compared with :func:`course.numeric.perspective_project_segment` at several l.
    """
    def reference(length: float) -> float:
        return float(numeric.perspective_project_segment(P, u, length, camera, screen)[2])

    at_one = reference(1.0)
    orthogonal = float(numeric.project_segment_onto_plane(P, u, 1.0, screen)[2])
    linear_hint = ("t(l) is not linear in perspective: ŵ contains l, so b and Q₁ depend on l "
                   "non-linearly; a segment twice as long gives an image less than twice as long.")
    traps = [
        _Trap(lambda length: at_one * length, linear_hint + " (You scaled t(1) by l.)"),
        _Trap(lambda length: orthogonal * length,
              "that is the orthogonal projection's t(l) = l·√(1 − (û·n̂)²); in perspective, shoot "
              "the rays from the camera through P and through Q."),
    ]

    def diagnose(value: sp.Expr) -> str | None:
        if _is_linear_in_l(value):
            return linear_hint
        if abs(complex(value.subs(sym.l, 0).evalf())) > 1e-12:
            return "your t(0) is not 0: when l = 0, Q = P and the image is the single point P₁."
        return None

    return _judge_t_of_l(answer, reference,
                         "t(l) = |P₁Q₁| for every l: not linear in l, and it tends to a finite "
                         "limit (the distance from P₁ to the vanishing point).", traps, diagnose)


def _perspective_length_or_none(P: Any, u: Any, l: Any, camera: Any, screen: Any) -> float | None:
    try:
        return numeric.perspective_project_segment(P, u, l, camera, screen)[2]
    except ValueError:
        return None


@_exercise
def perspective_image_length(t: Any, P: Any, u: Any, l: Any, camera: Any, screen: Any) -> Feedback:
    """Exercise: the length of the image of PQ on the screen, or None when it has none."""
    expected = _perspective_length_or_none(P, u, l, camera, screen)
    n, D = _plane_numbers(screen)
    eye = np.asarray(camera, dtype=float)
    Q = np.asarray(P, dtype=float) + float(l) * _unit(u)
    traps = []
    if expected is None:
        w = (Q - eye) / np.linalg.norm(Q - eye)
        if abs(w @ n) > 0:
            b = -(n @ eye + D) / (w @ n)
            P1 = _perspective_or_none(P, camera, screen)
            if P1 is not None:
                bogus = float(np.linalg.norm(eye + b * w - P1))
                traps.append(_Trap(bogus, "Q is behind the camera (b < 0): the segment crosses the "
                                          "camera's plane, so its image runs off the screen to infinity; "
                                          "|P₁Q₁| measures a bogus Q₁. Does PQ have a finite image at all?"))
    success = (f"t = {_fmt(expected)}." if expected is not None else
               "None: PQ crosses the camera's plane, so it has no finite image.")
    return _judge(t, _optional(lambda v: _to_float(v, "t")), expected, _same_number, success,
                  traps,
                  _closeness(expected, "that is not the image's length: first check that all of "
                                       "PQ is in front of the camera (the signs of a and b)."),
                  otherwise="that is not |P₁Q₁|: shoot the rays from the camera through P and Q, "
                            "find P₁ and Q₁ on the screen, and measure their distance.")


_PERSPECTIVE_CASES = (
    _Case((np.array([2.0, 4.0, 4.0]), np.array([0.0, 0.0, 0.0]), (0.0, 0.0, 1.0, -1.0)),
          "P = (2, 4, 4), the camera at the origin and the screen z = 1"),
    _Case((np.array([1.0, -2.0, 9.0]), np.array([1.0, 1.0, 1.0]), (0.0, 0.0, 2.0, -6.0)),
          "P = (1, −2, 9), the camera at (1, 1, 1) and the screen 2z − 6 = 0"),
    _Case((np.array([0.5, 0.5, 0.5]), np.array([0.0, 0.0, 0.0]), (0.0, 0.0, 1.0, -1.0)),
          "P = (0.5, 0.5, 0.5) between the camera at the origin and the screen z = 1"),
    _Case((np.array([3.0, 1.0, 2.0]), np.array([0.0, 0.0, 0.0]), (1.0, 1.0, 1.0, -1.0)),
          "P = (3, 1, 2), the camera at the origin and the screen x + y + z = 1"),
    _Case((np.array([2.0, 4.0, -4.0]), np.array([0.0, 0.0, 0.0]), (0.0, 0.0, 1.0, -1.0)),
          "P = (2, 4, −4) behind the camera at the origin (screen z = 1)"),
    _Case((np.array([2.0, 4.0, 0.0]), np.array([0.0, 0.0, 0.0]), (0.0, 0.0, 1.0, -1.0)),
          "P = (2, 4, 0) in the camera's plane z = 0 (screen z = 1)"),
    _Case((np.array([2.0, 4.0, 4.0]), np.array([0.0, 0.0, 1.0]), (0.0, 0.0, 1.0, -1.0)),
          "the camera (0, 0, 1) on its screen z = 1"),
)


_PERSPECTIVE_OFF_ORIGIN = (
    _Case((np.array([2.0, 4.0, 4.0]), np.array([0.0, 0.0, 0.0]), (0.0, 0.0, -1.0, 1.0)),
          "P = (2, 4, 4), the camera at the origin and the screen z = 1 written as −z + 1 = 0"),
    _Case((np.array([2.0, 4.0, -4.0]), np.array([0.0, 0.0, 0.0]), (0.0, 0.0, -1.0, 1.0)),
          "P = (2, 4, −4) behind the camera, the screen z = 1 written as −z + 1 = 0"),
    _Case((np.array([3.0, -1.0, -6.0]), np.array([1.0, 2.0, -1.0]), (0.0, 0.0, 1.0, 3.0)),
          "P = (3, −1, −6), the camera at (1, 2, −1) looking down at the screen z = −3"),
    _Case((np.array([3.0, -1.0, 4.0]), np.array([1.0, 2.0, -1.0]), (0.0, 0.0, 1.0, 3.0)),
          "P = (3, −1, 4) behind the camera at (1, 2, −1) (screen z = −3)"),
)


def _perspective_cases() -> list[_Case]:
    cases = list(_PERSPECTIVE_CASES) + list(_PERSPECTIVE_OFF_ORIGIN)
    cases += [_Case((*c.arguments[:2], _flipped(c.arguments[2])),
                    f"{c.description}, the screen's coefficients negated") for c in _PERSPECTIVE_CASES]
    rng = np.random.default_rng(3_06)
    while len(cases) < len(_PERSPECTIVE_CASES) * 2 + len(_PERSPECTIVE_OFF_ORIGIN) + 10:
        camera = rng.uniform(-3, 3, 3).round(2)
        normal = rng.integers(-3, 4, 3).astype(float)
        P = rng.uniform(-6, 6, 3).round(2)
        if not normal.any() or np.linalg.norm(P - camera) < 0.5:
            continue
        distance = float(rng.uniform(0.5, 3) * rng.choice([-1, 1]))
        D = float(-(normal @ camera) - distance * np.linalg.norm(normal))
        along = float(normal @ (P - camera)) / (np.linalg.norm(normal) * np.linalg.norm(P - camera))
        if abs(along) < 0.1:  # keep away from the knife edge of P in the camera's plane
            continue
        cases.append(_random_case(("P", "camera", "screen"), (P, camera, (*normal, round(D, 6)))))
    return cases


@_exercise
def perspective_point_function(function: Any) -> Feedback:
    """Exercise: ``project_from_camera(P, camera, screen)`` returning P₁ or None, on hidden cases."""
    return _check_function(
        function, _perspective_cases(), _perspective_or_none,
        lambda v: _to_vector(v, "P₁"), _same_point, _perspective_traps,
        "the image P₁ on the screen", "project_from_camera",
        "Return None when the camera cannot see P (or cannot project at all)",
        "the camera cannot see P (or cannot project at all)")
