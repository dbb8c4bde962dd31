"""Build the student and solution versions of the exercise notebooks from one source.

``python -m course.exercises COMMAND``: the command line above both the builder
(:mod:`course.exercises.builder`) and the lecturer's grading tools
(:mod:`course.grading.autograder`), which it loads only for ``autograder`` and ``release``.
The builder itself knows nothing of grading.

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
``python -m course.exercises copy [--to FOLDER]``
    Make the student's own copies in ``notebooks/my_exercises/``, or bring them up to
    date with the lecturer's corrections, answers kept (:mod:`course.exercises.update`).
``python -m course.exercises autograder OUT/`` and ``release OUT/``
    The lecturer's autograders and the student release (:mod:`course.grading.autograder`).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

from course.atomic import AtomicWriteError, describe_os_error
from course.cli import OneLineParser
from course.exercises import folders
from course import atomic
from course.exercises import update
from course.exercises.builder import (EditedNotebookError, MarkerError, MissingFolderError, _compare, _shown,
                                      build, unexecuted_notebooks)
__all__ = ["main"]


def _existing_folder(text: str) -> Path:
    """An argparse type: a folder that exists."""
    path = Path(text)
    if not path.exists():
        raise argparse.ArgumentTypeError(f"{text} does not exist")
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a file, not a folder")
    return path


def _cannot_write_in(path: Path) -> str | None:
    """Why files cannot be written in the folder ``path`` (made if missing), or None."""
    if path.exists() and not path.is_dir():
        return f"{path} is a file, not a folder"
    existing = path
    while not existing.exists() and existing.parent != existing:
        existing = existing.parent
    if not existing.is_dir():
        return f"{path} cannot be made: {existing} is a file, not a folder"
    if not os.access(existing, os.W_OK | os.X_OK):
        return f"{path}: permission denied (cannot write in {existing})"
    return None


def _output_folder(text: str) -> Path:
    """An argparse type: a folder that exists or can be made, and can be written in."""
    problem = _cannot_write_in(Path(text))
    if problem:
        raise argparse.ArgumentTypeError(problem)
    return Path(text)


def _seed(text: str) -> int:
    """An argparse type: a whole number ≥ 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"the seed must be a whole number ≥ 0, not {text!r}")
    return value


def _date(text: str):
    """An argparse type: a date YYYY-MM-DD."""
    import datetime

    try:
        return datetime.date.fromisoformat(text)
    except ValueError as problem:
        raise argparse.ArgumentTypeError(f"{text!r} is not a date YYYY-MM-DD ({problem})") from None


class _Interruption:
    """Within, Ctrl-C (SIGINT) is remembered: whatever exception it causes deep inside a
    running notebook's client (a dead kernel, a failed clean-up), the command can tell that
    it was interrupted, say so in one line and exit 130."""

    def __init__(self) -> None:
        self.happened = False
        self._previous = None

    def __enter__(self) -> "_Interruption":
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._interrupt)
        return self

    def _interrupt(self, number, frame) -> None:
        self.happened = True
        raise KeyboardInterrupt

    def __exit__(self, *exception) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)

    def caused(self, problem: BaseException) -> bool:
        return self.happened or isinstance(problem, KeyboardInterrupt)


def _one_line(problem: BaseException) -> str:
    """An error as one line: an OSError names its file and the reason ("disk full")."""
    if isinstance(problem, OSError) and not isinstance(problem, AtomicWriteError):
        where = f"{problem.filename}: " if problem.filename else ""
        return f"{where}{describe_os_error(problem)}"
    return " ".join(str(problem).split())


def _folder_arguments(parser: argparse.ArgumentParser, writes: bool = False) -> None:
    """--root, --source, --solutions, --student; ``writes``: the last two are written to."""
    output = _output_folder if writes else Path
    parser.add_argument("--root", type=_existing_folder, help="the workbook's folder (default: the "
                        "checkout this module is in, or else the current folder)")
    parser.add_argument("--source", type=_existing_folder,
                        help="folder of the sources (ROOT/exercises/source)")
    parser.add_argument("--solutions", type=output,
                        help="folder of the solution notebooks (ROOT/notebooks/exercises/solutions)")
    parser.add_argument("--student", type=output,
                        help="folder of the student notebooks (ROOT/notebooks/exercises/student)")


def _resolve_folders(args) -> dict[str, Path]:
    if args.root is None:
        defaults = {"source_dir": folders.SOURCE_DIR, "solutions_dir": folders.SOLUTIONS_DIR,
                    "student_dir": folders.STUDENT_DIR}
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
    """``autograder OUT/`` and ``release OUT/`` (see :mod:`course.grading.autograder`)."""
    autograder = commands.add_parser("autograder", help="write an otter-grader autograder and the "
                                     "student notebook of every set (for course.grade and Gradescope)")
    autograder.add_argument("out", type=_output_folder, help="folder to write, e.g. autograder/")
    autograder.add_argument("names", nargs="*", help="sets to build, e.g. 01_point_onto_plane")
    autograder.add_argument("--seed", type=_seed, default=None,
                            help="seed of the graded random cases (default: a fresh secret one)")
    autograder.add_argument("--no-zip", action="store_true", help="skip the otter-grader zip files")
    release = commands.add_parser("release", help="write the student release: no solutions, "
                                  "no hidden tests, no autograder")
    release.add_argument("out", type=_output_folder, help="an empty or new folder, e.g. release/")
    release.add_argument("--today", type=_date, default=None,
                         help="the date that decides which solutions are released (YYYY-MM-DD)")


