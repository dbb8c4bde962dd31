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
    Copy the student notebooks into the student's own folder (``notebooks/my_exercises``),
    never overwriting one.
``python -m course.exercises autograder OUT/`` and ``release OUT/``
    The lecturer's autograders and the student release (:mod:`course.grading.autograder`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from course.exercises import folders
from course.exercises.builder import (EditedNotebookError, MarkerError, MissingFolderError, _compare, _shown,
                                      build, copy_for_student)

__all__ = ["main"]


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
        from course.grading import autograder
    except ImportError:
        print("error: the grading tools (course/grading/autograder.py) are not part of the student release",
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
    build_command.add_argument("--force", action="store_true",
                               help="also overwrite edited notebooks, after keeping a backup")
    check_command = commands.add_parser(
        "check", help="exit 1 when a generated notebook is stale or was edited")
    copy_command = commands.add_parser(
        "copy", help="copy the student notebooks to the student's own folder (never overwriting)")
    copy_command.add_argument("--to", type=Path, help="the folder (default: notebooks/my_exercises)")
    for command in (build_command, check_command, copy_command):
        _folder_arguments(command)
    _add_lecturer_commands(commands)
    args = parser.parse_args(argv)
    if args.command in _LECTURER_COMMANDS:
        return _run_lecturer_command(args)
    chosen = _resolve_folders(args)
    try:
        if args.command == "build":
            written = build(args.names, execute=not args.no_execute, force=args.force,
                            log=print, **chosen)
            for path in written:
                print(f"wrote {_shown(path)}")
            return 0
        if args.command == "copy":
            target = args.to
            if target is None:
                target = chosen["student_dir"].parent.parent / folders.MY_EXERCISES_DIR.name
            copied = copy_for_student(target, chosen["student_dir"])
            for path in copied:
                print(f"copied {_shown(path)}")
            print(f"your exercises: {_shown(target)} ({len(copied)} new, existing ones kept)")
            return 0
        stale, edited = _compare(**chosen)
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
