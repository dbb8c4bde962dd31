"""How long a student waits: `import course.numeric` against `import numpy`, and each notebook.

    .venv/bin/python benchmarks/startup.py            # both
    .venv/bin/python benchmarks/startup.py --imports  # only the import ratio

The import times are medians over fresh interpreters (python -X importtime is not used:
it measures differently from what a student waits for). The goals: the ratio
import course.numeric / import numpy ≤ 1.5, and every notebook ≤ 10 s.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
IMPORT_GOAL_RATIO = 1.5
NOTEBOOK_GOAL_SECONDS = 10.0


def _import_seconds(module: str, repeats: int) -> float:
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    samples = []
    for _ in range(repeats):
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                check=True, cwd=ROOT)
        samples.append(float(result.stdout))
    return statistics.median(samples)


def measure_imports(repeats: int = 15) -> tuple[float, float]:
    # Warm the file cache once so the first sample is not an outlier.
    _import_seconds("course.numeric", 1)
    numpy_seconds = _import_seconds("numpy", repeats)
    course_seconds = _import_seconds("course.numeric", repeats)
    return numpy_seconds, course_seconds


def measure_notebooks() -> list[tuple[str, float]]:
    import nbformat
    from nbclient import NotebookClient

    timings = []
    for path in sorted((ROOT / "notebooks").glob("**/*.ipynb")):
        if ".ipynb_checkpoints" in path.parts:
            continue
        notebook = nbformat.read(path, as_version=4)
        client = NotebookClient(notebook, timeout=600, kernel_name="python3",
                                resources={"metadata": {"path": str(path.parent)}})
        start = time.perf_counter()
        client.execute()
        timings.append((str(path.relative_to(ROOT)), time.perf_counter() - start))
    return timings


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--imports", action="store_true", help="only the import ratio")
    args = parser.parse_args(argv)

    numpy_seconds, course_seconds = measure_imports()
    ratio = course_seconds / numpy_seconds
    print(f"import numpy           {numpy_seconds * 1e3:7.1f} ms")
    print(f"import course.numeric  {course_seconds * 1e3:7.1f} ms   ratio {ratio:.2f} "
          f"(goal ≤ {IMPORT_GOAL_RATIO})")
    if args.imports:
        return 0
    print()
    print("notebook execution (kernel start included)")
    for name, seconds in measure_notebooks():
        flag = "" if seconds <= NOTEBOOK_GOAL_SECONDS else f"   over the {NOTEBOOK_GOAL_SECONDS:.0f} s goal"
        print(f"{seconds:7.2f} s  {name}{flag}")
    return 0


if __name__ == "__main__":
    from course._display import select_offscreen_window

    select_offscreen_window()
    sys.exit(main())
