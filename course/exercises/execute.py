"""Execute notebooks in place, so that their stored outputs are those of a fresh run.

nbval compares a notebook's stored outputs with a fresh run; this module is the one
way the workbook stores outputs. ``scripts/execute_notebooks.py`` and
``python -m course.exercises build`` both use it, and it works from an installed
package as well as from the checkout.

Cell timing metadata is not recorded and execution counts are renumbered from 1, so
that re-running an unchanged notebook gives an unchanged file. Only outputs change:
the cells' sources, and so any answer typed into them, are written back as they were.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import nbformat

from course._display import select_offscreen_window

__all__ = ["clean_metadata", "execute_notebook"]

# The same environment as the test run (conftest.py): EGL on headless Linux. The
# kernel inherits it, so it must be set before the kernel starts.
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


def execute_notebook(path: Path | str, timeout: int = 600) -> float:
    """Run every cell of the notebook at ``path`` in a fresh kernel and store the outputs.

    The kernel's working folder is the notebook's own folder, wherever it is.

    Parameters
    ----------
    path : Path or str
        The notebook (``.ipynb``), in the checkout or anywhere else.
    timeout : int
        Seconds one cell may run.

    Returns
    -------
    float
        The seconds the run took, kernel start included.
    """
    from nbclient import NotebookClient

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no notebook at {path}")
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        notebook,
        timeout=timeout,
        kernel_name="python3",
        record_timing=False,
        resources={"metadata": {"path": str(path.resolve().parent)}},
    )
    start = time.perf_counter()
    client.execute()
    elapsed = time.perf_counter() - start
    clean_metadata(notebook)
    nbformat.write(notebook, path)
    return elapsed
