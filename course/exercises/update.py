"""The student's own copies of the exercises: made once, then kept up to date, answers kept.

``python -m course.exercises copy`` (which ``make lab``, ``python -m course lab``, the
hub's ``binder/start`` and the start page's first cell run every time) calls
:func:`update_copies`. For each student notebook of ``notebooks/exercises/student/`` it

* makes the copy in ``notebooks/my_exercises/`` when there is none: clean, without
  outputs or run numbers;
* brings an existing copy up to date with the lecturer's version: the lecturer's text,
  given data and checks, with every answer line, function body and added cell of the
  student kept as they were typed, byte for byte; the old copy is first kept in
  ``my_exercises/backups/``, and a report says what changed;
* replaces a copy that is not a complete notebook (a copy interrupted by a kill or a
  full disk) by a fresh one, keeping the broken file as a backup.

How the merge works
-------------------
It is keyed on the exercise, not on the cell position. Every cell of a generated
notebook has an id that ``build`` keeps from the source (``01-04``); the copy records,
in its metadata (:data:`COPY_RECORD_KEY`), the text of every cell of the lecturer's
version it was made from or last updated to (the *base*). On the next update:

* a cell whose id is in the lecturer's new version gets the lecturer's new text; in a
  code cell the student's answers are put back where they belong. An *answer slot* is a
  line the builder wrote as a placeholder: ``name = ...  # your answer here`` (keyed on
  ``name``) or ``...  # your code here`` (keyed on the function it is the body of).
  A line-by-line diff of the base cell against the student's cell says what the student
  typed: what replaced or surrounds a slot is that slot's answer; what replaced one of
  the lecturer's lines (the given data, the check) is undone, and reported, so that a
  check never judges an answer against data the grader does not use;
* a cell the student added (an id the base does not know) is kept after the cell it
  followed;
* a cell the lecturer removed is dropped if the student never changed it, and otherwise
  kept as a marked raw cell (shown, never run, never graded); so is an answer whose slot
  the lecturer renamed or removed. Nothing the student typed is dropped;
* outputs are kept only where a cell's text did not change, so that no old ✓ is shown
  for data that changed.

A copy made before copies kept a record has no base: the lecturer's current version is
used as its base, which gives the same result (the student's answer slots are found the
same way; a given line that differs from the lecturer's is the lecturer's again).

Why not nbgitpuller or nbdime? nbgitpuller merges whole files with git and keeps the
user's side of a conflicting file, so a notebook the student typed in never receives the
lecturer's correction. nbdime's three-way merge aligns cells by content and resolves a
conflict by a general strategy; it cannot know that an answer line is the student's and
a given-data line the lecturer's, which is what this merge is about.
"""

from __future__ import annotations

import copy
import difflib
import re
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from course import atomic

__all__ = ["COPY_RECORD_KEY", "BACKUP_FOLDER", "ANSWER_MARK", "CODE_MARK", "CopyReport",
           "BUILD_RECORD_KEY", "KEPT_TAG", "fresh_copy", "merge_copy", "update_copies",
           "answer_slots", "line_key"]

#: Notebook metadata of a copy: the lecturer's version it was made from or updated to.
COPY_RECORD_KEY = "course_copy"
#: The folder, inside the copies' folder, that keeps each copy as it was before an update.
BACKUP_FOLDER = "backups"
#: The comments of the builder's placeholders (``course.exercises.builder``).
ANSWER_MARK = "# your answer here"
CODE_MARK = "# your code here"
#: The build record of a generated notebook; a copy is the student's own, so it is dropped.
BUILD_RECORD_KEY = "course_exercises"
#: Marks a raw cell that keeps what the lecturer's version no longer has.
KEPT_TAG = "kept-from-your-earlier-copy"

_ANSWER_SLOT = re.compile(r"^(?P<target>\s*[^=#]+?)\s*=\s*\.\.\.(?:\s*,\s*\.\.\.)*\s*"
                          + re.escape(ANSWER_MARK) + r"\s*$")
