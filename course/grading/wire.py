"""Answers as plain data: what crosses from a submission's process to the grader.

The grader never unpickles anything a submission's process sends (unpickling runs
code). Instead, the submission's process turns each answer into JSON with
:func:`encode`, and the grader rebuilds it with :func:`decode`, which only creates
plain values: numbers (``int``, ``float``, ``complex``, :class:`~fractions.Fraction`,
:class:`~decimal.Decimal`, NumPy scalars of every numeric dtype, from ``bool`` and
``float16`` to ``longdouble`` and ``complex256``), lists, tuples, NumPy arrays of numbers,
and SymPy objects of classes found in the ``sympy`` namespace (its numbers included).
Everything a check of :mod:`course.checks` accepts as a number crosses. Whatever else an answer is becomes a
stand-in object with the same type name, which every check reports as "not a
number" (or "not a point", …). A function is not sent at all: it gets a number,
and the grader calls it through the connection (:class:`RemoteFunction`).

The format is private to :mod:`course.grading.batch`; it is a module of its own so that a
sandboxed submission process needs nothing else from the grader.
"""

from __future__ import annotations

import decimal
import json
import math
import re
from fractions import Fraction
from typing import Any, Callable

import numpy as np

__all__ = ["encode", "decode", "dumps", "loads", "WireError"]

#: Deeper nesting or more nodes than this is not an answer to any exercise.
MAX_DEPTH = 60
MAX_NODES = 50_000

_NUMERIC_KINDS = "biufc"
_IDENTIFIER = re.compile(r"[^A-Za-z0-9_]")


class WireError(ValueError):
    """A message from a submission's process that is not in the format."""


def dumps(message: Any) -> bytes:
    return json.dumps(message, ensure_ascii=False, allow_nan=False).encode("utf-8")


def loads(data: bytes) -> Any:
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as problem:
        raise WireError(f"not a message: {problem}") from None


# --------------------------------------------------------------------------------------
# encoding (runs in the submission's process, or in the grader for function arguments)
# --------------------------------------------------------------------------------------


def encode(value: Any, functions: list[Callable] | None = None) -> Any:
    """``value`` as JSON-ready data; functions are appended to ``functions``."""
    counter = [0]
    return _encode(value, functions, 0, counter)


def _float(value: float) -> dict:
    return {"float": repr(float(value))}


def _encode(value: Any, functions: list | None, depth: int, counter: list[int]) -> Any:
    counter[0] += 1
    if depth > MAX_DEPTH or counter[0] > MAX_NODES:
        return {"opaque": "object"}
    if value is None or isinstance(value, str) and len(value) < 10_000:
        return value
    if value is Ellipsis:
        return {"ellipsis": True}
    if isinstance(value, (bool, np.bool_)):
        return {"bool": bool(value)}
    if type(value) is int:
        return {"int": str(value)} if abs(value) < 10 ** 4000 else {"float": "inf" if value > 0 else "-inf"}
    if type(value) is float:
        return _float(value)
    if type(value) is complex:
        return {"complex": [repr(value.real), repr(value.imag)]}
    if type(value) is Fraction:
        return {"fraction": [str(value.numerator), str(value.denominator)]}
    if type(value) is decimal.Decimal:
        text = str(value)
        return {"decimal": text} if len(text) <= 5000 else {"opaque": "Decimal"}
    if isinstance(value, np.ndarray):
        if value.dtype.kind in _NUMERIC_KINDS and value.size <= MAX_NODES:
            return {"ndarray": value.dtype.str, "shape": list(value.shape),
                    "data": [_scalar_text(item) for item in value.ravel()]}
        if value.dtype.kind == "O" and value.size <= 1000:
            return {"object_array": [_encode(item, functions, depth + 1, counter) for item in value.ravel()],
                    "shape": list(value.shape)}
        return {"opaque": "ndarray"}
    if isinstance(value, np.generic) and value.dtype.kind in _NUMERIC_KINDS:
        return {"scalar": value.dtype.str, "value": _scalar_text(value)}
    if type(value) in (list, tuple):
        return {type(value).__name__: [_encode(item, functions, depth + 1, counter) for item in value]}
    sympy = _sympy_if_loaded()
    if sympy is not None:
        if isinstance(value, sympy.MatrixBase):
            return {"matrix": [[_encode(item, functions, depth + 1, counter) for item in row]
                               for row in value.tolist()]}
        if isinstance(value, sympy.Basic):
            return _encode_sympy(value, sympy, functions, depth, counter)
    if callable(value) and functions is not None and not isinstance(value, type):
        functions.append(value)
        return {"function": len(functions) - 1}
    return {"opaque": type(value).__name__}


