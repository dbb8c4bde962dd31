"""NumPy evaluation of the lecture's formulas, vectorised, with input checks.

Used in notebooks 00–07 (and by the exercise checks); see also :mod:`course.symbolic`
(the derivations) and :mod:`course.figures` (the pictures) for each formula's other homes.

The lecture's notation is kept: a point P = (x₀, y₀, z₀), a plane (or screen)
A·x + B·y + C·z + D = 0 with normal n = (A, B, C), a direction û and a length l
(so Q = P + l·û), a camera (x_c, y_c, z_c), an eye E, a ray direction v̂, a sphere
with centre (h, k, l) and radius r, spherical angles θ (polar, from +z) and φ
(azimuth). The workbook's own letters: d_s = −(n·camera + D) and s = n·(P − camera),
the signed depths of the screen and of P (notebook 03), μ = n·û, and d, the distance
from a sphere's centre to a ray's line (notebook 05). What an eye sees is the first
hit with t > 0.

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

from course import validate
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
    "screen_depth",
    "camera_height",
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


class _PlaneCoefficients(NamedTuple):
    A: float
    B: float
    C: float
    D: float


class Plane(_PlaneCoefficients):
    """The plane A·x + B·y + C·z + D = 0.

    A plain sequence ``(A, B, C, D)`` works wherever a ``Plane`` is asked for;
    :func:`as_plane` turns either into a checked ``Plane``. A ``Plane`` built directly
    is checked too: its coefficients must be four finite real numbers with
    (A, B, C) ≠ (0, 0, 0).

    Examples
    --------
    The plane z = 2, and the signed distance of the origin to it:

    >>> screen = Plane(0, 0, 1, -2)
    >>> float(screen.signed_distance([0, 0, 0]))
    -2.0

    Any multiple of the coefficients is the same plane, at every scale:

    >>> float(Plane(1e200, 0, 0, 0).signed_distance([1, 2, 3]))
    1.0
    """

    __slots__ = ()

    def __new__(cls, A: float, B: float, C: float, D: float) -> "Plane":
        validate.plane_coefficients((A, B, C, D), "Plane(A, B, C, D)")
        return super().__new__(cls, A, B, C, D)

    def _scaled(self) -> tuple[NDArray[np.float64], float]:
        """(A, B, C) and D divided by a common factor when their squares would leave float64."""
        A, B, C, D = validate.plane_coefficients(self, "plane")
        return np.array([A, B, C]), D

    @property
    def normal(self) -> NDArray[np.float64]:
        """The normal n = (A, B, C), not normalised."""
        return np.array([self.A, self.B, self.C], dtype=float)

    @property
    def unit_normal(self) -> NDArray[np.float64]:
        """n̂ = (A, B, C) / √(A² + B² + C²)."""
        normal, _ = self._scaled()
        return normal / np.linalg.norm(normal)

    def signed_distance(self, X: ArrayLike) -> NDArray[np.float64] | float:
        """(A·x + B·y + C·z + D) / √(A² + B² + C²): positive on the side n points to."""
        points, single = validate.points(X, "X")
        normal, D = self._scaled()
        distance = _plane_value(points, normal, D) / np.linalg.norm(normal)
        return float(distance[0]) if single else distance


PlaneLike = Union[Plane, Sequence[float], NDArray[np.float64]]


def as_plane(plane: PlaneLike, name: str = "plane") -> Plane:
    """Check the four coefficients (A, B, C, D) of a plane and return them as a ``Plane``.

    (k·A, k·B, k·C, k·D) is the same plane for every k ≠ 0: far-out coefficients come
    back divided by the largest of |A|, |B|, |C| (see
    :func:`course.validate.plane_coefficients`), others unchanged.

    Raises
    ------
    ValueError
        When there are not exactly four finite coefficients, or A = B = C = 0
        (then A·x + B·y + C·z + D = 0 is no plane).
    """
    return Plane(*validate.plane_coefficients(plane, name))


def _plane_value(points: NDArray[np.float64], normal: NDArray[np.float64], D: float) -> NDArray[np.float64]:
    """n·P + D for every row, also where n·P alone would overflow (rows near 10³⁰⁸)."""
    with np.errstate(over="ignore", invalid="ignore"):
        value = points @ normal + D
    overflowed = ~np.isfinite(value)
    if np.any(overflowed):
        # k·(n·P + D) = n·(k·P) + k·D: evaluate the bad rows at a scale where it fits.
        rows = points[overflowed]
        scale = np.maximum(np.max(np.abs(rows), axis=1), abs(D))
        scaled = (rows / scale[:, None]) @ normal + D / scale
        with np.errstate(over="ignore"):
            value[overflowed] = scaled * scale
        if not np.all(np.isfinite(value)):
            raise ValueError(
                "A·x + B·y + C·z + D for P is beyond float64 (> 10³⁰⁸): the point is too far "
                "out to measure its distance to the plane"
            )
    return value


# --------------------------------------------------------------------------------------
# Input checks: course.validate is their one home; these names keep the formulas short
# --------------------------------------------------------------------------------------

_SAFE_LOW = validate.SAFE_LOW
_SAFE_HIGH = validate.SAFE_HIGH
_row_lengths = validate.row_lengths
_unit_rows = validate.unit_rows
_row_dot = validate.row_dot

_LENGTH = (" (it is a length)", "to go the other way, reverse the direction instead")


def _scene_scale(*arrays: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per row, the largest absolute coordinate involved: the size of the scene.

    No floor: a scene 10⁻¹⁰⁰ across is judged against its own size, like one 1 across.
    """
    scale = np.zeros(len(arrays[0]))
    for array in arrays:
        if array.ndim == 2:
            scale = np.maximum(scale, np.max(np.abs(array), axis=1))
        else:
            scale = np.maximum(scale, np.abs(array))
    return scale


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


