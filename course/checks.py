"""Self-checking exercises: each check says ✓ with a reason, or ✗ with what is wrong and a hint.

Used in the exercise notebooks ``notebooks/exercises/{student,solutions}/01–05``.

Every check takes the student's answer first and the exercise's given data after it,
computes the expected answer with :mod:`course.numeric` or :mod:`course.symbolic`
(one implementation of each formula), and returns a :class:`Feedback`, which a
notebook displays as one line of text. A check never raises because of what the
student passes: an unusable answer, or a student function that raises, loops or
calls ``exit()``, becomes ✗ feedback that says so. An unanswered placeholder ``...``
gives "not answered yet". A bug in a check itself is reported as an "internal error
in the check checks.<name>", never blamed on the answer or on the given data.

One exercise, one cell
----------------------
A verdict depends only on the exercise's own data, whatever order the cells were
run in (Run All, going back to an earlier exercise, ...). The exercise notebooks get
this by binding everything to the exercise itself:

* one code cell per exercise holds its given data, the answer line and the check
  call, e.g. ::

      P, camera, screen = (2, 4, 4), (0, 0, 0), (0, 0, 1, -1)
      P1_in_front = [0.5, 1, 1]  ### SOLUTION
      checks.perspective_point(P1_in_front, P, camera, screen)

  so running the cell always judges the answer against the data shown above it;
  the data is visible in one obvious place, where a lecturer edits it;
* every answer has a name of its own within its set (``P1_in_front``,
  ``P1_behind``, ...), and function exercises define functions with distinct
  names. A grader that runs the whole notebook top to bottom and then its hidden
  tests (as the solution notebooks' ``hidden-tests`` cell does, with the given
  data written out) therefore finds each exercise's answer unambiguously;
* checks of a function take no data from the notebook: their hidden cases live
  here.

Kinds of answer
---------------
* a finite real number: ``int``, ``float``, :class:`fractions.Fraction`,
  :class:`decimal.Decimal`, a NumPy or SymPy number. Infinities, NaN and numbers
  too large for a float (``10**400``, ``sp.oo``, ``sp.Float('1e400')``), also inside
  a list, are "not a finite number";
* a point or vector: three numbers as a list, tuple, NumPy array or SymPy Matrix;
* a SymPy expression, compared by meaning on the exercise's domain (θ ∈ [0, π],
  l ≥ 0, ...): the difference with the expected expression is evaluated at seeded
  random points (and, if that is inconclusive, simplified), never by its printed
  form; a symbol the student made with the same name as one of
  :mod:`course.symbolic` (e.g. their own ``sp.Symbol("l")``) counts as that symbol;
* ``None`` where the exercise asks "or None if there is nothing to see";
* a function, run on hidden cases listed in this module (edge cases, both
  orientations of every plane, ...) plus randomised cases drawn on every check
  from a fixed-seed generator. Each call gets fresh copies of its arguments, and
  each case runs under a time limit of :data:`TIME_LIMIT` seconds.

The time limit
--------------
The student's function runs in a daemon thread that the check waits for in short
slices (so Ctrl-C, "interrupt the kernel", still stops a check on every OS) up to
:data:`TIME_LIMIT` seconds per case. Past it the verdict is ✗ "your function took
longer than 2 s on …", and the thread is asked to stop by an asynchronous
exception (it ends an endless Python loop; a ``time.sleep`` or a long NumPy call ends
on its own, in the background). A thread, not a process or ``SIGALRM``: a function
defined in a notebook cannot be sent to another process on Windows or macOS (spawn
start method), and ``SIGALRM`` exists only on Unix and only in the main thread. The
limit is read from the environment variable ``COURSE_CHECK_TIME_LIMIT`` (seconds)
when the module is imported, and tests may set :data:`TIME_LIMIT` directly.

Each check knows the traps of its exercise: plausible wrong answers (computed from
the same given data) with a hint in the lecture's words. An answer that matches a
trap gets that hint; any other wrong answer gets a description of what is wrong
with it (not on the plane, not on the sphere, not linear in l, ...). A hint points
to the reason and the next step; only the ✓ message states the answer.

Example
-------
>>> distance_to_plane(19 / 3, P=(4, 5, 6), plane=(2, 1, 2, -6))
✓ a = 6.33333 is the distance from P to the plane (v̂ is the unit normal).
>>> distance_to_plane(19, P=(4, 5, 6), plane=(2, 1, 2, -6)).passed
False
>>> distance_to_plane(..., P=(4, 5, 6), plane=(2, 1, 2, -6))
… not answered yet: replace the ... with your answer and run the cell again.
"""

