"""How many digits the ray–sphere formulas keep: the slide's formula against better forms.

The lecture substitutes the ray E + t·v̂ into (x − h)² + (y − k)² + (z − l)² = r² and
solves a·t² + b·t + c = 0 with t = −b/2a ± √(b² − 4ac)/2a. This module solves that
quadratic three ways, in a floating-point type of your choice (float64 or float32),
and measures each against an exact reference:

``"slide formula"``
    a = v̂·v̂, b = 2·v̂·f, c = f·f − r² with f = E − (h, k, l), and t = −b/2a ± √(b² − 4ac)/2a,
    literally as on the slide.
``"stable quadratic"``
    The same a, b, c and b² − 4ac, but the roots from q = −(b + sign(b)·√(b² − 4ac))/2 as
    t = q/a and t = c/q: no cancellation in −b ± √(b² − 4ac).
``"Ray Tracing Gems"``
    The form of Haines, Günther and Akenine-Möller (Ray Tracing Gems, ch. 7, 2019) that
    :func:`course.numeric.ray_sphere_roots` implements: the quarter discriminant computed
    as r² − |f − (f·v̂)v̂|² and the roots from q as above.

The reference, :func:`exact_roots`, redoes the arithmetic in mpmath with 50 digits on
the very same (already rounded) inputs, so every error it reports is the formula's own,
not the rounding of the inputs. Errors are reported in ulps (units in the last place of
the exact root, in the working type) and as the distance of the hit point from the
sphere's surface in radii.

A measurement is seeded and takes about a millisecond per ray and type, so a notebook can
afford a few thousand rays:

>>> rays = rays_at_distance(1e8, count=50, seed=1)
>>> exact = exact_roots(rays)
>>> slide = measure("slide formula", rays, exact)
>>> gems = measure("Ray Tracing Gems", rays, exact)
>>> bool(gems.worst_ulp < 8 and gems.false_misses == 0), bool(slide.worst_ulp > 1e6)
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import NamedTuple

import mpmath
import numpy as np
from numpy.typing import DTypeLike, NDArray

from course import validate
from course.numeric import ray_sphere_roots

__all__ = [
    "METHODS",
    "RayBatch",
    "Roots",
    "ExactRoots",
    "Measurement",
    "rays_at_distance",
    "slide_coefficients",
    "slide_formula",
    "stable_quadratic",
    "ray_tracing_gems",
    "solve",
    "exact_roots",
    "ulp_error",
    "radii_off_surface",
    "points_off_surface",
    "measure",
    "precision_study",
    "format_table",
    "plot_study",
]

#: Digits of the mpmath reference: far more than the 16 of float64, whose rounding
#: errors it must resolve even after losing 20 digits to cancellation at 10¹⁰ radii.
REFERENCE_DIGITS = 50

#: The most rays one batch may hold. The exact reference takes about a millisecond a ray,
#: so a million rays is a quarter of an hour already; beyond it memory is not the limit,
#: patience is.
MAX_RAYS = 1_000_000

#: The digits :func:`exact_roots` accepts: more than float64's 17, so that the reference
#: resolves float64's rounding, and few enough that one ray stays a fraction of a second.
REFERENCE_DIGITS_RANGE = (20, 1000)

#: The floating-point types a batch of rays may be in.
_WORKING_TYPES = (np.dtype(np.float64), np.dtype(np.float32))


class RayBatch(NamedTuple):
    """N rays E + t·v̂ and N spheres with centre (h, k, l) and radius r, row by row.

    Attributes
    ----------
    E, v, centre : (N, 3) float
    r : (N,) float
    """

    E: NDArray
    v: NDArray
    centre: NDArray
    r: NDArray

    def astype(self, dtype: DTypeLike) -> "RayBatch":
        """The same rays with every input rounded to ``dtype`` (float32 or float64)."""
        return RayBatch(*(np.asarray(array, dtype=dtype) for array in self))

    @property
    def dtype(self) -> np.dtype:
        return self.E.dtype


class Roots(NamedTuple):
    """What one method computed, in its working type.

    Attributes
    ----------
    discriminant : (N,) float
        The method's discriminant, b² − 4ac or a positive multiple of it: the method
        reports a hit where it is ≥ 0.
    t1, t2 : (N,) float
        t1 ≤ t2; NaN where the discriminant is negative.
    """

    discriminant: NDArray
    t1: NDArray
    t2: NDArray


class ExactRoots(NamedTuple):
    """The reference for a :class:`RayBatch`, computed with :data:`REFERENCE_DIGITS` digits.

    Each exact root is stored as a sum of two float64 numbers, ``t1_high + t1_low``, which
    holds about 32 digits: enough to measure the error of a float64 root to a fraction
    of an ulp without going back to mpmath.

    Attributes
    ----------
    sign : (N,) int
        +1 where b² − 4ac > 0 (two points), 0 where it is exactly 0, −1 where it is < 0.
    t1_high, t1_low, t2_high, t2_low : (N,) float64
        NaN where sign < 0.
    miss_over_r : (N,) float64
        How far the ray passes from the centre, in radii (< 1 for a hit).
    """

    sign: NDArray[np.int8]
    t1_high: NDArray[np.float64]
    t1_low: NDArray[np.float64]
    t2_high: NDArray[np.float64]
    t2_low: NDArray[np.float64]
    miss_over_r: NDArray[np.float64]


class Measurement(NamedTuple):
    """How one method did on one batch of rays.

    Attributes
    ----------
    method, dtype : str
    distance_over_radius : float
    rays, hits : int
        How many rays, and how many of them truly hit (exact discriminant > 0).
    worst_ulp, median_ulp : float
        Error of t1 and t2 in ulps, over the true hits the method also reports.
    worst_radii_off : float
        Largest ||P1 − centre| − r| / r of those hit points P1 = E + t1·v̂.
    false_misses, false_hits : int
        True hits reported as misses, and true misses reported as hits.
    """

    method: str
    dtype: str
    distance_over_radius: float
    rays: int
    hits: int
    worst_ulp: float
    median_ulp: float
    worst_radii_off: float
    false_misses: int
    false_hits: int


# --------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------


def _checked_rays(rays, name: str = "rays") -> RayBatch:
    """A RayBatch of N ≥ 1 finite rays in one working type, v ≠ 0 and r > 0 on every row."""
    validate.instance(rays, RayBatch, name, "a RayBatch (see rays_at_distance())")
    shapes = {"E": 2, "v": 2, "centre": 2, "r": 1}
    arrays = {}
    for field, array in zip(RayBatch._fields, rays):
        label = f"{name}.{field}"
        what = "an (N,) array of radii" if field == "r" else "an (N, 3) array of points (x, y, z)"
        checked = validate.real_array(array, label, what)
        original = np.asarray(array)
        arrays[field] = original if original.dtype in _WORKING_TYPES else checked
        if checked.ndim != shapes[field] or (field != "r" and checked.shape[1] != 3):
            raise ValueError(f"{label} has shape {checked.shape}; it must be {what}, one row per ray")
        if not np.all(np.isfinite(checked)):
            raise ValueError(f"{label} contains NaN or inf; every ray needs finite numbers")
    counts = {field: len(array) for field, array in arrays.items()}
    if len(set(counts.values())) != 1:
        listed = ", ".join(f"{field} has {count}" for field, count in counts.items())
        raise ValueError(f"the arrays of {name} disagree on how many rays there are: {listed}")
    if counts["r"] == 0:
        raise ValueError(f"{name} holds no rays; give at least one")
    types = {array.dtype for array in arrays.values()}
    if len(types) != 1:
        raise ValueError(f"the arrays of {name} have different types ({', '.join(sorted(map(str, types)))}); "
                         f"round them to one with {name}.astype(np.float32) or np.float64")
    validate.scalars(arrays["r"], f"{name}.r", positive=True, meaning=" (a radius r > 0)")
    if np.any(np.all(arrays["v"] == 0, axis=1)):
        row = int(np.flatnonzero(np.all(arrays["v"] == 0, axis=1))[0])
        raise ValueError(f"{name}.v is the zero vector (row {row}); a ray needs a direction of "
                         "non-zero length")
    return RayBatch(**arrays)


def _checked_measurements(results, name: str = "results") -> list[Measurement]:
    if isinstance(results, (str, bytes)) or not isinstance(results, Iterable):
        raise TypeError(f"{name} must be a list of Measurement (see precision_study()), not {results!r}")
    checked = list(results)
    for index, item in enumerate(checked):
        validate.instance(item, Measurement, f"{name}[{index}]", "a Measurement (see measure())")
    return checked


# --------------------------------------------------------------------------------------
# Test rays
# --------------------------------------------------------------------------------------


def _random_unit_vectors(rng: np.random.Generator, count: int) -> NDArray[np.float64]:
    vectors = rng.normal(size=(count, 3))
    return vectors / np.linalg.norm(vectors, axis=1)[:, None]


def rays_at_distance(distance_over_radius: float, count: int, seed: int = 0, *,
                     impact: tuple[float, float] = (0.0, 1.2), radius: float = 1.0) -> RayBatch:
    """Rays from the origin towards a sphere ``distance_over_radius`` radii away.

    Each ray gets its own sphere, in a random direction, and aims at a point beside the
    sphere's centre, at an impact parameter (distance of the ray from the centre) drawn
    uniformly from ``impact`` (in radii): below 1 the ray hits, above 1 it misses, and
    near 1 it grazes. A far sphere and a small sphere are the same thing here: only
    distance/radius matters.

    Parameters
    ----------
    distance_over_radius : float
        |centre − E| / r.
    count : int
    seed : int
        Seed of ``np.random.default_rng``: the same seed gives the same rays.
    impact : (float, float)
        Range of the impact parameter in radii; (0, 1.2) makes five rays in six hit.
    radius : float

    Returns
    -------
    RayBatch
        float64 inputs; E = (0, 0, 0) for every ray.

    Raises
    ------
    ValueError
        For a distance or radius that is not a finite number > 0, or whose product
        leaves float64; a count outside 1 … :data:`MAX_RAYS`; a seed that is not a whole
        number ≥ 0; an impact range that is not two numbers 0 ≤ low ≤ high.
    """
    distance_over_radius = validate.positive(distance_over_radius, "distance_over_radius",
                                             " (|centre − E| / r)")
    count = validate.count(count, "count", minimum=1, maximum=MAX_RAYS)
    seed = validate.count(seed, "seed", minimum=0)
    radius = validate.positive(radius, "radius", " (the radius r of every sphere)")
    impact = _checked_impact(impact)
    if not np.isfinite(distance_over_radius * radius * (1.0 + impact[1])):
        raise ValueError(f"distance_over_radius × radius = {distance_over_radius:g} × {radius:g} is "
                         "beyond float64's range; choose a smaller distance or radius")
    rng = np.random.default_rng(seed)
    towards = _random_unit_vectors(rng, count)
    centre = distance_over_radius * radius * towards
    sideways = np.cross(towards, _random_unit_vectors(rng, count))
    sideways /= np.linalg.norm(sideways, axis=1)[:, None]
    impact_parameter = rng.uniform(*impact, size=count) * radius
    aim = centre + impact_parameter[:, None] * sideways
    v = aim / np.linalg.norm(aim, axis=1)[:, None]
    return RayBatch(np.zeros((count, 3)), v, centre, np.full(count, float(radius)))


def _checked_impact(impact) -> tuple[float, float]:
    pair = validate.real_array(impact, "impact", "a pair (low, high) of impact parameters in radii")
    if pair.shape != (2,):
        raise ValueError(f"impact has shape {pair.shape}; give two numbers (low, high), in radii")
    low, high = (validate.non_negative(value, "impact", " (an impact parameter, in radii)")
                 for value in pair)
    if low > high:
        raise ValueError(f"impact = ({low:g}, {high:g}) runs backwards; give (low, high) with low ≤ high")
    return low, high


# --------------------------------------------------------------------------------------
# The three methods, in the batch's own floating-point type
# --------------------------------------------------------------------------------------


def _unit(v: NDArray) -> NDArray:
    return v / np.sqrt(np.sum(v * v, axis=1))[:, None]


def slide_coefficients(rays: RayBatch):
    """The lecture's a = v̂·v̂, b = 2 v̂·f, c = f·f − r² (f = E − centre), in the rays' type."""
    rays = _checked_rays(rays)
    v_hat = _unit(rays.v)
    f = rays.E - rays.centre
    a = np.sum(v_hat * v_hat, axis=1)
    b = 2 * np.sum(v_hat * f, axis=1)
    c = np.sum(f * f, axis=1) - rays.r * rays.r
    return a, b, c


def slide_formula(rays: RayBatch) -> Roots:
    """t = −b/2a ± √(b² − 4ac)/2a, with a, b, c as derived, in the rays' own type."""
    a, b, c = slide_coefficients(rays)
    discriminant = b * b - 4 * a * c
    with np.errstate(invalid="ignore"):
        root = np.sqrt(discriminant)
    t1 = -b / (2 * a) - root / (2 * a)
    t2 = -b / (2 * a) + root / (2 * a)
    return Roots(discriminant, t1, t2)


