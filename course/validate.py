"""The one home of the workbook's input checks: NumPy only, public, used by every module.

Every notebook meets it through :mod:`course.numeric` and :mod:`course.figures`; the
traps shown as printed errors in notebooks 01, 03, 05 and 07 are its messages.

Every public function of :mod:`course.numeric`, :mod:`course.figures`,
:mod:`course.raytrace` and :mod:`course.interactive` checks its arguments here, so
that bad input is answered the same way everywhere: a :class:`ValueError` (a
:class:`TypeError` for an argument of the wrong kind, such as ``Sphere(r=None)``)
whose message names the argument in the lecture's words, never a raw NumPy or
Python message, a silently dropped imaginary part or a wrong number.

The checks reject, for every kind of input: strings, ``None``, complex numbers, wrong
shapes (``(0, 3)``, ``(2,)``, ``(3, 3, 3)`` for a point), NaN and inf; and the
degenerate geometry of each kind (a zero direction, a plane with (A, B, C) = 0, a
radius ≤ 0).

Many inputs come as "one or many": a point of shape ``(3,)`` or points of shape
``(N, 3)``, a number or an ``(N,)`` array. Their checks return :class:`Rows`, the
(N, …) array with a flag saying whether the input was single, and one verb,
:meth:`Rows.broadcast`, that gives the rows for a common count.

Layer 1 of the package: it imports only NumPy, so
:mod:`course.numeric` and everything above can use it.

Examples
--------
>>> P = points([1.0, 2.0, 3.0], "P")
>>> P.single, P.values.shape, P.broadcast(2).tolist()
(True, (1, 3), [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
>>> point("a", "camera")
Traceback (most recent call last):
...
ValueError: camera must be a point (x, y, z), not 'a'
"""

from __future__ import annotations

import numbers
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Rows",
    "SAFE_LOW",
    "SAFE_HIGH",
    "MAX_IMAGE_PIXELS",
    "real_array",
    "point",
    "points",
    "direction",
    "directions",
    "unit_rows",
    "plane_coefficients",
    "sphere",
    "angles",
    "scalar",
    "scalars",
    "finite",
    "positive",
    "non_negative",
    "colour",
    "fraction",
    "count",
    "image_size",
    "instance",
    "common_count",
    "first_bad_row",
    "row_dot",
    "row_lengths",
    "safe_rows",
]

#: |x| between these: x² neither overflows nor underflows in float64 (2⁻⁵⁰⁰ and 2⁵⁰⁰).
SAFE_LOW = 2.0 ** -500
SAFE_HIGH = 2.0 ** 500

#: The largest image :func:`image_size` accepts: 2²⁴ pixels (4096 × 4096, twice 4K UHD).
#: A rendered image takes 24 bytes a pixel (400 MB at the limit) and the per-pixel
#: results of a trace 64 bytes (1.1 GB); beyond that a laptop runs out of memory.
MAX_IMAGE_PIXELS = 1 << 24


class Rows(NamedTuple):
    """A checked "one or many" input: its rows, and whether it was a single value.

    Attributes
    ----------
    values : (N, 3) or (N,) float
        One row per point, direction or number; a single input is one row.
    single : bool
        True when the input was one point ``(3,)`` or one number (shape ``()``).

    It unpacks like the pair it replaces: ``values, single = points(P, "P")``.
    """

    values: NDArray[np.float64]
    single: bool

    @property
    def count(self) -> int:
        """N, the number of rows."""
        return len(self.values)

    def broadcast(self, count: int) -> NDArray[np.float64]:
        """The rows for ``count`` rows: a single input repeated (a read-only view), else as is."""
        if self.single:
            return np.broadcast_to(self.values[0], (count,) + self.values.shape[1:])
        return self.values


# --------------------------------------------------------------------------------------
# Numbers in, floats out
# --------------------------------------------------------------------------------------


