"""Points per exercise, read from the exercise sources, and shown in the notebooks.

An exercise set's source (``exercises/source/NN_topic.ipynb``) lists the exercises
that are worth more than :data:`DEFAULT_POINTS` in its notebook metadata::

    "metadata": {"course": {"points": {"1.6": 2}}}

Every graded item is one check cell: its id is the number of its section heading
(``## 1.1 …``), with a letter appended when a section has several check cells
(4.3a, 4.3b). An id missing from the metadata is worth :data:`DEFAULT_POINTS`.

The student and solution notebooks show each section's points in its heading and
the set's total on the first cell (:func:`with_points`).
"""

from __future__ import annotations

import ast
import copy
import re
from dataclasses import dataclass

import nbformat

__all__ = ["DEFAULT_POINTS", "GradedItem", "graded_items", "with_points", "check_call"]

#: Points of an exercise whose id is not in the source's ``course.points`` metadata.
DEFAULT_POINTS = 1

_SECTION = re.compile(r"^##\s+(?P<number>\d+\.\d+)\s+(?P<title>.*?)\s*(?:\(\d+ points?\))?\s*$")
_POINTS_SUFFIX = re.compile(r"\s*\(\d+ points?\)\s*$")
_TOTAL_LINE = "**Points:**"


@dataclass(frozen=True)
class GradedItem:
    """One graded check cell of an exercise set.

    ``cell`` is the index of the check cell in the source notebook, ``check`` the
    name of the function of :mod:`course.checks` it calls, and ``occurrence`` how
    many earlier check cells of the set call that same function (0 for the first).
    """

    id: str
    section: str
    title: str
    points: float
    cell: int
    check: str
    occurrence: int


def check_call(source: str) -> ast.Call | None:
    """The ``checks.<name>(…)`` call a code cell consists of, or None.

    A check cell is a cell with a top-level expression statement that calls a
    function of ``checks``; ``assert checks.x(…).passed`` (hidden tests) is not one.
    """
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return None
    for statement in tree.body:
        if (isinstance(statement, ast.Expr) and isinstance(statement.value, ast.Call)
                and isinstance(statement.value.func, ast.Attribute)
                and isinstance(statement.value.func.value, ast.Name)
                and statement.value.func.value.id == "checks"):
            return statement.value
    return None


def _points_metadata(notebook: nbformat.NotebookNode) -> dict:
    points = notebook.get("metadata", {}).get("course", {}).get("points", {})
    if not isinstance(points, dict):
        raise ValueError("the notebook metadata course.points must map exercise ids to points")
    for key, value in points.items():
        if not isinstance(value, (int, float)) or isinstance(value, bool) or value < 0:
            raise ValueError(f"the points of exercise {key} must be a number ≥ 0, not {value!r}")
    return points


def graded_items(notebook: nbformat.NotebookNode) -> list[GradedItem]:
    """The graded check cells of an exercise set (source, student or solution version)."""
    points = _points_metadata(notebook)
    found: list[tuple[str, str, int, str]] = []
    section, title = "", ""
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type == "markdown":
            match = _SECTION.match(cell.source.split("\n", 1)[0])
            if match:
                section, title = match.group("number"), match.group("title")
            continue
        if cell.cell_type != "code" or "hidden-tests" in cell.get("metadata", {}).get("tags", []):
            continue
        call = check_call(cell.source)
        if call is not None and section:
            found.append((section, title, index, call.func.attr))
    per_section: dict[str, int] = {}
    for section, *_ in found:
        per_section[section] = per_section.get(section, 0) + 1
    items, seen_in_section, occurrences = [], {}, {}
    for section, title, index, check in found:
        number = seen_in_section.get(section, 0)
        seen_in_section[section] = number + 1
        item_id = section if per_section[section] == 1 else f"{section}{'abcdefghij'[number]}"
        occurrence = occurrences.get(check, 0)
        occurrences[check] = occurrence + 1
        items.append(GradedItem(item_id, section, title, points.get(item_id, DEFAULT_POINTS),
                                index, check, occurrence))
    unknown = set(points) - {item.id for item in items}
    if unknown:
        raise ValueError(f"course.points names exercises that have no check cell: {', '.join(sorted(unknown))}")
    return items


def _points_text(points: float) -> str:
    shown = f"{points:g}"
    return f"({shown} point{'' if points == 1 else 's'})"


def with_points(notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """A copy of the notebook whose section headings show their points and whose
    first cell ends with the set's total."""
    items = graded_items(notebook)
    if not items:
        return notebook
    per_section: dict[str, float] = {}
    for item in items:
        per_section[item.section] = per_section.get(item.section, 0) + item.points
    result = copy.deepcopy(notebook)
    for cell in result.cells:
        if cell.cell_type != "markdown":
            continue
        first, newline, rest = cell.source.partition("\n")
        match = _SECTION.match(first)
        if match and match.group("number") in per_section:
            first = _POINTS_SUFFIX.sub("", first) + " " + _points_text(per_section[match.group("number")])
            cell.source = first + newline + rest
    total = sum(per_section.values())
    listing = ", ".join(f"{section}: {points:g}" for section, points in per_section.items())
    line = f"{_TOTAL_LINE} {total:g} in total ({listing})."
    first_cell = result.cells[0]
    if first_cell.cell_type == "markdown":
        kept = [text for text in first_cell.source.split("\n\n") if not text.startswith(_TOTAL_LINE)]
        first_cell.source = "\n\n".join(kept + [line])
    return result
