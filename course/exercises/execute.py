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
import subprocess
import time
from pathlib import Path

import nbformat

from course._display import select_offscreen_window
from course.atomic import write_notebook

__all__ = ["clean_metadata", "execute_notebook", "run_notebook"]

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


def _client_class():
    """nbclient's NotebookClient that remembers a Ctrl-C (SIGINT) during the run.

    nbclient answers SIGINT by shutting the kernel down, after which the run ends with a
    "kernel died" error; this client records that the signal came, so that the run can
    end with KeyboardInterrupt, which a command reports in one line.
    """
    import asyncio
    import atexit
    import signal

    from nbclient import NotebookClient

    class InterruptibleClient(NotebookClient):
        interrupted = False

        async def async_start_new_kernel(self, **kwargs) -> None:
            # nbclient has just put its own SIGINT handler in place: take it over, so that
            # a Ctrl-C while the kernel starts is remembered too.
            try:
                asyncio.get_running_loop().add_signal_handler(signal.SIGINT, self._interrupt)
            except (NotImplementedError, RuntimeError):
                pass  # Windows, or not the main thread: Ctrl-C raises KeyboardInterrupt itself
            await super().async_start_new_kernel(**kwargs)

        def _interrupt(self) -> None:
            # What nbclient's own handler does (shut the kernel down, once), and remember it.
            self.interrupted = True
            self._async_cleanup_kernel_future = asyncio.ensure_future(self._async_cleanup_kernel())
            atexit.unregister(self._cleanup_kernel)

    return InterruptibleClient


def run_notebook(notebook: nbformat.NotebookNode, folder: Path | str,
                 timeout: int = 600) -> float:
    """Run every cell of ``notebook`` in a fresh kernel whose working folder is ``folder``.

    The outputs are stored in ``notebook`` itself, in memory: nothing is written, so that
    the caller writes the notebook once, whole, with its outputs (an interrupted run
    leaves the file on disk as it was).

    Returns
    -------
    float
        The seconds the run took, kernel start included.
    """
    client = _client_class()(
        notebook,
        timeout=timeout,
        kernel_name="python3",
        record_timing=False,
        resources={"metadata": {"path": str(Path(folder).resolve())}},
    )
    start = time.perf_counter()
    # The kernel's own log lines (e.g. "running over TCP without encryption") are not the
    # notebook's outputs, which reach the notebook through the kernel's messages anyway.
    try:
        client.execute(stderr=subprocess.DEVNULL)
    except BaseException:
        if client.interrupted:
            # Ctrl-C: whatever the stopped kernel made the client raise, it was an interruption.
            raise KeyboardInterrupt from None
        raise
    elapsed = time.perf_counter() - start
    clean_metadata(notebook)
    return elapsed


def execute_notebook(path: Path | str, timeout: int = 600) -> float:
    """Run every cell of the notebook at ``path`` in a fresh kernel and store the outputs.

    The kernel's working folder is the notebook's own folder, wherever it is. The file
    is replaced atomically, after the run: an interrupted run leaves it as it was.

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
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"no notebook at {path}")
    notebook = nbformat.read(path, as_version=4)
    elapsed = run_notebook(notebook, path.parent, timeout)
    write_notebook(path, notebook)
    return elapsed