def real_array(value: Any, name: str, what: str) -> NDArray[np.float64]:
    """``value`` as a float array, refusing what is not real numbers.

    Strings (also "1.5", which NumPy would read as a number), ``None``, complex numbers
    (NumPy would drop the imaginary part with only a warning), ragged nestings, True and
    False (NumPy would read them as 1 and 0), masked arrays (NumPy would use the hidden
    values under the mask) and numbers too large for a float (an integer or a Fraction
    beyond 1.8·10³⁰⁸) are refused with a :class:`ValueError` that says what ``name``
    should be.
    """
    def refusal() -> str:
        # Built only when refusing: the repr of a large array costs more than the checks.
        return f"{name} must be {what}, not {_brief(value)}"

    if value is None or isinstance(value, (str, bytes)):
        raise ValueError(refusal())
    if _holds(value, (bool, np.bool_)):
        raise ValueError(f"{refusal()}: True and False are not numbers here")
    if _holds(value, np.ma.MaskedArray):
        raise ValueError(
            f"{name} is a masked array; its hidden (masked) values would be used as numbers. "
            f"Give {what} as a plain array: drop the masked entries (.compressed()) or "
            "fill them with the values you mean (.filled(value))"
        )
    try:
        array = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(refusal()) from None
    except Exception as error:  # noqa: BLE001 - the caller's object raised while being read
        raise ValueError(f"{refusal()}: reading it as numbers raised "
                         f"{type(error).__name__}: {error}") from None
    kind = array.dtype.kind
    if kind in "iuf":
        return array.astype(float, copy=False)
    if kind == "b":
        raise ValueError(f"{refusal()}: True and False are not numbers here")
    if kind == "c":
        raise ValueError(f"{name} is complex ({_brief(value)}); it must be {what} of real numbers")
    if kind == "O":
        try:
            converted = [_real_number(item) for item in array.ravel()]
        except OverflowError:
            raise ValueError(
                f"{name} holds a number too large for a float (beyond ±1.8·10³⁰⁸); "
                f"{name} must be {what} within float64's range: scale it down"
            ) from None
        except (TypeError, ValueError):
            raise ValueError(refusal()) from None
        return np.array(converted, dtype=float).reshape(array.shape)
    raise ValueError(refusal())


#: How many items of a nested list or tuple :func:`_holds` looks at: enough for any
#: hand-typed input, and a bound on the time spent on a huge list (NumPy reads it anyway).
_ITEMS_LOOKED_AT = 1 << 16


def _holds(value: Any, kind: type | tuple[type, ...]) -> bool:
    """True when value is a ``kind``, or a list or tuple with a ``kind`` among its items."""
    if isinstance(value, kind):
        return True
    if not isinstance(value, (list, tuple)):
        return False
    waiting, looked_at = [value], 0
    while waiting and looked_at < _ITEMS_LOOKED_AT:
        for item in waiting.pop():
            looked_at += 1
            if isinstance(item, kind):
                return True
            if isinstance(item, (list, tuple)):
                waiting.append(item)
    return False


#: The longest repr of a value that a message quotes; beyond it the repr is cut with "…".
_BRIEF_LENGTH = 80


def _brief(value: Any) -> str:
    """repr(value) on one line, at most :data:`_BRIEF_LENGTH` characters (messages are one line)."""
    try:
        text = " ".join(repr(value).split())
    except Exception:  # noqa: BLE001 - a hostile __repr__ must not replace the refusal
        text = f"<{type(value).__name__} object>"
    return text if len(text) <= _BRIEF_LENGTH else text[:_BRIEF_LENGTH - 1] + "…"


def _real_number(item: Any) -> float:
    # float() refuses None, Python's complex and a SymPy number with an imaginary part,
    # but reads strings and bools and drops the imaginary part of a NumPy complex:
    # refuse those first.
    if isinstance(item, (str, bytes, bool, np.bool_, np.complexfloating)):
        raise TypeError(item)
    return float(item)


def _finite_or_refuse(array: NDArray[np.float64], name: str, what: str = "every coordinate") -> None:
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or inf; {what} must be a finite number")


# --------------------------------------------------------------------------------------
# Points and directions
# --------------------------------------------------------------------------------------


def points(X: ArrayLike, name: str, what: str = "a point") -> Rows:
    """One point ``(3,)`` or many ``(N, 3)``, N ≥ 1, finite: the rows and whether it was one.

    Raises
    ------
    ValueError
        "P has shape (2,); a point needs 3 coordinates (x, y, z): …", and for strings,
        None, complex numbers, no rows at all, NaN or inf.
    """
    array = real_array(X, name, f"{what} (x, y, z) or an (N, 3) array")
    if array.shape == (3,):
        single = True
        array = array.reshape(1, 3)
    elif array.ndim == 2 and array.shape[1] == 3 and array.shape[0] > 0:
        single = False
    elif array.ndim == 2 and array.shape[1] == 3:
        raise ValueError(f"{name} has shape {array.shape}: it is empty; give {what} (x, y, z) "
                         "or an (N, 3) array with N ≥ 1")
    else:
        raise ValueError(
            f"{name} has shape {array.shape}; {what} needs 3 coordinates (x, y, z): "
            "give shape (3,) for one or (N, 3) for many"
        )
    _finite_or_refuse(array, name)
    return Rows(array, single)


