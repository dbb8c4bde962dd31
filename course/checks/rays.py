"""The checks of exercise set 05, ray–sphere intersection: the quadratic's coefficients, the
visible distance t, and the function that finds it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from course import numeric
from course.checks.engine import (
    Feedback, _Case, _Trap, _check_function, _close, _closeness, _exercise, _fmt, _fmt_point, _judge,
    _optional, _random_case, _same_number, _same_point, _to_float, _to_vector)

__all__ = ["quadratic_coefficients", "visible_distance", "visible_distance_function"]


def _multiple_of(expected: np.ndarray) -> Callable[[np.ndarray], str | None]:
    """Recognise k·(a, b, c): the same equation, but not the lecture's coefficients."""
    def diagnose(value: np.ndarray) -> str | None:
        k = float(value @ expected) / float(expected @ expected)
        if k != 0 and _same_point(value / k, expected):
            return (f"that is {_fmt(k)} times the lecture's (a, b, c): the same equation, but the "
                    "lecture collects (x − h)² + (y − k)² + (z − l)² − r² = 0, so that a = v·v.")
        return None
    return diagnose


@_exercise
def quadratic_coefficients(coefficients: Any, E: Any, v: Any, centre: Any, r: Any) -> Feedback:
    """Exercise: (a, b, c) of a·t² + b·t + c = 0 for the ray E + t·v (v as given)."""
    direction = np.asarray(v, dtype=float)
    f = np.asarray(E, dtype=float) - np.asarray(centre, dtype=float)
    radius = float(r)
    expected = np.array([direction @ direction, 2 * direction @ f, f @ f - radius**2])
    unit = direction / np.linalg.norm(direction)
    traps = [
        _Trap(np.array([1.0, 2 * unit @ f, expected[2]]),
              "you normalised v: that is the quadratic of the ray E + t·v̂ with the unit v̂. This "
              "exercise asks for the ray E + t·v with v as given (not a unit vector), so a = v·v "
              "and b = 2·v·(E − (h, k, l)) use that v."),
        _Trap(np.array([expected[0], direction @ f, expected[2]]),
              "b lacks its factor 2: (x₀ + t·v_x − h)² = v_x²·t² + 2·v_x·(x₀ − h)·t + (x₀ − h)², "
              "so b = 2·v̂·(E − (h, k, l))."),
        _Trap(np.array([expected[0], -expected[1], expected[2]]),
              "b has the wrong sign: it is 2·v̂·(E − (h, k, l)), eye minus centre."),
        _Trap(np.array([expected[0], expected[1], f @ f + radius**2]),
              "c = |E − (h, k, l)|² − r²: r² moves to the left-hand side with a minus sign."),
        _Trap(np.array([1.0, expected[1], expected[2]]),
              "a = v̂·v̂ = v_x² + v_y² + v_z², which is 1 only for a unit v̂; this v is not one."),
    ]
    return _judge(coefficients, lambda value: _to_vector(value, "(a, b, c)"), expected, _same_point,
                  f"(a, b, c) = {_fmt_point(expected)}: a = v·v, b = 2·v·(E − (h, k, l)), "
                  "c = |E − (h, k, l)|² − r².", traps, _multiple_of(expected),
                  otherwise="that is not (a, b, c): substitute x = x₀ + t·v_x, … into "
                            "(x − h)² + (y − k)² + (z − l)² − r² and collect the powers of t.")


def _visible_or_none(E: Any, v: Any, centre: Any, r: Any) -> float | None:
    hit = numeric.intersect_ray_sphere(np.asarray(E, dtype=float), np.asarray(v, dtype=float),
                                       np.asarray(centre, dtype=float), float(r))
    return None if math.isnan(hit.t_visible) else float(hit.t_visible)