def _scalar_text(item: np.generic) -> Any:
    """One NumPy number as text that gives back the same value in its own dtype.

    ``str`` of a NumPy float has all the digits its dtype needs (``longdouble``'s 18 or more
    too, which a Python float would lose); a complex number is two such texts.
    """
    if item.dtype.kind == "b":
        return "True" if item else "False"
    if item.dtype.kind in "iu":
        return str(int(item))
    if item.dtype.kind == "c":
        return [_scalar_text(item.real), _scalar_text(item.imag)]
    return np.format_float_positional(item, unique=True) if np.isfinite(item) else str(item)


def _sympy_if_loaded():
    import sys
    return sys.modules.get("sympy")


def _encode_sympy(value: Any, sympy: Any, functions: list | None, depth: int, counter: list[int]) -> Any:
    if isinstance(value, sympy.Symbol):  # Dummy and Wild are Symbols too
        given = getattr(value, "_assumptions_orig", None) or value.assumptions0  # as the student wrote them
        assumptions = {key: bool(flag) for key, flag in given.items() if flag is not None}
        return {"symbol": str(value.name), "assumptions": assumptions}
    if isinstance(value, sympy.Integer):
        return {"sympy_integer": str(int(value))}
    if isinstance(value, sympy.Rational):
        return {"sympy_rational": [str(int(value.p)), str(int(value.q))]}
    if isinstance(value, sympy.Float):
        return {"sympy_float": str(value), "precision": int(value._prec)}
    name = type(value).__name__
    if getattr(sympy.S, name, None) is value:  # pi, E, oo, nan, zoo, I, …
        return {"sympy_singleton": name}
    return {"sympy": name, "args": [_encode(item, functions, depth + 1, counter) for item in value.args]}


# --------------------------------------------------------------------------------------
# decoding (runs in the grader: accepts any data, builds only plain values)
# --------------------------------------------------------------------------------------


class _Stand_in:
    """An answer of a kind the format does not carry (shown by its type's name)."""

    def __repr__(self) -> str:
        return f"<{type(self).__name__}>"


def _stand_in(name: Any) -> Any:
    text = _IDENTIFIER.sub("_", str(name))[:40] or "object"
    if not text[0].isalpha():
        text = "object_" + text
    return type(text, (_Stand_in,), {})()


def decode(data: Any, call: Callable[[int], Callable] | None = None) -> Any:
    """The value ``data`` describes; ``call(index)`` gives the stand-in for a function."""
    counter = [0]
    return _decode(data, call, 0, counter)


def _number(text: Any, kind: Callable = float) -> Any:
    if not isinstance(text, str) or len(text) > 5000:
        raise WireError("a number must be sent as a short text")
    return kind(text)


def _decode(data: Any, call: Any, depth: int, counter: list[int]) -> Any:
    counter[0] += 1
    if depth > MAX_DEPTH or counter[0] > MAX_NODES:
        raise WireError("an answer nested too deeply or too large")
    if data is None or isinstance(data, str):
        return data
    if isinstance(data, (bool, int, float)):  # not produced by encode, but harmless
        return data
    if isinstance(data, list):
        raise WireError("a bare list")
    if not isinstance(data, dict) or len(data) == 0:
        raise WireError("an item that is not an object")
    if "ellipsis" in data:
        return Ellipsis
    if "bool" in data:
        return bool(data["bool"])
    if "int" in data:
        return _number(data["int"], int)
    if "float" in data:
        return _number(data["float"])
    if "complex" in data:
        real, imag = data["complex"]
        return complex(_number(real), _number(imag))
    if "fraction" in data:
        numerator, denominator = data["fraction"]
        return Fraction(_number(numerator, int), _number(denominator, int))
    if "decimal" in data:
        try:
            return _number(data["decimal"], decimal.Decimal)
        except decimal.InvalidOperation:
            raise WireError("a Decimal that is not a number") from None
    if "ndarray" in data:
        dtype = np.dtype(str(data["ndarray"]))
        if dtype.kind not in _NUMERIC_KINDS:
            raise WireError("an array of something other than numbers")
        shape = tuple(int(size) for size in data["shape"])
        items = data["data"]
        if not isinstance(items, list) or len(items) != math.prod(shape):
            raise WireError("an array whose data does not fit its shape")
        counter[0] += len(items)
        converted = [_array_item(text, dtype) for text in items]
        return np.array(converted, dtype=dtype).reshape(shape)
    if "object_array" in data:
        items = [_decode(item, call, depth + 1, counter) for item in data["object_array"]]
        array = np.empty(len(items), dtype=object)
        array[:] = items
        return array.reshape(tuple(int(size) for size in data["shape"]))
    if "scalar" in data:
        dtype = np.dtype(str(data["scalar"]))
        if dtype.kind not in _NUMERIC_KINDS:
            raise WireError("a scalar that is not a number")
        return dtype.type(_array_item(data["value"], dtype))
    if "list" in data:
        return [_decode(item, call, depth + 1, counter) for item in _items(data["list"])]
    if "tuple" in data:
        return tuple(_decode(item, call, depth + 1, counter) for item in _items(data["tuple"]))
    if "function" in data:
        if call is None:
            raise WireError("a function where none can be called")
        return call(int(data["function"]))
    if "opaque" in data:
        return _stand_in(data["opaque"])
    return _decode_sympy(data, call, depth, counter)


