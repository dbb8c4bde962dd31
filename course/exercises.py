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

Commands
--------
``python -m course.exercises build [--no-execute] [NAME ...]``
    Generate both versions of every source (or of the named ones, e.g.
    ``01_point_onto_plane``) and execute them with ``scripts/execute_notebooks.py``,
    so that the stored outputs are those of a fresh run.
``python -m course.exercises check``
    Exit with status 1 when a committed notebook is stale: when its cells (type,
    source, tags) differ from what ``build`` would generate now, or when one is
    missing or has no source. Outputs are not compared here; nbval compares them.
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat

from course.points import with_points

__all__ = [
    "ROOT", "SOURCE_DIR", "SOLUTIONS_DIR", "STUDENT_DIR",
    "MarkerError", "student_version", "solution_version",
    "build", "stale_notebooks", "main",
]

ROOT = Path(__file__).resolve().parents[1]
SOURCE_DIR = ROOT / "exercises" / "source"
SOLUTIONS_DIR = ROOT / "notebooks" / "exercises" / "solutions"
STUDENT_DIR = ROOT / "notebooks" / "exercises" / "student"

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


def _sources(names: Sequence[str] = ()) -> list[Path]:
    paths = sorted(SOURCE_DIR.glob("*.ipynb"))
    if names:
        wanted = {Path(name).stem for name in names}
        unknown = wanted - {path.stem for path in paths}
        if unknown:
            raise SystemExit(f"no exercise source named {', '.join(sorted(unknown))} in exercises/source/")
        paths = [path for path in paths if path.stem in wanted]
    return paths


def _generated(path: Path) -> dict[Path, nbformat.NotebookNode]:
    source = nbformat.read(path, as_version=4)
    return {
        SOLUTIONS_DIR / path.name: solution_version(source, path.name),
        STUDENT_DIR / path.name: student_version(source, path.name),
    }


def _execute(paths: Sequence[Path]) -> None:
    """Run ``scripts/execute_notebooks.py`` on the paths: one way of storing outputs."""
    script = ROOT / "scripts" / "execute_notebooks.py"
    specification = importlib.util.spec_from_file_location("execute_notebooks", script)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    module.main([str(path) for path in paths])


def build(names: Sequence[str] = (), execute: bool = True) -> list[Path]:
    """Write both versions of every (or every named) source; execute them unless told not to."""
    written = []
    for path in _sources(names):
        for target, notebook in _generated(path).items():
            target.parent.mkdir(parents=True, exist_ok=True)
            nbformat.write(notebook, target)
            written.append(target)
    if execute and written:
        _execute(written)
    return written


def _cells_signature(notebook: nbformat.NotebookNode) -> list[tuple[str, str, tuple[str, ...]]]:
    return [(cell.cell_type, cell.source, tuple(cell.get("metadata", {}).get("tags", [])))
            for cell in notebook.cells]


def stale_notebooks() -> list[str]:
    """Why each committed generated notebook is stale; empty when all are up to date."""
    problems = []
    expected_paths = set()
    for path in _sources():
        for target, notebook in _generated(path).items():
            expected_paths.add(target)
            shown = target.relative_to(ROOT)
            if not target.exists():
                problems.append(f"{shown} is missing")
                continue
            committed = nbformat.read(target, as_version=4)
            if _cells_signature(committed) != _cells_signature(notebook):
                problems.append(f"{shown} differs from its source {path.relative_to(ROOT)}")
    for directory in (SOLUTIONS_DIR, STUDENT_DIR):
        for target in sorted(directory.glob("*.ipynb")):
            if target not in expected_paths:
                problems.append(f"{target.relative_to(ROOT)} has no source in exercises/source/")
    return problems


_LECTURER_COMMANDS = ("autograder", "release")


def _add_lecturer_commands(commands: argparse._SubParsersAction) -> None:
    """``autograder OUT/`` and ``release OUT/`` (see :mod:`course.autograder`)."""
    autograder = commands.add_parser("autograder", help="write an otter-grader autograder and the "
                                     "student notebook of every set (for course.grade and Gradescope)")
    autograder.add_argument("out", type=Path, help="folder to write, e.g. autograder/")
    autograder.add_argument("names", nargs="*", help="sets to build, e.g. 01_point_onto_plane")
    autograder.add_argument("--seed", type=int, default=None,
                            help="seed of the graded random cases (default: a fresh secret one)")
    autograder.add_argument("--no-zip", action="store_true", help="skip the otter-grader zip files")
    release = commands.add_parser("release", help="write the student release: no solutions, "
                                  "no hidden tests, no autograder")
    release.add_argument("out", type=Path, help="an empty or new folder, e.g. release/")
    release.add_argument("--today", default=None,
                         help="the date that decides which solutions are released (YYYY-MM-DD)")


def _run_lecturer_command(args: argparse.Namespace) -> int:
    import datetime

    try:
        from course import autograder
    except ImportError:
        print("error: the grading tools (course/autograder.py) are not part of the student release",
              file=sys.stderr)
        return 2
    try:
        if args.command == "autograder":
            written = autograder.build_autograders(args.out, args.names, seed=args.seed,
                                                   otter_zip=not args.no_zip)
        else:
            today = datetime.date.fromisoformat(args.today) if args.today else None
            written = autograder.release(args.out, today=today)
    except (MarkerError, ValueError, RuntimeError) as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m course.exercises",
                                     description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    build_command = commands.add_parser("build", help="generate the student and solution notebooks")
    build_command.add_argument("names", nargs="*", help="sources to build, e.g. 01_point_onto_plane")
    build_command.add_argument("--no-execute", action="store_true",
                               help="write the notebooks without running them (no outputs)")
    commands.add_parser("check", help="exit 1 when a generated notebook is stale")
    _add_lecturer_commands(commands)
    args = parser.parse_args(argv)
    if args.command in _LECTURER_COMMANDS:
        return _run_lecturer_command(args)
    try:
        if args.command == "build":
            for path in build(args.names, execute=not args.no_execute):
                print(f"wrote {path.relative_to(ROOT)}")
            return 0
        problems = stale_notebooks()
    except MarkerError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for problem in problems:
        print(f"stale: {problem}", file=sys.stderr)
    if problems:
        print("run `python -m course.exercises build` and commit the notebooks", file=sys.stderr)
        return 1
    print("the student and solution notebooks are up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