def _visible_traps(E: Any, v: Any, centre: Any, r: Any) -> list[_Trap]:
    direction = np.asarray(v, dtype=np.float64)
    length = float(np.linalg.norm(direction))
    hit = numeric.intersect_ray_sphere(np.asarray(E, dtype=float), direction,
                                       np.asarray(centre, dtype=float), float(r))
    traps = []
    if hit.case == "tangent":
        traps.append(_Trap(None, "b² − 4ac = 0 is a tangent ray: it touches the sphere at P1 = P2 "
                                 "(t = −b/2a); that is a hit, not a miss."))
    if hit.case == "two" and hit.t2 < 0:
        for root in (hit.t1, hit.t2, -hit.t1, -hit.t2):
            traps.append(_Trap(root, "b² − 4ac > 0, but both roots are negative: the sphere is "
                                     "behind the eye. Only t ≥ 0 is in front of the eye: what does "
                                     "the eye see of this sphere?"))
    if hit.case == "two" and hit.t1 < 0 <= hit.t2:
        traps.append(_Trap(hit.t1, "t1 < 0 is behind the eye: the eye is inside the sphere and "
                                   "sees P2, at t2 ≥ 0."))
        traps.append(_Trap(-hit.t1, "|t1| is not a hit in front of the eye: the eye is inside the "
                                    "sphere; it sees P2 at t2 ≥ 0."))
    if not _close(length, 1.0) and not math.isnan(hit.t_visible):
        traps.append(_Trap(hit.t_visible / length,
                           f"that t is the root for |v| = {_fmt(length)}: t is a distance only along "
                           "a unit v̂ (then a = v̂·v̂ = 1); normalise v first, or multiply t by |v|."))
    if np.asarray(E).dtype == np.float32 or np.asarray(centre).dtype == np.float32:
        single = _slide_formula_float32(E, v, centre, r)
        if single is None or not _same_number(single, hit.t_visible):
            traps.append(_Trap(single, "in float32 the slide formula loses every digit of b² − 4ac "
                                       "for a far, small sphere (b² and 4ac agree in all their "
                                       "digits). Compute in float64 (np.asarray(…, dtype=float)) or "
                                       "use Δ = r² − |f − (f·v̂)v̂|² with f = E − (h, k, l)."))
    return traps


def _slide_formula_float32(E: Any, v: Any, centre: Any, r: Any) -> float | None:
    """The lecture's t = −b/2a − √(b² − 4ac)/2a, evaluated entirely in float32."""
    direction = np.asarray(v, dtype=np.float32)
    direction = direction / np.sqrt(direction @ direction)
    f = np.asarray(E, dtype=np.float32) - np.asarray(centre, dtype=np.float32)
    radius = np.float32(r)
    a = direction @ direction
    b = np.float32(2) * (direction @ f)
    c = f @ f - radius * radius
    discriminant = b * b - np.float32(4) * a * c
    if discriminant < 0:
        return None
    with np.errstate(all="ignore"):
        roots = [(-b - np.sqrt(discriminant)) / (2 * a), (-b + np.sqrt(discriminant)) / (2 * a)]
    visible = [float(t) for t in roots if t >= 0]
    return visible[0] if visible else None


@_exercise
def visible_distance(t: Any, E: Any, v: Any, centre: Any, r: Any) -> Feedback:
    """Exercise: the distance from the eye to the point it sees on the sphere, or None."""
    expected = _visible_or_none(E, v, centre, r)
    success = (f"t = {_fmt(expected)}: the nearest point with t ≥ 0, a distance along the unit v̂."
               if expected is not None else "None: the eye sees nothing of this sphere.")
    return _judge(t, _optional(lambda value: _to_float(value, "t")), expected, _same_number,
                  success, _visible_traps(E, v, centre, r),
                  _closeness(expected, "that is not what the eye sees: check the signs of both roots; "
                                            "only t ≥ 0 lies in front of the eye."),
                  otherwise="that is not the visible t: solve a·t² + b·t + c = 0 for the unit v̂ "
                            "and take the smallest root t ≥ 0.")