from __future__ import annotations

import builtins
import contextlib
import copy
import ctypes
import decimal
import fractions
import functools
import html
import inspect
import math
import numbers
import os
import threading
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sp

from course import numeric
from course import symbolic as sym

__all__ = [
    "Feedback", "TIME_LIMIT",
    # 01 a point onto a plane
    "distance_to_plane", "sign_rule", "foot_of_perpendicular", "a_expression",
    "project_point_function",
    # 02 a segment onto a plane
    "orthogonal_image_length", "orthogonal_t_of_l", "image_length_function",
    # 03 perspective
    "perspective_point", "perspective_t_of_l", "perspective_image_length",
    "perspective_point_function",
    # 04 the sphere and spherical coordinates
    "sphere_point", "outward_normal", "spherical_basis_vector", "tangent_plane",
    "sphere_point_function",
    # 05 ray–sphere
    "quadratic_coefficients", "visible_distance", "visible_distance_function",
    # for graders
    "Case", "FUNCTION_CHECKS", "cases_replaced", "RELATIVE",
]

#: Relative tolerance for numbers and points: tight enough that a rounded 6.33 for
#: 19/3 is caught (and told to use more digits), loose enough for float arithmetic.
RELATIVE = 1e-6
#: Relative distance within which a wrong number is reported as "close".
CLOSE = 1e-2


def _time_limit_from_environment(default: float = 2.0) -> float:
    try:
        value = float(os.environ.get("COURSE_CHECK_TIME_LIMIT", default))
    except ValueError:
        return default
    return value if math.isfinite(value) and value > 0 else default


#: Seconds a student's function may take on one hidden case (about 2 s; see "The time
#: limit" above). Generous: every correct function in the exercises takes well under 1 ms.
TIME_LIMIT = _time_limit_from_environment()


# --------------------------------------------------------------------------------------
# Feedback
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Feedback:
    """The outcome of a check: ``status`` is "correct", "wrong", "unanswered" or "error".

    Displayed (text/plain and HTML) as one line: ✓ or ✗ and the message,
    "… not answered yet", or "⚠ internal error in the check …" (a bug in the
    workbook, not in the answer). The text is deterministic so that stored
    notebook outputs compare equal on every run.
    """

    status: str
    message: str

    @property
    def passed(self) -> bool:
        """True only for a correct answer."""
        return self.status == "correct"

    @property
    def symbol(self) -> str:
        return {"correct": "✓", "wrong": "✗", "unanswered": "…", "error": "⚠"}[self.status]

    def __repr__(self) -> str:
        return f"{self.symbol} {self.message}"

    def _repr_html_(self) -> str:
        colour = {"correct": "#1a7f37", "wrong": "#cf222e", "unanswered": "#6e7781",
                  "error": "#9a6700"}[self.status]
        return (f'<div style="color: {colour}; font-family: sans-serif;">'
                f"<b>{self.symbol}</b> {html.escape(self.message)}</div>")


def _correct(message: str) -> Feedback:
    return Feedback("correct", message)


def _wrong(message: str) -> Feedback:
    return Feedback("wrong", message)


NOT_ANSWERED = Feedback(
    "unanswered", "not answered yet: replace the ... with your answer and run the cell again.")
NOT_WRITTEN = Feedback(
    "unanswered", "not answered yet: your function returns nothing (None) for every case; "
    "replace the ... in its body with your code and run the cell again.")


class _GivenDataError(Exception):
    """The exercise's given data (not the answer) cannot be used."""


#: How each name of given data is checked before a check runs.
_POINT_NAMES = {"P", "camera", "E", "centre", "X"}
_DIRECTION_NAMES = {"u", "v"}
_PLANE_NAMES = {"plane", "screen"}


def _check_given(name: str, value: Any) -> None:
    """Refuse given data that no exercise could have, in the lecture's words."""
    try:
        if name in _PLANE_NAMES:
            numeric.as_plane(value, name)
        elif name in _POINT_NAMES or name in _DIRECTION_NAMES:
            coordinates = np.asarray(value, dtype=float)
            if coordinates.shape != (3,):
                raise ValueError(f"{name} has shape {coordinates.shape}; it needs 3 coordinates (x, y, z)")
            if not np.all(np.isfinite(coordinates)):
                raise ValueError(f"{name} contains a number that is not finite")
            if name in _DIRECTION_NAMES and not np.any(coordinates):
                raise ValueError(f"the direction {name} is the zero vector")
        elif name in ("l", "r", "theta", "phi"):
            number = float(value)
            if not math.isfinite(number):
                raise ValueError(f"{name} is not a finite number")
            if name == "r" and number <= 0:
                raise ValueError("the radius r must be positive")
            if name == "l" and number < 0:
                raise ValueError("the length l must be ≥ 0")
    except (ValueError, TypeError, OverflowError) as problem:
        raise _GivenDataError(f"{problem}") from None


