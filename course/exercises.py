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
``python -m course.exercises copy [--to FOLDER]``
    Make the student's own copies in ``notebooks/my_exercises/``, or bring them up to
    date with the answers kept (:mod:`course.exercises_update`).
``python -m course.exercises check``
    Exit with status 1 when a committed notebook is stale: when its cells (type,
    source, tags) differ from what ``build`` would generate now, or when one is
    missing or has no source. Outputs are not compared here; nbval compares them.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import re
import shutil
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import nbformat

from course.points import with_points

__all__ = [
    "ROOT", "SOURCE_DIR", "SOLUTIONS_DIR", "STUDENT_DIR", "MY_EXERCISES_DIR",
    "MarkerError", "MissingFolderError", "EditedNotebookError",
    "student_version", "solution_version", "build", "stale_notebooks", "edited_notebooks",
    "edited_since_build", "copy_for_student", "main",
]


def _default_root() -> Path:
    """The checkout this module is in; for an installed package, the current folder."""
    checkout = Path(__file__).resolve().parents[1]
    if (checkout / "exercises" / "source").is_dir() or not (Path.cwd() / "exercises").is_dir():
        return checkout
    return Path.cwd()


ROOT = _default_root()
SOURCE_DIR = ROOT / "exercises" / "source"
SOLUTIONS_DIR = ROOT / "notebooks" / "exercises" / "solutions"
STUDENT_DIR = ROOT / "notebooks" / "exercises" / "student"
#: The student's own copies (``copy`` makes and updates them, answers kept): not in git.
MY_EXERCISES_DIR = ROOT / "notebooks" / "my_exercises"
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
    # Read at call time, so that a changed ROOT (or SOURCE_DIR, …) is seen.
    return (Path(source_dir) if source_dir is not None else SOURCE_DIR,
            Path(solutions_dir) if solutions_dir is not None else SOLUTIONS_DIR,
            Path(student_dir) if student_dir is not None else STUDENT_DIR)


def _shown(path: Path) -> str:
    """A path relative to the workbook's folder when it is inside it (with / on every platform)."""
    try:
        return path.relative_to(ROOT).as_posix()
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
    """Store fresh outputs with ``course.execute``: one way of storing outputs."""
    from course.execute import execute_notebook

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

    ``notebooks/my_exercises/`` (not in git, not run by the tests, never written by
    ``build``) gets each student notebook it does not have yet. The ``copy`` command
    (and ``make lab``) uses :func:`course.exercises_update.update_copies` instead, which
    also brings existing copies up to date with the answers kept.

    Returns
    -------
    list of Path
        The notebooks copied now; empty when the folder already had them all.
    """
    student_dir = _folders(None, None, student_dir)[2]
    target_dir = Path(target_dir) if target_dir is not None else MY_EXERCISES_DIR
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


def _folder_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--root", type=Path, help="the workbook's folder (default: the checkout "
                        "this module is in, or else the current folder)")
    parser.add_argument("--source", type=Path, help="folder of the sources (ROOT/exercises/source)")
    parser.add_argument("--solutions", type=Path,
                        help="folder of the solution notebooks (ROOT/notebooks/exercises/solutions)")
    parser.add_argument("--student", type=Path,
                        help="folder of the student notebooks (ROOT/notebooks/exercises/student)")


def _resolve_folders(args) -> dict[str, Path]:
    if args.root is None:
        defaults = {"source_dir": SOURCE_DIR, "solutions_dir": SOLUTIONS_DIR,
                    "student_dir": STUDENT_DIR}
    else:
        root = args.root.resolve()
        defaults = {"source_dir": root / "exercises" / "source",
                    "solutions_dir": root / "notebooks" / "exercises" / "solutions",
                    "student_dir": root / "notebooks" / "exercises" / "student"}
    given = {"source_dir": args.source, "solutions_dir": args.solutions,
             "student_dir": args.student}
    return {name: given[name] if given[name] is not None else defaults[name] for name in defaults}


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


def _copy_command(args: argparse.Namespace, folders: dict[str, Path]) -> int:
    """``copy``: make the student's copies, or bring them up to date (course.exercises_update)."""
    from course import atomic, exercises_update

    target = args.to
    if target is None:
        target = folders["student_dir"].parent.parent / MY_EXERCISES_DIR.name
    try:
        reports = exercises_update.update_copies(target, folders["student_dir"])
    except atomic.AtomicWriteError as problem:
        print(f"error: {problem}; the copies written before it are complete", file=sys.stderr)
        return 1
    except ValueError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: every copy is either updated or as it was (backups in "
              f"{_shown(target / exercises_update.BACKUP_FOLDER)})", file=sys.stderr)
        return 130
    workbook = target.resolve().parent.parent

    def shown(path: Path) -> str:  # relative to the workbook: notebooks/my_exercises/…
        try:
            return path.resolve().relative_to(workbook).as_posix()
        except ValueError:
            return str(path)

    for report in reports:
        for line in report.lines(shown):
            print(line)
    print(f"your exercises: {shown(target)}/ (your answers are kept; the old version of an "
          f"updated copy is in {shown(target / exercises_update.BACKUP_FOLDER)}/)")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m course.exercises",
                                     description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    build_command = commands.add_parser("build", help="generate the student and solution notebooks")
    build_command.add_argument("names", nargs="*", help="sources to build, e.g. 01_point_onto_plane")
    build_command.add_argument("--no-execute", action="store_true",
                               help="write the notebooks without running them (no outputs)")
    build_command.add_argument("--force", action="store_true",
                               help="also overwrite edited notebooks, after keeping a backup")
    check_command = commands.add_parser(
        "check", help="exit 1 when a generated notebook is stale or was edited")
    copy_command = commands.add_parser(
        "copy", help="make or update the student's own copies (answers kept, backups kept)")
    copy_command.add_argument("--to", type=Path, help="the folder (default: notebooks/my_exercises)")
    for command in (build_command, check_command, copy_command):
        _folder_arguments(command)
    _add_lecturer_commands(commands)
    args = parser.parse_args(argv)
    if args.command in _LECTURER_COMMANDS:
        return _run_lecturer_command(args)
    folders = _resolve_folders(args)
    try:
        if args.command == "build":
            written = build(args.names, execute=not args.no_execute, force=args.force,
                            log=print, **folders)
            for path in written:
                print(f"wrote {_shown(path)}")
            return 0
        if args.command == "copy":
            return _copy_command(args, folders)
        stale, edited = _compare(**folders)
    except EditedNotebookError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 1
    except (MarkerError, MissingFolderError) as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    for problem in stale:
        print(f"stale: {problem}", file=sys.stderr)
    for problem in edited:
        print(f"edited: {problem}", file=sys.stderr)
    if stale:
        print("run `python -m course.exercises build` and commit the notebooks", file=sys.stderr)
    if edited:
        print("an edited notebook is not overwritten by `build` (use --force, which keeps a "
              "backup); students work in notebooks/my_exercises/ instead", file=sys.stderr)
    if stale or edited:
        return 1
    print("the student and solution notebooks are up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