def stable_quadratic(rays: RayBatch) -> Roots:
    """The slide's a, b, c and b² − 4ac, with roots q/a and c/q, q = −(b + sign(b)√(b² − 4ac))/2."""
    a, b, c = slide_coefficients(rays)
    discriminant = b * b - 4 * a * c
    with np.errstate(invalid="ignore", divide="ignore"):
        q = -(b + np.copysign(np.sqrt(discriminant), b)) / 2
        first, second = q / a, c / q
    return Roots(discriminant, np.minimum(first, second), np.maximum(first, second))


def ray_tracing_gems(rays: RayBatch) -> Roots:
    """The Ray Tracing Gems ch. 7 form: :func:`course.numeric.ray_sphere_roots` in the rays' type."""
    rays = _checked_rays(rays)
    f = rays.E - rays.centre
    quarter_discriminant, t1, t2, _ = ray_sphere_roots(f, _unit(rays.v), rays.r)
    return Roots(quarter_discriminant, t1, t2)


#: The three methods by name, in the order the notebook shows them.
METHODS: dict[str, Callable[[RayBatch], Roots]] = {
    "slide formula": slide_formula,
    "stable quadratic": stable_quadratic,
    "Ray Tracing Gems": ray_tracing_gems,
}


def solve(method: str, rays: RayBatch) -> Roots:
    """Run the method called ``method`` (a key of :data:`METHODS`) on the rays."""
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, not {method!r}")
    return METHODS[method](rays)


