"""The graded cases of the function exercises: for the autograder only.

This file is not part of the package students install, nor of the student release
(``python -m course.exercises release``). ``python -m course.exercises autograder``
calls :func:`graded_cases` with a seed known only to the autograder it writes, and
stores the resulting cases there as data. The practice cases in ``course/checks/``
stay what students see while they work; these are different ones:

* fixed cases chosen to be asymmetric (off-centre eyes, both orientations of every
  plane's coefficients, both signs of v̂, lists as well as arrays), which catch the
  plausible wrong functions that symmetric cases let through;
* seeded random cases, different for every seed.

Each case is ``(arguments, description)``; arguments are what the student's
function is called with, in its parameter order.
"""

from __future__ import annotations

import math

import numpy as np

RANDOM_CASES = 8


def _plane(rng: np.random.Generator) -> list[float]:
    normal = rng.integers(-4, 5, size=3).astype(float)
    while not normal.any():
        normal = rng.integers(-4, 5, size=3).astype(float)
    return [*normal.tolist(), float(rng.integers(-6, 7))]


def _point(rng: np.random.Generator, scale: float = 5.0) -> np.ndarray:
    return np.round(rng.uniform(-scale, scale, size=3), 2)


def _shown(values) -> str:
    return "(" + ", ".join(f"{value:g}" for value in np.asarray(values, dtype=float)) + ")"


def project_point_cases(rng: np.random.Generator) -> list[tuple[tuple, str]]:
    cases = [
        ((np.array([2.5, -1.5, 4.25]), (0.0, 0.0, -2.0, 1.5)), "P = (2.5, −1.5, 4.25) and the plane −2z + 1.5 = 0"),
        ((np.array([-3.5, 2.0, 0.75]), [1.0, -2.0, 2.0, 4.5]), "P = (−3.5, 2, 0.75) and the plane [1, −2, 2, 4.5]"),
        (([0.0, 0.0, 0.0], (3.0, 4.0, 0.0, -12.5)), "P at the origin and the plane 3x + 4y − 12.5 = 0"),
    ]
    for _ in range(RANDOM_CASES):
        P, plane = _point(rng), _plane(rng)
        cases.append(((P, plane), f"P = {_shown(P)} and the plane {_shown(plane)}"))
    return cases


def image_length_cases(rng: np.random.Generator) -> list[tuple[tuple, str]]:
    cases = [
        ((np.array([1.5, 0.25, 2.0]), np.array([0.0, -0.28, -0.96]), 2.75, (0.0, 0.0, -1.5, 3.0)),
         "û = (0, −0.28, −0.96), l = 2.75 and the plane −1.5z + 3 = 0"),
        (([0.0, 1.5, 1.0], [2.5, 0.0, 0.0], 1.25, [1.0, 1.0, 0.0, 0.5]),
         "u = [2.5, 0, 0] not a unit vector, l = 1.25 and the plane x + y + 0.5 = 0, all lists"),
    ]
    for _ in range(RANDOM_CASES):
        P, plane = _point(rng), _plane(rng)
        u = rng.normal(size=3)
        u = u / np.linalg.norm(u) * rng.choice([1.0, 2.5])
        length = float(np.round(rng.uniform(0.5, 6.0), 2))
        cases.append(((P, u, length, plane), f"P = {_shown(P)}, u = {_shown(u)}, l = {length:g} "
                                             f"and the plane {_shown(plane)}"))
    return cases


