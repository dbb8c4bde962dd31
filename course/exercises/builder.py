"""Build the student and solution versions of the exercise notebooks from one source.

Builds the exercise notebooks ``notebooks/exercises/{student,solutions}/01–05``.

The lecturer writes each exercise set once, as ``exercises/source/NN_topic.ipynb``
(no outputs needed), with solution markers; this module generates

* ``notebooks/exercises/solutions/NN_topic.ipynb``: the source with the marker
  lines removed, hidden tests kept: every check shows ✓;
* ``notebooks/exercises/student/NN_topic.ipynb``: solutions replaced by
  placeholders, hidden tests removed: every check shows "not answered yet".

Both are committed with their outputs and run under nbval.

Markers
-------
In code cells:

``answer = 19 / 3  ### SOLUTION``
    One line: in the student version the right-hand side becomes ``...``
    (``answer = ...  # your answer here``); ``v, a = -n / 3, 7 / 3  ### SOLUTION``
    becomes ``v, a = ..., ...  # your answer here``.
``### BEGIN SOLUTION`` … ``### END SOLUTION``
    A block (e.g. a function body): in the student version the block, markers
    included, becomes one line ``...  # your code here`` at the indentation of
    ``### BEGIN SOLUTION``; a function whose body is ``...`` returns None, which
    the checks report as "not answered yet".
A code cell tagged ``hidden-tests``
    Kept in the solution version, removed from the student version.

In markdown cells, ``<!-- BEGIN SOLUTION -->`` … ``<!-- END SOLUTION -->`` (each on a
line of its own) encloses text removed from the student version, e.g. a worked
explanation.

In the solution version, every marker line is removed, the ``### SOLUTION`` comment
is stripped, and the first heading gets " (solutions)".

The command line is :mod:`course.exercises.__main__` (``python -m course.exercises``).
"""

from __future__ import annotations

import copy
import hashlib
import json
import re
import shutil
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat

from course.exercises import folders
from course.exercises.points import with_points

__all__ = [
    "MarkerError", "MissingFolderError", "EditedNotebookError",
    "student_version", "solution_version", "build", "stale_notebooks", "edited_notebooks",
    "edited_since_build", "copy_for_student", "BUILD_RECORD_KEY", "HIDDEN_TESTS_TAG",
]


#: Notebook metadata in which ``build`` records the fingerprint of the cells it wrote.
BUILD_RECORD_KEY = "course_exercises"

HIDDEN_TESTS_TAG = "hidden-tests"
ANSWER_PLACEHOLDER = "...  # your answer here"
CODE_PLACEHOLDER = "...  # your code here"

_INLINE = re.compile(r"^(?P<target>\s*[^=#]+?)\s*=\s*(?P<value>.+?)\s*###\s*SOLUTION\s*$")
_BEGIN_CODE = re.compile(r"^(?P<indent>\s*)###\s*BEGIN SOLUTION\s*$")
_END_CODE = re.compile(r"^\s*###\s*END SOLUTION\s*$")
_BEGIN_TEXT = re.compile(r"^\s*<!--\s*BEGIN SOLUTION\s*-->\s*$")
_END_TEXT = re.compile(r"^\s*<!--\s*END SOLUTION\s*-->\s*$")


class MarkerError(ValueError):
    """A source notebook whose solution markers do not pair up or cannot be read."""


@dataclass(frozen=True)
class _Where:
    notebook: str
    cell: int

    def __str__(self) -> str:
        return f"{self.notebook}, cell {self.cell}"


