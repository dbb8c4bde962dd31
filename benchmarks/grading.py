"""Graded notebooks per minute with `python -m course.grade`, against a Jupyter kernel per notebook.

    .venv/bin/python benchmarks/grading.py            # 5 sets × 8 students = 40 notebooks
    .venv/bin/python benchmarks/grading.py --quick    # 5 sets × 2 students

The class is half answered notebooks (the solutions without their hidden-tests
cell), half blank student notebooks, graded on
``--jobs`` processes (default: the cores). Reported: notebooks per minute, and the
time per notebook split into process start (fork from the preloaded server, a
fresh IPython shell) and work (running the cells, judging the answers). The
reference, measured in the same run, is what nbval or ``otter run`` pay per
notebook: a fresh Jupyter kernel started with nbclient that executes the same
solution notebook. Goal: at least 60 notebooks per minute on 2 cores (300
students × 5 sets in under half an hour).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
GOAL_PER_MINUTE = 60.0
#: Issue 21's goal for the sandbox: this many notebooks a minute on 2 cores, within this ratio.
SANDBOXED_GOAL_PER_MINUTE = 200.0
SANDBOX_RATIO_GOAL = 1.2


def _kernel_seconds(notebook_path: Path) -> tuple[float, float]:
    """(kernel start, execution) seconds of one notebook in a fresh Jupyter kernel."""
    import nbformat
    from nbclient import NotebookClient
    notebook = nbformat.read(notebook_path, as_version=4)
    client = NotebookClient(notebook, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(notebook_path.parent)}})
    start = time.perf_counter()
    with client.setup_kernel():
        started = time.perf_counter()
        for index, cell in enumerate(notebook.cells):
            client.execute_cell(cell, index)
    end = time.perf_counter()
    return started - start, end - started


def _at_least_one(text: str) -> int:
    try:
        number = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if number < 1:
        raise argparse.ArgumentTypeError(f"{number}: it must be at least 1")
    return number


def _spread(rates: list[float]) -> str:
    return ", ".join(f"{rate:.0f}" for rate in rates)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--students", type=_at_least_one, default=None)
    parser.add_argument("--jobs", type=_at_least_one, default=None)
    parser.add_argument("--isolation", choices=("fork", "subprocess"), default="fork",
                        help="how each submission's process starts (course.grade --isolation)")
    parser.add_argument("--repeat", type=_at_least_one, default=3,
                        help="rounds of both ways, alternating (the best round of each is compared)")
    parser.add_argument("--sandbox-per-submission", action="store_true",
                        help="sandboxed run without the forking grading server (the fallback where the "
                             "kernel refuses nested namespaces)")
    args = parser.parse_args(argv)
    students = args.students or (2 if args.quick else 8)
    jobs = args.jobs or os.cpu_count() or 1

    import nbformat

    from course.grading import autograder, batch
    from course.exercises import SOLUTIONS_DIR, STUDENT_DIR

    with tempfile.TemporaryDirectory(prefix="grading-benchmark-") as scratch:
        scratch = Path(scratch)
        autograder.build_autograders(scratch / "autograder", seed=1, otter_zip=False)
        for number in range(students):
            folder = scratch / "submissions" / f"student{number:03d}"
            folder.mkdir(parents=True)
            source = SOLUTIONS_DIR if number % 2 == 0 else STUDENT_DIR
            for path in sorted(source.glob("*.ipynb")):
                # an answered notebook as students hand it in: no hidden-tests cell
                notebook = nbformat.read(path, as_version=4)
                notebook.cells = [cell for cell in notebook.cells
                                  if "hidden-tests" not in cell.get("metadata", {}).get("tags", [])]
                nbformat.write(notebook, folder / path.name)
        autograders = batch.load_autograders(scratch / "autograder")
        # the same class in bubblewrap (course.grading.sandbox): by default each submission is forked from
        # one sandboxed grading server per job; --sandbox-per-submission starts a sandboxed interpreter each
        from course.grading import sandbox as sandboxes
        box = sandboxes.choose("auto")
        if box is not None and args.sandbox_per_submission:
            box.close()
            box.forking = False
        # the two ways alternate, so that a change in the machine's load reaches both alike
        plain_rates: list[float] = []
        boxed_rates: list[float] = []
        for round_number in range(args.repeat):
            # the server process starts (and imports NumPy, SymPy, the course) once per batch
            book = batch.grade(scratch / "submissions", scratch / f"out{round_number}", autograders, jobs=jobs,
                               quiet=True, isolation=args.isolation, sandbox=None)
            timings = book.timings
            plain_rates.append(book.submissions / book.seconds * 60)
            if box is not None:
                whole = time.perf_counter()
                boxed = batch.grade(scratch / "submissions", scratch / f"boxed{round_number}", autograders,
                                    jobs=jobs, quiet=True, sandbox=box)
                boxed_servers = time.perf_counter() - whole - boxed.seconds
                boxed_timings = boxed.timings
                boxed_rates.append(boxed.submissions / boxed.seconds * 60)
        per_minute = max(plain_rates)
        kernel_start, kernel_work = _kernel_seconds(SOLUTIONS_DIR / "05_ray_sphere.ipynb")

    import subprocess
    server = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import course.grading._server"], check=True, cwd=ROOT)
    server = time.perf_counter() - server

    starts = [start for _, _, start, _ in timings]
    answered = [total - start for student, _, start, total in timings if int(student[-3:]) % 2 == 0]
    blank = [total - start for student, _, start, total in timings if int(student[-3:]) % 2 == 1]
    print(f"graded {book.submissions} notebooks ({args.isolation}) on {jobs} processes, last round in "
          f"{book.seconds:.1f} s; best round {per_minute:.0f} notebooks/min (goal ≥ {GOAL_PER_MINUTE:.0f} on 2 cores)")
    print(f"per notebook (medians): process start {statistics.median(starts) * 1000:.0f} ms; work "
          f"(cells run, answers judged) {statistics.median(answered):.2f} s answered, "
          f"{statistics.median(blank):.2f} s blank")
    print(f"reference, a fresh Jupyter kernel per notebook (nbclient, 05_ray_sphere solutions): "
          f"kernel start {kernel_start:.2f} s, cells {kernel_work:.2f} s; "
          f"kernel start / process start = {kernel_start / max(statistics.median(starts), 1e-6):.0f}×")
    print(f"once per batch, not counted above: the grading server's start (imports, derivations) {server:.1f} s")
    print(f"300 students × 5 sets at this rate: {1500 / per_minute:.1f} min")
    if box is None:
        print("sandbox: bubblewrap is not available here, so no sandboxed run")
    else:
        boxed_starts = [start for _, _, start, _ in boxed_timings]
        boxed_totals = [total for *_, total in boxed_timings]
        plain_totals = [total for *_, total in timings]
        how = "a fresh interpreter per notebook" if not box.forking else "each notebook forked from a grading server"
        print(f"sandboxed (bubblewrap, {how}): {boxed.submissions} notebooks, last round in "
              f"{boxed.seconds:.1f} s = {boxed.submissions / boxed.seconds * 60:.0f} notebooks/min; per notebook "
              f"(median) {statistics.median(boxed_totals):.2f} s with the sandbox, of which start "
              f"{statistics.median(boxed_starts):.2f} s, against {statistics.median(plain_totals):.2f} s without "
              f"(ratio {statistics.median(boxed_totals) / max(statistics.median(plain_totals), 1e-6):.1f}×)")
        boxed_per_minute = max(boxed_rates)
        if box.forking:
            print(f"once per batch, not counted above: {jobs} sandboxed grading servers' start, side by side, "
                  f"{boxed_servers:.1f} s (one of them already started by the sandbox's check)")
        print(f"side by side, one run, best of {args.repeat} alternating rounds: sandboxed "
              f"{boxed_per_minute:.0f} notebooks/min (rounds {_spread(boxed_rates)}), unsandboxed "
              f"{per_minute:.0f} notebooks/min (rounds {_spread(plain_rates)}): "
              f"unsandboxed / sandboxed = {per_minute / boxed_per_minute:.2f}× "
              f"(goal: sandboxed ≥ {SANDBOXED_GOAL_PER_MINUTE:.0f}/min on 2 cores, within "
              f"{SANDBOX_RATIO_GOAL:g}×)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