def _raised_by_numeric(problem: BaseException) -> bool:
    """True when the course's formulas refused the data: a ValueError or TypeError raised
    inside the course package (numeric and the modules it validates with), not in this module."""
    if not isinstance(problem, (ValueError, TypeError)):
        return False
    frames = traceback.extract_tb(problem.__traceback__)
    if not frames:
        return False
    package = Path(numeric.__file__).resolve().parent
    innermost = Path(frames[-1].filename).resolve()
    return innermost.parent == package and innermost.name != Path(__file__).name


def _exercise(check: Callable[..., Feedback]) -> Callable[..., Feedback]:
    """Make a check safe to call with anything.

    An unanswered ``...`` is reported before any work is done (the student notebook
    stays fast). Given data that no exercise could have (P of two numbers, a plane
    (0, 0, 0, 1), ...), or that :mod:`course.numeric` refuses, is reported as ✗ "the
    exercise's given data cannot be used". Any other exception is a bug in the check
    and is reported as an internal error naming the check. KeyboardInterrupt (Ctrl-C)
    passes through.
    """
    parameters = list(inspect.signature(check).parameters)[1:]

    @functools.wraps(check)
    def safe_check(answer: Any, *given: Any, **named: Any) -> Feedback:
        if answer is Ellipsis or any(value is Ellipsis for value in (*given, *named.values())):
            return NOT_ANSWERED
        try:
            bound = dict(zip(parameters, given)) | named
            for name, value in bound.items():
                _check_given(name, value)
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                return check(answer, *given, **named)
        except _GivenDataError as problem:
            return _given_data_problem(problem)
        except Exception as problem:
            if _raised_by_numeric(problem):
                return _given_data_problem(problem)
            return Feedback("error", f"internal error in the check checks.{check.__name__}: "
                                     f"{type(problem).__name__}: {problem}. This is a bug in the "
                                     "workbook, not in your answer; please tell your lecturer.")
    return safe_check


def _given_data_problem(problem: BaseException) -> Feedback:
    return _wrong(f"the exercise's given data cannot be used: {problem}. This check judges the "
                  "data written in its own cell; restore the data as given and run the cell again.")


class _Unusable(Exception):
    """The answer cannot be read as the kind of answer the exercise asks for."""


# --------------------------------------------------------------------------------------
# Reading answers
# --------------------------------------------------------------------------------------


def _describe(value: Any) -> str:
    """A short, deterministic description of a value (no memory addresses)."""
    if isinstance(value, str):
        return f"the text {value!r}"
    if callable(value):
        return "a function"
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape}"
    if isinstance(value, (list, tuple)):
        return f"a {type(value).__name__} of {len(value)} items"
    return f"a {type(value).__name__}"


_NON_FINITE = (sp.oo, -sp.oo, sp.zoo, sp.nan)


def _not_finite(what: str, shown: str) -> _Unusable:
    return _Unusable(f"{what} is {shown}, which is not a finite number (a division by zero, "
                     "or a number too large for a float?)")


def _to_float(value: Any, what: str) -> float:
    """A finite real float from any number type; ∞, NaN and overflow are refused."""
    if isinstance(value, (bool, np.bool_)):
        raise _Unusable(f"{what} should be a number, not {value}")
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.reshape(()).item() if value.dtype != object else value.reshape(-1)[0]
    if isinstance(value, sp.Basic):
        if not isinstance(value, sp.Expr):
            raise _Unusable(f"{what} should be a number, not {_describe(value)}")
        if value.free_symbols:
            raise _Unusable(f"{what} should be a number, but it contains the symbols "
                            f"{_symbol_names(value)}; substitute the given numbers")
        if value.has(*_NON_FINITE):
            raise _not_finite(what, sp.sstr(value))
        try:
            number = complex(sp.N(value, 20))
        except (TypeError, ValueError, OverflowError):
            raise _Unusable(f"{what} should be a number, not {value}") from None
        if not (math.isfinite(number.real) and math.isfinite(number.imag)):
            raise _not_finite(what, sp.sstr(sp.N(value, 6)))
        if abs(number.imag) > 1e-12 * max(1.0, abs(number.real)):
            raise _Unusable(f"{what} should be a real number, but it is {number:.6g}: "
                            "a square root of a negative number?")
        return float(number.real)
    if isinstance(value, (complex, np.complexfloating)):
        if value.imag != 0:
            raise _Unusable(f"{what} should be a real number, not the complex number {value}")
        value = value.real
    if isinstance(value, (numbers.Real, decimal.Decimal, np.integer, np.floating)):
        try:
            number = float(value)
        except OverflowError:
            raise _not_finite(what, f"a number with {len(str(abs(int(value))))} digits") from None
        except (TypeError, ValueError, ArithmeticError):
            raise _Unusable(f"{what} should be a number, not {_describe(value)}") from None
        if not math.isfinite(number):
            raise _not_finite(what, str(number) if not isinstance(value, numbers.Integral)
                              else f"a number with {len(str(abs(int(value))))} digits")
        return number
    raise _Unusable(f"{what} should be a number, not {_describe(value)}")


