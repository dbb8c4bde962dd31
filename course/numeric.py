"""NumPy evaluation of the lecture's formulas, vectorised, with input checks.

The lecture's notation is kept: a point P = (x₀, y₀, z₀), a plane (or screen)
A·x + B·y + C·z + D = 0 with normal n = (A, B, C), a direction û and a length l
(so Q = P + l·û), a camera (x_c, y_c, z_c), an eye E, a ray direction v̂, a sphere
with centre (h, k, l) and radius r, spherical angles θ (polar, from +z) and φ
(azimuth).

Every public function accepts one point as shape ``(3,)`` or many as ``(N, 3)``;
the results keep that shape, and many points give row by row what single calls
give. Bad input raises :class:`ValueError` with a message in the lecture's words.

Importing this module loads NumPy only: the symbolic derivations live in
:mod:`course.symbolic`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from course.tolerances import TOL

__all__ = [
    "Plane",
    "as_plane",
    "perpendicular_ray",
    "project_point_onto_plane",
    "project_segment_onto_plane",
    "perspective_ray",
    "perspective_project_point",
    "perspective_project_segment",
    "vanishing_point",
    "spherical_basis",
    "spherical_point",
    "tangent_plane",
    "RaySphereIntersection",
    "intersect_ray_sphere",
    "ray_plane_parameter",
    "ray_sphere_roots",
]

#: A point (x, y, z) or many points, shape (3,) or (N, 3).
Point = NDArray[np.float64]
#: A direction (not necessarily of unit length), shape (3,) or (N, 3).
Vector = NDArray[np.float64]


# --------------------------------------------------------------------------------------
# Planes
# --------------------------------------------------------------------------------------


class Plane(NamedTuple):
    """The plane A·x + B·y + C·z + D = 0.

    A plain sequence ``(A, B, C, D)`` works wherever a ``Plane`` is asked for;
    :func:`as_plane` turns either into a checked ``Plane``.

    Examples
    --------
    The plane z = 2, and the signed distance of the origin to it:

    >>> screen = Plane(0, 0, 1, -2)
    >>> float(screen.signed_distance([0, 0, 0]))
    -2.0
    """

    A: float
    B: float
    C: float
    D: float

    @property
    def normal(self) -> NDArray[np.float64]:
        """The normal n = (A, B, C), not normalised."""
        return np.array([self.A, self.B, self.C], dtype=float)

    @property
    def unit_normal(self) -> NDArray[np.float64]:
        """n̂ = (A, B, C) / √(A² + B² + C²)."""
        normal = self.normal
        return normal / np.linalg.norm(normal)

    def signed_distance(self, X: ArrayLike) -> NDArray[np.float64] | float:
        """(A·x + B·y + C·z + D) / √(A² + B² + C²): positive on the side n points to."""
        points, single = _as_points(X, "X")
        distance = (points @ self.normal + self.D) / np.linalg.norm(self.normal)
        return float(distance[0]) if single else distance


PlaneLike = Union[Plane, Sequence[float], NDArray[np.float64]]


def as_plane(plane: PlaneLike, name: str = "plane") -> Plane:
    """Check the four coefficients (A, B, C, D) of a plane and return them as a ``Plane``.

    Raises
    ------
    ValueError
        When there are not exactly four finite coefficients, or A = B = C = 0
        (then A·x + B·y + C·z + D = 0 is no plane).
    """
    try:
        coefficients = np.asarray(plane, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be the four numbers (A, B, C, D) of A·x + B·y + C·z + D = 0, "
            f"not {plane!r}"
        ) from None
    if coefficients.shape != (4,):
        count = coefficients.size if coefficients.ndim == 1 else None
        described = f"{count} coefficients" if count is not None else f"shape {coefficients.shape}"
        raise ValueError(
            f"{name} has {described}; a plane A·x + B·y + C·z + D = 0 needs exactly "
            "four: (A, B, C, D)"
        )
    if not np.all(np.isfinite(coefficients)):
        raise ValueError(f"{name} contains NaN or inf; A, B, C and D must be finite numbers")
    # (k·A, k·B, k·C, k·D) is the same plane for every k ≠ 0: bring far-out coefficients
    # back to size 1, so that n·n and n·P neither overflow nor underflow.
    largest = float(np.max(np.abs(coefficients)))
    if largest > 0 and not (_SAFE_LOW <= largest <= _SAFE_HIGH):
        coefficients = coefficients / largest
        largest = 1.0
    normal_length = np.linalg.norm(coefficients[:3])
    # Relative to the largest coefficient, not to 1: x = 0 is a plane whatever its scale.
    if not normal_length > TOL.degenerate * largest:
        raise ValueError(
            f"{name}: the plane A·x + B·y + C·z + D = 0 needs (A, B, C) ≠ (0, 0, 0); "
            "with A = B = C = 0 it has no normal and is not a plane"
        )
    return Plane(*(float(c) for c in coefficients))


# --------------------------------------------------------------------------------------
# Input checks shared by every public function
# --------------------------------------------------------------------------------------


def _as_points(X: ArrayLike, name: str, what: str = "a point") -> tuple[NDArray[np.float64], bool]:
    """Return X as an (N, 3) float array and whether it was one point of shape (3,)."""
    try:
        array = np.asarray(X, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what} (x, y, z) or an (N, 3) array, not {X!r}") from None
    if array.ndim == 1 and array.shape == (3,):
        single = True
        array = array.reshape(1, 3)
    elif array.ndim == 2 and array.shape[1] == 3:
        single = False
    else:
        raise ValueError(
            f"{name} has shape {array.shape}; {what} needs 3 coordinates (x, y, z): "
            "give shape (3,) for one or (N, 3) for many"
        )
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or inf; every coordinate must be a finite number")
    return array, single


#: |x| between these: x² neither overflows nor underflows in float64 (2⁻⁵⁰⁰ and 2⁵⁰⁰).
_SAFE_LOW = 2.0 ** -500
_SAFE_HIGH = 2.0 ** 500


def _row_lengths(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """|row| for every row, without overflow or underflow in the squares."""
    largest = np.max(np.abs(array), axis=1)
    safe = np.where(largest > 0, largest, 1.0)
    scaled = array / safe[:, None]
    return safe * np.sqrt(np.einsum("ij,ij->i", scaled, scaled))


def _safe_rows(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """array, with rows whose |row|² would overflow or underflow divided by their largest entry."""
    largest = np.max(np.abs(array), axis=1)
    unsafe = (largest > 0) & ~((largest >= _SAFE_LOW) & (largest <= _SAFE_HIGH))
    if not np.any(unsafe):
        return array
    array = array.copy()
    array[unsafe] /= largest[unsafe, None]
    return array


def _as_directions(u: ArrayLike, name: str) -> tuple[NDArray[np.float64], bool]:
    """Return unit directions û = u/|u| as an (N, 3) array; reject a zero direction."""
    array, single = _as_points(u, name, what="a direction")
    return _unit_rows(array, name, single), single


def _unit_rows(array: NDArray[np.float64], name: str, single: bool,
               first_row: int = 0) -> NDArray[np.float64]:
    """u/|u| for every row of a checked (N, 3) array; ``first_row`` numbers rows in messages."""
    lengths = np.sqrt(_row_dot(array, array))
    # The direction of u is that of k·u: rescale the rare rows whose |u|² left the float
    # range (checked on the lengths, which is cheaper than scanning every row first).
    if not np.all((lengths >= _SAFE_LOW) & (lengths <= _SAFE_HIGH)):
        array = _safe_rows(array)
        lengths = np.sqrt(_row_dot(array, array))
    # Only an exactly zero (or underflowing) direction is refused: a direction has no
    # scene to be small against, and (1e-20, 0, 0) normalises fine.
    degenerate = ~(lengths >= np.finfo(np.float64).tiny)
    if np.any(degenerate):
        row = first_row + int(np.flatnonzero(degenerate)[0])
        where = "" if single else f" (row {row})"
        raise ValueError(
            f"{name} is the zero vector{where}; a direction needs a non-zero length so that "
            f"{name}/|{name}| is a unit vector"
        )
    # Dividing by exactly 1 changes nothing, so skip it when every length is exactly 1;
    # each row gets the same digits as it would in a call of its own either way.
    if np.all(lengths == 1.0):
        return array
    unit = np.empty_like(array)
    for axis in range(3):
        np.divide(array[:, axis], lengths, out=unit[:, axis])
    return unit


def _as_scalars(value: ArrayLike, name: str, *, positive: bool = False,
                non_negative: bool = False) -> tuple[NDArray[np.float64], bool]:
    """Return a scalar or an (N,) array as an (N,) float array and whether it was a scalar."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or an (N,) array of numbers, not {value!r}") from None
    if array.ndim == 0:
        single = True
        array = array.reshape(1)
    elif array.ndim == 1:
        single = False
    else:
        raise ValueError(f"{name} has shape {array.shape}; give a number or an (N,) array")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or inf; it must be a finite number")
    if positive and np.any(array <= 0):
        raise ValueError(f"{name} must be positive, got {array[array <= 0][0]:g}")
    if non_negative and np.any(array < 0):
        raise ValueError(
            f"{name} must be ≥ 0 (it is a length), got {array[array < 0][0]:g}; "
            "to go the other way, reverse the direction instead"
        )
    return array, single


