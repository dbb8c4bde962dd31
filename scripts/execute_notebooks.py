"""Re-execute notebooks in place so that their stored outputs match a fresh run.

nbval compares the stored outputs with a fresh run, so run this after changing a
notebook or the code it calls, then commit the notebooks:

    .venv/bin/python scripts/execute_notebooks.py              # every notebook
    .venv/bin/python scripts/execute_notebooks.py notebooks/01_point_onto_plane.ipynb

Cell timing metadata is not recorded and execution counts are renumbered from 1,
so that re-running an unchanged notebook gives an unchanged file.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[1]

# The same environment as the test run (tests/conftest.py): EGL without a display.
from course._display import select_offscreen_window  # noqa: E402

select_offscreen_window()


def clean_metadata(notebook: nbformat.NotebookNode) -> None:
    """Drop metadata that changes from run to run and means nothing to a reader."""
    for cell in notebook.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("collapsed", None)
        cell.metadata.pop("scrolled", None)
    notebook.metadata.pop("widgets", None)
    notebook.metadata["kernelspec"] = {
        "display_name": "Python 3 (ipykernel)",
        "language": "python",
        "name": "python3",
    }


def execute(path: Path, timeout: int = 600) -> float:
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=timeout,
        kernel_name="python3",
        record_timing=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    start = time.perf_counter()
    client.execute()
    elapsed = time.perf_counter() - start
    clean_metadata(notebook)
    nbformat.write(notebook, path)
    return elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", type=Path)
    args = parser.parse_args(argv)
    paths = args.paths or sorted((ROOT / "notebooks").glob("**/*.ipynb"))
    paths = [p for p in paths if ".ipynb_checkpoints" not in p.parts]
    for path in paths:
        elapsed = execute(path)
        print(f"{elapsed:6.2f} s  {path.relative_to(ROOT) if path.is_absolute() else path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