def _items(items: Any) -> list:
    if not isinstance(items, list):
        raise WireError("a list that is not a list")
    return items


def _array_item(text: Any, dtype: np.dtype) -> Any:
    kind = dtype.kind
    if kind == "b":
        return text == "True"
    if kind in "iu":
        return _number(text, int)
    if kind == "c":
        if not (isinstance(text, list) and len(text) == 2):
            raise WireError("a complex number must be sent as two texts")
        real_dtype = np.empty(0, dtype).real.dtype
        value = np.zeros((), dtype)
        value.real = _array_item(text[0], real_dtype)
        value.imag = _array_item(text[1], real_dtype)
        return value[()]
    # the dtype parses its own text: a longdouble keeps the digits a float would round away
    try:
        return dtype.type(_number(text, str))
    except (TypeError, ValueError):
        raise WireError("a number that is not a number") from None


def _decode_sympy(data: dict, call: Any, depth: int, counter: list[int]) -> Any:
    import sympy
    if "symbol" in data:
        assumptions = data.get("assumptions", {})
        if not isinstance(assumptions, dict):
            raise WireError("symbol assumptions that are not a mapping")
        known = {key: bool(flag) for key, flag in assumptions.items()
                 if isinstance(key, str) and key in _ASSUMPTION_NAMES}
        try:
            return sympy.Symbol(str(data["symbol"]), **known)
        except Exception:  # contradictory assumptions
            return sympy.Symbol(str(data["symbol"]))
    if "sympy_integer" in data:
        return sympy.Integer(_number(data["sympy_integer"], int))
    if "sympy_rational" in data:
        p, q = data["sympy_rational"]
        return sympy.Rational(_number(p, int), _number(q, int))
    if "sympy_float" in data:
        precision = min(max(int(data.get("precision", 53)), 2), 3400)
        return sympy.Float(str(data["sympy_float"])[:4000], precision=precision)
    if "sympy_singleton" in data:
        value = getattr(sympy.S, str(data["sympy_singleton"]), None)
        if not isinstance(value, sympy.Basic):
            raise WireError("an unknown SymPy constant")
        return value
    if "matrix" in data:
        rows = [[_decode(item, call, depth + 1, counter) for item in _items(row)] for row in _items(data["matrix"])]
        return sympy.Matrix(rows)
    if "sympy" in data:
        name = str(data["sympy"])
        cls = getattr(sympy, name, None)
        arguments = [_decode(item, call, depth + 1, counter) for item in _items(data.get("args", []))]
        if not (isinstance(cls, type) and issubclass(cls, sympy.Basic)):
            return _stand_in(name)
        try:
            if cls in (sympy.Add, sympy.Mul, sympy.Pow):
                built = cls(*arguments, evaluate=False)
            else:
                built = cls(*arguments)
        except Exception:
            return _stand_in(name)
        # Function("f") and the like make classes, not expressions: not an answer
        return built if isinstance(built, sympy.Basic) else _stand_in(name)
    raise WireError("an item of an unknown kind")


_ASSUMPTION_NAMES = {
    "real", "positive", "negative", "nonnegative", "nonpositive", "integer", "rational",
    "zero", "nonzero", "finite", "infinite", "complex", "imaginary", "extended_real",
    "commutative", "even", "odd", "prime", "composite", "irrational", "algebraic",
    "transcendental", "hermitian", "antihermitian", "extended_positive", "extended_negative",
    "extended_nonnegative", "extended_nonpositive", "extended_nonzero", "noninteger",
}