def _transform_code(source: str, where: _Where, student: bool) -> str:
    lines = source.split("\n")
    output: list[str] = []
    inside: str | None = None  # the indentation of the open BEGIN marker
    for line in lines:
        if _BEGIN_CODE.match(line):
            if inside is not None:
                raise MarkerError(f"{where}: ### BEGIN SOLUTION inside another solution block")
            inside = _BEGIN_CODE.match(line).group("indent")
            if student:
                output.append(inside + CODE_PLACEHOLDER)
            continue
        if _END_CODE.match(line):
            if inside is None:
                raise MarkerError(f"{where}: ### END SOLUTION without ### BEGIN SOLUTION")
            inside = None
            continue
        if inside is not None:
            if not student:
                output.append(line)
            continue
        if "### SOLUTION" in line:
            match = _INLINE.match(line)
            if match is None:
                raise MarkerError(f"{where}: '### SOLUTION' must end a line 'name = value  ### SOLUTION', "
                                  f"not {line.strip()!r}")
            if student:
                target = match.group("target")
                # v, a = ... would fail to unpack: one ... per name.
                names = len([name for name in target.split(",") if name.strip()])
                placeholder = ", ".join(["..."] * names) + ANSWER_PLACEHOLDER[3:]
                output.append(f"{target} = {placeholder}")
            else:
                output.append(f"{match.group('target')} = {match.group('value')}")
            continue
        output.append(line)
    if inside is not None:
        raise MarkerError(f"{where}: ### BEGIN SOLUTION without ### END SOLUTION")
    return "\n".join(output)


def _transform_markdown(source: str, where: _Where, student: bool) -> str:
    output: list[str] = []
    inside = False
    for line in source.split("\n"):
        if _BEGIN_TEXT.match(line):
            if inside:
                raise MarkerError(f"{where}: <!-- BEGIN SOLUTION --> inside another solution block")
            inside = True
            continue
        if _END_TEXT.match(line):
            if not inside:
                raise MarkerError(f"{where}: <!-- END SOLUTION --> without <!-- BEGIN SOLUTION -->")
            inside = False
            continue
        if inside and student:
            continue
        output.append(line)
    if inside:
        raise MarkerError(f"{where}: <!-- BEGIN SOLUTION --> without <!-- END SOLUTION -->")
    return "\n".join(output).strip("\n")


def _version(source: nbformat.NotebookNode, name: str, student: bool) -> nbformat.NotebookNode:
    notebook = copy.deepcopy(source)
    cells = []
    for index, cell in enumerate(notebook.cells):
        where = _Where(name, index)
        tags = cell.get("metadata", {}).get("tags", [])
        if cell.cell_type == "code":
            if student and HIDDEN_TESTS_TAG in tags:
                continue
            cell.source = _transform_code(cell.source, where, student)
            cell.outputs = []
            cell.execution_count = None
        elif cell.cell_type == "markdown":
            cell.source = _transform_markdown(cell.source, where, student)
        cells.append(cell)
    if not student and cells and cells[0].cell_type == "markdown":
        first, _, rest = cells[0].source.partition("\n")
        if first.startswith("# "):
            cells[0].source = first + " (solutions)" + ("\n" + rest if rest else "")
    notebook.cells = cells
    return with_points(notebook)


def student_version(source: nbformat.NotebookNode, name: str = "notebook") -> nbformat.NotebookNode:
    """The student notebook: solutions replaced by placeholders, hidden tests removed."""
    return _version(source, name, student=True)


def solution_version(source: nbformat.NotebookNode, name: str = "notebook") -> nbformat.NotebookNode:
    """The solution notebook: marker lines removed, hidden tests kept."""
    return _version(source, name, student=False)


def _folders(source_dir: Path | None, solutions_dir: Path | None,
             student_dir: Path | None) -> tuple[Path, Path, Path]:
    # Read at call time, so that a changed folders.SOURCE_DIR (or another folder) is seen.
    return (Path(source_dir) if source_dir is not None else folders.SOURCE_DIR,
            Path(solutions_dir) if solutions_dir is not None else folders.SOLUTIONS_DIR,
            Path(student_dir) if student_dir is not None else folders.STUDENT_DIR)


def _shown(path: Path) -> str:
    """A path relative to the workbook's folder when it is inside it (with / on every platform)."""
    try:
        return path.relative_to(folders.ROOT).as_posix()
    except ValueError:
        return str(path)