def _components(X: NDArray[np.float64]):
    """x, y, z of one point (as floats) or of (N, 3) rows (as (N,) views)."""
    if X.ndim == 1:
        return float(X[0]), float(X[1]), float(X[2])
    return X[:, 0], X[:, 1], X[:, 2]


def ray_sphere_roots(f: NDArray[np.float64], d: NDArray[np.float64],
                     r: float | NDArray[np.float64]):
    """Both roots of |f + t·v̂|² = r² in the Ray Tracing Gems ch. 7 form, unchecked.

    With f = E − (h, k, l) and a unit v̂ the lecture's quadratic a·t² + b·t + c = 0 has
    a = 1, b = 2 b′ with b′ = f·v̂ and c = |f|² − r². Its quarter discriminant
    Δ = b′² − c is computed as r² − d² with d² = |f − (f·v̂)v̂|² (d the distance of the
    centre from the ray's line, notebook 05's (05.4)), which keeps its digits when the
    sphere is far or small; the roots come from q = −(b′ + sign(b′)√Δ) as t = c/q and t = q, which
    avoids the cancellation in −b′ ± √Δ.

    Parameters
    ----------
    f : (3,), (1, 3) or (N, 3) float
        E − centre: one eye for every ray (a (1, 3) row broadcasts too), or one per ray.
    d : (N, 3) float
        Unit ray directions v̂ (the argument is called d; d alone is the distance of
        the centre from the ray's line).
    r : float or (N,) float
        Radius.

    Returns
    -------
    delta : (N,) float
        Δ = b′² − c = (b² − 4ac)/4 for a unit v̂.
    t1, t2 : (N,) float
        t1 ≤ t2 where Δ ≥ 0; NaN where Δ < 0.
    miss_squared : (N,) float
        d² = |f − (f·v̂)v̂|², the squared distance of the centre from the ray's line.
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

    See Also
    --------
    symbolic.point_onto_plane, figures.point_onto_plane; notebook 01

    Examples
    --------
    P lies 3 above the plane z = 0, so the ray points down and a = 3:

    >>> v, a = perpendicular_ray([1.0, 2.0, 3.0], (0, 0, 1, 0))
    >>> v.tolist(), a
    ([0.0, 0.0, -1.0], 3.0)
    """
    plane = as_plane(plane)
    points, single = validate.points(P, "P")
    unit_normal = plane.unit_normal
    # a = −(n̂·P + D/|n|)/(n̂·n̂) for the ray along +n̂, robust for P near 10³⁰⁸.
    a_plus = -_plane_value(points, unit_normal, plane.D / np.linalg.norm(plane.normal)) / (unit_normal @ unit_normal)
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

    See Also
    --------
    symbolic.point_onto_plane, figures.point_onto_plane; notebook 01

    Examples
    --------
    The projected point lies on the plane:

    >>> plane = Plane(1, 2, 2, -6)
    >>> P1 = project_point_onto_plane([4.0, 5.0, 6.0], plane)
    >>> bool(abs(plane.signed_distance(P1)) < 1e-12)
    True
    """
    plane = as_plane(plane)
    points, single = validate.points(P, "P")
    P1 = _project_onto_plane(points, plane)
    return _shape_back(P1, single)


def _project_onto_plane(points: NDArray[np.float64], plane: Plane) -> NDArray[np.float64]:
    normal = plane.normal
    with np.errstate(over="ignore", invalid="ignore"):
        a_over_norm = (points @ normal + plane.D) / (normal @ normal)
        P1 = points - a_over_norm[:, None] * normal
    overflowed = ~np.all(np.isfinite(P1), axis=1)
    if np.any(overflowed):
        # Points near 10³⁰⁸: n·P overflows although P₁ exists. P₁ is linear in (P, D),
        # so project k·P onto k·D and scale back, with k = 1/max|coordinate|.
        rows = points[overflowed]
        scale = np.maximum(np.max(np.abs(rows), axis=1), abs(plane.D) / float(np.max(np.abs(normal))))
        small = rows / scale[:, None]
        a_small = (small @ normal + plane.D / scale) / (normal @ normal)
        with np.errstate(over="ignore", invalid="ignore"):
            P1[overflowed] = (small - a_small[:, None] * normal) * scale[:, None]
        if not np.all(np.isfinite(P1)):
            raise ValueError("P₁ lies beyond float64 (a coordinate > 10³⁰⁸); it cannot be represented")
    return P1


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

    See Also
    --------
    symbolic.segment_onto_plane, figures.segment_onto_plane; notebook 02
    """
    plane = as_plane(plane)
    points = validate.points(P, "P")
    directions = validate.directions(u, "u")
    lengths = validate.scalars(l, "l", non_negative=True, meaning=_LENGTH)
    count, single = validate.common_count(P=points, u=directions, l=lengths)
    P_rows = points.broadcast(count)
    u_rows = directions.broadcast(count)
    l_rows = lengths.broadcast(count)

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
    """Reject a camera on its screen; return d_s = −(n·camera + D), which is never 0."""
    normal = plane.normal
    d_s = -(cameras @ normal + plane.D)
    # d_s is rounded relative to the camera's coordinates and to D: that is the scale.
    scale = _scene_scale(cameras, np.full(len(cameras), plane.D / np.linalg.norm(normal)))
    on_screen = np.abs(d_s) / np.linalg.norm(normal) <= TOL.on_plane * scale
    if np.any(on_screen):
        raise ValueError(
            "the camera lies on its screen A·x + B·y + C·z + D = 0"
            f"{validate.first_bad_row(on_screen, single)}: every ray from it meets the screen at "
            "the camera itself, so nothing can be projected; move the camera off the screen"
        )
    return d_s