# --------------------------------------------------------------------------------------
# The exact reference and the error measures
# --------------------------------------------------------------------------------------


def _as_mpf_rows(array: NDArray) -> list:
    return [[mpmath.mpf(float(value)) for value in row] for row in np.asarray(array, dtype=np.float64)]


def _split(value) -> tuple[float, float]:
    """A 50-digit number as high + low float64s (≈ 32 digits)."""
    high = float(value)
    return high, float(value - high)


def exact_roots(rays: RayBatch, digits: int = REFERENCE_DIGITS) -> ExactRoots:
    """The roots of |E + t·v̂ − centre|² = r² for the rays' exact (rounded) inputs.

    v̂ = v/|v| is normalised exactly, and Δ = (f·v̂)² − (f·f − r²) is computed directly:
    with 50 digits the cancellation that ruins float64 still leaves 30 correct ones.

    Raises
    ------
    ValueError
        For rays that are not a RayBatch of finite rays with r > 0, and for ``digits``
        outside :data:`REFERENCE_DIGITS_RANGE`.
    """
    rays = _checked_rays(rays)
    fewest, most = REFERENCE_DIGITS_RANGE
    digits = validate.count(digits, "digits", minimum=fewest, maximum=most)
    count = len(rays.r)
    sign = np.empty(count, dtype=np.int8)
    values = np.full((5, count), np.nan)
    with mpmath.workdps(digits):
        for row, (E, v, centre, r) in enumerate(zip(_as_mpf_rows(rays.E), _as_mpf_rows(rays.v),
                                                    _as_mpf_rows(rays.centre),
                                                    np.asarray(rays.r, dtype=np.float64))):
            radius = mpmath.mpf(float(r))
            length = mpmath.sqrt(sum(component * component for component in v))
            d = [component / length for component in v]
            f = [E[i] - centre[i] for i in range(3)]
            half_b = sum(f[i] * d[i] for i in range(3))
            c = sum(component * component for component in f) - radius * radius
            delta = half_b * half_b - c
            sign[row] = int(mpmath.sign(delta))
            values[4, row] = float(mpmath.sqrt(max(radius * radius - delta, 0)) / radius)
            if delta >= 0:
                root = mpmath.sqrt(delta)
                values[0:2, row] = _split(-half_b - root)
                values[2:4, row] = _split(-half_b + root)
    return ExactRoots(sign, *values)