def point(X: ArrayLike, name: str, what: str = "a point") -> NDArray[np.float64]:
    """Exactly one finite point (x, y, z), shape ``(3,)``.

    >>> point((1, 2, 3), "E").tolist()
    [1.0, 2.0, 3.0]
    """
    array = real_array(X, name, f"{what} (x, y, z)")
    if array.shape != (3,):
        raise ValueError(f"{name} has shape {array.shape}; {what} needs 3 coordinates (x, y, z), shape (3,)")
    _finite_or_refuse(array, name)
    return array


def row_dot(X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Row-wise dot products of two (N, 3) arrays (einsum: no (N, 3) temporary)."""
    return np.einsum("ij,ij->i", X, Y)


def row_lengths(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """|row| for every row, without overflow or underflow in the squares."""
    largest = np.max(np.abs(array), axis=1)
    safe = np.where(largest > 0, largest, 1.0)
    scaled = array / safe[:, None]
    return safe * np.sqrt(np.einsum("ij,ij->i", scaled, scaled))


def safe_rows(array: NDArray[np.float64]) -> NDArray[np.float64]:
    """array, with rows whose |row|² would overflow or underflow divided by their largest entry."""
    largest = np.max(np.abs(array), axis=1)
    unsafe = (largest > 0) & ~((largest >= SAFE_LOW) & (largest <= SAFE_HIGH))
    if not np.any(unsafe):
        return array
    array = array.copy()
    array[unsafe] /= largest[unsafe, None]
    return array


def unit_rows(array: NDArray[np.float64], name: str, single: bool,
              first_row: int = 0) -> NDArray[np.float64]:
    """u/|u| for every row of a checked (N, 3) array; ``first_row`` numbers rows in messages.

    Raises
    ------
    ValueError
        For a zero row: a direction needs a non-zero length.
    """
    lengths = np.sqrt(row_dot(array, array))
    # The direction of u is that of k·u: rescale the rare rows whose |u|² left the float
    # range (checked on the lengths, which is cheaper than scanning every row first).
    if not np.all((lengths >= SAFE_LOW) & (lengths <= SAFE_HIGH)):
        array = safe_rows(array)
        lengths = np.sqrt(row_dot(array, array))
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


def directions(u: ArrayLike, name: str) -> Rows:
    """Unit directions û = u/|u|, one ``(3,)`` or many ``(N, 3)``; a zero direction is refused."""
    checked = points(u, name, what="a direction")
    return Rows(unit_rows(checked.values, name, checked.single), checked.single)


def direction(u: ArrayLike, name: str) -> NDArray[np.float64]:
    """One unit direction û = u/|u|, shape ``(3,)``.

    >>> direction([0, 0, 2], "v").tolist()
    [0.0, 0.0, 1.0]
    """
    array = point(u, name, what="a direction")
    return unit_rows(array.reshape(1, 3), name, True)[0]


# --------------------------------------------------------------------------------------
# Planes, spheres, angles
# --------------------------------------------------------------------------------------


def plane_coefficients(plane: Any, name: str = "plane") -> tuple[float, float, float, float]:
    """The four checked coefficients (A, B, C, D) of the plane A·x + B·y + C·z + D = 0.

    (k·A, k·B, k·C, k·D) is the same plane for every k ≠ 0, so coefficients whose squares
    would overflow or underflow are divided by the largest of |A|, |B|, |C|; otherwise they
    are returned unchanged. :func:`course.numeric.as_plane` wraps them in a ``Plane``.

    Raises
    ------
    ValueError
        When there are not exactly four finite real coefficients, when A = B = C = 0 (no
        normal: not a plane), or when the plane is so far from the origin
        (|D|/|(A, B, C)| beyond float64) that no point of it can be represented.

    Examples
    --------
    The plane z = 10¹⁵ is a plane like any other:

    >>> plane_coefficients((0, 0, 1, -1e15))
    (0.0, 0.0, 1.0, -1000000000000000.0)
    """
    coefficients = real_array(plane, name, "the four numbers (A, B, C, D) of A·x + B·y + C·z + D = 0")
    if coefficients.shape != (4,):
        described = (f"{coefficients.size} coefficients" if coefficients.ndim == 1
                     else f"shape {coefficients.shape}")
        raise ValueError(
            f"{name} has {described}; a plane A·x + B·y + C·z + D = 0 needs exactly "
            "four: (A, B, C, D)"
        )
    _finite_or_refuse(coefficients, name, "each of A, B, C and D")
    largest_normal = float(np.max(np.abs(coefficients[:3])))
    if largest_normal == 0.0:
        raise ValueError(
            f"{name}: the plane A·x + B·y + C·z + D = 0 needs (A, B, C) ≠ (0, 0, 0); "
            "with A = B = C = 0 it has no normal and is not a plane"
        )
    largest = max(largest_normal, abs(float(coefficients[3])))
    if not (SAFE_LOW <= largest_normal and largest <= SAFE_HIGH):
        # Bring the normal to size 1, so that n·n and n·P neither overflow nor underflow.
        with np.errstate(over="ignore"):
            coefficients = coefficients / largest_normal
        if not np.isfinite(coefficients[3]):
            raise ValueError(
                f"{name}: the plane A·x + B·y + C·z + D = 0 is |D|/|(A, B, C)| > 10³⁰⁸ from "
                "the origin, beyond what float64 can represent; no point of it can be computed"
            )
    return tuple(float(c) for c in coefficients)  # type: ignore[return-value]


def sphere(centre: ArrayLike, r: Any, centre_name: str = "centre",
           radius_name: str = "r") -> tuple[NDArray[np.float64], float]:
    """One sphere: its centre (h, k, l), shape ``(3,)``, and its radius r > 0.

    >>> centre, r = sphere((0, 0, 0), 2)
    >>> centre.tolist(), r
    ([0.0, 0.0, 0.0], 2.0)
    """
    centre_point = real_array(centre, centre_name, "the centre (h, k, l)")
    if centre_point.ndim == 2 and centre_point.shape[1] == 3:
        raise ValueError(f"{centre_name} must be one point (h, k, l) of shape (3,), "
                         f"not {centre_point.shape[0]} of them")
    centre_point = point(centre_point, centre_name, what="the centre (h, k, l)")
    radius_array = real_array(r, radius_name, "one number, the radius")
    if radius_array.ndim != 0:
        raise ValueError(f"{radius_name} must be one number, the radius, not an array of shape {radius_array.shape}")
    radius = float(radius_array)
    if not np.isfinite(radius) or radius <= 0:
        where = "" if radius_name == "r" else f"{radius_name}: "
        raise ValueError(f"{where}the radius r must be a finite positive number, got {radius!r}")
    return centre_point, radius


def angles(theta: ArrayLike, phi: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """θ and φ (radians), finite, broadcast to one shape."""
    thetas = real_array(theta, "θ", "an angle in radians (a number or an array)")
    phis = real_array(phi, "φ", "an angle in radians (a number or an array)")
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


# --------------------------------------------------------------------------------------
# Numbers
# --------------------------------------------------------------------------------------


def _sign_checks(array: NDArray[np.float64], name: str, positive: bool, non_negative: bool,
                 meaning: str | tuple[str, str]) -> None:
    what, hint = (meaning, "") if isinstance(meaning, str) else meaning
    hint = f"; {hint}" if hint else ""
    if positive and np.any(array <= 0):
        raise ValueError(f"{name} must be positive{what}, got {array[array <= 0][0]:g}{hint}")
    if non_negative and np.any(array < 0):
        raise ValueError(f"{name} must be ≥ 0{what}, got {array[array < 0][0]:g}{hint}")


def scalars(value: ArrayLike, name: str, *, positive: bool = False,
            non_negative: bool = False, meaning: str | tuple[str, str] = "") -> Rows:
    """A number or an ``(N,)`` array of finite numbers, N ≥ 1, as :class:`Rows`.

    ``meaning`` is added to a sign refusal, e.g. ``" (it is a length)"``, or is a pair
    (that, a hint) whose hint follows the refusal.
    """
    array = real_array(value, name, "a number or an (N,) array of numbers")
    if array.ndim == 0:
        single = True
        array = array.reshape(1)
    elif array.ndim == 1 and array.size > 0:
        single = False
    elif array.ndim == 1:
        raise ValueError(f"{name} is empty; give a number or an (N,) array with N ≥ 1")
    else:
        raise ValueError(f"{name} has shape {array.shape}; give a number or an (N,) array")
    _finite_or_refuse(array, name, "it")
    _sign_checks(array, name, positive, non_negative, meaning)
    return Rows(array, single)


def scalar(value: Any, name: str, *, positive: bool = False, non_negative: bool = False,
           meaning: str = "") -> float:
    """One finite real number (not a bool, a string or None) as a float.

    >>> scalar(2, "r", positive=True)
    2.0
    """
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a number, not {value!r}: True and False are not numbers here")
    array = real_array(value, name, "a number")
    if array.ndim != 0:
        raise ValueError(f"{name} must be one number, not an array of shape {array.shape}")
    number = float(array)
    if not np.isfinite(number):
        raise ValueError(f"{name} is {number!r}; it must be a finite number")
    _sign_checks(np.array([number]), name, positive, non_negative, meaning)
    return number


def finite(value: Any, name: str) -> float:
    """One finite number."""
    return scalar(value, name)


def positive(value: Any, name: str, meaning: str = "") -> float:
    """One finite number > 0."""
    return scalar(value, name, positive=True, meaning=meaning)


def non_negative(value: Any, name: str, meaning: str = "") -> float:
    """One finite number ≥ 0."""
    return scalar(value, name, non_negative=True, meaning=meaning)


def fraction(value: Any, name: str) -> float:
    """One number in [0, 1], such as a mirror's share of the light.

    >>> fraction(0.25, "mirror")
    0.25
    """
    number = scalar(value, name)
    if not 0.0 <= number <= 1.0:
        raise ValueError(f"{name} must be between 0 and 1, got {number!r}")
    return number


def colour(value: Any, name: str) -> NDArray[np.float64]:
    """A colour (red, green, blue), each in [0, 1], shape ``(3,)``."""
    rgb = real_array(value, name, "a colour (red, green, blue)")
    if rgb.shape != (3,):
        raise ValueError(f"{name} has shape {rgb.shape}; a colour (red, green, blue) needs 3 numbers")
    _finite_or_refuse(rgb, name, "each of red, green, blue")
    if np.any(rgb < 0) or np.any(rgb > 1):
        raise ValueError(f"{name} = {tuple(rgb.tolist())}; each of red, green, blue must be in [0, 1]")
    return rgb


def count(value: Any, name: str, *, minimum: int = 0, maximum: int | None = None) -> int:
    """A whole number between ``minimum`` and ``maximum`` (bools refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} must be a whole number, got {_brief(value)}")
    number = int(value)
    if number < minimum or (maximum is not None and number > maximum):
        limit = f"between {minimum} and {maximum}" if maximum is not None else f"≥ {minimum}"
        raise ValueError(f"{name} must be {limit}, got {number}")
    return number


def image_size(width: Any, height: Any, max_pixels: int = MAX_IMAGE_PIXELS) -> tuple[int, int]:
    """An image size in whole pixels, each ≥ 1, at most ``max_pixels`` in all.

    Raises
    ------
    ValueError
        "the image width must be a whole number of pixels ≥ 1 …", or, above the limit,
        a message that states the limit (:data:`MAX_IMAGE_PIXELS`).

    >>> image_size(640, 360)
    (640, 360)
    """
    for name, value in (("width", width), ("height", height)):
        if (isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, np.integer))
                or value < 1):
            raise ValueError(f"the image {name} must be a whole number of pixels ≥ 1, got {_brief(value)}")
    pixels = int(width) * int(height)
    if pixels > max_pixels:
        raise ValueError(
            f"an image of {int(width)} × {int(height)} = {pixels:,} pixels is larger than the "
            f"limit of {max_pixels:,} pixels (4096 × 4096); render a smaller image"
        )
    return int(width), int(height)