def _to_vector(value: Any, what: str, size: int = 3) -> np.ndarray:
    if isinstance(value, sp.MatrixBase):
        value = list(value)
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        example = "[x, y, z]" if size == 3 else "[A, B, C, D]"
        raise _Unusable(f"{what} should be {size} numbers, e.g. a list {example}, "
                        f"not {_describe(value)}")
    items = np.asarray(value, dtype=object).reshape(-1) if isinstance(value, np.ndarray) else list(value)
    if len(items) != size:
        raise _Unusable(f"{what} should have {size} numbers, but it has {len(items)}")
    return np.array([_to_float(item, f"a number of {what}") for item in items])


def _symbol_names(expression: sp.Basic) -> str:
    return ", ".join(sorted(str(s) for s in expression.free_symbols))


def _to_expression(value: Any, what: str, allowed: Sequence[sp.Symbol]) -> sp.Expr:
    """A SymPy expression in the allowed symbols; same-named symbols are identified."""
    by_name = {str(s): s for s in allowed}
    if isinstance(value, str):
        try:
            value = sp.sympify(value, locals=dict(by_name))
        except (sp.SympifyError, SyntaxError, TypeError, ValueError, AttributeError):
            raise _Unusable(f"{what}: SymPy cannot read the text {value!r}") from None
    if isinstance(value, (bool, np.bool_)) or value is None:
        raise _Unusable(f"{what} should be a SymPy expression, not {value}")
    if isinstance(value, (numbers.Real, decimal.Decimal, np.integer, np.floating)) \
            and not isinstance(value, sp.Basic):
        value = sp.Rational(value) if isinstance(value, fractions.Fraction) else sp.sympify(_to_float(value, what))
    if not isinstance(value, sp.Expr):
        raise _Unusable(f"{what} should be a SymPy expression, not {_describe(value)}")
    if value.has(*_NON_FINITE):
        raise _Unusable(f"{what} contains {', '.join(sp.sstr(s) for s in _NON_FINITE if value.has(s))}: "
                        "it is not a finite number")
    for number in value.atoms(sp.Number):
        try:
            too_large = not math.isfinite(float(number))
        except (OverflowError, TypeError, ValueError):
            too_large = True
        if too_large:
            raise _not_finite(f"a number in {what}", sp.sstr(sp.N(number, 6)))
    unknown = [s for s in value.free_symbols if str(s) not in by_name]
    if unknown:
        names = ", ".join(sorted(str(s) for s in unknown))
        allowed_names = ", ".join(str(s) for s in allowed)
        raise _Unusable(f"{what} contains {names}, which is not part of this exercise; "
                        f"use only {allowed_names}")
    return value.subs({s: by_name[str(s)] for s in value.free_symbols})


# --------------------------------------------------------------------------------------
# Comparing answers
# --------------------------------------------------------------------------------------