def _run_lecturer_command(args: argparse.Namespace) -> int:
    try:
        from course.grading import autograder
    except ImportError:
        print("error: the grading tools (course/grading/autograder.py) are not part of the student release",
              file=sys.stderr)
        return 2
    interruption = _Interruption().__enter__()
    try:
        if args.command == "autograder":
            written = autograder.build_autograders(args.out, args.names, seed=args.seed,
                                                   otter_zip=not args.no_zip)
        else:
            written = autograder.release(args.out, today=args.today)
    except BaseException as problem:
        if interruption.caused(problem):
            print(f"interrupted: {args.command} stopped; {args.out} may hold part of its files "
                  "(each of them whole); run it again into a new folder", file=sys.stderr)
            return 130
        if not isinstance(problem, (MarkerError, ValueError, RuntimeError, OSError)):
            raise
        print(f"error: {_one_line(problem)}", file=sys.stderr)
        return 2
    finally:
        interruption.__exit__()
    for path in written:
        print(f"wrote {path}")
    return 0


def _copy_command(args: argparse.Namespace, chosen: dict[str, Path]) -> int:
    """``copy``: make the student's copies, or bring them up to date (course.exercises.update)."""
    target = args.to
    if target is None:
        target = chosen["student_dir"].parent.parent / folders.MY_EXERCISES_DIR.name
    backups = target / update.BACKUP_FOLDER
    try:
        reports = update.update_copies(target, chosen["student_dir"])
    except atomic.AtomicWriteError as problem:
        print(f"error: {problem}; the copies written before it are complete", file=sys.stderr)
        return 1
    except ValueError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"interrupted: every copy is either updated or as it was (backups in {backups})",
              file=sys.stderr)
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
          f"updated copy is in {shown(backups)}/)")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m course.exercises",
                                     description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    build_command = commands.add_parser("build", help="generate the student and solution notebooks")
    build_command.add_argument("names", nargs="*", help="sources to build, e.g. 01_point_onto_plane")
    build_command.add_argument("--no-execute", action="store_true",
                               help="write the notebooks without running them (no outputs)")
    build_command.add_argument("--force", action="store_true",
                               help="also overwrite edited notebooks, after keeping a backup")
    check_command = commands.add_parser(
        "check", help="exit 1 when a generated notebook is stale, was edited or has no outputs")
    copy_command = commands.add_parser(
        "copy", help="make or update the student's own copies (answers kept, backups kept)")
    copy_command.add_argument("--to", type=Path, help="the folder (default: notebooks/my_exercises)")
    _folder_arguments(build_command, writes=True)
    for command in (check_command, copy_command):
        _folder_arguments(command)
    _add_lecturer_commands(commands)
    args = parser.parse_args(argv)
    if args.command in _LECTURER_COMMANDS:
        return _run_lecturer_command(args)
    chosen = _resolve_folders(args)
    if args.command == "build":
        for option, name in (("--solutions", "solutions_dir"), ("--student", "student_dir")):
            problem = _cannot_write_in(chosen[name])
            if problem:
                print(f"error: {option}: {problem}", file=sys.stderr)
                return 2
    written: list[Path] = []
    interruption = _Interruption().__enter__()

    def wrote(line: str) -> None:
        print(line, flush=True)
        if line.startswith("wrote "):
            written.append(Path(line[len("wrote "):]))

    try:
        if args.command == "build":
            build(args.names, execute=not args.no_execute, force=args.force, log=wrote, **chosen)
            return 0
        if args.command == "copy":
            return _copy_command(args, chosen)
        stale, edited = _compare(**chosen)
        unexecuted = unexecuted_notebooks(**chosen)
    except EditedNotebookError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 1
    except (MarkerError, MissingFolderError) as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    except BaseException as problem:
        kept = (f"; {len(written)} notebooks were written whole (listed above), every other one "
                "keeps its previous version") if args.command == "build" else ""
        if interruption.caused(problem):
            print(f"interrupted: {args.command} stopped{kept}", file=sys.stderr)
            return 130
        if isinstance(problem, OSError):
            print(f"error: {_one_line(problem)}{kept}", file=sys.stderr)
            return 2
        if type(problem).__name__ not in ("CellExecutionError", "CellTimeoutError", "DeadKernelError"):
            raise
        first = next((line for line in str(problem).splitlines() if line.strip()), type(problem).__name__)
        print(f"error: a notebook failed to run ({' '.join(first.split())[:200]}); it was not "
              "written, the others keep their previous version", file=sys.stderr)
        return 1
    finally:
        interruption.__exit__()
    for problem in stale:
        print(f"stale: {problem}", file=sys.stderr)
    for problem in edited:
        print(f"edited: {problem}", file=sys.stderr)
    for problem in unexecuted:
        print(f"no outputs: {problem}", file=sys.stderr)
    if stale or unexecuted:
        print("run `python -m course.exercises build` and commit the notebooks", file=sys.stderr)
    if edited:
        print("an edited notebook is not overwritten by `build` (use --force, which keeps a "
              "backup); students work in notebooks/my_exercises/ instead", file=sys.stderr)
    if stale or edited or unexecuted:
        return 1
    print("the student and solution notebooks are up to date")
    return 0


if __name__ == "__main__":
    sys.exit(main())