def ulp_error(t: NDArray, high: NDArray[np.float64], low: NDArray[np.float64]) -> NDArray[np.float64]:
    """|t − t_exact| in ulps of t_exact in t's own type, with t_exact = high + low.

    t may hold inf (an overflowed root: infinitely many ulps off); t_exact must be finite.
    """
    t, high, low = _checked_ulp_inputs(t, high, low)
    # t and t_exact agree in their leading bits wherever the error is worth measuring,
    # so t − high is exact (Sterbenz) and only the small low part is added in float64.
    error = np.abs((np.asarray(t, dtype=np.float64) - high) - low)
    ulp = np.spacing(np.abs(high).astype(np.asarray(t).dtype)).astype(np.float64)
    return error / ulp


def _checked_ulp_inputs(t, high, low):
    roots = validate.real_array(t, "t", "an array of roots")
    original = np.asarray(t)
    if original.dtype not in _WORKING_TYPES:
        original = roots
    if np.any(np.isnan(roots)):
        raise ValueError("t contains NaN (a miss); measure the error of roots that exist only")
    exact = []
    for name, value in (("high", high), ("low", low)):
        array = validate.real_array(value, name, "an array of float64 numbers (the exact root's parts)")
        if array.shape != roots.shape:
            raise ValueError(f"{name} has shape {array.shape} and t has shape {roots.shape}; "
                             "give one exact root per root")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name} contains NaN or inf; the exact roots must be finite numbers")
        exact.append(array)
    return original, exact[0], exact[1]