def _close(x: float, y: float, rtol: float = RELATIVE) -> bool:
    """Relatively close; never for a non-finite number (∞ ≤ ∞ must not pass)."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return False
    return abs(x - y) <= rtol * max(1.0, abs(x), abs(y))


def _same_number(x: float | None, y: float | None, rtol: float = RELATIVE) -> bool:
    if x is None or y is None:
        return x is None and y is None
    return _close(x, y, rtol)


def _same_point(X: np.ndarray | None, Y: np.ndarray | None, rtol: float = RELATIVE) -> bool:
    if X is None or Y is None:
        return X is None and Y is None
    X, Y = np.asarray(X, dtype=float), np.asarray(Y, dtype=float)
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Y))):
        return False
    scale = max(1.0, float(np.max(np.abs(X))), float(np.max(np.abs(Y))))
    return bool(np.all(np.abs(X - Y) <= rtol * scale))


#: Where the exercises' symbols live: θ is the polar angle, l a length; the other
#: symbols take either sign, so that an |a| is told apart from ±a.
_DOMAINS = {"theta": (0.05, math.pi - 0.05), "phi": (-math.pi, math.pi), "l": (0.3, 4.0)}


def _sample_points(symbols: Sequence[sp.Symbol], count: int = 8) -> list[dict]:
    """Seeded values for every symbol on the exercise's domain.

    θ ∈ (0, π) (the polar range, where |sin θ| = sin θ), φ ∈ (−π, π), l ∈ (0.3, 4);
    every other symbol 0.4 ≤ |value| ≤ 2.3 of either sign, away from 0 and from the
    simple poles of the expressions in the exercises.
    """
    rng = np.random.default_rng(20240419)
    points = []
    for _ in range(count):
        point = {}
        for s in symbols:
            if str(s) in _DOMAINS:
                low, high = _DOMAINS[str(s)]
                point[s] = sp.Float(float(rng.uniform(low, high)), 30)
            else:
                point[s] = sp.Float(float(rng.uniform(0.4, 2.3) * rng.choice([-1.0, 1.0])), 30)
        points.append(point)
    return points


def _same_expression(answer: sp.Expr, expected: sp.Expr, symbols: Sequence[sp.Symbol]) -> bool:
    """Equal by meaning on the domain: the difference vanishes at random points (or simplifies to 0)."""
    difference = answer - expected
    inconclusive = False
    for point in _sample_points(symbols):
        try:
            wanted = complex(expected.subs(point).evalf(30))
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            inconclusive = True
            continue
        if not (math.isfinite(wanted.real) and math.isfinite(wanted.imag)):
            inconclusive = True  # a pole of the expected expression: no verdict from this point
            continue
        scale = max(1.0, abs(wanted))
        try:
            value = complex(difference.subs(point).evalf(30))
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            inconclusive = True
            continue
        if not (math.isfinite(value.real) and math.isfinite(value.imag)):
            return False  # the answer is not finite where the expected expression is
        if abs(value) > 1e-12 * scale:
            return False
    if inconclusive:
        return sp.simplify(difference) == 0
    return True


def _same_vector_expression(answer: list[sp.Expr], expected: Sequence[sp.Expr],
                            symbols: Sequence[sp.Symbol]) -> bool:
    return all(_same_expression(a, e, symbols) for a, e in zip(answer, expected))


# --------------------------------------------------------------------------------------
# The judging skeleton shared by every check
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Trap:
    """A plausible wrong answer and the hint for a student who gives it."""

    wrong: Any
    hint: str


def _judge(answer: Any, read: Callable[[Any], Any], expected: Any, same: Callable[[Any, Any], bool],
           success: str, traps: Iterable[_Trap] = (), diagnose: Callable[[Any], str | None] | None = None,
           otherwise: str = "that is not the expected answer.") -> Feedback:
    """Read the answer, compare it with the expected one, then with each trap.

    Every exception raised while reading the answer becomes ✗ feedback: the student
    sees what is wrong with their answer, never the checker's traceback.
    """
    if answer is Ellipsis:
        return NOT_ANSWERED
    try:
        value = read(answer)
    except _Unusable as problem:
        return _wrong(f"{problem}.")
    except Exception as problem:  # the student's object misbehaved while being read
        return _wrong(f"your answer could not be read: {type(problem).__name__}: {problem}")
    # The value is now a float, an array or an expression the comparisons can handle: an
    # exception from here on is the check's own (reported by _exercise as an internal error).
    try:
        if same(value, expected):
            return _correct(success)
        for trap in traps:
            if same(value, trap.wrong):
                return _wrong(trap.hint)
        if diagnose is not None:
            described = diagnose(value)
            if described:
                return _wrong(described)
    except _Unusable as problem:
        return _wrong(f"{problem}.")
    return _wrong(otherwise)


def _optional(read: Callable[[Any], Any]) -> Callable[[Any], Any]:
    """Let None through: for "… or None if the camera/eye sees nothing"."""
    def read_or_none(value: Any) -> Any:
        return None if value is None else read(value)
    return read_or_none


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _fmt_point(X: np.ndarray) -> str:
    # Rounding residue such as 5e-17 for an exact 0 would only distract.
    scale = max(1.0, float(np.max(np.abs(X))))
    shown = [0.0 if abs(c) < 1e-12 * scale else float(c) + 0.0 for c in X]
    return "(" + ", ".join(_fmt(c) for c in shown) + ")"


def _closeness(expected: float | None, nothing: str = "") -> Callable[[Any], str | None]:
    """Report a number near the expected one (rounded digits), or a mix-up of None and a number.

    ``nothing`` is the hint for a number where the answer is None.
    """
    def diagnose(value: Any) -> str | None:
        if expected is None:
            return nothing if value is not None else None
        if value is None:
            return "there is something to see here; None is only for when there is nothing."
        if _close(value, expected, CLOSE):
            return (f"{_fmt(value)} is close but not within {RELATIVE:g} (relative): use the "
                    "exact value or more digits, not a rounded number.")
        return None
    return diagnose


# --------------------------------------------------------------------------------------
# Checking a student's function on hidden cases
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Case:
    """One hidden case: the arguments, a description for the feedback, and its tolerance."""

    arguments: tuple
    description: str
    rtol: float = RELATIVE


def _capitalised(hint: str) -> str:
    """Start a hint with a capital when it follows a sentence (û and θ stay as they are)."""
    return hint[0].upper() + hint[1:] if hint[:1].isascii() else hint


class _StopStudentFunction(BaseException):
    """Raised inside a student's function that ran past the time limit (or on Ctrl-C)."""