def _common_count(**arrays: tuple[NDArray[np.float64], bool]) -> tuple[int, bool]:
    """The shared N of several (N, ...) inputs, and whether every input was single."""
    counts = {name: len(array) for name, (array, single) in arrays.items() if not single}
    if len(set(counts.values())) > 1:
        listed = ", ".join(f"{name} has {count}" for name, count in counts.items())
        raise ValueError(f"the inputs disagree on how many there are: {listed}")
    all_single = not counts
    return (next(iter(counts.values())) if counts else 1), all_single


def _scene_scale(*arrays: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per row, the largest absolute coordinate involved, at least 1: the size of the scene."""
    scale = np.ones(len(arrays[0]))
    for array in arrays:
        if array.ndim == 2:
            scale = np.maximum(scale, np.max(np.abs(array), axis=1))
        else:
            scale = np.maximum(scale, np.abs(array))
    return scale


def _first_bad_row(mask: NDArray[np.bool_], single: bool) -> str:
    return "" if single else f" (row {int(np.flatnonzero(mask)[0])})"


def _shape_back(array: NDArray[np.float64], single: bool):
    """Undo the (N, ...) promotion of single inputs."""
    if single:
        return float(array[0]) if array.ndim == 1 else array[0]
    return array


# --------------------------------------------------------------------------------------
# Shared kernels: one implementation of each formula, no checks, (N, 3) arrays
# --------------------------------------------------------------------------------------


def ray_plane_parameter(origins: NDArray[np.float64], directions: NDArray[np.float64],
                        normal: NDArray[np.float64], D: float) -> NDArray[np.float64]:
    """The a that solves A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0.

    a = −(n·P + D) / (n·v̂) for every row of ``origins`` (P) and ``directions`` (v̂),
    unchecked: where n·v̂ = 0 (or underflows) a is ±inf or NaN, without a warning. This is the kernel that the
    projections and the ray tracer share.

    Parameters
    ----------
    origins : (N, 3) or (1, 3) float
        One origin per ray, or one row shared by every ray.
    directions : (N, 3) float
    normal : (3,) float
        n = (A, B, C).
    D : float

    Returns
    -------
    a : (N,) float
    """
    # A ray (nearly) parallel to the plane gives ±inf or NaN here, which a ray tracer
    # reads as "no hit"; the checked functions refuse such rays before they get here.
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        return -(origins @ normal + D) / (directions @ normal)


def _row_dot(X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise dot products of two (N, 3) arrays (einsum: no (N, 3) temporary)."""
    return np.einsum("ij,ij->i", X, Y)


def _components(X: NDArray[np.float64]):
    """x, y, z of one point (as floats) or of (N, 3) rows (as (N,) views)."""
    if X.ndim == 1:
        return float(X[0]), float(X[1]), float(X[2])
    return X[:, 0], X[:, 1], X[:, 2]


def ray_sphere_roots(f: NDArray[np.float64], d: NDArray[np.float64],
                     r: float | NDArray[np.float64]):
    """Both roots of |f + t·d̂|² = r² in the Ray Tracing Gems ch. 7 form, unchecked.

    With f = E − (h, k, l) and a unit d̂ the lecture's quadratic a·t² + b·t + c = 0 has
    a = 1, b = 2 b′ with b′ = f·d̂ and c = |f|² − r². Its quarter discriminant
    Δ = b′² − c is computed as r² − |f − (f·d̂)d̂|² (the squared distance of the centre
    from the ray, subtracted from r²), which keeps its digits when the sphere is far
    or small; the roots come from q = −(b′ + sign(b′)√Δ) as t = c/q and t = q, which
    avoids the cancellation in −b′ ± √Δ.

    Parameters
    ----------
    f : (3,), (1, 3) or (N, 3) float
        E − centre: one eye for every ray (a (1, 3) row broadcasts too), or one per ray.
    d : (N, 3) float
        Unit ray directions d̂ (= v̂).
    r : float or (N,) float
        Radius.

    Returns
    -------
    delta : (N,) float
        Δ = b′² − c = (b² − 4ac)/4 for a unit d̂.
    t1, t2 : (N,) float
        t1 ≤ t2 where Δ ≥ 0; NaN where Δ < 0.
    miss_squared : (N,) float
        |f − (f·d̂)d̂|², the squared distance at which the ray passes the centre.
    """
    # Component by component: NumPy's (N, 1) × (N, 3) broadcasting runs an inner loop
    # of length 3 and is several times slower than three loops of length N.
    dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
    fx, fy, fz = _components(f)
    # The same order of operations for one eye and for one eye per ray, so that many
    # rays give to the last digit what single calls give.
    f_length = np.sqrt(fx * fx + fy * fy + fz * fz)
    half_b = fx * dx + fy * dy + fz * dz
    offset_x = fx - half_b * dx
    offset_y = fy - half_b * dy
    offset_z = fz - half_b * dz
    miss_squared = offset_x * offset_x + offset_y * offset_y + offset_z * offset_z
    delta = r * r - miss_squared
    # (|f| − r)(|f| + r) rather than |f|² − r²: exact when the eye is on the sphere.
    c = (f_length - r) * (f_length + r)
    with np.errstate(invalid="ignore", divide="ignore"):
        q = np.sqrt(delta)
        np.copysign(q, half_b, out=q)
        q += half_b
        np.negative(q, out=q)
        near = c / q
    # q = 0 only when b′ = 0 and Δ = 0: the ray grazes at t = 0.
    near[q == 0] = 0.0
    t1 = np.minimum(near, q)
    t2 = np.maximum(near, q)
    return delta, t1, t2, miss_squared


# --------------------------------------------------------------------------------------
# Projecting a point onto a plane (orthogonally)
# --------------------------------------------------------------------------------------


def perpendicular_ray(P: ArrayLike, plane: PlaneLike) -> tuple[Vector, NDArray[np.float64] | float]:
    """The ray from P perpendicular to the plane: v̂ and the a where it meets the plane.

    The lecture shoots v̂ = ±(A, B, C)/√(A² + B² + C²) from P and solves
    A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0 for a; if a < 0 it uses −v̂
    instead. With that sign rule a ≥ 0 is the distance from P to the plane.

    Parameters
    ----------
    P : (3,) or (N, 3) float
    plane : (A, B, C, D)

    Returns
    -------
    v : (3,) or (N, 3) float
        The unit v̂ that points from P towards the plane (+n̂ when P lies on it).
    a : float or (N,) float
        The distance from P to the plane, a ≥ 0.

    Examples
    --------
    P lies 3 above the plane z = 0, so the ray points down and a = 3:

    >>> v, a = perpendicular_ray([1.0, 2.0, 3.0], (0, 0, 1, 0))
    >>> v.tolist(), a
    ([0.0, 0.0, -1.0], 3.0)
    """
    plane = as_plane(plane)
    points, single = _as_points(P, "P")
    unit_normal = plane.unit_normal
    a_plus = ray_plane_parameter(points, np.broadcast_to(unit_normal, points.shape),
                                 unit_normal, plane.D / np.linalg.norm(plane.normal))
    sign = np.where(a_plus < 0, -1.0, 1.0)
    # + 0.0 turns the −0.0 components of a flipped normal into 0.0 for display.
    v = sign[:, None] * unit_normal + 0.0
    a = sign * a_plus + 0.0  # + 0.0: a point on the plane has distance +0, not −0
    return _shape_back(v, single), _shape_back(a, single)


def project_point_onto_plane(P: ArrayLike, plane: PlaneLike) -> Point:
    """P₁, the foot of the perpendicular from P onto the plane A·x + B·y + C·z + D = 0.

    P₁ = P + a·v̂ with a and v̂ from :func:`perpendicular_ray`, evaluated as
    P₁ = P − (n·P + D)/(n·n) · n so that no square root enters.

    Parameters
    ----------
    P : (3,) or (N, 3) float
    plane : (A, B, C, D)

    Returns
    -------
    P1 : (3,) or (N, 3) float

    Examples
    --------
    The projected point lies on the plane:

    >>> plane = Plane(1, 2, 2, -6)
    >>> P1 = project_point_onto_plane([4.0, 5.0, 6.0], plane)
    >>> bool(abs(plane.signed_distance(P1)) < 1e-12)
    True
    """
    plane = as_plane(plane)
    points, single = _as_points(P, "P")
    P1 = _project_onto_plane(points, plane)
    return _shape_back(P1, single)


def _project_onto_plane(points: NDArray[np.float64], plane: Plane) -> NDArray[np.float64]:
    normal = plane.normal
    a_over_norm = (points @ normal + plane.D) / (normal @ normal)
    return points - a_over_norm[:, None] * normal


def project_segment_onto_plane(P: ArrayLike, u: ArrayLike, l: ArrayLike, plane: PlaneLike):
    """Project the segment PQ, Q = P + l·û, orthogonally onto the plane.

    The lecture shoots a ray ⊥ to the plane from P (meeting it at P₁, parameter a) and
    one from Q (meeting it at Q₁, parameter b) and measures t = |P₁Q₁|. That length is
    t(l) = l·√(1 − (û·n̂)²): linear in l. It is computed in that form, from the
    in-plane part of l·û, rather than by subtracting P₁ from Q₁, which would lose
    digits when the segment is short and far from the origin.

    Parameters
    ----------
    P : (3,) or (N, 3) float
    u : (3,) or (N, 3) float
        The direction û of the segment; any non-zero length, normalised here.
    l : float or (N,) float
        The length of PQ, l ≥ 0.
    plane : (A, B, C, D)

    Returns
    -------
    P1, Q1 : (3,) or (N, 3) float
    t : float or (N,) float
        The length of the projected segment P₁Q₁, 0 ≤ t ≤ l.
    """
    plane = as_plane(plane)
    points = _as_points(P, "P")
    directions = _as_directions(u, "u")
    lengths = _as_scalars(l, "l", non_negative=True)
    count, single = _common_count(P=points, u=directions, l=lengths)
    P_rows = np.broadcast_to(points[0], (count, 3)) if points[1] else points[0]
    u_rows = np.broadcast_to(directions[0], (count, 3)) if directions[1] else directions[0]
    l_rows = np.broadcast_to(lengths[0], (count,)) if lengths[1] else lengths[0]

    Q = P_rows + l_rows[:, None] * u_rows
    P1 = _project_onto_plane(P_rows, plane)
    Q1 = _project_onto_plane(Q, plane)
    unit_normal = plane.unit_normal
    along_normal = u_rows @ unit_normal
    in_plane = u_rows - along_normal[:, None] * unit_normal
    t = l_rows * np.linalg.norm(in_plane, axis=1)
    return _shape_back(P1, single), _shape_back(Q1, single), _shape_back(t, single)


# --------------------------------------------------------------------------------------
# Perspective projection from a camera onto a screen
# --------------------------------------------------------------------------------------


def _check_camera(cameras: NDArray[np.float64], plane: Plane, single: bool) -> NDArray[np.float64]:
    """Reject a camera on its screen; return h = −(n·camera + D), which is never 0."""
    normal = plane.normal
    h = -(cameras @ normal + plane.D)
    scale = _scene_scale(cameras, np.full(len(cameras), plane.D / np.linalg.norm(normal)))
    on_screen = np.abs(h) / np.linalg.norm(normal) <= TOL.on_plane * scale
    if np.any(on_screen):
        raise ValueError(
            "the camera lies on its screen A·x + B·y + C·z + D = 0"
            f"{_first_bad_row(on_screen, single)}: every ray from it meets the screen at "
            "the camera itself, so nothing can be projected; move the camera off the screen"
        )
    return h


def _perspective_parameters(points: NDArray[np.float64], cameras: NDArray[np.float64],
                            plane: Plane, h: NDArray[np.float64], single: bool, name: str = "P"):
    """v̂ from the camera to the points and the a where the ray meets the screen, checked."""
    offsets = points - cameras
    distances = _row_lengths(offsets)
    at_camera = distances <= TOL.degenerate * _scene_scale(points, cameras)
    if np.any(at_camera):
        raise ValueError(
            f"{name} is at the camera{_first_bad_row(at_camera, single)}: the direction "
            f"v̂ from the camera to {name} is undefined"
        )
    v = offsets / distances[:, None]
    unit_normal = plane.unit_normal
    cosine = v @ unit_normal
    parallel = np.abs(cosine) < TOL.parallel
    if np.any(parallel):
        raise ValueError(
            f"the ray from the camera through {name} is parallel to the screen"
            f"{_first_bad_row(parallel, single)}: {name} lies in the camera's plane (the "
            "plane through the camera parallel to the screen) and its image is at infinity"
        )
    a = h / (v @ plane.normal)
    behind = a <= 0
    if np.any(behind):
        raise ValueError(
            f"{name} is behind the camera{_first_bad_row(behind, single)}: the ray from the "
            f"camera through {name} meets the screen behind the camera (a ≤ 0), so the "
            "camera cannot see it"
        )
    return v, a


def _perspective_rows(P: ArrayLike, camera: ArrayLike, plane: PlaneLike):
    """Checked rows for the ray from the camera through P: (camera, v̂, a, single)."""
    plane = as_plane(plane, "screen")
    points = _as_points(P, "P")
    cameras = _as_points(camera, "camera")
    count, single = _common_count(P=points, camera=cameras)
    P_rows = np.broadcast_to(points[0], (count, 3)) if points[1] else points[0]
    C_rows = np.broadcast_to(cameras[0], (count, 3)) if cameras[1] else cameras[0]
    h = _check_camera(C_rows, plane, single)
    v, a = _perspective_parameters(P_rows, C_rows, plane, h, single)
    return C_rows, v, a, single


def perspective_ray(P: ArrayLike, camera: ArrayLike, plane: PlaneLike):
    """The ray from the camera through P: v̂ and the a where it meets the screen.

    v̂ = (P − camera)/|P − camera| and a solves
    A(x_c + a·v_x) + B(y_c + a·v_y) + C(z_c + a·v_z) + D = 0.

    Parameters
    ----------
    P, camera : (3,) or (N, 3) float
    plane : (A, B, C, D)
        The screen.

    Returns
    -------
    v : (3,) or (N, 3) float
    a : float or (N,) float
        The distance from the camera to P₁ along v̂, a > 0.

    Raises
    ------
    ValueError
        For a camera on its screen, P at the camera, a ray parallel to the screen or
        P behind the camera (a ≤ 0).
    """
    _, v, a, single = _perspective_rows(P, camera, plane)
    return _shape_back(v, single), _shape_back(a, single)


def perspective_project_point(P: ArrayLike, camera: ArrayLike, plane: PlaneLike) -> Point:
    """P₁, where the ray from the camera through P meets the screen: camera + a·v̂.

    Parameters
    ----------
    P, camera : (3,) or (N, 3) float
    plane : (A, B, C, D)
        The screen.

    Returns
    -------
    P1 : (3,) or (N, 3) float

    Raises
    ------
    ValueError
        As :func:`perspective_ray`.

    Examples
    --------
    A camera at the origin, the screen z = 1, P at depth 4: the image shrinks by 4.

    >>> perspective_project_point([2.0, 4.0, 4.0], [0, 0, 0], (0, 0, 1, -1)).tolist()
    [0.5, 1.0, 1.0]
    """
    C_rows, v, a, single = _perspective_rows(P, camera, plane)
    P1 = C_rows + a[:, None] * v
    return _shape_back(P1, single)


def perspective_project_segment(P: ArrayLike, u: ArrayLike, l: ArrayLike,
                                camera: ArrayLike, plane: PlaneLike):
    """Project the segment PQ, Q = P + l·û, from the camera onto the screen.

    The lecture shoots a ray from the camera along v̂ (through P, meeting the screen at
    P₁) and one along ŵ (through Q, meeting it at Q₁; ŵ contains l) and measures
    t = |P₁Q₁|. Unlike the orthogonal case t(l) is not linear in l: it tends to the
    distance from P₁ to the vanishing point as l → ∞.

    Parameters
    ----------
    P : (3,) or (N, 3) float
    u : (3,) or (N, 3) float
        The direction û of the segment; any non-zero length, normalised here.
    l : float or (N,) float
        The length of PQ, l ≥ 0.
    camera : (3,) or (N, 3) float
    plane : (A, B, C, D)
        The screen.

    Returns
    -------
    P1, Q1 : (3,) or (N, 3) float
    t : float or (N,) float
        The length of the image P₁Q₁ on the screen.

    Raises
    ------
    ValueError
        As :func:`perspective_ray` for P or Q, and when the segment crosses the camera's
        plane (part of it is behind the camera, so t(l) is not the length of an image).
    """
    plane = as_plane(plane, "screen")
    points = _as_points(P, "P")
    directions = _as_directions(u, "u")
    lengths = _as_scalars(l, "l", non_negative=True)
    cameras = _as_points(camera, "camera")
    count, single = _common_count(P=points, u=directions, l=lengths, camera=cameras)
    P_rows = np.broadcast_to(points[0], (count, 3)) if points[1] else points[0]
    u_rows = np.broadcast_to(directions[0], (count, 3)) if directions[1] else directions[0]
    l_rows = np.broadcast_to(lengths[0], (count,)) if lengths[1] else lengths[0]
    C_rows = np.broadcast_to(cameras[0], (count, 3)) if cameras[1] else cameras[0]

    h = _check_camera(C_rows, plane, single)
    v, a = _perspective_parameters(P_rows, C_rows, plane, h, single, "P")
    Q = P_rows + l_rows[:, None] * u_rows
    # P is in front of the camera; Q must be on the same side of the camera's plane,
    # and then (by linearity) so is every point of PQ.
    front_side = np.sign(h)
    Q_depth = ((Q - C_rows) @ plane.normal) * front_side
    crosses = Q_depth <= TOL.degenerate * _scene_scale(Q, C_rows) * np.linalg.norm(plane.normal)
    if np.any(crosses):
        raise ValueError(
            "the segment PQ crosses the camera's plane (the plane through the camera "
            f"parallel to the screen){_first_bad_row(crosses, single)}: part of it is behind "
            "the camera, so t(l) is not the length of an image; shorten l or turn û"
        )
    w, b = _perspective_parameters(Q, C_rows, plane, h, single, "Q")
    P1 = C_rows + a[:, None] * v
    Q1 = C_rows + b[:, None] * w
    t = np.linalg.norm(Q1 - P1, axis=1)
    return _shape_back(P1, single), _shape_back(Q1, single), _shape_back(t, single)


def vanishing_point(u: ArrayLike, camera: ArrayLike, plane: PlaneLike) -> Point:
    """Where the image Q₁ of Q = P + l·û tends as l → ∞, for any P in front of the camera.

    The limit of the ray from the camera through Q is the ray along û itself, so the
    vanishing point is camera + (h / (n·û))·û with h = −(n·camera + D): every line
    along û, wherever it starts, runs towards this one point of the screen.

    Parameters
    ----------
    u : (3,) float
        The direction û; any non-zero length.
    camera : (3,) float
    plane : (A, B, C, D)
        The screen.

    Returns
    -------
    V : (3,) float

    Raises
    ------
    ValueError
        When û is parallel to the screen (parallel lines stay parallel in the image: no
        vanishing point), or when û points back past the camera (a long enough
        segment goes behind the camera).
    """
    plane = as_plane(plane, "screen")
    directions, single_u = _as_directions(u, "u")
    cameras, single_c = _as_points(camera, "camera")
    if not (single_u and single_c):
        raise ValueError("vanishing_point takes one direction u of shape (3,) and one camera")
    h = _check_camera(cameras, plane, True)
    cosine = float(directions[0] @ plane.unit_normal)
    if abs(cosine) < TOL.parallel:
        raise ValueError(
            "û is parallel to the screen: lines along û stay parallel in the image and have "
            "no vanishing point (t(l) grows linearly without bound)"
        )
    if cosine * h[0] <= 0:
        raise ValueError(
            "û points away from the screen, back past the camera: a long enough segment "
            "along û goes behind the camera, so its image has no vanishing point"
        )
    return cameras[0] + (h[0] / (directions[0] @ plane.normal)) * directions[0]


# --------------------------------------------------------------------------------------
# The sphere and spherical coordinates
# --------------------------------------------------------------------------------------


def _as_angles(theta: ArrayLike, phi: ArrayLike):
    thetas = np.asarray(theta, dtype=float)
    phis = np.asarray(phi, dtype=float)
    if not (np.all(np.isfinite(thetas)) and np.all(np.isfinite(phis))):
        raise ValueError("θ and φ contain NaN or inf; the angles must be finite numbers (radians)")
    try:
        thetas, phis = np.broadcast_arrays(thetas, phis)
    except ValueError:
        raise ValueError(
            f"θ has shape {thetas.shape} and φ has shape {phis.shape}; they must have "
            "the same shape (or one of them be a single number)"
        ) from None
    return thetas, phis


def _as_sphere(centre: ArrayLike, r: ArrayLike) -> tuple[NDArray[np.float64], float]:
    centres, single = _as_points(centre, "centre", what="the centre (h, k, l)")
    if not single:
        raise ValueError("centre must be one point (h, k, l) of shape (3,)")
    radius = np.asarray(r, dtype=float) if np.isscalar(r) or np.ndim(r) == 0 else None
    if radius is None:
        raise ValueError(f"r must be one number, the radius, not an array of shape {np.shape(r)}")
    if not np.isfinite(radius) or radius <= 0:
        raise ValueError(f"the radius r must be a finite positive number, got {float(radius)!r}")
    return centres[0], float(radius)


def spherical_basis(theta: ArrayLike, phi: ArrayLike):
    """The right-handed orthonormal frame (û_r, û_θ, û_φ) at the angles θ, φ.

    û_r = (sin θ cos φ, sin θ sin φ, cos θ) is the outward normal;
    û_θ = (cos θ cos φ, cos θ sin φ, −sin θ) and û_φ = (−sin φ, cos φ, 0) span the
    tangent plane. They are the normalised partial derivatives of the parametric
    form (see :func:`course.symbolic.spherical_basis`). At the poles (sin θ = 0)
    ∂/∂φ vanishes; û_φ is then its limit, and the frame is still orthonormal.

    Parameters
    ----------
    theta : float or array
        θ, the polar angle from +z, in radians.
    phi : float or array
        φ, the azimuth in the xy-plane from +x, in radians.

    Returns
    -------
    u_r, u_theta, u_phi : (3,) or (..., 3) float
        One frame for scalar angles, else one per broadcast pair (θ, φ).
    """
    thetas, phis = _as_angles(theta, phi)
    sin_t, cos_t = np.sin(thetas), np.cos(thetas)
    sin_p, cos_p = np.sin(phis), np.cos(phis)
    u_r = np.stack([sin_t * cos_p, sin_t * sin_p, cos_t], axis=-1)
    u_theta = np.stack([cos_t * cos_p, cos_t * sin_p, -sin_t], axis=-1)
    u_phi = np.stack([-sin_p, cos_p, np.zeros_like(phis)], axis=-1)
    return u_r, u_theta, u_phi


def spherical_point(centre: ArrayLike, r: float, theta: ArrayLike, phi: ArrayLike) -> Point:
    """The point (h, k, l) + r·û_r(θ, φ) of the sphere: the parametric form.

    Parameters
    ----------
    centre : (3,) float
        (h, k, l).
    r : float
        The radius, r > 0.
    theta, phi : float or array
        θ from +z and φ from +x, in radians.

    Returns
    -------
    P : (3,) or (..., 3) float

    Examples
    --------
    The point satisfies the implicit form (x − h)² + (y − k)² + (z − l)² = r²:

    >>> P = spherical_point([1.0, 2.0, 3.0], 2.0, 0.7, 1.9)
    >>> bool(abs(((P - [1.0, 2.0, 3.0]) ** 2).sum() - 4.0) < 1e-12)
    True
    """
    centre_point, radius = _as_sphere(centre, r)
    u_r, _, _ = spherical_basis(theta, phi)
    return centre_point + radius * u_r


def tangent_plane(centre: ArrayLike, r: float, theta: ArrayLike, phi: ArrayLike):
    """The tangent plane at P(θ, φ): normal û_r, through P.

    Returns (A, B, C) = û_r and D = −û_r·P, so that the signed distance of a point to
    the plane is its height above the sphere's surface there.

    Returns
    -------
    plane : Plane for scalar angles, else an (..., 4) float array of (A, B, C, D) rows
    """
    centre_point, radius = _as_sphere(centre, r)
    u_r, _, _ = spherical_basis(theta, phi)
    P = centre_point + radius * u_r
    D = -np.sum(u_r * P, axis=-1)
    if u_r.ndim == 1:
        return Plane(float(u_r[0]), float(u_r[1]), float(u_r[2]), float(D))
    return np.concatenate([u_r, D[..., None]], axis=-1)


# --------------------------------------------------------------------------------------
# Ray–sphere intersection
# --------------------------------------------------------------------------------------

_CASE_NAMES = np.array(["none", "tangent", "two"])


class RaySphereIntersection(NamedTuple):
    """Where the ray E + t·v̂ meets the sphere, for one ray or for N.

    Attributes
    ----------
    case : str or (N,) str
        ``"two"`` (b² − 4ac > 0: P1 and P2), ``"tangent"`` (b² − 4ac = 0: P1 = P2) or
        ``"none"`` (b² − 4ac < 0: no intersection).
    t1, t2 : float or (N,) float
        The roots t1 ≤ t2, distances along the unit v̂; equal when tangent, NaN when none.
    P1, P2 : (3,) or (N, 3) float
        E + t1·v̂ and E + t2·v̂, moved onto the sphere along the normal (pbrt's
        re-projection), so that they lie on its surface to an ulp or two of r however
        far the eye; NaN rows when none.
    t_visible : float or (N,) float
        What the eye sees: the smallest t ≥ 0, i.e. t1, or t2 when the eye is inside the
        sphere; NaN when there is no intersection or the sphere is entirely behind the
        eye (then b² − 4ac > 0, yet nothing is visible).
    discriminant : float or (N,) float
        b² − 4ac of the lecture's quadratic for the unit v̂ (a = 1), = 4Δ; ±inf (or 0) where
        it lies beyond the float range (a sphere of r above ~10¹⁵⁴ or below ~10⁻¹⁵⁴), while
        the case, t1, t2, P1 and P2 stay right.
    """

    case: str | NDArray[np.str_]
    t1: float | NDArray[np.float64]
    t2: float | NDArray[np.float64]
    P1: Point
    P2: Point
    t_visible: float | NDArray[np.float64]
    discriminant: float | NDArray[np.float64]


def intersect_ray_sphere(E: ArrayLike, v: ArrayLike, centre: ArrayLike, r: float) -> RaySphereIntersection:
    """Intersect the ray E + t·v̂ with the sphere (x − h)² + (y − k)² + (z − l)² = r².

    The lecture substitutes the ray into the implicit form and solves
    a·t² + b·t + c = 0 with t = −b/2a ± √(b² − 4ac)/2a. That literal formula loses
    its digits for far or small spheres; this function uses the Ray Tracing Gems
    ch. 7 form (:func:`ray_sphere_roots`), whose roots stay within a few ulp of the
    exact ones up to distance/radius = 10¹⁰.

    A ray is "tangent" when it passes the centre within ``TOL.tangent·r +
    TOL.rounding·s`` of the radius, s the largest of |E − centre| and the coordinates of E
    and the centre (see :class:`course.tolerances.Tolerances`);
    it then reports t1 = t2 = the parameter of its closest approach.

    Parameters
    ----------
    E : (3,) or (N, 3) float
        The eye (x₀, y₀, z₀).
    v : (3,) or (N, 3) float
        The ray direction; any non-zero length, normalised here so that t is a distance.
    centre : (3,) float
        (h, k, l).
    r : float
        The radius, r > 0.

    Returns
    -------
    RaySphereIntersection
        Scalars and (3,) points for one ray; (N,) and (N, 3) arrays for N rays.

    Examples
    --------
    An eye 5 in front of the unit sphere sees it at t = 4; the ray leaves at t = 6:

    >>> hit = intersect_ray_sphere([0, 0, -5], [0, 0, 1], [0, 0, 0], 1.0)
    >>> hit.case, hit.t1, hit.t2, hit.t_visible
    ('two', 4.0, 6.0, 4.0)
    """
    centre_point, radius = _as_sphere(centre, r)
    eyes = _as_points(E, "E", what="the eye")
    # The directions are normalised below, once their count is known; here they are only
    # checked for shape and finiteness.
    directions = _as_points(v, "v", what="a direction")
    count, single = _common_count(E=eyes, v=directions)
    one_eye = eyes[1]
    one_direction = directions[1]
    if one_direction:
        d_rows = np.broadcast_to(_unit_rows(directions[0], "v", True), (count, 3))
    else:
        d_rows = directions[0]

    d = d_rows if one_direction else _unit_rows(d_rows, "v", single)
    eye = eyes[0][0] if one_eye else eyes[0]
    code, t1, t2, P1, P2, t_visible, discriminant = ray_sphere_hits(eye, d, centre_point, radius)
    case = _CASE_NAMES[code]
    if single:
        return RaySphereIntersection(str(case[0]), float(t1[0]), float(t2[0]), P1[0], P2[0],
                                     float(t_visible[0]), float(discriminant[0]))
    return RaySphereIntersection(case, t1, t2, P1, P2, t_visible, discriminant)


#: Rows whose largest coordinate lies outside [2⁻⁵⁰⁰, 2⁵⁰⁰] are rescaled before squaring.
_SAFE_RANGE = (_SAFE_LOW, _SAFE_HIGH)


def _power_of_two_units(f: NDArray[np.float64], r: float):
    """Per row, a power of two near max(|f|, r) where that leaves the safe range, else 1; None if all safe.

    Dividing by a power of two is exact, so a row computed in these units and scaled
    back gives the same digits as one computed directly, without overflow or underflow.
    """
    size = np.maximum(np.max(np.abs(f), axis=-1), r)
    unsafe = ~((size >= _SAFE_LOW) & (size <= _SAFE_HIGH))
    if not np.any(unsafe):
        return None
    _, exponent = np.frexp(size)
    return np.where(unsafe, np.ldexp(1.0, exponent), 1.0)


def ray_sphere_hits(eye: NDArray[np.float64], d: NDArray[np.float64], centre: NDArray[np.float64],
                    r: float):
    """The body of :func:`intersect_ray_sphere` for checked rays, unchecked.

    With f = E − (h, k, l): the roots of the lecture's quadratic from
    :func:`ray_sphere_roots`; the case from Δ against the tangent band; the tangent
    parameter −f·d̂ for grazing rays; P = E + t·v̂, moved onto the sphere as pbrt does,
    P ← (h, k, l) + r·(P − (h, k, l))/|P − (h, k, l)|, so that a hit point lies on the
    surface to a few ulp of r even when the eye is far away (E + t·v̂ alone rounds in
    the eye's coordinates). Rays whose coordinates would overflow or underflow when
    squared are computed in units of a power of two (exact) and scaled back.

    Parameters
    ----------
    eye : (3,) or (N, 3) float
        One eye for every ray, or one per ray.
    d : (N, 3) float
        Unit directions v̂.
    centre : (3,) float
    r : float

    Returns
    -------
    code : (N,) int
        0 none, 1 tangent, 2 two (an index into ("none", "tangent", "two")).
    t1, t2, P1, P2, t_visible, discriminant
        As :class:`RaySphereIntersection`; the discriminant b² − 4ac is inf where it
        exceeds the float range (r above ~10¹⁵⁴), while t1, t2, P1 and P2 stay exact.
    """
    f = eye - centre
    units = _power_of_two_units(f, r)
    centre_scale = float(np.max(np.abs(centre)))
    eye_scale = np.max(np.abs(eye), axis=-1)
    radius = r
    if units is not None:
        f = f / (units[..., None] if f.ndim == 2 else units)
        radius = r / units
        centre_scale = centre_scale / units
        eye_scale = eye_scale / units
    delta, near, far, _ = ray_sphere_roots(f, d, radius)
    # Rounding grows with the distance |f| and with the coordinates the ray was built from.
    fx, fy, fz = _components(f)
    f_length = np.sqrt(fx * fx + fy * fy + fz * fz)
    input_scale = np.maximum(f_length, np.maximum(centre_scale, eye_scale))
    band = TOL.tangent * radius + TOL.rounding * input_scale
    # |miss distance − r| ≤ band, written for Δ = r² − miss²: −band(2r + band) ≤ Δ ≤ band(2r − band).
    two = delta > band * (2 * radius - band)
    tangent = (delta >= -band * (2 * radius + band)) & ~two
    t1 = np.where(two, near, np.nan)
    t2 = np.where(two, far, np.nan)
    if np.any(tangent):
        # Grazing rays: both roots collapse onto the closest approach t = −f·d̂.
        closest = -(fx * d[:, 0] + fy * d[:, 1] + fz * d[:, 2])
        t1[tangent] = closest[tangent] if np.ndim(closest) else closest
        t2[tangent] = t1[tangent]
    discriminant = 4.0 * delta
    if units is not None:
        t1 *= units
        t2 *= units
        with np.errstate(over="ignore"):
            # Twice by the unit, not once by its square (which may overflow to inf).
            discriminant *= units
            discriminant *= units
    discriminant[tangent] = 0.0
    code = 2 * two + tangent
    t_visible = np.where(t1 >= 0, t1, np.where(t2 >= 0, t2, np.nan))
    P1 = _on_sphere(eye, t1, d, centre, r)
    P2 = _on_sphere(eye, t2, d, centre, r)
    return code, t1, t2, P1, P2, t_visible, discriminant


def _on_sphere(eye, t, d, centre, r) -> NDArray[np.float64]:
    """E + t·d̂, re-projected onto the sphere: (h, k, l) + r·(P − (h, k, l))/|P − (h, k, l)|."""
    # P − (h, k, l) = (E − (h, k, l)) + t·d̂ in units of r: about 1 long, so squaring it
    # neither overflows nor underflows whatever the size of the sphere.
    offset = [(t * d[:, axis] + (eye[..., axis] - centre[axis])) / r for axis in range(3)]
    length = np.sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2])
    P = np.empty((len(t), 3))
    for axis in range(3):
        # Computed on contiguous (N,) arrays, then written once into the column.
        P[:, axis] = (offset[axis] / length) * r + centre[axis]
    return P