def perspective_point_cases(rng: np.random.Generator) -> list[tuple[tuple, str]]:
    cases = [
        ((np.array([1.5, -2.5, 5.0]), np.array([0.5, 0.0, 0.0]), (0.0, 0.0, -2.0, 2.5)),
         "P = (1.5, −2.5, 5), the camera at (0.5, 0, 0) and the screen z = 1.25 written as −2z + 2.5 = 0"),
        ((np.array([1.5, -2.5, -3.5]), np.array([0.5, 0.0, 0.0]), (0.0, 0.0, -2.0, 2.5)),
         "P = (1.5, −2.5, −3.5) behind the camera at (0.5, 0, 0), the screen written as −2z + 2.5 = 0"),
        (([1.0, 1.5, -6.5], [0.0, 0.5, -1.0], [0.0, 0.0, 1.0, 2.75]),
         "the camera (0, 0.5, −1) looking down −z at the screen z = −2.75, all lists"),
    ]
    for _ in range(RANDOM_CASES):
        camera = _point(rng, 2.0)
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        distance = float(rng.uniform(0.5, 2.0))
        sign = float(rng.choice([-1.0, 1.0]))  # both orientations of the screen's coefficients
        normal = np.round(direction * rng.uniform(1.0, 3.0), 3)
        D = -float(normal @ (camera + distance * direction))
        screen = [*(sign * normal).tolist(), sign * D]
        depth = float(rng.choice([rng.uniform(2.0, 8.0), -rng.uniform(1.0, 4.0)]))
        sideways = rng.normal(size=3)
        P = np.round(camera + depth * direction + sideways - (sideways @ direction) * direction, 3)
        cases.append(((P, camera, screen), f"P = {_shown(P)}, the camera {_shown(camera)} "
                                           f"and the screen {_shown(screen)}"))
    return cases


def sphere_point_cases(rng: np.random.Generator) -> list[tuple[tuple, str]]:
    cases = [
        ((np.array([2.5, -1.5, 0.25]), 0.75, 3 * math.pi / 4, -math.pi / 3),
         "centre (2.5, −1.5, 0.25), r = 0.75, θ = 3π/4, φ = −π/3"),
        (([0.0, 0.5, 0.0], 2.25, 1.25, 7.5), "the centre as a list, θ = 1.25, φ = 7.5 (more than 2π)"),
    ]
    for _ in range(RANDOM_CASES):
        centre = _point(rng)
        r = float(np.round(rng.uniform(0.2, 5.0), 2))
        theta, phi = float(rng.uniform(0.0, math.pi)), float(rng.uniform(-math.pi, 2 * math.pi))
        cases.append(((centre, r, theta, phi),
                      f"centre {_shown(centre)}, r = {r:g}, θ = {theta:.4g}, φ = {phi:.4g}"))
    return cases


def visible_distance_cases(rng: np.random.Generator) -> list[tuple[tuple, str]]:
    cases = [
        ((np.array([0.75, 0.25, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0]), 1.75),
         "the eye inside the sphere but off its centre: E = (0.75, 0.25, 0), v̂ = (1, 0, 0), r = 1.75"),
        ((np.array([0.75, 0.25, 0.0]), np.array([-1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.0]), 1.75),
         "the eye inside off-centre looking the other way: E = (0.75, 0.25, 0), v̂ = (−1, 0, 0), r = 1.75"),
        ((np.array([0.0, 0.5, 0.0]), np.array([0.0, 0.0, -2.5]), np.array([0.0, 0.25, 10.5]), 1.25),
         "the sphere behind the eye along −z, v = (0, 0, −2.5)"),
        (([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.1, 750.0], 0.5),
         "a far, small sphere at (0, 0.1, 750), r = 0.5, given as lists"),
    ]
    for _ in range(RANDOM_CASES):
        centre = _point(rng)
        r = float(np.round(rng.uniform(0.5, 3.0), 2))
        E = np.round(centre + rng.normal(size=3) * rng.uniform(0.2, 3.0) * r, 3)
        aim = centre + rng.normal(size=3) * r * 0.8 - E
        v = aim / np.linalg.norm(aim) * float(rng.choice([1.0, -1.0, 3.0]))
        cases.append(((E, v, centre, r), f"E = {_shown(E)}, v = {_shown(v)}, centre {_shown(centre)}, r = {r:g}"))
    return cases


#: The check in course.checks of each function exercise, and its graded cases.
GENERATORS = {
    "project_point_function": project_point_cases,
    "image_length_function": image_length_cases,
    "perspective_point_function": perspective_point_cases,
    "sphere_point_function": sphere_point_cases,
    "visible_distance_function": visible_distance_cases,
}


def graded_cases(check: str, seed: int) -> list[tuple[tuple, str]]:
    """The graded cases of the function exercise checked by ``check``, for ``seed``."""
    if check not in GENERATORS:
        raise ValueError(f"{check!r} is not a function exercise with graded cases; those are "
                         f"{', '.join(sorted(GENERATORS))}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"the seed of the graded cases must be a whole number ≥ 0, not {seed!r}")
    rng = np.random.default_rng([seed, sorted(GENERATORS).index(check)])
    return GENERATORS[check](rng)