def screen_depth(camera: ArrayLike, plane: PlaneLike) -> float:
    """d_s = −(n·camera + D), the screen's signed depth, for one camera on no screen.

    d_s/|n| is the signed distance from the camera to the screen, measured along n
    (positive when n points from the camera towards the screen). It is a *signed*
    depth: the screen z = 2 seen from the origin has d_s = 2 written as (0, 0, 1, −2)
    and d_s = −2 written as (0, 0, −1, 2). With s = n·(P − camera), the signed depth of
    P, the sign-free facts are: P is in front of the camera ⇔ d_s·s > 0, and P₁ is P
    pulled towards the camera by the depth ratio d_s/s (both unchanged when n and D
    change sign together). Every perspective function needs d_s ≠ 0.

    Raises
    ------
    ValueError
        "the camera lies on its screen …" (as :func:`perspective_ray`).

    See Also
    --------
    symbolic.perspective_projection (``screen_depth``); notebook 03

    Examples
    --------
    >>> screen_depth([0, 0, 0], (0, 0, 1, -1))
    1.0
    >>> screen_depth([0, 0, 0], (0, 0, -1, 1))
    -1.0
    """
    screen = as_plane(plane, "screen")
    position = validate.point(camera, "camera")
    return float(_check_camera(position[None, :], screen, True)[0])