def radii_off_surface(rays: RayBatch, t: NDArray) -> NDArray[np.float64]:
    """||P − centre| − r| / r for P = E + t·v̂, P computed in the rays' type, measured exactly.

    NaN where t is NaN: a miss has no point P.
    """
    rays = _checked_rays(rays)
    values = validate.real_array(t, "t", "an (N,) array of ray parameters")
    if values.shape != rays.r.shape:
        raise ValueError(f"t has shape {values.shape}; give one t per ray, shape {rays.r.shape}")
    t = np.asarray(t, dtype=rays.dtype)
    P = rays.E + t[:, None] * _unit(rays.v)
    return points_off_surface(P, rays.centre, rays.r)


def points_off_surface(P: NDArray, centre: NDArray, r: NDArray) -> NDArray[np.float64]:
    """||P − centre| − r| / r for given points P, row by row, measured exactly (mpmath).

    P is (N, 3) or one point (3,), and may hold NaN rows (no point: NaN out); centre is
    one (3,) or (N, 3), r one number or (N,), r > 0.
    """
    points = validate.real_array(P, "P", "a point (x, y, z) or an (N, 3) array")
    points = points.reshape(1, 3) if points.shape == (3,) else points
    if points.ndim != 2 or points.shape[1] != 3 or not len(points):
        raise ValueError(f"P has shape {np.shape(P)}; give a point (x, y, z) or an (N, 3) array")
    centres = validate.points(centre, "centre", what="the centre (h, k, l)")
    radii = validate.scalars(r, "r", positive=True, meaning=" (a radius r > 0)")
    count = len(points)
    validate.common_count(P=validate.Rows(points, np.shape(P) == (3,)), centre=centres, r=radii)
    P = points
    centre = centres.broadcast(count)
    r = radii.broadcast(count)
    off = np.empty(count)
    with mpmath.workdps(REFERENCE_DIGITS):
        for row, (point, centre, r) in enumerate(zip(_as_mpf_rows(P), _as_mpf_rows(centre), r)):
            offset = [point[i] - centre[i] for i in range(3)]
            distance = mpmath.sqrt(sum(component * component for component in offset))
            off[row] = float(abs(distance / mpmath.mpf(float(r)) - 1))
    return off


def _summary(values: NDArray[np.float64], reduce) -> float:
    """reduce(values), or NaN when there are none (no ray both hit and was reported)."""
    return float(reduce(values)) if values.size else float("nan")


