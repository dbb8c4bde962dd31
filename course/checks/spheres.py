"""The checks of exercise set 04, the sphere and spherical coordinates: a point (θ, φ) of the
sphere, its outward normal, the basis vectors, the tangent plane, and the point function.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np
import sympy as sp

from course import numeric
from course import symbolic as sym
from course.checks.engine import (
    Feedback, RELATIVE, _Case, _Trap, _Unusable, _check_function, _close, _describe, _exercise, _fmt,
    _fmt_point, _judge, _random_case, _same_point, _same_vector_expression, _to_expression, _to_vector,
    _wrong)

__all__ = [
    "sphere_point", "outward_normal", "spherical_basis_vector", "tangent_plane", "sphere_point_function",
]


def _sphere_traps(centre: Any, r: Any, theta: Any, phi: Any) -> list[_Trap]:
    middle = np.asarray(centre, dtype=float)
    radius, polar, azimuth = float(r), float(theta), float(phi)
    swapped = np.array([math.sin(azimuth) * math.cos(polar), math.sin(azimuth) * math.sin(polar),
                        math.cos(azimuth)])
    u_r = numeric.spherical_basis(polar, azimuth)[0]
    in_degrees = numeric.spherical_basis(math.radians(polar), math.radians(azimuth))[0]
    return [
        _Trap(middle + radius * swapped,
              "you swapped θ and φ: θ is the polar angle from +z (z = l + r·cos θ), φ the azimuth in "
              "the xy-plane from +x; swapped, (û_r, û_θ, û_φ) turns into a left-handed basis."),
        _Trap(middle + u_r, "multiply û_r by the radius: (x, y, z) = (h, k, l) + r·û_r."),
        _Trap(radius * u_r, "add the centre: (x, y, z) = (h, k, l) + r·û_r."),
        _Trap(middle + radius * in_degrees,
              "the angles are in radians here; you treated them as degrees."),
    ]


def _sphere_diagnosis(centre: Any, r: Any) -> Callable[[np.ndarray], str | None]:
    middle = np.asarray(centre, dtype=float)

    def diagnose(X: np.ndarray) -> str | None:
        squared = float(np.sum((X - middle) ** 2))
        if not _close(squared, float(r) ** 2):
            return (f"your point is not on the sphere: (x − h)² + (y − k)² + (z − l)² = "
                    f"{_fmt(squared)}, not r² = {_fmt(float(r) ** 2)}.")
        return ("your point is on the sphere, but not at these θ and φ: û_r = "
                "(sin θ cos φ, sin θ sin φ, cos θ).")
    return diagnose


@_exercise
def sphere_point(X: Any, centre: Any, r: Any, theta: Any, phi: Any) -> Feedback:
    """Exercise: the point of the sphere at the angles θ (polar) and φ (azimuth)."""
    expected = numeric.spherical_point(centre, r, theta, phi)
    return _judge(X, lambda v: _to_vector(v, "the point"), expected, _same_point,
                  f"(x, y, z) = {_fmt_point(expected)} = (h, k, l) + r·û_r(θ, φ).",
                  _sphere_traps(centre, r, theta, phi), _sphere_diagnosis(centre, r))


@_exercise
def outward_normal(normal: Any, X: Any, centre: Any, r: Any) -> Feedback:
    """Exercise: the outward unit normal û_r at the point X of the sphere."""
    middle = np.asarray(centre, dtype=float)
    offset = np.asarray(X, dtype=float) - middle
    expected = offset / np.linalg.norm(offset)
    traps = [
        _Trap(offset, f"û_r is a unit vector: divide X − (h, k, l) by its length r = {_fmt(float(r))}."),
        _Trap(-expected, "that normal points inward; û_r points out of the sphere, from the centre to X."),
    ]

    def diagnose(value: np.ndarray) -> str | None:
        length = float(np.linalg.norm(value))
        if not _close(length, 1.0):
            return f"your normal has length {_fmt(length)}; û_r is a unit vector."
        return "your normal is not along X − (h, k, l): û_r points from the centre to X."

    return _judge(normal, lambda v: _to_vector(v, "û_r"), expected, _same_point,
                  f"û_r = {_fmt_point(expected)} = (X − (h, k, l))/r.", traps, diagnose)


@_exercise
def spherical_basis_vector(answer: Any, name: str) -> Feedback:
    """Exercise: û_θ or û_φ (``name`` "theta" or "phi") as three SymPy expressions in θ and φ."""
    if not isinstance(name, str) or name not in ("theta", "phi"):
        return _wrong(f"name must be 'theta' or 'phi', not {name!r}.")
    basis = sym.spherical_basis()
    expected = basis.u_theta if name == "theta" else basis.u_phi
    letter = "θ" if name == "theta" else "φ"
    angles = (sym.theta, sym.phi)
    derivative = sym.sphere_parametric().diff(sym.theta if name == "theta" else sym.phi)
    derivative = derivative.subs(sym.r, 1)

    def read(value: Any) -> list[sp.Expr]:
        if isinstance(value, sp.MatrixBase):
            value = list(value)
        if isinstance(value, np.ndarray):
            value = list(value.reshape(-1))
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise _Unusable(f"û_{letter} should be three SymPy expressions, e.g. "
                            f"[sp.cos(theta), 0, 1], not {_describe(value)}")
        if len(value) != 3:
            raise _Unusable(f"û_{letter} should have 3 components, but it has {len(value)}")
        return [_to_expression(item, f"each component of û_{letter}", angles) for item in value]

    def same(x: list[sp.Expr], y: Sequence[sp.Expr]) -> bool:
        return _same_vector_expression(x, list(y), angles)

    def traps() -> Iterator[_Trap]:
        # A generator: the swapped basis (a slow derivation) is derived only for a wrong answer.
        yield _Trap(list(-expected), f"with your û_{letter} the basis (û_r, û_θ, û_φ) is left-handed: "
                                     "û_r × û_θ must equal +û_φ. Flip its sign.")
        swapped = sym.spherical_basis(sym.phi, sym.theta)
        yield _Trap(list(swapped.u_theta if name == "theta" else swapped.u_phi),
                    "you swapped θ and φ: θ is the polar angle from +z, φ the azimuth; with them "
                    "swapped (û_r, û_θ, û_φ) is left-handed.")
        yield _Trap(list(derivative), f"that is ∂/∂{letter} of û_r, not yet a unit vector: divide it by "
                                      f"its length{' sin θ' if name == 'phi' else ''}.")

    def diagnose(value: list[sp.Expr]) -> str | None:
        # SymPy's normalized() writes √(sin²θ) = |sin θ|: equal to sin θ on θ ∈ [0, π], where the
        # comparison runs, so an answer that still differs has another slip; say where to look.
        if any(component.has(sp.Abs) for component in value):
            return (f"your û_{letter} contains an absolute value, e.g. |sin θ| (SymPy writes it when it "
                    "normalises); on the polar range θ ∈ [0, π], |sin θ| = sin θ. Even so it differs "
                    f"from û_{letter}: check the signs and the derivative you normalised.")
        return None

    return _judge(answer, read, list(expected), same,
                  f"û_{letter} = ({', '.join(sp.sstr(c) for c in expected)}): a unit vector, ⊥ to û_r, "
                  "and (û_r, û_θ, û_φ) is right-handed.", traps(), diagnose,
                  otherwise=f"that is not û_{letter}: differentiate (h, k, l) + r·û_r with respect "
                            f"to {letter} and normalise.")


@_exercise
def tangent_plane(coefficients: Any, centre: Any, r: Any, theta: Any, phi: Any) -> Feedback:
    """Exercise: (A, B, C, D) of the tangent plane at P(θ, φ); any non-zero multiple is the same plane."""
    expected_plane = numeric.tangent_plane(centre, r, theta, phi)
    expected = np.array(expected_plane, dtype=float)
    u_r = expected[:3]
    middle = np.asarray(centre, dtype=float)

    def same(x: np.ndarray, y: np.ndarray) -> bool:
        # Two coefficient rows describe the same plane when one is a multiple of the other.
        scale = float(np.max(np.abs(x[:3])))
        if scale == 0:
            return False
        k = float(x[:3] @ y[:3]) / float(y[:3] @ y[:3])
        return k != 0 and _same_point(x / abs(k), np.sign(k) * y)

    def read(value: Any) -> np.ndarray:
        row = _to_vector(value, "(A, B, C, D)", size=4)
        # Any non-zero multiple is the same plane: judge the row relative to its own size.
        size = float(np.max(np.abs(row)))
        if size == 0 or float(np.max(np.abs(row[:3]))) <= 1e-12 * size:
            raise _Unusable("A = B = C = 0 is no plane: its normal (A, B, C) is the zero vector")
        return row / size

    traps = [
        _Trap(np.append(u_r, float(u_r @ middle)),
              "your plane goes through the reflection of P: D = −û_r·P, with a minus sign."),
        _Trap(np.append(u_r, -float(u_r @ middle)),
              "your plane goes through the centre, not through P: D = −û_r·P with P = (h, k, l) + r·û_r."),
    ]

    def diagnose(value: np.ndarray) -> str | None:
        if np.linalg.norm(np.cross(value[:3], u_r)) > RELATIVE * float(np.linalg.norm(value[:3])):
            return "your normal (A, B, C) is not along û_r: the outward normal at P is û_r."
        return "your normal is right, but the plane does not go through P: D = −(A, B, C)·P."

    return _judge(coefficients, read, expected, same,
                  f"(A, B, C, D) = {_fmt_point(expected)} (or any non-zero multiple): normal û_r, "
                  "through P.", traps, diagnose)


_SPHERE_CASES = (
    _Case((np.array([0.0, 0.0, 0.0]), 1.0, math.pi / 2, 0.0), "the unit sphere, θ = π/2, φ = 0"),
    _Case((np.array([1.0, 2.0, 3.0]), 2.0, math.pi / 3, math.pi / 2), "centre (1, 2, 3), r = 2, θ = π/3, φ = π/2"),
    _Case((np.array([0.0, 0.0, 0.0]), 3.0, 0.0, 1.0), "the north pole θ = 0 (φ = 1 does not matter)"),
    _Case((np.array([-1.0, 0.0, 2.0]), 0.5, math.pi, 2.0), "the south pole θ = π"),
    _Case((np.array([0.0, 1.0, 0.0]), 1.5, 2.0, 4.0), "θ = 2, φ = 4 (more than π)"),
    _Case((np.array([5.0, -5.0, 5.0]), 10.0, 0.3, -1.2), "a negative azimuth φ = −1.2"),
)


def _sphere_cases() -> list[_Case]:
    cases = list(_SPHERE_CASES)
    rng = np.random.default_rng(4_05)
    for index in range(10):
        centre = rng.uniform(-5, 5, 3).round(2)
        arguments = (centre if index % 2 else list(centre), round(float(rng.uniform(0.2, 6)), 3),
                     float(rng.uniform(0, math.pi)), float(rng.uniform(-2 * math.pi, 2 * math.pi)))
        cases.append(_random_case(("centre", "r", "θ", "φ"), arguments))
    return cases


@_exercise
def sphere_point_function(function: Any) -> Feedback:
    """Exercise: ``sphere_point(centre, r, theta, phi)`` returning the point, on hidden cases."""
    return _check_function(
        function, _sphere_cases(),
        lambda centre, r, theta, phi: numeric.spherical_point(centre, r, theta, phi),
        lambda v: _to_vector(v, "the point"), _same_point, _sphere_traps,
        "(h, k, l) + r·û_r(θ, φ)", "sphere_point")