class _TimedOut(Exception):
    """The student's function did not return within the time limit."""


def _set_async_exception(thread_id: int, exception: type[BaseException] | None) -> None:
    """Raise ``exception`` in another thread at its next Python instruction (None: cancel).

    CPython's PyThreadState_SetAsyncExc exists on every OS. Where it is missing (other
    Pythons), a runaway daemon thread is left to finish on its own.
    """
    try:
        ctypes.pythonapi.PyThreadState_SetAsyncExc(
            ctypes.c_ulong(thread_id), ctypes.py_object(exception) if exception is not None else None)
    except (AttributeError, TypeError, ValueError, OSError):
        pass


def _run_student_function(function: Callable[..., Any], arguments: tuple, limit: float) -> tuple[str, Any]:
    """Call function(*arguments) in a thread; ("returned", value) or ("raised", exception).

    Raises _TimedOut past ``limit`` seconds, after asking the thread to stop. The wait is
    cut into short slices so that KeyboardInterrupt (Ctrl-C, "interrupt the kernel")
    reaches the waiting thread on every OS; it stops the student's function and passes
    through. A lock and a "finished" flag make sure the stop request only ever lands
    inside the student's function (a late one is cancelled, an early one keeps the function
    from starting), never in threading's own code.
    """
    outcome: dict[str, Any] = {}
    lock = threading.Lock()
    state = {"inside": False, "cancelled": False}

    def call() -> None:
        try:
            with lock:
                if state["cancelled"]:  # stopped before it began (a very busy machine)
                    outcome["stopped"] = True
                    return
                state["inside"] = True
            # NumPy's error state belongs to this thread's context (NumPy ≥ 2): set, not restored,
            # so that no Python code of ours runs between the function's return and the flag.
            np.seterr(all="ignore")
            try:
                outcome["returned"] = function(*arguments)
            except _StopStudentFunction:
                outcome["stopped"] = True
            except BaseException as problem:  # SystemExit from exit() too: reported, never raised
                outcome["raised"] = problem
            finally:
                with lock:
                    state["inside"] = False
                    _set_async_exception(threading.get_ident(), None)
        except _StopStudentFunction:  # arrived after the function ended, before the cancel
            outcome["stopped"] = True

    def stop(worker: threading.Thread) -> None:
        with lock:
            state["cancelled"] = True
            if state["inside"]:
                _set_async_exception(worker.ident, _StopStudentFunction)

    worker = threading.Thread(target=call, name="student function (course.checks)", daemon=True)
    deadline = time.monotonic() + limit
    worker.start()
    try:
        while worker.is_alive():
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            worker.join(min(remaining, 0.05))
    except BaseException:
        stop(worker)
        raise
    if worker.is_alive() or "stopped" in outcome:
        stop(worker)
        raise _TimedOut
    if "raised" in outcome:
        return "raised", outcome["raised"]
    return "returned", outcome.get("returned")


def _raise_system_exit(*arguments: Any, **named: Any) -> None:
    raise SystemExit(*arguments[:1])


@contextlib.contextmanager
def _exit_raises_system_exit(function: Any) -> Iterator[None]:
    """Within, exit() and quit() raise SystemExit, as in plain Python.

    In a Jupyter kernel IPython puts its own exit/quit into the notebook's namespace (and
    builtins); they do not raise but ask the kernel to shut down. A student's function
    that calls exit() must get ✗ naming the case, not end the kernel.
    """
    namespaces = [vars(builtins)]
    own = getattr(function, "__globals__", None)
    if isinstance(own, dict):
        namespaces.append(own)
    replaced = []
    for namespace in namespaces:
        for name in ("exit", "quit"):
            current = namespace.get(name)
            if current is not None and "ExitAutocall" in type(current).__name__:
                replaced.append((namespace, name, current))
                namespace[name] = _raise_system_exit
    try:
        yield
    finally:
        for namespace, name, original in replaced:
            namespace[name] = original


