"""The checks of exercise set 02, a segment onto a plane (orthogonal projection): the image's
length, t(l), and the function that computes the image's length.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp

from course import numeric
from course.checks.engine import (
    Feedback, _Case, _Trap, _check_function, _close, _closeness, _exercise, _flipped, _fmt, _is_linear_in_l,
    _judge, _judge_t_of_l, _plane_numbers, _random_case, _same_number, _to_float, _unit)

__all__ = ["orthogonal_image_length", "orthogonal_t_of_l", "image_length_function"]


def _orthogonal_traps(P: Any, u: Any, l: Any, plane: Any) -> list[_Trap]:
    n, _ = _plane_numbers(plane)
    cosine = float(abs(_unit(u) @ (n / np.linalg.norm(n))))
    length = float(l)
    raw = np.asarray(u, dtype=float)
    raw_in_plane = raw - (raw @ n) / (n @ n) * n
    traps = [
        _Trap(length * cosine, "you kept the part of PQ along the normal (l·|û·n̂|, a cosine); "
                               "the image keeps the part in the plane: t = l·√(1 − (û·n̂)²)."),
        _Trap(length, "t = l only when PQ is parallel to the plane; shoot a ray ⊥ to the plane "
                      "from P and from Q and measure P₁Q₁."),
    ]
    if not _close(float(np.linalg.norm(raw)), 1.0):
        traps.append(_Trap(length * float(np.linalg.norm(raw_in_plane)),
                           "û must be a unit vector for Q = P + l·û to be at distance l from P: "
                           "normalise u first."))
    return traps


@_exercise
def orthogonal_image_length(t: Any, P: Any, u: Any, l: Any, plane: Any) -> Feedback:
    """Exercise: t = |P₁Q₁| for the segment PQ, Q = P + l·û, projected ⊥ onto the plane."""
    _, _, expected = numeric.project_segment_onto_plane(P, u, l, plane)
    return _judge(t, lambda v: _to_float(v, "t"), expected, _same_number,
                  f"t = {_fmt(expected)} = l·√(1 − (û·n̂)²): the image keeps the part of PQ in the plane.",
                  _orthogonal_traps(P, u, l, plane), _closeness(expected),
                  otherwise="that is not |P₁Q₁|: project P and Q = P + l·û with rays ⊥ to the plane "
                            "and measure the distance between P₁ and Q₁.")


@_exercise
def orthogonal_t_of_l(answer: Any, P: Any, u: Any, plane: Any) -> Feedback:
    """Exercise: t(l) as a SymPy expression in l for the given P, û and plane.

    Compared with :func:`course.numeric.project_segment_onto_plane` at several l.
    """
    def reference(length: float) -> float:
        return float(numeric.project_segment_onto_plane(P, u, length, plane)[2])

    n, _ = _plane_numbers(plane)
    cosine = float(abs(_unit(u) @ (n / np.linalg.norm(n))))
    traps = [
        _Trap(lambda length: length * cosine,
              "you kept the part along the normal (l·|û·n̂|, a cosine); the image "
              "keeps the part in the plane: t = l·√(1 − (û·n̂)²)."),
        _Trap(lambda length: length,
              "t = l only when PQ is parallel to the plane; measure P₁Q₁ with the rays ⊥ "
              "to the plane from P and from Q."),
    ]

    def diagnose(value: sp.Expr) -> str | None:
        if not _is_linear_in_l(value):
            return ("your t(l) is not linear in l; in the orthogonal case it is: t(2l) = 2·t(l), "
                    "because a ray ⊥ to the plane keeps the same direction for every point of PQ.")
        return None

    slope = reference(1.0)
    return _judge_t_of_l(answer, reference,
                         f"t(l) = {_fmt(slope)}·l: linear in l, t = l·√(1 − (û·n̂)²).",
                         traps, diagnose)


_IMAGE_LENGTH_CASES = (
    _Case((np.array([0.0, 0.0, 3.0]), np.array([1.0, 0.0, 0.0]), 2.0, (0.0, 0.0, 1.0, 0.0)),
          "û = (1, 0, 0) parallel to the plane z = 0, l = 2"),
    _Case((np.array([1.0, 1.0, 3.0]), np.array([0.6, 0.0, 0.8]), 5.0, (0.0, 0.0, 2.0, -2.0)),
          "û = (0.6, 0, 0.8), l = 5 and the plane 2z − 2 = 0"),
    _Case((np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 1.0]), 4.0, (0.0, 0.0, 1.0, 5.0)),
          "û = (0, 0, 1) ⊥ to the plane z = −5 (the image is a point)"),
    _Case((np.array([0.0, 0.0, 0.0]), np.array([3.0, 0.0, 4.0]), 10.0, (0.0, 0.0, 1.0, 0.0)),
          "u = (3, 0, 4), not a unit vector (û = u/|u|), l = 10 and the plane z = 0"),
    _Case((np.array([2.0, -1.0, 0.5]), np.array([1.0, 2.0, 2.0]) / 3.0, 0.0, (1.0, 1.0, 1.0, 1.0)),
          "l = 0 (Q = P)"),
    _Case((np.array([2.0, -1.0, 0.5]), np.array([2.0, 1.0, -2.0]) / 3.0, 3.0, (1.0, 2.0, 2.0, -7.0)),
          "û = (2, 1, −2)/3, l = 3 and the plane x + 2y + 2z − 7 = 0"),
)


def _image_length_cases() -> list[_Case]:
    cases = list(_IMAGE_LENGTH_CASES)
    cases += [_Case((*c.arguments[:3], _flipped(c.arguments[3])),
                    f"{c.description}, the plane's coefficients negated") for c in _IMAGE_LENGTH_CASES]
    rng = np.random.default_rng(2_04)
    for index in range(8):
        normal = rng.integers(-4, 5, 3).astype(float)
        if not normal.any():
            normal[index % 3] = 3.0
        u = rng.integers(-4, 5, 3).astype(float)
        if not u.any():
            u[(index + 1) % 3] = -2.0
        P = rng.uniform(-5, 5, 3).round(2)
        length = round(float(rng.uniform(0.5, 6)), 2)
        plane = (*normal, round(float(rng.uniform(-5, 5)), 2))
        kind = (list, tuple, np.array)[index % 3]
        cases.append(_random_case(("P", "u", "l", "plane"), (kind(P), kind(u), length, kind(plane))))
    return cases


@_exercise
def image_length_function(function: Any) -> Feedback:
    """Exercise: ``image_length(P, u, l, plane)`` returning t, on hidden cases."""
    return _check_function(
        function, _image_length_cases(),
        lambda P, u, l, plane: numeric.project_segment_onto_plane(P, u, l, plane)[2],
        lambda v: _to_float(v, "t"), _same_number, _orthogonal_traps,
        "the length t of the image P₁Q₁", "image_length")