_CODE_SLOT = re.compile(r"^(?P<indent>\s*)\.\.\.\s*" + re.escape(CODE_MARK) + r"\s*$")
_DEF = re.compile(r"^(?P<indent>\s*)def\s+(?P<name>\w+)")
_ASSIGNMENT = re.compile(r"^\s*(?P<target>[A-Za-z_][\w\s,]*?)\s*=(?!=)")
_CALL = re.compile(r"^\s*(?P<callee>[A-Za-z_][\w.]*)\s*\(")
_SECTION = re.compile(r"^##\s+(?P<number>\d+\.\d+)")


def answer_slots(lines: Sequence[str]) -> dict[int, str]:
    """The placeholder lines of a generated code cell: line index → the slot's key.

    ``a = ...  # your answer here`` has the key ``answer a``; ``v, a = ..., ...`` the key
    ``answer v, a``; the ``...  # your code here`` body of ``def project_point`` the key
    ``body of project_point``.
    """
    slots: dict[int, str] = {}
    for index, line in enumerate(lines):
        answer = _ANSWER_SLOT.match(line)
        if answer:
            target = ", ".join(part.strip() for part in answer.group("target").split(","))
            slots[index] = f"answer {target}"
            continue
        code = _CODE_SLOT.match(line)
        if code:
            name = f"block {index}"
            for previous in reversed(lines[:index]):
                definition = _DEF.match(previous)
                if definition and len(definition.group("indent")) < len(code.group("indent")):
                    name = definition.group("name")
                    break
            slots[index] = f"body of {name}"
    return slots


def line_key(line: str) -> str | None:
    """What a line sets or calls (``P, plane``; ``checks.sign_rule``), to pair an edited line
    with the line of the lecturer it was made from."""
    assignment = _ASSIGNMENT.match(line)
    if assignment:
        return "=" + "".join(assignment.group("target").split())
    call = _CALL.match(line)
    if call:
        return call.group("callee") + "("
    return None


@dataclass
class _CellMerge:
    source: str
    replaced: list[str] = field(default_factory=list)   # the student's lines of the lecturer's
    orphans: dict[str, list[str]] = field(default_factory=dict)  # answers of vanished slots


_SLOT_LINE = object()  # where the placeholder of an unanswered slot stood among its lines


def _merge_code(base: str, mine: str, new: str) -> _CellMerge:
    """The lecturer's new cell with the student's answers of ``mine`` put into its slots."""
    base_lines, mine_lines, new_lines = base.split("\n"), mine.split("\n"), new.split("\n")
    base_slots = answer_slots(base_lines)
    slot_positions = sorted(base_slots)
    answers: dict[str, list[tuple[int, object]]] = {}
    replaced: list[str] = []

    def nearest_slot(position: int) -> str | None:
        if not slot_positions:
            return None
        return base_slots[min(slot_positions, key=lambda slot: (abs(slot - position + 0.5), slot))]

    matcher = difflib.SequenceMatcher(None, base_lines, mine_lines, autojunk=False)
    for tag, i1, i2, j1, j2 in matcher.get_opcodes():
        if tag == "equal":
            for offset in range(i2 - i1):
                if i1 + offset in base_slots:
                    answers.setdefault(base_slots[i1 + offset], []).append((j1 + offset, _SLOT_LINE))
            continue
        slots_here = [base_slots[index] for index in range(i1, i2) if index in base_slots]
        lecturer_keys = {line_key(base_lines[index]) for index in range(i1, i2)
                         if index not in base_slots} - {None}
        for j in range(j1, j2):
            line = mine_lines[j]
            if line_key(line) in lecturer_keys:
                replaced.append(line)  # an edit of the given data or the check: undone
                continue
            owner = slots_here[0] if slots_here else nearest_slot(i1)
            if owner is None:
                owner = "lines you added"
            answers.setdefault(owner, []).append((j, line))
        for key in slots_here[1:]:
            answers.setdefault(key, [])  # answered together with the first slot of the hunk

    output: list[str] = []
    new_slots = answer_slots(new_lines)
    placed: set[str] = set()
    extra = answers.get("lines you added")
    if extra:
        output.extend(text for _, text in sorted(extra, key=lambda entry: entry[0]))
        placed.add("lines you added")
    for index, line in enumerate(new_lines):
        key = new_slots.get(index)
        if key is None or key not in answers:
            output.append(line)
            continue
        placed.add(key)
        for _, text in sorted(answers[key], key=lambda entry: entry[0]):
            output.append(line if text is _SLOT_LINE else text)
    orphans = {}
    for key, entries in answers.items():
        typed = [text for _, text in sorted(entries, key=lambda entry: entry[0])
                 if text is not _SLOT_LINE]
        if key not in placed and typed:
            orphans[key] = typed
    return _CellMerge("\n".join(output), replaced, orphans)