_FAR = np.float32
_VISIBLE_CASES = (
    _Case((np.array([0.0, 0.0, -5.0]), np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.0]), 1.0),
          "E = (0, 0, −5) looking along +z at the unit sphere"),
    _Case((np.array([0.0, 2.0, -5.0]), np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.0]), 1.0),
          "a ray that misses the unit sphere"),
    _Case((np.array([0.0, 1.0, -5.0]), np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.0]), 1.0),
          "the tangent ray from E = (0, 1, −5) along +z (b² − 4ac = 0)"),
    _Case((np.array([0.0, 0.0, 5.0]), np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.0]), 1.0),
          "the unit sphere behind the eye E = (0, 0, 5) looking along +z"),
    _Case((np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0]), 2.0),
          "the eye inside the sphere (at its centre, r = 2)"),
    _Case((np.array([1.0, 1.0, -4.0]), np.array([0.0, 0.0, 3.0]), np.array([1.0, 1.0, 2.0]), 1.5),
          "v = (0, 0, 3), not a unit vector (t must be a distance)"),
    _Case((np.array([0.0, 0.0, 0.0], _FAR), np.array([0.0, 0.0, 1.0], _FAR),
           np.array([0.0, 0.6, 5000.0], _FAR), _FAR(1.0)),
          "a far, small sphere in float32: centre (0, 0.6, 5000), r = 1", rtol=1e-5),
)


_VISIBLE_ASYMMETRIC = (
    _Case((np.array([0.5, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0]), 2.0),
          "the eye inside the sphere off its centre: E = (0.5, 0, 0), v = (1, 0, 0), r = 2"),
    _Case((np.array([0.5, 0.0, 0.0]), np.array([-2.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0]), 2.0),
          "the eye inside off its centre, looking back: E = (0.5, 0, 0), v = (−2, 0, 0), r = 2"),
    _Case((np.array([1.0, -1.0, 2.0]), np.array([0.0, 3.0, 4.0]), np.array([1.0, 0.0, 3.0]), 2.5),
          "the eye inside, v = (0, 3, 4): E = (1, −1, 2), centre (1, 0, 3), r = 2.5"),
    _Case((np.array([0.0, 0.0, -5.0]), np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 0.0]), 1.0),
          "the unit sphere behind the eye E = (0, 0, −5) looking along −z"),
    _Case((np.array([2.0, 0.3, 1.0]), np.array([-4.0, 0.0, 0.0]), np.array([-3.0, 0.0, 1.0]), 1.0),
          "E = (2, 0.3, 1) looking along v = (−4, 0, 0) at a sphere off the axis"),
    _Case((np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([0.02, 0.0, 1000.0]), 0.05),
          "a far, small sphere in float64: centre (0.02, 0, 1000), r = 0.05"),
    _Case((np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -800.0]), 0.5),
          "a far, small sphere behind the eye: centre (0, 0, −800), r = 0.5"),
)


def _visible_cases() -> list[_Case]:
    cases = list(_VISIBLE_CASES) + list(_VISIBLE_ASYMMETRIC)
    rng = np.random.default_rng(5_07)
    while len(cases) < len(_VISIBLE_CASES) + len(_VISIBLE_ASYMMETRIC) + 12:
        E = rng.uniform(-5, 5, 3).round(2)
        v = rng.uniform(-3, 3, 3).round(2)
        centre = rng.uniform(-5, 5, 3).round(2)
        r = round(float(rng.uniform(0.3, 4)), 2)
        if np.linalg.norm(v) < 0.3:
            continue
        f = E - centre
        d = v / np.linalg.norm(v)
        closest = f - (f @ d) * d
        delta = r * r - closest @ closest
        # Away from the knife edges: grazing rays and an eye on the sphere.
        if abs(delta) < 0.1 * r * r or abs(f @ f - r * r) < 0.1 * r * r:
            continue
        cases.append(_random_case(("E", "v", "centre", "r"), (E, v, centre, r)))
    return cases


@_exercise
def visible_distance_function(function: Any) -> Feedback:
    """Exercise: ``visible_distance(E, v, centre, r)`` returning t or None, on hidden cases."""
    return _check_function(
        function, _visible_cases(), _visible_or_none,
        lambda value: _to_float(value, "t"), _same_number, _visible_traps,
        "the distance to the nearest visible point", "visible_distance",
        "Return None when the eye sees nothing of the sphere",
        "the eye sees nothing of the sphere")