def instance(value: Any, kind: type | tuple[type, ...], name: str, what: str) -> Any:
    """``value`` itself when it is a ``kind``; else a :class:`TypeError` naming ``name``."""
    if not isinstance(value, kind):
        raise TypeError(f"{name} must be {what}, not {_brief(value)}")
    return value


# --------------------------------------------------------------------------------------
# Several "one or many" inputs together
# --------------------------------------------------------------------------------------


def common_count(**inputs: Rows) -> tuple[int, bool]:
    """The shared N of several checked inputs, and whether every input was single.

    >>> common_count(P=points([[0, 0, 0], [1, 1, 1]], "P"), l=scalars(2.0, "l"))
    (2, False)
    """
    counts = {name: len(rows[0]) for name, rows in inputs.items() if not rows[1]}
    if len(set(counts.values())) > 1:
        listed = ", ".join(f"{name} has {count}" for name, count in counts.items())
        raise ValueError(f"the inputs disagree on how many there are: {listed}")
    all_single = not counts
    return (next(iter(counts.values())) if counts else 1), all_single


def first_bad_row(mask: NDArray[np.bool_], single: bool) -> str:
    """" (row k)" for the first True row of ``mask``, or "" for a single input."""
    return "" if single else f" (row {int(np.flatnonzero(mask)[0])})"