def _sources(names: Sequence[str] = (), source_dir: Path | None = None,
             allow_none: bool = False) -> list[Path]:
    """The exercise sources; a folder without any is an error, never "nothing to do"."""
    source_dir = _folders(source_dir, None, None)[0]
    paths = sorted(source_dir.glob("*.ipynb"))
    if not paths and not allow_none:
        raise MissingFolderError(
            f"no exercise sources (*.ipynb) in {source_dir}: run this in the workbook's folder "
            "(a git checkout; an installed package carries no notebooks), or name the folders "
            "with --root or --source/--solutions/--student")
    if names:
        wanted = {Path(name).stem for name in names}
        unknown = wanted - {path.stem for path in paths}
        if unknown:
            raise MissingFolderError(f"no exercise source named {', '.join(sorted(unknown))} "
                                     f"in {_shown(source_dir)}")
        paths = [path for path in paths if path.stem in wanted]
    return paths


class MissingFolderError(ValueError):
    """The folders the command needs (the exercise sources) are not there."""


class EditedNotebookError(ValueError):
    """``build`` would overwrite generated notebooks that somebody edited since."""

    def __init__(self, paths: Sequence[Path]):
        self.paths = list(paths)
        names = ", ".join(_shown(path) for path in self.paths)
        super().__init__(
            f"not overwriting {names}: edited since it was built (typed answers are kept). "
            "Work in a copy (python -m course.exercises copy), or rebuild anyway with "
            "`python -m course.exercises build --force`, which first keeps a backup in "
            f"{_shown(_backup_dir(self.paths[0]))}")


def _cells_signature(notebook: nbformat.NotebookNode) -> list[tuple[str, str, tuple[str, ...]]]:
    return [(cell.cell_type, cell.source, tuple(cell.get("metadata", {}).get("tags", [])))
            for cell in notebook.cells]