def camera_height(camera: ArrayLike, plane: PlaneLike) -> float:
    """The former name of :func:`screen_depth`, kept so that old code keeps working.

    It returns d_s = −(n·camera + D), the screen's signed depth (once called h; the
    workbook keeps h for the x of a sphere's centre (h, k, l)).

    Examples
    --------
    >>> camera_height([0, 0, 0], (0, 0, 1, -1))
    1.0
    """
    return screen_depth(camera, plane)


def _perspective_parameters(points: NDArray[np.float64], cameras: NDArray[np.float64],
                            plane: Plane, d_s: NDArray[np.float64], single: bool, name: str = "P"):
    """v̂ from the camera to the points and the a where the ray meets the screen, checked."""
    offsets = points - cameras
    distances = _row_lengths(offsets)
    at_camera = distances <= TOL.degenerate * _scene_scale(points, cameras)
    if np.any(at_camera):
        raise ValueError(
            f"{name} is at the camera{validate.first_bad_row(at_camera, single)}: the direction "
            f"v̂ from the camera to {name} is undefined"
        )
    v = offsets / distances[:, None]
    unit_normal = plane.unit_normal
    cosine = v @ unit_normal
    parallel = np.abs(cosine) < TOL.parallel
    if np.any(parallel):
        raise ValueError(
            f"the ray from the camera through {name} is parallel to the screen"
            f"{validate.first_bad_row(parallel, single)}: {name} lies in the camera's plane (the "
            "plane through the camera parallel to the screen) and its image is at infinity"
        )
    a = d_s / (v @ plane.normal)
    behind = a <= 0
    if np.any(behind):
        raise ValueError(
            f"{name} is behind the camera{validate.first_bad_row(behind, single)}: the ray from the "
            f"camera through {name} meets the screen behind the camera (a ≤ 0), so the "
            "camera cannot see it"
        )
    return v, a