def measure(method: str, rays: RayBatch, exact: ExactRoots, distance_over_radius: float = float("nan")) -> Measurement:
    """Run ``method`` on the rays and compare with the exact reference.

    Parameters
    ----------
    method : str
        A key of :data:`METHODS`.
    rays : RayBatch
        In the type to measure (``rays.astype(np.float32)`` for float32).
    exact : ExactRoots
        ``exact_roots(rays)`` of the same rays in the same type.
    distance_over_radius : float
        The distance the rays were made for, kept in the result (NaN: not given).
    """
    rays = _checked_rays(rays)
    validate.instance(exact, ExactRoots, "exact", "the ExactRoots of exact_roots(rays)")
    if any(len(array) != len(rays.r) for array in exact):
        raise ValueError(f"exact holds {len(exact.sign)} rays and rays holds {len(rays.r)}; "
                         "give exact_roots(rays) of the same rays")
    if not (isinstance(distance_over_radius, float) and np.isnan(distance_over_radius)):
        distance_over_radius = validate.positive(distance_over_radius, "distance_over_radius")
    roots = solve(method, rays)
    with np.errstate(invalid="ignore"):
        reported_hit = roots.discriminant >= 0
    true_hit = exact.sign > 0
    both = true_hit & reported_hit
    ulps = np.maximum(ulp_error(roots.t1[both], exact.t1_high[both], exact.t1_low[both]),
                      ulp_error(roots.t2[both], exact.t2_high[both], exact.t2_low[both]))
    subset = RayBatch(*(array[both] for array in rays))
    radii = radii_off_surface(subset, roots.t1[both]) if np.any(both) else np.empty(0)
    return Measurement(
        method=method,
        dtype=str(rays.dtype),
        distance_over_radius=float(distance_over_radius),
        rays=len(rays.r),
        hits=int(np.count_nonzero(true_hit)),
        worst_ulp=_summary(ulps, np.max),
        median_ulp=_summary(ulps, np.median),
        worst_radii_off=_summary(radii, np.max),
        false_misses=int(np.count_nonzero(true_hit & ~reported_hit)),
        false_hits=int(np.count_nonzero((exact.sign < 0) & reported_hit)),
    )


def precision_study(distances: Iterable[float], count: int = 200, seed: int = 0, *,
                    dtypes: Sequence[DTypeLike] = (np.float64, np.float32),
                    impact: tuple[float, float] = (0.0, 1.2),
                    methods: Sequence[str] = tuple(METHODS)) -> list[Measurement]:
    """Measure every method at every distance/radius and in every type.

    The rays at one distance are the same for every method and type (seed + index of the
    distance); only their rounding to the type differs, and each type gets its own exact
    reference.
    """
    count = validate.count(count, "count", minimum=1, maximum=MAX_RAYS)
    seed = validate.count(seed, "seed", minimum=0)
    impact = _checked_impact(impact)
    if isinstance(distances, (str, bytes)) or not isinstance(distances, Iterable):
        raise TypeError(f"distances must be a list of distances/radius, not {distances!r}")
    distances = [validate.positive(distance, f"distances[{index}]", " (a distance/radius)")
                 for index, distance in enumerate(distances)]
    if isinstance(methods, str) or not isinstance(methods, Iterable):
        raise TypeError(f"methods must be a list of names from {', '.join(METHODS)}, not {methods!r}")
    methods = list(methods)
    for method in methods:
        if not isinstance(method, str) or method not in METHODS:
            raise ValueError(f"methods: each must be one of {', '.join(METHODS)}, not {method!r}")
    dtypes = _checked_dtypes(dtypes)
    results = []
    for index, distance in enumerate(distances):
        rays = rays_at_distance(distance, count, seed + index, impact=impact)
        for dtype in dtypes:
            rounded = rays.astype(dtype)
            exact = exact_roots(rounded)
            for method in methods:
                results.append(measure(method, rounded, exact, distance))
    return results


def _checked_dtypes(dtypes) -> list[np.dtype]:
    if isinstance(dtypes, str) or not isinstance(dtypes, Iterable):
        dtypes = [dtypes]
    checked = []
    for dtype in dtypes:
        try:
            working = np.dtype(dtype)
        except TypeError:
            working = None
        if working not in _WORKING_TYPES:
            raise ValueError(f"dtypes: each must be np.float64 or np.float32, not {dtype!r}")
        checked.append(working)
    return checked