def _fingerprint(notebook: nbformat.NotebookNode) -> str:
    """A hash of the cells as a reader sees them (type, source, tags), outputs ignored."""
    text = json.dumps(_cells_signature(notebook), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _record(notebook: nbformat.NotebookNode) -> str | None:
    return (notebook.metadata.get(BUILD_RECORD_KEY) or {}).get("cells_sha256")


def _generated(path: Path, solutions_dir: Path | None = None,
               student_dir: Path | None = None) -> dict[Path, nbformat.NotebookNode]:
    """Both versions of one source, each recording the fingerprint of its cells."""
    _, solutions_dir, student_dir = _folders(None, solutions_dir, student_dir)
    source = nbformat.read(path, as_version=4)
    versions = {
        solutions_dir / path.name: solution_version(source, path.name),
        student_dir / path.name: student_version(source, path.name),
    }
    for notebook in versions.values():
        notebook.metadata[BUILD_RECORD_KEY] = {"source": path.name,
                                               "cells_sha256": _fingerprint(notebook)}
    return versions


def edited_since_build(path: Path | str) -> bool:
    """Whether somebody changed the cells of a generated notebook since ``build`` wrote it.

    ``build`` records a fingerprint of the cells (type, source, tags) it wrote in the
    notebook's metadata; running the cells changes only outputs, typing an answer
    changes a source. A notebook without that record counts as not edited.
    """
    notebook = nbformat.read(Path(path), as_version=4)
    recorded = _record(notebook)
    return recorded is not None and recorded != _fingerprint(notebook)


def _backup_dir(target: Path) -> Path:
    # Beside solutions/ and student/: open in JupyterLab, not run by nbval, not in git.
    return target.parent.parent / "backups"


def _back_up(target: Path) -> Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    backup = _backup_dir(target) / f"{target.parent.name}-{target.stem}-{stamp}.ipynb"
    backup.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(target, backup)
    return backup


def _execute(paths: Sequence[Path]) -> None:
    """Store fresh outputs with ``course.exercises.execute``: one way of storing outputs."""
    from course.exercises.execute import execute_notebook

    for path in paths:
        execute_notebook(path)


def build(names: Sequence[str] = (), execute: bool = True, *, force: bool = False,
          source_dir: Path | None = None, solutions_dir: Path | None = None,
          student_dir: Path | None = None, log=None) -> list[Path]:
    """Write both versions of every (or every named) source; execute them unless told not to.

    A generated notebook that was edited since it was built (somebody typed in it) is
    never overwritten silently: without ``force`` nothing is written and
    :class:`EditedNotebookError` names the files; with ``force`` each is first copied to
    ``notebooks/exercises/backups/``.

    Returns
    -------
    list of Path
        The notebooks written.
    """
    generated = {}
    for path in _sources(names, source_dir):
        generated.update(_generated(path, solutions_dir, student_dir))
    edited = [target for target in generated if target.exists() and edited_since_build(target)]
    if edited and not force:
        raise EditedNotebookError(edited)
    for target in edited:
        backup = _back_up(target)
        if log is not None:
            log(f"kept {_shown(target)} as {_shown(backup)}")
    written = []
    for target, notebook in generated.items():
        target.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(notebook, target)
        written.append(target)
    if execute and written:
        _execute(written)
    return written


def _compare(source_dir, solutions_dir, student_dir) -> tuple[list[str], list[str]]:
    source_dir, solutions_dir, student_dir = _folders(source_dir, solutions_dir, student_dir)
    stale, edited = [], []
    expected_paths = set()
    sources = _sources(source_dir=source_dir, allow_none=True)
    generated = [target for directory in (solutions_dir, student_dir)
                 for target in sorted(directory.glob("*.ipynb"))]
    if not sources and not generated:
        _sources(source_dir=source_dir)  # nothing to compare at all: say which folder is empty
    for path in sources:
        for target, notebook in _generated(path, solutions_dir, student_dir).items():
            expected_paths.add(target)
            shown = _shown(target)
            if not target.exists():
                stale.append(f"{shown} is missing")
                continue
            committed = nbformat.read(target, as_version=4)
            recorded, now = _record(committed), _fingerprint(committed)
            expected = _record(notebook)
            if recorded is None:
                # Built before builds were recorded: stale and edited look alike.
                if now != expected:
                    stale.append(f"{shown} differs from its source {_shown(path)}")
                continue
            if recorded != expected:
                stale.append(f"{shown} differs from its source {_shown(path)} "
                             "(the source changed since it was built)")
            if now != recorded:
                edited.append(f"{shown} was edited since it was built (typed answers are kept)")
    for target in generated:
        if target not in expected_paths:
            stale.append(f"{_shown(target)} has no source in {_shown(source_dir)}/")
    return stale, edited


def stale_notebooks(source_dir: Path | None = None, solutions_dir: Path | None = None,
                    student_dir: Path | None = None) -> list[str]:
    """Why each generated notebook is stale (its source changed); empty when none is.

    A notebook that somebody edited is reported by :func:`edited_notebooks` instead.
    """
    return _compare(source_dir, solutions_dir, student_dir)[0]


def edited_notebooks(source_dir: Path | None = None, solutions_dir: Path | None = None,
                     student_dir: Path | None = None) -> list[str]:
    """Each generated notebook whose cells were edited since ``build`` wrote it."""
    return _compare(source_dir, solutions_dir, student_dir)[1]


def copy_for_student(target_dir: Path | None = None, student_dir: Path | None = None) -> list[Path]:
    """Copy the student notebooks into the student's own folder, never overwriting one.

    ``make lab`` calls this: ``notebooks/my_exercises/`` (not in git, not run by the
    tests, never written by ``build``) gets each student notebook it does not have yet.

    Returns
    -------
    list of Path
        The notebooks copied now; empty when the folder already had them all.
    """
    student_dir = _folders(None, None, student_dir)[2]
    target_dir = Path(target_dir) if target_dir is not None else folders.MY_EXERCISES_DIR
    notebooks = sorted(student_dir.glob("*.ipynb"))
    if not notebooks:
        raise MissingFolderError(f"no student notebooks (*.ipynb) in {student_dir}: run "
                                 "`python -m course.exercises build`, or name the folder with "
                                 "--student")
    copied = []
    for notebook_path in notebooks:
        target = target_dir / notebook_path.name
        if target.exists():
            continue
        notebook = nbformat.read(notebook_path, as_version=4)
        notebook.metadata.pop(BUILD_RECORD_KEY, None)  # the student's own now
        target_dir.mkdir(parents=True, exist_ok=True)
        # Exclusive creation: a notebook that appeared meanwhile is not overwritten.
        with open(target, "x", encoding="utf-8") as output:
            nbformat.write(notebook, output)
        copied.append(target)
    return copied
