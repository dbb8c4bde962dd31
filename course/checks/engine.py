"""The engine of the exercise checks: what every exercise set's checks share.

:class:`Feedback` and its "not answered yet" outcomes; the safety net of every check
(``_exercise``: an unanswered ``...``, unusable given data, a bug in a check); reading
an answer as a number, a point or an expression (``_to_float``, ``_to_vector``,
``_to_expression``); comparing numbers, points and expressions on the exercise's
domain; the judging skeleton with its traps (``_judge``, ``_Trap``); running a
student's function on hidden cases under :data:`TIME_LIMIT` (``_check_function``,
``_Case``); and the helpers more than one set uses (``_plane_numbers``, ``_unit``,
``_is_linear_in_l``, ``_judge_t_of_l``). The sets' modules import this one; it imports
no set. :mod:`course.checks` describes the checks as students and lecturers meet them.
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
import sys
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

__all__ = ["Feedback", "TIME_LIMIT", "RELATIVE", "CLOSE", "NOT_ANSWERED", "NOT_WRITTEN", "Case"]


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
#: limit" in :mod:`course.checks`). Generous: every correct function in the exercises takes well under 1 ms.
TIME_LIMIT = _time_limit_from_environment()


def _time_limit() -> float:
    """:data:`TIME_LIMIT` as ``course.checks`` has it now.

    Tests and the grader set ``checks.TIME_LIMIT`` on the package (it re-exports this
    module's value); the package's value is the one that counts.
    """
    package = sys.modules.get(__package__ or "")
    return float(getattr(package, "TIME_LIMIT", TIME_LIMIT))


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
    limit = _time_limit()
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


# --------------------------------------------------------------------------------------
# Helpers of more than one exercise set
# --------------------------------------------------------------------------------------


def _plane_numbers(plane: Any) -> tuple[np.ndarray, float]:
    checked = numeric.as_plane(plane)
    return checked.normal, checked.D


def _unit(u: Any) -> np.ndarray:
    vector = np.asarray(u, dtype=float)
    return vector / np.linalg.norm(vector)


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


#: One case of a function exercise (the arguments, a description, its tolerance).
Case = _Case
