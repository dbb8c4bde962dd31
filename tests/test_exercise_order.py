"""A check's verdict depends only on its own exercise, whatever order the cells ran in.

Each exercise set (solution and student version) is run top-down in one kernel, as
after Run All; then, in the same kernel, its code cells are re-run in reverse order and
in a few seeded random orders (a student going back to any exercise). After every run
of a check cell its output must be ✓ in the solution version and "not answered yet" in
the student version, and no cell may show an error (the solutions' hidden tests, which
judge every exercise after the whole notebook has run, included).

One kernel per notebook version; the two kernels of a set start together.
"""

from __future__ import annotations

import random
import time
import re
import nbformat
import pytest
from jupyter_client.manager import KernelManager

from course import exercises

TOPICS = ["01_point_onto_plane", "02_segment_onto_plane", "03_perspective", "04_sphere",
          "05_ray_sphere"]
SEEDS = (1, 2, 3)
CHECK_CALL = re.compile(r"^checks\.\w+\(", re.MULTILINE)


def _run(client, source: str) -> list[tuple[str, str]]:
    """Execute one cell; its outputs as (kind, text) pairs."""
    outputs: list[tuple[str, str]] = []

    def keep(message):
        kind, content = message["msg_type"], message["content"]
        if kind == "execute_result":
            outputs.append(("result", content["data"].get("text/plain", "")))
        elif kind == "error":
            outputs.append(("error", f"{content['ename']}: {content['evalue']}"))

    client.execute_interactive(source, output_hook=keep, timeout=120, store_history=False)
    return outputs


def _orders(count: int) -> list[tuple[str, list[int]]]:
    forward = list(range(count))
    orders = [("top-down", forward), ("reverse", forward[::-1])]
    for seed in SEEDS:
        shuffled = forward.copy()
        random.Random(seed).shuffle(shuffled)
        orders.append((f"random order (seed {seed})", shuffled))
    return orders


def _start_kernel(path) -> tuple[KernelManager, object]:
    manager = KernelManager(kernel_name="python3")
    manager.start_kernel(cwd=str(path.parent))
    client = manager.client()
    client.start_channels()
    return manager, client


def _problems_in_any_order(path, expected_start: str, manager, client) -> list[str]:
    """Every order-dependent verdict (or error) of the notebook at path, described."""
    notebook = nbformat.read(path, as_version=4)
    cells = [cell.source for cell in notebook.cells if cell.cell_type == "code"]
    problems = []
    try:
        client.wait_for_ready(timeout=120)
        for order_name, order in _orders(len(cells)):
            for index in order:
                outputs = _run(client, cells[index])
                errors = [text for kind, text in outputs if kind == "error"]
                if errors:
                    problems.append(f"{path.name} [{order_name}] cell {index}: {errors[0]}")
                if CHECK_CALL.search(cells[index]):
                    shown = [text for kind, text in outputs if kind == "result"]
                    if not shown or not shown[-1].startswith(expected_start):
                        problems.append(f"{path.name} [{order_name}] cell {index}: {shown}")
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
    return problems


@pytest.mark.parametrize("topic", TOPICS)
def test_every_verdict_is_the_same_in_any_cell_order(topic):
    versions = [(exercises.SOLUTIONS_DIR / f"{topic}.ipynb", "✓"),
                (exercises.STUDENT_DIR / f"{topic}.ipynb", "… not answered yet")]
    kernels = [_start_kernel(path) for path, _ in versions]  # both start while neither waits
    problems = [problem for (path, start), (manager, client) in zip(versions, kernels)
                for problem in _problems_in_any_order(path, start, manager, client)]
    assert problems == [], "\n".join(problems)


def test_interrupting_the_kernel_stops_a_check():
    """Ctrl-C (interrupt the kernel) stops a check that waits for an endless loop."""
    manager, client = _start_kernel(exercises.STUDENT_DIR / "05_ray_sphere.ipynb")
    try:
        client.wait_for_ready(timeout=120)
        _run(client, "from course import checks\nchecks.TIME_LIMIT = 120\n"
                     "def loops(*arguments):\n    while True:\n        pass")
        message_id = client.execute("checks.visible_distance_function(loops)")
        time.sleep(1.0)
        manager.interrupt_kernel()
        errors = []
        while True:
            message = client.get_iopub_msg(timeout=60)
            if message["parent_header"].get("msg_id") != message_id:
                continue
            if message["msg_type"] == "error":
                errors.append(message["content"]["ename"])
            if message["msg_type"] == "status" and message["content"]["execution_state"] == "idle":
                break
        assert errors == ["KeyboardInterrupt"]
        assert _run(client, "1 + 1") == [("result", "2")]  # the kernel goes on working
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)


def test_exit_in_a_students_function_keeps_the_kernel():
    """In a kernel exit() asks the kernel to shut down; inside a check it is a ✗ instead."""
    manager, client = _start_kernel(exercises.STUDENT_DIR / "04_sphere.ipynb")
    try:
        client.wait_for_ready(timeout=120)
        outputs = _run(client, "from course import checks\n"
                               "def sphere_point(centre, r, theta, phi):\n    exit()\n"
                               "checks.sphere_point_function(sphere_point)")
        assert outputs and outputs[0][0] == "result", outputs
        assert "your function called exit()" in outputs[0][1]
        assert _run(client, "1 + 1") == [("result", "2")]  # the kernel is still there
        assert manager.is_alive()
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)
