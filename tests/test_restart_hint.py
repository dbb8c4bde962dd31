"""After a kernel restart, running one exercise cell gives a short hint, not a traceback.

A fresh kernel stands for a restarted one: nothing has run in it. Each cell comes from the
student version the builder makes of the exercise sources now.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from jupyter_client.manager import KernelManager

from course import exercises, restart_hint

HINT_START = "Nothing above this cell has run since the kernel started"


def _student_cell(topic: str, cell_id: str) -> str:
    source = nbformat.read(exercises.SOURCE_DIR / f"{topic}.ipynb", as_version=4)
    student = exercises.student_version(source, topic)
    return next(cell.source for cell in student.cells if cell.get("id") == cell_id)


@pytest.fixture
def fresh_kernel():
    manager = KernelManager(kernel_name="python3")
    manager.start_kernel()
    client = manager.client()
    client.start_channels()
    client.wait_for_ready(timeout=120)

    def run(source: str) -> list[dict]:
        errors: list[dict] = []

        def keep(message):
            if message["msg_type"] == "error":
                errors.append(message["content"])

        client.execute_interactive(source, output_hook=keep, timeout=120, store_history=False)
        return errors

    yield run
    client.stop_channels()
    manager.shutdown_kernel(now=True)


def test_every_exercise_cell_starts_by_importing_its_checks():
    for path in sorted(exercises.SOURCE_DIR.glob("*.ipynb")):
        student = exercises.student_version(nbformat.read(path, as_version=4), path.name)
        for cell in student.cells[2:]:
            if cell.cell_type == "code" and "checks." in cell.source:
                assert cell.source.startswith("from course import checks\n"), (path.name, cell.source)


def test_given_data_that_needs_the_imports_says_what_to_do(fresh_kernel):
    # 4.1's given data uses np, which only the imports cell defines.
    cell = _student_cell("04_sphere", "04-04")
    assert "np.pi" in cell
    (error,) = fresh_kernel(cell)
    assert error["ename"] == "NameError"
    assert error["traceback"] == ["NameError: name 'np' is not defined.",
                                  error["traceback"][1]]
    assert error["traceback"][1].startswith(HINT_START)


def test_the_check_of_a_function_not_yet_defined_says_what_to_do(fresh_kernel):
    (error,) = fresh_kernel(_student_cell("01_point_onto_plane", "01-23"))
    assert error["traceback"][0] == "NameError: name 'project_point' is not defined."
    assert len(error["traceback"]) == 2 and error["traceback"][1].startswith(HINT_START)


def test_a_cell_that_needs_nothing_else_just_runs_after_a_restart(fresh_kernel):
    assert fresh_kernel(_student_cell("01_point_onto_plane", "01-04")) == []


def test_a_name_error_deeper_down_keeps_its_traceback_and_gets_the_hint(fresh_kernel):
    fresh_kernel("import course")
    (error,) = fresh_kernel("def f():\n    return undefined_name\n\nf()")
    text = "\n".join(error["traceback"])
    assert "Traceback" in text and "undefined_name" in text
    assert error["traceback"][-1].startswith(HINT_START)
    (other,) = fresh_kernel("1 / 0")
    assert other["ename"] == "ZeroDivisionError" and HINT_START not in "\n".join(other["traceback"])


def test_outside_ipython_nothing_is_installed():
    # a fresh interpreter: in this one another test may have left an IPython shell behind
    script = "from course import restart_hint; print(restart_hint.install())"
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                         cwd=Path(restart_hint.__file__).resolve().parents[1])
    assert run.stdout.strip() == "False"
    assert restart_hint.hint_for(NameError("name 'P' is not defined")).startswith(
        "NameError: name 'P' is not defined.\n" + HINT_START)
