"""The workbook's two commands on every platform: ``python -m course lab`` and ``python -m course test``.

Run them from the workbook's folder with the Python of its virtual environment::

    python -m course lab     # make or update your exercise copies, then start JupyterLab
    python -m course test    # run every test (pytest with the project's settings)

On Linux ``make lab`` and ``make test`` set up what is missing (``scripts/setup.sh``)
and then call these. On Windows and macOS create the environment as the README says
and call them directly. Arguments after the command go to JupyterLab or pytest:
``python -m course lab --port=8890``, ``python -m course test tests/test_numeric_spheres.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

__all__ = ["lab", "test", "main"]

USAGE = """usage: python -m course {lab,test} [ARGUMENTS ...]

  lab   make your own copies of the exercises in notebooks/my_exercises/, or bring
        them up to date with the lecturer's corrections (your answers are kept, the old
        copy is backed up), then start JupyterLab on notebooks/; ARGUMENTS go to
        JupyterLab (e.g. --no-browser, --port=8890, --notebook-dir=FOLDER)
  test  run every test with the project's settings; ARGUMENTS go to pytest
        (e.g. tests/test_numeric_projections.py -x)
"""


def _checkout() -> Path:
    """The workbook's folder: the one this package is in, or the current one."""
    for candidate in (Path(__file__).resolve().parents[1], Path.cwd()):
        if (candidate / "notebooks").is_dir() and (candidate / "pyproject.toml").is_file():
            return candidate
    raise SystemExit("error: the workbook's folder (with notebooks/ and pyproject.toml) was not "
                     "found: run this in the folder you cloned or unpacked the workbook into")


def _option(arguments: Sequence[str], name: str) -> str | None:
    """The value of ``--name=VALUE`` or ``--name VALUE`` in ``arguments``, if given."""
    for index, argument in enumerate(arguments):
        if argument.startswith(name + "="):
            return argument.split("=", 1)[1]
        if argument == name and index + 1 < len(arguments):
            return arguments[index + 1]
    return None


def _run(command: list[str], root: Path, environment: dict[str, str] | None = None) -> int:
    """Run ``command`` in ``root`` until it ends; Ctrl-C is the child's to handle.

    The terminal sends Ctrl-C to both processes: JupyterLab then shuts its kernels down
    (or asks first), pytest prints what ran. Killing the child at once, as
    ``subprocess.call`` does, would leave JupyterLab's kernels running.
    """
    process = subprocess.Popen(command, cwd=root, env=environment)
    while True:
        try:
            return process.wait()
        except KeyboardInterrupt:
            continue


def lab(arguments: Sequence[str] = ()) -> int:
    """Make or update the student's exercise copies, then run JupyterLab on the notebooks (127.0.0.1)."""
    from course import exercises
    from course.exercises import update as exercises_update

    root = _checkout()
    arguments = list(arguments)
    notebook_dir = _option(arguments, "--notebook-dir")
    if notebook_dir is None:
        notebook_dir = str(root / "notebooks")
        arguments.append(f"--notebook-dir={notebook_dir}")
    student_dir = root / "notebooks" / "exercises" / "student"
    if student_dir.is_dir():
        mine = Path(notebook_dir) / exercises.MY_EXERCISES_DIR.name
        try:
            for report in exercises_update.update_copies(mine, student_dir):
                print("\n".join(report.lines()))
        except OSError as problem:  # a full disk: JupyterLab still starts, the copies are whole
            print(f"warning: your exercise copies were not all updated: {problem}",
                  file=sys.stderr)
        print(f"your exercises: {mine} (your answers are kept; old copies in "
              f"{mine / exercises_update.BACKUP_FOLDER})")
    command = [sys.executable, "-m", "jupyterlab", "--ip=127.0.0.1", *arguments]
    if hasattr(os, "geteuid") and os.geteuid() == 0 and "--allow-root" not in arguments:
        command.append("--allow-root")  # JupyterLab refuses root otherwise (containers, CI)
    return _run(command, root, environment=_lab_environment(root))


def _lab_environment(root: Path) -> dict[str, str]:
    """The environment with the workbook's JupyterLab settings (jupyter-config/) put first.

    They open JupyterLab on the start page and turn the news pop-up off; a user's own
    JUPYTER_CONFIG_PATH entries follow, and their own settings still win.
    """
    environment = dict(os.environ)
    config_dirs = [str(root / "jupyter-config")]
    if environment.get("JUPYTER_CONFIG_PATH"):
        config_dirs.append(environment["JUPYTER_CONFIG_PATH"])
    environment["JUPYTER_CONFIG_PATH"] = os.pathsep.join(config_dirs)
    return environment


def test(arguments: Sequence[str] = ()) -> int:
    """Run pytest in the workbook's folder, with its settings (pyproject.toml)."""
    root = _checkout()
    return _run([sys.executable, "-m", "pytest", *arguments], root)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(USAGE)
        return 0 if argv else 2
    command, arguments = argv[0], argv[1:]
    if command == "lab":
        return lab(arguments)
    if command == "test":
        return test(arguments)
    print(f"error: unknown command {command!r}\n\n{USAGE}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
