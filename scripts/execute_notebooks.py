"""Re-execute notebooks in place so that their stored outputs match a fresh run.

nbval compares the stored outputs with a fresh run, so run this after changing a
notebook or the code it calls, then commit the notebooks:

    .venv/bin/python scripts/execute_notebooks.py              # every notebook
    .venv/bin/python scripts/execute_notebooks.py notebooks/01_point_onto_plane.ipynb

A notebook may also lie outside the checkout. Without arguments it runs every
notebook under notebooks/ except the students' own copies (notebooks/my_exercises/)
and the backups kept by ``python -m course.exercises build --force``.

Cell timing metadata is not recorded and execution counts are renumbered from 1,
so that re-running an unchanged notebook gives an unchanged file; the cells' sources
(a student's typed answers included) are kept as they are. The work is done by
``course.exercises.execute``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the checkout's course package, also without an install

from course.exercises.execute import clean_metadata, execute_notebook  # noqa: E402

__all__ = ["clean_metadata", "execute", "main"]

#: Folders under notebooks/ that hold people's own work, not the workbook's notebooks.
NOT_THE_WORKBOOKS = ("my_exercises", "backups", ".ipynb_checkpoints")


def execute(path: Path, timeout: int = 600) -> float:
    """Execute one notebook in place (see ``course.exercises.execute.execute_notebook``)."""
    return execute_notebook(path, timeout)


def _shown(path: Path) -> str:
    """The path relative to the checkout when it is inside it, else as given."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", type=Path)
    args = parser.parse_args(argv)
    if args.paths:
        paths = list(args.paths)
    else:
        paths = [path for path in sorted((ROOT / "notebooks").glob("**/*.ipynb"))
                 if not set(path.relative_to(ROOT).parts) & set(NOT_THE_WORKBOOKS)]
    missing = [str(path) for path in paths if not path.is_file()]
    if missing:
        print(f"error: no notebook at {', '.join(missing)}", file=sys.stderr)
        return 2
    for path in paths:
        elapsed = execute(path)
        print(f"{elapsed:6.2f} s  {_shown(path)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
