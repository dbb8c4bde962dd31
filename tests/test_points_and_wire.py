"""Points per exercise in the notebooks, and answers as plain data (course.exercises.points, course.grading.wire)."""

from __future__ import annotations

import math
from fractions import Fraction

import nbformat
import numpy as np
import pytest
import sympy as sp

from course.grading import wire
from course.exercises import SOURCE_DIR, STUDENT_DIR
from course.exercises.points import DEFAULT_POINTS, graded_items, with_points
from course.symbolic import A, B, C, D, l, x_0


def test_every_exercise_has_points_and_the_function_exercises_two():
    totals = {}
    for path in sorted(SOURCE_DIR.glob("*.ipynb")):
        items = graded_items(nbformat.read(path, as_version=4))
        totals[path.stem] = sum(item.points for item in items)
        functions = [item.id for item in items if item.check.endswith("_function")]
        assert len(functions) == 1 and all(item.points == 2 for item in items if item.id in functions)
        assert all(item.points == DEFAULT_POINTS for item in items if item.id not in functions)
    # counted by hand from the sources: check cells worth 1, plus 2 for the function exercise
    assert totals == {"01_point_onto_plane": 7, "02_segment_onto_plane": 5, "03_perspective": 7,
                      "04_sphere": 7, "05_ray_sphere": 8}


def test_student_notebooks_show_each_sections_points_and_the_total():
    notebook = nbformat.read(STUDENT_DIR / "04_sphere.ipynb", as_version=4)
    headings = [cell.source.split("\n", 1)[0] for cell in notebook.cells
                if cell.cell_type == "markdown" and cell.source.startswith("## 4.")]
    assert headings[2] == "## 4.3 û_θ and û_φ in symbols (2 points)"  # two check cells of 1 point
    assert headings[4].endswith("`sphere_point` (2 points)")
    assert notebook.cells[0].source.endswith(
        "**Points:** 7 in total (4.1: 1, 4.2: 1, 4.3: 2, 4.4: 1, 4.5: 2).")


def test_showing_points_twice_changes_nothing():
    notebook = nbformat.read(STUDENT_DIR / "01_point_onto_plane.ipynb", as_version=4)
    assert with_points(notebook).cells == notebook.cells


def test_points_for_an_exercise_without_a_check_cell_are_refused():
    notebook = nbformat.read(SOURCE_DIR / "01_point_onto_plane.ipynb", as_version=4)
    notebook.metadata["course"] = {"points": {"1.9": 3}}
    with pytest.raises(ValueError, match="no check cell: 1.9"):
        graded_items(notebook)
    notebook.metadata["course"] = {"points": {"1.1": -1}}
    with pytest.raises(ValueError, match="must be a number ≥ 0"):
        graded_items(notebook)


@pytest.mark.parametrize("value", [
    3, -2.5, 10**400, Fraction(19, 3), None, Ellipsis, "text", True, complex(1, 2),
    [1, (2.0, [3])], np.array([1.0, 2.0, 3.0], np.float32), np.arange(6).reshape(2, 3), np.float64(0.1),
    sp.Rational(1, 2) - 1 / (2 + l), -(A * x_0 + D) / sp.sqrt(A**2 + B**2 + C**2), sp.oo, sp.pi / 3,
    sp.Float("1e400"), [sp.nan, 1, 2], sp.Matrix([1, sp.sin(x_0), 3]), sp.Symbol("l", positive=True),
], ids=repr)
def test_answers_cross_as_plain_data_unchanged(value):
    decoded = wire.decode(wire.loads(wire.dumps(wire.encode(value, []))))
    assert type(decoded) is type(value)
    if isinstance(value, np.ndarray):
        assert decoded.dtype == value.dtype and np.array_equal(decoded, value)
    elif isinstance(value, (sp.Basic, sp.MatrixBase)):
        assert sp.srepr(decoded) == sp.srepr(value)
    elif isinstance(value, list):
        assert repr(decoded) == repr(value)
    else:
        assert decoded == value or (isinstance(value, float) and math.isnan(value))


def test_other_objects_become_stand_ins_named_after_their_type():
    class Sneaky(float):
        def __eq__(self, other):
            return True

    functions: list = []
    encoded = wire.encode([Sneaky(1.0), {"a": 1}, lambda P, plane: P], functions)
    decoded = wire.decode(encoded, call=lambda index: ("called", index))
    assert type(decoded[0]).__name__ == "Sneaky" and not isinstance(decoded[0], float)
    assert type(decoded[1]).__name__ == "dict"
    assert decoded[2] == ("called", 0) and len(functions) == 1


@pytest.mark.parametrize("message", [
    {"sympy": "__import__", "args": ["os"]},
    {"sympy": "Function", "args": ["system"]},
    {"opaque": "os.system('echo hacked')"},
    {"ndarray": "O", "shape": [1], "data": ["__import__('os')"]},
])
def test_crafted_messages_build_nothing_but_data(message):
    try:
        decoded = wire.decode(message)
    except (wire.WireError, ValueError, TypeError):
        return
    assert not callable(decoded) or isinstance(decoded, sp.Basic)
    assert type(decoded).__module__ in {"course.grading.wire", "sympy.core.function"} or isinstance(decoded, sp.Basic)


def test_unpicklable_bytes_are_not_a_message():
    import pickle
    with pytest.raises(wire.WireError):
        wire.loads(pickle.dumps(object()))


#: Every numeric NumPy scalar type a check accepts (kinds b, i, u, f, c).
NUMERIC_DTYPES = [np.bool_, np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16, np.uint32, np.uint64,
                  np.float16, np.float32, np.float64, np.longdouble, np.complex64, np.complex128, np.clongdouble]


@pytest.mark.parametrize("dtype", NUMERIC_DTYPES, ids=lambda dtype: dtype.__name__)
def test_every_numeric_numpy_dtype_crosses_the_wire_with_its_value_and_dtype(dtype):
    value = dtype(True) if dtype is np.bool_ else (dtype(1) / dtype(3) if np.dtype(dtype).kind in "fc" else dtype(7))
    if np.dtype(dtype).kind == "c":
        value = value + dtype(2j) / dtype(7)
    array = np.array([value, value * 2 if dtype is not np.bool_ else value], dtype=dtype)
    for sent in (value, array):
        back = wire.decode(wire.loads(wire.dumps(wire.encode(sent))))
        assert np.asarray(back).dtype == np.asarray(sent).dtype or dtype is np.bool_
        assert np.array_equal(np.asarray(back), np.asarray(sent))  # every digit, longdouble's too


def test_decimal_fraction_and_sympy_numbers_cross_the_wire_exactly():
    import decimal
    for value in (decimal.Decimal("3"), decimal.Decimal("0.1000000000000000000000001"), Fraction(19, 3),
                  sp.Integer(3), sp.Rational(19, 3), sp.Float("6.3333333333333333333333", 30), sp.pi, sp.sqrt(2) / 3):
        back = wire.decode(wire.loads(wire.dumps(wire.encode(value))))
        assert type(back) is type(value) and back == value, (value, back)