def format_table(results: Iterable[Measurement]) -> str:
    """The measurements as a text table, two significant digits.

    Columns: the worst and the median error of t in ulps; "radii off", the *worst* hit
    point's distance from the sphere in radii (not a median); the true hits reported as
    misses (of all true hits) and the true misses reported as hits.
    """
    results = _checked_measurements(results)
    lines = [f"{'dist/r':>7} {'type':>7}  {'method':<17}{'worst ulp':>10}{'median':>9}"
             f"{'radii off':>10}{'false misses':>14}{'false hits':>11}"]
    for m in results:
        lines.append(f"{m.distance_over_radius:7.0e} {m.dtype:>7}  {m.method:<17}{m.worst_ulp:10.2g}"
                     f"{m.median_ulp:9.2g}{m.worst_radii_off:10.2g}{m.false_misses:>8} of {m.hits:<4}"
                     f"{m.false_hits:>8}")
    return "\n".join(lines)


def plot_study(results: Sequence[Measurement], figsize: tuple[float, float] = (11.0, 3.6), dpi: int = 100):
    """Three panels against distance/radius: worst ulp, radii off the surface, false misses.

    One colour and marker per method (:func:`course.plot_style.line_look`); solid lines
    float64, dashed float32. The slide formula is drawn
    wide and pale under the stable quadratic, so that both show where they coincide. The
    legend runs under the three panels. Returns the matplotlib figure.
    """
    results = _checked_measurements(results)
    size = validate.real_array(figsize, "figsize", "a pair (width, height) in inches")
    if size.shape != (2,):
        raise ValueError(f"figsize has shape {size.shape}; give (width, height) in inches")
    width, height = (validate.positive(value, "figsize", " (width and height in inches)")
                     for value in size)
    dots = validate.positive(dpi, "dpi", " (dots per inch)")
    if width * dots * height * dots > validate.MAX_IMAGE_PIXELS:
        raise ValueError(f"figsize × dpi = {width * dots:.0f} × {height * dots:.0f} pixels is larger "
                         f"than the limit of {validate.MAX_IMAGE_PIXELS:,} pixels; draw it smaller")
    figsize, dpi = (width, height), dots

    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    figure, axes = plt.subplots(1, 3, figsize=figsize, dpi=dpi, layout="constrained")
    panels = [("worst error of t (ulp)", lambda m: m.worst_ulp, "log"),
              ("hit point off the surface (radii)", lambda m: m.worst_radii_off, "log"),
              ("true hits reported as misses", lambda m: m.false_misses / max(m.hits, 1), "linear")]
    from course.plot_style import line_look

    # The workbook's colour-blind-safe colours, and a marker of its own per method, so
    # that the methods differ under protanopia and in grey as well.
    slide, stable, gems = line_look(1), line_look(2), line_look(0)
    looks = {"slide formula": dict(color=slide.color, marker=slide.marker, linewidth=5,
                                   alpha=0.35),
             "stable quadratic": dict(color=stable.color, marker=stable.marker, linewidth=1.5),
             "Ray Tracing Gems": dict(color=gems.color, marker=gems.marker, linewidth=1.5)}
    styles = {"float64": "-", "float32": "--"}
    for axis, (title, value, scale) in zip(axes, panels):
        for method in METHODS:
            for dtype, style in styles.items():
                rows = [m for m in results if m.method == method and m.dtype == dtype]
                if rows:
                    axis.plot([m.distance_over_radius for m in rows], [value(m) for m in rows],
                              style, markersize=3, **looks[method])
        axis.set_xscale("log")
        axis.set_yscale(scale)
        axis.set_xlabel("distance / radius")
        axis.set_title(title, fontsize=10)
        axis.grid(True, which="major", alpha=0.3)
    axes[2].yaxis.set_major_formatter(plt.FuncFormatter(lambda y, _: f"{y:.0%}"))
    handles = [Line2D([], [], **looks[method], label=method) for method in METHODS]
    handles += [Line2D([], [], color="grey", linestyle=style, label=dtype) for dtype, style in styles.items()]
    # One legend for the three panels, under them at the size of the axis labels: inside
    # a panel, at a small size, it was hard to read and covered the curves.
    figure.legend(handles=handles, loc="outside lower center", ncols=len(handles),
                  fontsize=10, handlelength=3, frameon=False)
    return figure
