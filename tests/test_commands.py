"""The two commands on every platform: ``python -m course lab`` and ``python -m course test``,
with ``make lab`` / ``make test`` as thin Linux wrappers around them."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import nbformat

from course import exercises

ROOT = Path(__file__).resolve().parents[1]


def _course(*arguments: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "course", *arguments], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def test_usage_names_both_commands():
    result = _course("--help")
    assert result.returncode == 0
    assert "lab" in result.stdout and "test" in result.stdout
    unknown = _course("teach")
    assert unknown.returncode == 2 and "unknown command 'teach'" in unknown.stderr


def test_course_test_runs_pytest_with_the_project_settings(tmp_path):
    # From another folder too: the command runs in the workbook's folder.
    result = _course("test", "--collect-only", "-q", "-n", "0", "tests/test_packaging.py",
                     cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "tests/test_packaging.py::test_ci_runs_the_readme_test_command" in result.stdout


def test_course_lab_copies_the_exercises_before_jupyterlab_starts(tmp_path):
    # --help: JupyterLab prints its options and exits instead of serving.
    result = _course("lab", f"--notebook-dir={tmp_path}", "--help")
    assert result.returncode == 0, result.stderr[-2000:]
    copied = sorted(path.name for path in (tmp_path / "my_exercises").glob("*.ipynb"))
    assert copied == sorted(path.name for path in exercises.STUDENT_DIR.glob("*.ipynb"))
    assert copied  # the student notebooks exist
    first = nbformat.read(tmp_path / "my_exercises" / copied[0], as_version=4)
    assert exercises.BUILD_RECORD_KEY not in first.metadata  # the student's own now


def test_make_lab_and_make_test_are_thin_wrappers():
    makefile = (ROOT / "Makefile").read_text()
    lab = re.search(r"^lab:.*\n((?:\t.*\n)+)", makefile, re.MULTILINE).group(1)
    test = re.search(r"^test:.*\n((?:\t.*\n)+)", makefile, re.MULTILINE).group(1)
    assert re.search(r"-m course lab\b", lab)
    assert re.search(r"-m course test\s*$", test, re.MULTILINE)
    readme = (ROOT / "README.md").read_text()
    for command in ("make lab", "make test", "python -m course lab", "python -m course test"):
        assert command in readme