def _raised_text(problem: BaseException) -> str:
    if isinstance(problem, SystemExit):
        return ("called exit() (SystemExit): a function ends with return and its answer; "
                "exit() would stop the whole program")
    return f"raised {type(problem).__name__}: {problem}"


def _is_nan_result(returned: Any) -> bool:
    """A NaN (or an array with a NaN) where the answer is None."""
    try:
        values = np.asarray(returned, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return False
    return values.size > 0 and bool(np.any(np.isnan(values)))


def _check_function(function: Any, cases: Sequence[_Case], expected_of: Callable[..., Any],
                    read: Callable[[Any], Any], same: Callable[[Any, Any, float], bool],
                    traps_of: Callable[..., Sequence[_Trap]], what: str, name: str,
                    none_means: str = "", nothing: str = "there is nothing to see") -> Feedback:
    """Run the student's function on every hidden case; report the first failure.

    Every call gets a deep copy of the case's arguments (the hidden table stays
    intact whatever the function does to its inputs) and runs under TIME_LIMIT.
    ``none_means`` tells a student whose function raised where None was expected
    what None stands for (e.g. "return None when the camera cannot see P");
    ``nothing`` names the situation in which the answer is None (for NaN returns).
    """
    if function is Ellipsis:
        return NOT_ANSWERED
    if not callable(function):
        return _wrong(f"pass your function itself (e.g. {name}, without brackets), "
                      f"not {_describe(function)}.")
    limit = float(TIME_LIMIT)
    expected_values = [expected_of(*copy.deepcopy(case.arguments)) for case in cases]
    results = []
    with _exit_raises_system_exit(function):
        for case in cases:
            try:
                kind, returned = _run_student_function(function, copy.deepcopy(case.arguments), limit)
            except _TimedOut:
                return _wrong(f"your function took longer than {limit:g} s on {case.description}: "
                              "is there an endless loop?")
            results.append((case, kind, returned))
            if kind == "raised":  # the first exception is what the student hears about
                break
    if all(kind == "returned" and returned is None for _, kind, returned in results):
        if not all(expected is None for expected in expected_values):
            return NOT_WRITTEN
    for (case, kind, returned), expected in zip(results, expected_values):
        if kind == "raised":
            hint = f" {none_means}." if expected is None and none_means else ""
            return _wrong(f"for {case.description}, your function {_raised_text(returned)}.{hint}")
        if expected is None and returned is not None and _is_nan_result(returned):
            return _wrong(f"for {case.description}, your function returned nan: when {nothing}, "
                          "the function returns None, not NaN (NaN is no answer a caller can test).")
        try:
            value = _optional(read)(returned)
        except _Unusable as problem:
            return _wrong(f"for {case.description}, {problem}.")
        except Exception as problem:
            return _wrong(f"for {case.description}, what your function returned could not be "
                          f"read: {type(problem).__name__}: {problem}.")
        if same(value, expected, case.rtol):
            continue
        shown = "None" if value is None else (
            _fmt(value) if np.ndim(value) == 0 else _fmt_point(value))
        for trap in traps_of(*copy.deepcopy(case.arguments)):
            if same(value, trap.wrong, case.rtol):
                return _wrong(f"for {case.description}, your function returned {shown}. "
                              f"{_capitalised(trap.hint)}")
        if expected is None:
            return _wrong(f"for {case.description}, your function returned {shown}, but "
                          f"{nothing} in this case: what does the exercise ask for then?")
        return _wrong(f"for {case.description}, your function returned {shown}, "
                      f"which is not {what}.")
    return _correct(f"your function passes all {len(cases)} hidden cases, edge cases and "
                    "randomised cases included.")


def _shown(value: Any) -> str:
    """A given value as the feedback shows it: (1, 2.5, −3) or 0.75."""
    if np.ndim(value) == 0:
        return _fmt(float(value))
    return "(" + ", ".join(_fmt(float(c)) for c in np.asarray(value, dtype=float)) + ")"


def _random_case(names: Sequence[str], arguments: tuple, rtol: float = RELATIVE) -> _Case:
    described = ", ".join(f"{name} = {_shown(value)}" for name, value in zip(names, arguments))
    return _Case(arguments, f"the randomised case {described}", rtol)


def _flipped(plane: Any) -> tuple:
    """The same plane with every coefficient negated: the other orientation of its normal."""
    return tuple(-float(c) for c in plane)


# ======================================================================================
# 01 A point onto a plane
# ======================================================================================


def _plane_numbers(plane: Any) -> tuple[np.ndarray, float]:
    checked = numeric.as_plane(plane)
    return checked.normal, checked.D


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


# ======================================================================================
# 02 A segment onto a plane (orthogonal projection)
# ======================================================================================


def _unit(u: Any) -> np.ndarray:
    vector = np.asarray(u, dtype=float)
    return vector / np.linalg.norm(vector)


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


#: Segment lengths at which an answer t(l) is compared with the numerical t: seeded,
#: away from l = 0 (where every t(l) through the origin agrees).
_SAMPLE_LENGTHS = tuple(float(value) for value in np.random.default_rng(7).uniform(0.3, 4.0, 6))


def _same_function_of_l(answer: sp.Expr, reference: Callable[[float], float]) -> bool:
    """The expression t(l) equals the reference function at every sample length."""
    for length in _SAMPLE_LENGTHS:
        try:
            value = complex(answer.subs(sym.l, length).evalf(30))
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            raise _Unusable(f"your t(l) has no number value at l = {_fmt(length)}") from None
        if not (math.isfinite(value.real) and math.isfinite(value.imag)):
            raise _Unusable(f"your t(l) at l = {_fmt(length)} is not a finite number")
        wanted = reference(length)
        if abs(value.imag) > 1e-12 or not _close(value.real, wanted, 1e-9):
            return False
    return True


def _is_linear_in_l(expression: sp.Expr) -> bool:
    """d²t/dl² vanishes: at the sample lengths first (fast), then symbolically."""
    second = sp.diff(expression, sym.l, 2)
    try:
        values = [complex(second.subs(sym.l, length).evalf(20)) for length in _SAMPLE_LENGTHS]
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        values = None
    if values is not None and any(abs(value) > 1e-9 for value in values):
        return False
    return sp.simplify(second) == 0


def _judge_t_of_l(answer: Any, reference: Callable[[float], float], success: str,
                  traps: Sequence[_Trap], diagnose: Callable[[sp.Expr], str | None]) -> Feedback:
    """Judge t(l) by its values: the traps are functions of l too."""
    def same(value: sp.Expr, wanted: Callable[[float], float]) -> bool:
        return _same_function_of_l(value, wanted)

    return _judge(answer, lambda v: _to_expression(v, "t", (sym.l,)), reference, same,
                  success, traps, diagnose,
                  otherwise="that is not t(l): at some lengths l it differs from |P₁Q₁|.")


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


# ======================================================================================
# 03 Perspective
# ======================================================================================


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


# ======================================================================================
# 04 The sphere and spherical coordinates
# ======================================================================================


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


# ======================================================================================
# 05 Ray–sphere intersection
# ======================================================================================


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


# ======================================================================================
# For graders: the function exercises on other cases
# ======================================================================================

#: One case of a function exercise (the arguments, a description, its tolerance).
Case = _Case

# The lister of each function exercise's practice cases, by the check's name.
_PRACTICE_CASE_LISTERS = {
    "project_point_function": "_project_point_cases",
    "image_length_function": "_image_length_cases",
    "perspective_point_function": "_perspective_cases",
    "sphere_point_function": "_sphere_cases",
    "visible_distance_function": "_visible_cases",
}

#: The checks whose answer is a function, run on cases.
FUNCTION_CHECKS = tuple(_PRACTICE_CASE_LISTERS)


@contextlib.contextmanager
def cases_replaced(check: str, cases: Sequence[Case]) -> Iterator[None]:
    """Within, the function exercise ``check`` runs a student's function on ``cases``.

    For a grader (``course.grade``): the graded cases of its autograder, which students
    do not have, judged with the same reading, traps and hints as the practice cases
    listed in this module. Not thread-safe: one check at a time.
    """
    if check not in _PRACTICE_CASE_LISTERS:
        raise ValueError(f"{check!r} is not a function exercise; those are {', '.join(FUNCTION_CHECKS)}")
    if not cases or not all(isinstance(case, _Case) for case in cases):
        raise TypeError("cases must be a non-empty sequence of checks.Case")
    name = _PRACTICE_CASE_LISTERS[check]
    namespace = globals()
    practice = namespace[name]
    namespace[name] = lambda: list(cases)
    try:
        yield
    finally:
        namespace[name] = practice