def _perspective_rows(P: ArrayLike, camera: ArrayLike, plane: PlaneLike):
    """Checked rows for the ray from the camera through P: (camera, v̂, a, single)."""
    plane = as_plane(plane, "screen")
    points = validate.points(P, "P")
    cameras = validate.points(camera, "camera")
    count, single = validate.common_count(P=points, camera=cameras)
    P_rows = points.broadcast(count)
    C_rows = cameras.broadcast(count)
    d_s = _check_camera(C_rows, plane, single)
    v, a = _perspective_parameters(P_rows, C_rows, plane, d_s, single)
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

    See Also
    --------
    symbolic.perspective_projection, figures.perspective; notebook 03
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

    See Also
    --------
    symbolic.perspective_projection, figures.perspective; notebook 03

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
    t = |P₁Q₁|. Unlike the orthogonal case t(l) is in general not linear in l. What it
    does as l grows depends on the signs of s = n·(P − camera) (the signed depth of P)
    and μ = n·û (notebook 03, (03.4)):

    * μ·s > 0 (Q moves away from the camera's *plane*): t grows ever slower and tends
      to the distance from P₁ to the vanishing point V (:func:`vanishing_point`);
    * μ = 0 (û parallel to the screen): t = (|d_s|/|s|)·l, linear and unbounded;
    * μ·s < 0 (Q moves towards the camera's plane): t grows without bound as
      l → −s/μ, where Q reaches the camera's plane; longer segments are refused.

    And when s·û = μ·p, p = P − camera (the segment lies along the camera's line of
    sight through P), t = 0 for every l.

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

    See Also
    --------
    symbolic.perspective_projection, figures.perspective; notebook 03

    Examples
    --------
    û = (1, 0, 0) is parallel to the screen z = 2 (μ = 0): d_s = 2, s = 3, and the
    image of a segment of length l = 3 is (2/3)·3 = 2 long, for every l a third less:

    >>> _, _, t = perspective_project_segment([2, -1, 3], [1, 0, 0], 3.0, [0, 0, 0], (0, 0, 1, -2))
    >>> round(t, 12)
    2.0
    """
    plane = as_plane(plane, "screen")
    points = validate.points(P, "P")
    directions = validate.directions(u, "u")
    lengths = validate.scalars(l, "l", non_negative=True, meaning=_LENGTH)
    cameras = validate.points(camera, "camera")
    count, single = validate.common_count(P=points, u=directions, l=lengths, camera=cameras)
    P_rows = points.broadcast(count)
    u_rows = directions.broadcast(count)
    l_rows = lengths.broadcast(count)
    C_rows = cameras.broadcast(count)

    d_s = _check_camera(C_rows, plane, single)
    v, a = _perspective_parameters(P_rows, C_rows, plane, d_s, single, "P")
    Q = P_rows + l_rows[:, None] * u_rows
    # P is in front of the camera; Q must be on the same side of the camera's plane,
    # and then (by linearity) so is every point of PQ.
    front_side = np.sign(d_s)
    Q_depth = ((Q - C_rows) @ plane.normal) * front_side
    crosses = Q_depth <= TOL.degenerate * _scene_scale(Q, C_rows) * np.linalg.norm(plane.normal)
    if np.any(crosses):
        raise ValueError(
            "the segment PQ crosses the camera's plane (the plane through the camera "
            f"parallel to the screen){validate.first_bad_row(crosses, single)}: part of it is behind "
            "the camera, so t(l) is not the length of an image; shorten l or turn û"
        )
    w, b = _perspective_parameters(Q, C_rows, plane, d_s, single, "Q")
    P1 = C_rows + a[:, None] * v
    Q1 = C_rows + b[:, None] * w
    t = np.linalg.norm(Q1 - P1, axis=1)
    return _shape_back(P1, single), _shape_back(Q1, single), _shape_back(t, single)


def vanishing_point(u: ArrayLike, camera: ArrayLike, plane: PlaneLike) -> Point:
    """Where the image Q₁ of Q = P + l·û tends as l → ∞, for any P in front of the camera.

    It exists when μ·s > 0 (μ = n·û, s = n·(P − camera); with P in front of the camera
    that is μ·d_s > 0, a condition on û alone): Q then moves away from the camera's plane.

    The limit of the ray from the camera through Q is the ray along û itself, so the
    vanishing point is camera + (d_s / (n·û))·û with d_s = −(n·camera + D): every line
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

    See Also
    --------
    symbolic.perspective_projection, figures.perspective; notebook 03
    """
    plane = as_plane(plane, "screen")
    directions, single_u = validate.directions(u, "u")
    cameras, single_c = validate.points(camera, "camera")
    if not (single_u and single_c):
        raise ValueError("vanishing_point takes one direction u of shape (3,) and one camera")
    d_s = _check_camera(cameras, plane, True)
    cosine = float(directions[0] @ plane.unit_normal)
    if abs(cosine) < TOL.parallel:
        raise ValueError(
            "û is parallel to the screen: lines along û stay parallel in the image and have "
            "no vanishing point (t(l) grows linearly without bound)"
        )
    if cosine * d_s[0] <= 0:
        raise ValueError(
            "û points away from the screen, back past the camera: a long enough segment "
            "along û goes behind the camera, so its image has no vanishing point"
        )
    return cameras[0] + (d_s[0] / (directions[0] @ plane.normal)) * directions[0]


# --------------------------------------------------------------------------------------
# The sphere and spherical coordinates
# --------------------------------------------------------------------------------------


def spherical_basis(theta: ArrayLike, phi: ArrayLike):
    """The right-handed orthonormal frame (û_r, û_θ, û_φ) at the angles θ, φ.

    û_r = (sin θ cos φ, sin θ sin φ, cos θ) is the outward normal;
    û_θ = (cos θ cos φ, cos θ sin φ, −sin θ) and û_φ = (−sin φ, cos φ, 0) span the
    tangent plane. They are the normalised partial derivatives of the parametric
    form (see :func:`course.symbolic.spherical_basis`). At the poles (sin θ = 0)
    ∂/∂φ vanishes; the formulas above still give an orthonormal frame, but it is the
    limit only along the one meridian φ that is passed in: approaching the pole along
    another meridian gives another û_θ and û_φ (the point is the same, the frame is not).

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

    See Also
    --------
    symbolic.spherical_basis, figures.sphere_basis; notebook 04
    """
    thetas, phis = validate.angles(theta, phi)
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

    See Also
    --------
    symbolic.sphere_parametric, figures.sphere; notebook 04

    Examples
    --------
    The point satisfies the implicit form (x − h)² + (y − k)² + (z − l)² = r²:

    >>> P = spherical_point([1.0, 2.0, 3.0], 2.0, 0.7, 1.9)
    >>> bool(abs(((P - [1.0, 2.0, 3.0]) ** 2).sum() - 4.0) < 1e-12)
    True
    """
    centre_point, radius = validate.sphere(centre, r)
    u_r, _, _ = spherical_basis(theta, phi)
    return centre_point + radius * u_r


def tangent_plane(centre: ArrayLike, r: float, theta: ArrayLike, phi: ArrayLike):
    """The tangent plane at P(θ, φ): normal û_r, through P.

    Returns (A, B, C) = û_r and D = −û_r·P, so that the signed distance of a point X to
    the plane, û_r·(X − P), is its height above the *tangent plane* (not above the
    sphere: a point of the tangent plane other than P has height 0 and lies outside the
    sphere).

    Examples
    --------
    On the sphere r = 2 at θ = 0.7, φ = 1.9, the point X = P + 0.7·û_θ − 1.3·û_φ lies in
    the tangent plane (signed distance 0) but √(4 + 0.49 + 1.69) − 2 ≈ 0.486 outside the
    sphere:

    >>> plane = tangent_plane([0, 0, 0], 2.0, 0.7, 1.9)
    >>> _, u_theta, u_phi = spherical_basis(0.7, 1.9)
    >>> X = spherical_point([0, 0, 0], 2.0, 0.7, 1.9) + 0.7 * u_theta - 1.3 * u_phi
    >>> round(plane.signed_distance(X), 12) == 0, round(float(np.linalg.norm(X)) - 2.0, 3)
    (True, 0.486)

    Returns
    -------
    plane : Plane for scalar angles, else an (..., 4) float array of (A, B, C, D) rows

    See Also
    --------
    symbolic.tangent_plane, figures.sphere_basis; notebook 04
    """
    centre_point, radius = validate.sphere(centre, r)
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
        What the eye sees: the smallest t > 0 (strictly: t = 0 is the eye itself), i.e.
        t1, or t2 when the eye is inside the sphere or on its surface looking in; NaN when
        there is no intersection, when the sphere is entirely behind the eye (then
        b² − 4ac > 0, yet nothing is visible), or when the eye is on the surface looking
        out or along the tangent plane. :mod:`course.raytrace` uses the same rule.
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
    An eye 5 from the centre of the unit sphere (4 from its surface) sees it at t = 4;
    the ray leaves at t = 6:

    >>> hit = intersect_ray_sphere([0, 0, -5], [0, 0, 1], [0, 0, 0], 1.0)
    >>> hit.case, hit.t1, hit.t2, hit.t_visible
    ('two', 4.0, 6.0, 4.0)
    """
    centre_point, radius = validate.sphere(centre, r)
    eyes = validate.points(E, "E", what="the eye")
    # The directions are normalised below, once their count is known; here they are only
    # checked for shape and finiteness.
    directions = validate.points(v, "v", what="a direction")
    count, single = validate.common_count(E=eyes, v=directions)
    one_eye = eyes[1]
    one_direction = directions[1]
    if one_direction:
        d_rows = np.broadcast_to(_unit_rows(directions[0], "v", True), (count, 3))
    else:
        d_rows = directions[0]

    eye = eyes[0][0] if one_eye else eyes[0]
    # Many directions are normalised block by block, while each block is in the cache.
    code, t1, t2, P1, P2, t_visible, discriminant = _hits_block_by_block(
        eye, d_rows, centre_point, radius, normalise=not one_direction, single=single)
    case = _CASE_NAMES[code]
    if single:
        return RaySphereIntersection(str(case[0]), float(t1[0]), float(t2[0]), P1[0], P2[0],
                                     float(t_visible[0]), float(discriminant[0]))
    return RaySphereIntersection(case, t1, t2, P1, P2, t_visible, discriminant)


#: Rays per block in :func:`intersect_ray_sphere`. Each (n,) temporary of
#: :func:`ray_sphere_hits` is then 128 KB and stays in the CPU cache; one pass over 1920×1080
#: rays at once makes every temporary a 16 MB array in main memory and takes about twice as
#: long (benchmarks/ray_sphere.py).
RAYS_PER_BLOCK = 16384


def _hits_block_by_block(eye: NDArray[np.float64], d: NDArray[np.float64],
                         centre: NDArray[np.float64], r: float, normalise: bool = False,
                         single: bool = False):
    """:func:`ray_sphere_hits` on blocks of :data:`RAYS_PER_BLOCK` rays, into whole arrays.

    Each row's arithmetic is the same as in one pass over all rows, so the results are
    the same to the last bit (tests/test_kernels.py); only the order in which memory is
    touched differs. ``normalise``: d holds directions of any length, made unit vectors
    v̂ = v/|v| here, a block at a time (validate.unit_rows, which works row by row).
    """
    count = len(d)
    results = (np.empty(count, dtype=np.int8), np.empty(count), np.empty(count),
               np.empty((count, 3)), np.empty((count, 3)), np.empty(count), np.empty(count))
    for start in range(0, count, RAYS_PER_BLOCK):
        rows = slice(start, start + RAYS_PER_BLOCK)
        block_d = _unit_rows(d[rows], "v", single, first_row=start) if normalise else d[rows]
        ray_sphere_hits(eye if eye.ndim == 1 else eye[rows], block_d, centre, r,
                        out=tuple(result[rows] for result in results))
    return results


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
                    r: float, out: tuple | None = None):
    """The body of :func:`intersect_ray_sphere` for checked rays, unchecked.

    With f = E − (h, k, l): the roots of the lecture's quadratic from
    :func:`ray_sphere_roots`; the case from Δ against the tangent band; the tangent
    parameter −f·v̂ for grazing rays; P = E + t·v̂, moved onto the sphere as pbrt does,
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
    out : tuple of arrays or None
        Arrays of the shapes returned below (code of any integer type) to write the
        results into, or None for new arrays.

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
        # Grazing rays: both roots collapse onto the closest approach t = −f·v̂.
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
    # The visibility rule of the workbook (and of course.raytrace): the first t > 0. An eye
    # on the surface does not see the point it stands on (t = 0, or −0.0 looking out).
    t_visible = np.where(t1 > 0, t1, np.where(t2 > 0, t2, np.nan))
    if out is None:
        out = (np.empty(len(d), dtype=np.int8), t1, t2, np.empty((len(d), 3)), np.empty((len(d), 3)),
               t_visible, discriminant)
    code_out, t1_out, t2_out, P1_out, P2_out, t_visible_out, discriminant_out = out
    np.add(2 * two, tangent, out=code_out, casting="unsafe")
    for result, value in ((t1_out, t1), (t2_out, t2), (t_visible_out, t_visible),
                          (discriminant_out, discriminant)):
        if result is not value:
            result[...] = value
    # Only the rays that meet the sphere have points; the others' rows are NaN, which is
    # what E + t·v̂ gives for t = NaN, without the arithmetic.
    met = np.flatnonzero(two | tangent)
    everyone = len(met) == len(d)
    eye_met = eye if eye.ndim == 1 or everyone else eye[met]
    d_met = d if everyone else d[met]
    for points, t in ((P1_out, t1), (P2_out, t2)):
        on_sphere = _on_sphere(eye_met, t if everyone else t[met], d_met, centre, r)
        if everyone:
            points[...] = on_sphere
        else:
            points[...] = np.nan
            points[met] = on_sphere
    return out


def _on_sphere(eye, t, d, centre, r) -> NDArray[np.float64]:
    """E + t·v̂, re-projected onto the sphere: (h, k, l) + r·(P − (h, k, l))/|P − (h, k, l)|."""
    # P − (h, k, l) = (E − (h, k, l)) + t·v̂ in units of r: about 1 long, so squaring it
    # neither overflows nor underflows whatever the size of the sphere.
    offset = [(t * d[:, axis] + (eye[..., axis] - centre[axis])) / r for axis in range(3)]
    length = np.sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2])
    P = np.empty((len(t), 3))
    for axis in range(3):
        # Computed on contiguous (N,) arrays, then written once into the column.
        P[:, axis] = (offset[axis] / length) * r + centre[axis]
    return P