def _section_names(notebook: nbformat.NotebookNode) -> dict[str, str]:
    """Cell id → the exercise it belongs to ("1.2"), for the report."""
    names, current = {}, "the introduction"
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            match = _SECTION.match(cell.source.split("\n", 1)[0])
            if match:
                current = match.group("number")
        names[cell.get("id", "")] = current
    return names


def _clean(cell: nbformat.NotebookNode) -> nbformat.NotebookNode:
    cell = copy.deepcopy(cell)
    if cell.cell_type == "code":
        cell.outputs = []
        cell.execution_count = None
    return cell


def _record(notebook: nbformat.NotebookNode) -> dict[str, str]:
    return {"source": notebook.metadata.get(BUILD_RECORD_KEY, {}).get("source", ""),
            "cells": {cell.id: cell.source for cell in notebook.cells if "id" in cell}}


def fresh_copy(student_notebook: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The student's new copy of a generated student notebook: no outputs, no run numbers,
    and a record of the lecturer's version for later updates."""
    notebook = copy.deepcopy(student_notebook)
    notebook.cells = [_clean(cell) for cell in notebook.cells]
    notebook.metadata[COPY_RECORD_KEY] = _record(notebook)
    notebook.metadata.pop(BUILD_RECORD_KEY, None)
    return notebook


def _kept_cells(cell_source: str, why: str) -> list[nbformat.NotebookNode]:
    note = nbformat.v4.new_markdown_cell(
        f"**Kept from your earlier copy.** {why} What you had typed is in the cell below, "
        "as you left it: it is not run and not graded. Copy what you need into the exercise.")
    kept = nbformat.v4.new_raw_cell(cell_source)
    for cell in (note, kept):
        cell.metadata["tags"] = [KEPT_TAG]
    return [note, kept]


def merge_copy(mine: nbformat.NotebookNode,
               lecturers: nbformat.NotebookNode) -> tuple[nbformat.NotebookNode, list[str]]:
    """The student's copy ``mine`` brought up to date with the lecturer's student notebook.

    Returns
    -------
    merged : NotebookNode
        The lecturer's cells with the student's answers, added cells and kept cells;
        equal to ``mine`` (as JSON) when there is nothing to bring.
    changes : list of str
        What changed, one line each, in the student's words ("1.2: the given data or the
        check changed; your answer is kept").
    """
    record = mine.metadata.get(COPY_RECORD_KEY) or {}
    base = dict(record.get("cells") or {})
    if not base:  # a copy made before copies kept a record: the lecturer's version is the base
        base = {cell.id: cell.source for cell in lecturers.cells if "id" in cell}
    new_by_id = {cell.id: cell for cell in lecturers.cells if "id" in cell}
    mine_by_id = {cell.get("id"): cell for cell in mine.cells}
    names_new, names_mine = _section_names(lecturers), _section_names(mine)
    changes: list[str] = []

    # The student's cells that are not the lecturer's (added, or kept), after their anchor.
    following: dict[str | None, list[nbformat.NotebookNode]] = {}
    anchor: str | None = None
    for cell in mine.cells:
        cell_id = cell.get("id")
        if cell_id in new_by_id:
            anchor = cell_id
            continue
        if cell_id in base:  # the lecturer's cell, which the lecturer's new version has not
            if cell.source == base[cell_id]:
                changes.append(f"{names_mine.get(cell_id)}: removed by the lecturer")
            else:
                changes.append(f"{names_mine.get(cell_id)}: removed or renamed by the lecturer; "
                               "what you typed there is kept, marked, in a cell \"Kept from your "
                               "earlier copy\"")
                following.setdefault(anchor, []).extend(_kept_cells(
                    cell.source, f"Exercise {names_mine.get(cell_id)} was removed or renamed by "
                                 "the lecturer."))
            continue
        following.setdefault(anchor, []).append(cell)  # the student's own cell, as it is

    cells = list(following.get(None, []))
    for new_cell in lecturers.cells:
        cell_id = new_cell.get("id")
        name = names_new.get(cell_id)
        own = mine_by_id.get(cell_id)
        orphans: dict[str, list[str]] = {}
        kept_here: list[nbformat.NotebookNode] = []
        if own is None:
            merged_cell = _clean(new_cell)
            changes.append(f"{name}: restored (it was missing from your copy)" if cell_id in base
                           else f"{name}: new in the lecturer's version")
        elif new_cell.cell_type != "code" or own.cell_type != "code":
            # Text: the lecturer's when the lecturer changed it; else the student's, as it is.
            lecturer_changed = base.get(cell_id, new_cell.source) != new_cell.source
            student_changed = own.source != base.get(cell_id, own.source)
            if own.cell_type == new_cell.cell_type and not lecturer_changed:
                merged_cell = copy.deepcopy(own)
                merged_cell.metadata = copy.deepcopy(new_cell.metadata)
            else:
                merged_cell = _clean(new_cell)
                if own.source != new_cell.source:
                    changes.append(f"{name}: the text changed")
                if student_changed and own.source != new_cell.source:
                    changes.append(f"{name}: you had edited this text; your version is kept, "
                                   "marked, in a cell \"Kept from your earlier copy\"")
                    kept_here = _kept_cells(own.source, f"The lecturer changed a text of {name} "
                                                        "that you had edited.")
        else:
            merge = _merge_code(base.get(cell_id, new_cell.source), own.source, new_cell.source)
            orphans = merge.orphans
            merged_cell = copy.deepcopy(own)
            merged_cell.metadata = copy.deepcopy(new_cell.metadata)
            if merge.source != own.source:
                merged_cell.source = merge.source
                merged_cell.outputs, merged_cell.execution_count = [], None
                if len(merge.replaced) == 0 or base.get(cell_id) != new_cell.source:
                    changes.append(f"{name}: the given data or the check changed; your answer "
                                   "is kept")
            for line in merge.replaced:
                changes.append(f"{name}: you had changed the lecturer's line {line.strip()!r}; "
                               "it is the lecturer's again (the exercise is graded with it)")
            for key in orphans:
                changes.append(f"{name}: the exercise no longer has your {key}; what you typed "
                               "is kept, marked, in a cell \"Kept from your earlier copy\"")
        cells.append(merged_cell)
        cells.extend(kept_here)
        for key, lines in orphans.items():
            cells.extend(_kept_cells("\n".join(lines),
                                     f"Exercise {name} no longer has your {key} (the lecturer "
                                     "renamed or removed it)."))
        cells.extend(following.get(cell_id, []))

    merged = copy.deepcopy(mine)
    merged.cells = cells
    for key, value in lecturers.metadata.items():
        if key != BUILD_RECORD_KEY:
            merged.metadata[key] = copy.deepcopy(value)
    merged.metadata[COPY_RECORD_KEY] = _record(lecturers)
    merged.metadata.pop(BUILD_RECORD_KEY, None)
    merged.nbformat, merged.nbformat_minor = lecturers.nbformat, lecturers.nbformat_minor
    return merged, changes


@dataclass
class CopyReport:
    """What ``copy`` did to one notebook of the student's folder."""

    copy: Path
    status: str  # "new", "updated", "up to date", "unfinished copy replaced"
    changes: list[str] = field(default_factory=list)
    backup: Path | None = None

    def lines(self, shown=str) -> list[str]:
        """The report as lines for a terminal or a notebook."""
        head = f"{shown(self.copy)}: {self.status}"
        if self.backup is not None:
            head += f" (the old copy is kept as {shown(self.backup)})"
        return [head] + [f"  {change}" for change in self.changes]


def _backup_path(target: Path, suffix: str = "") -> Path:
    folder = target.parent / BACKUP_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    candidate = folder / f"{target.stem}{suffix}-{stamp}.ipynb"
    number = 2
    while candidate.exists():
        candidate = folder / f"{target.stem}{suffix}-{stamp}-{number}.ipynb"
        number += 1
    return candidate


def _read_copy(path: Path) -> nbformat.NotebookNode | None:
    """The student's copy, or None when it is not a complete notebook."""
    try:
        notebook = nbformat.read(path, as_version=4)
        nbformat.validate(notebook)
    except (OSError, ValueError, UnicodeDecodeError, nbformat.ValidationError, KeyError,
            AttributeError, TypeError):
        return None
    return notebook


def update_copies(target_dir: Path, student_dir: Path) -> list[CopyReport]:
    """Make or update the student's copy of every student notebook (see the module docstring).

    Parameters
    ----------
    target_dir
        The student's folder, ``notebooks/my_exercises/``; made when missing.
    student_dir
        The generated student notebooks, ``notebooks/exercises/student/``.

    Returns
    -------
    list of CopyReport
        One per student notebook, in name order.

    Raises
    ------
    ValueError
        ``student_dir`` holds no student notebook.
    course.atomic.AtomicWriteError
        A copy or backup could not be written (the copies written before are complete,
        the one being written is unchanged).
    """
    target_dir, student_dir = Path(target_dir), Path(student_dir)
    sources = sorted(student_dir.glob("*.ipynb"))
    if not sources:
        raise ValueError(f"no student notebooks (*.ipynb) in {student_dir}: run "
                         "`python -m course.exercises build`, or name the folder with --student")
    target_dir.mkdir(parents=True, exist_ok=True)
    reports = []
    for source in sources:
        lecturers = nbformat.read(source, as_version=4)
        target = target_dir / source.name
        if not target.exists():
            atomic.write_notebook(target, fresh_copy(lecturers))
            reports.append(CopyReport(target, "new"))
            continue
        mine = _read_copy(target)
        if mine is None:
            backup = _backup_path(target, "-unfinished")
            atomic.write_bytes(backup, target.read_bytes())
            atomic.write_notebook(target, fresh_copy(lecturers))
            reports.append(CopyReport(
                target, "unfinished copy replaced", ["it was not a complete notebook (a copy cut "
                                                     "off by a full disk or a kill?): a fresh copy "
                                                     "is made"], backup))
            continue
        merged, changes = merge_copy(mine, lecturers)
        if nbformat.writes(merged) == nbformat.writes(mine):
            reports.append(CopyReport(target, "up to date"))
            continue
        backup = _backup_path(target)
        atomic.write_bytes(backup, target.read_bytes())
        atomic.write_notebook(target, merged)
        if not changes:
            changes = ["nothing you see changed (the copy now records the lecturer's version)"]
        reports.append(CopyReport(target, "updated", changes, backup))
    return reports
