"""A student's answers are never lost, and the exercise tools say what they did not do.

A generated exercise notebook in which somebody typed an answer survives ``build``
(refused, or ``--force`` with a backup), ``check`` (which calls it edited, not stale),
``scripts/execute_notebooks.py`` (outputs change, sources stay), and the test run
(nbval skips it outside CI); ``make lab``'s copies in ``my_exercises/`` are never
overwritten and never run by the tests. From an installed package, without the
checkout, the tools fail with what is missing instead of reporting success.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from course import exercises

ROOT = Path(__file__).resolve().parents[1]
ANSWER = "answer = 19 / 3  # typed by a student"


def _source_notebook():
    notebook = new_notebook()
    notebook.cells = [
        new_markdown_cell("# Set 9\n\nGiven P and the plane, find a."),
        new_code_cell("answer = 19 / 3  ### SOLUTION"),
        new_code_cell("answer"),
    ]
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                       "language": "python"}
    return notebook


@pytest.fixture
def workbook(tmp_path):
    """A workbook folder outside the checkout with one exercise source, built once."""
    folders = {"source_dir": tmp_path / "exercises" / "source",
               "solutions_dir": tmp_path / "notebooks" / "exercises" / "solutions",
               "student_dir": tmp_path / "notebooks" / "exercises" / "student"}
    folders["source_dir"].mkdir(parents=True)
    nbformat.write(_source_notebook(), folders["source_dir"] / "09_set.ipynb")
    exercises.build(execute=False, **folders)
    return tmp_path, folders


def _folder_args(folders):
    return ["--source", str(folders["source_dir"]), "--solutions", str(folders["solutions_dir"]),
            "--student", str(folders["student_dir"])]


def _type_answer(path: Path) -> None:
    """What a student does in JupyterLab: replace the placeholder and save."""
    notebook = nbformat.read(path, as_version=4)
    assert notebook.cells[1].source == "answer = ...  # your answer here"
    notebook.cells[1].source = ANSWER
    nbformat.write(notebook, path)


def _answer_in(path: Path) -> str:
    return nbformat.read(path, as_version=4).cells[1].source


def test_a_fresh_build_is_neither_stale_nor_edited(workbook):
    _, folders = workbook
    assert exercises.stale_notebooks(**folders) == []
    assert exercises.edited_notebooks(**folders) == []
    assert not exercises.edited_since_build(folders["student_dir"] / "09_set.ipynb")


def test_build_refuses_to_overwrite_a_typed_answer(workbook, capsys):
    _, folders = workbook
    student = folders["student_dir"] / "09_set.ipynb"
    _type_answer(student)
    with pytest.raises(exercises.EditedNotebookError, match="09_set.ipynb.*--force"):
        exercises.build(execute=False, **folders)
    assert _answer_in(student) == ANSWER

    assert exercises.main(["build", "--no-execute", *_folder_args(folders)]) == 1
    err = capsys.readouterr().err
    assert "not overwriting" in err and str(student) in err and "--force" in err
    assert _answer_in(student) == ANSWER
    # Nothing was written, the solutions included: a refused build is all or nothing.
    assert not (folders["student_dir"].parent / "backups").exists()


def test_build_force_keeps_a_backup_of_the_typed_answer(workbook, capsys):
    _, folders = workbook
    student = folders["student_dir"] / "09_set.ipynb"
    _type_answer(student)
    assert exercises.main(["build", "--no-execute", "--force", *_folder_args(folders)]) == 0
    backups = sorted((folders["student_dir"].parent / "backups").glob("*.ipynb"))
    assert len(backups) == 1 and backups[0].name.startswith("student-09_set-")
    assert _answer_in(backups[0]) == ANSWER
    assert f"as {backups[0]}" in capsys.readouterr().out
    assert _answer_in(student) == "answer = ...  # your answer here"
    assert exercises.edited_notebooks(**folders) == []


def test_check_tells_an_edited_notebook_from_a_stale_one(workbook, capsys):
    _, folders = workbook
    student = folders["student_dir"] / "09_set.ipynb"
    _type_answer(student)
    assert exercises.main(["check", *_folder_args(folders)]) == 1
    err = capsys.readouterr().err
    assert "edited:" in err and "stale:" not in err
    assert exercises.stale_notebooks(**folders) == []

    source = folders["source_dir"] / "09_set.ipynb"
    changed = nbformat.read(source, as_version=4)
    changed.cells[0].source = "# Set 9\n\nGiven P and the plane A·x + B·y + C·z + D = 0, find a."
    nbformat.write(changed, source)
    stale = exercises.stale_notebooks(**folders)
    assert len(stale) == 2 and all("differs from its source" in line for line in stale)
    assert len(exercises.edited_notebooks(**folders)) == 1  # still the student's, still kept
    assert exercises.main(["check", *_folder_args(folders)]) == 1
    err = capsys.readouterr().err
    assert err.count("stale:") == 2 and err.count("edited:") == 1


def test_running_the_cells_is_not_editing(workbook):
    _, folders = workbook
    student = folders["student_dir"] / "09_set.ipynb"
    notebook = nbformat.read(student, as_version=4)
    notebook.cells[2].outputs = [nbformat.v4.new_output(
        "execute_result", {"text/plain": "Ellipsis"}, execution_count=1)]
    notebook.cells[2].execution_count = 1
    nbformat.write(notebook, student)
    assert not exercises.edited_since_build(student)
    assert exercises.edited_notebooks(**folders) == []


def test_copy_for_student_never_overwrites(workbook):
    root, folders = workbook
    mine = root / "notebooks" / "my_exercises"
    copied = exercises.copy_for_student(mine, folders["student_dir"])
    assert copied == [mine / "09_set.ipynb"]
    _type_answer(mine / "09_set.ipynb")
    assert exercises.copy_for_student(mine, folders["student_dir"]) == []
    assert _answer_in(mine / "09_set.ipynb") == ANSWER
    # A rebuild touches the generated notebooks only.
    exercises.build(execute=False, **folders)
    assert _answer_in(mine / "09_set.ipynb") == ANSWER


def test_execute_notebooks_keeps_the_answer_outside_the_checkout(workbook):
    _, folders = workbook
    student = folders["student_dir"] / "09_set.ipynb"
    _type_answer(student)
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "execute_notebooks.py"),
                             str(student)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert str(student) in result.stdout  # shown as given, not relative to the checkout
    notebook = nbformat.read(student, as_version=4)
    assert notebook.cells[1].source == ANSWER
    assert notebook.cells[2].outputs[0]["data"]["text/plain"] == "6.333333333333333"


def test_execute_notebooks_names_a_missing_notebook(tmp_path):
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "execute_notebooks.py"),
                             str(tmp_path / "nothing.ipynb")], capture_output=True, text=True)
    assert result.returncode == 2 and "no notebook at" in result.stderr


def _test_configuration(folder: Path) -> None:
    """The checkout's pytest configuration and conftest, as `make test` uses them."""
    shutil.copyfile(ROOT / "pyproject.toml", folder / "pyproject.toml")
    shutil.copyfile(ROOT / "conftest.py", folder / "conftest.py")


def test_the_test_run_skips_an_edited_notebook_and_my_exercises(workbook):
    root, folders = workbook
    _test_configuration(root)
    _type_answer(folders["student_dir"] / "09_set.ipynb")
    exercises.copy_for_student(root / "notebooks" / "my_exercises", folders["solutions_dir"])
    environment = {key: value for key, value in os.environ.items() if key != "CI"}
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-n", "0", "-p", "no:randomly", "-rs",
         "notebooks/exercises/student"],
        cwd=root, env=environment, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "skipped" in result.stdout and "was edited since it was built" in result.stdout
    collected = subprocess.run(
        [sys.executable, "-m", "pytest", "-n", "0", "-p", "no:randomly", "--collect-only", "-q",
         "notebooks"], cwd=root, env=environment, capture_output=True, text=True, timeout=300)
    assert "my_exercises" not in collected.stdout
    assert "notebooks/exercises/solutions/09_set.ipynb" in collected.stdout


def test_make_lab_copies_into_a_folder_the_tests_and_git_leave_alone():
    configuration = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]
    assert exercises.MY_EXERCISES_DIR.name in configuration["ini_options"]["norecursedirs"]
    assert "backups" in configuration["ini_options"]["norecursedirs"]
    ignored = (ROOT / ".gitignore").read_text().splitlines()
    assert "notebooks/my_exercises/" in ignored and "notebooks/exercises/backups/" in ignored
    makefile = (ROOT / "Makefile").read_text()
    assert "-m course lab" in makefile  # which copies them (course/__main__.py)


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """The workbook installed with `pip install .` (not editable) into a folder of its own;
    yields the environment that runs it, and a folder outside the checkout."""
    site = tmp_path_factory.mktemp("site-packages")
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(site), str(ROOT)],
                   check=True, capture_output=True, timeout=600)
    assert (site / "course" / "exercises" / "builder.py").is_file()
    assert (site / "course" / "exercises" / "__main__.py").is_file()
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    environment = {**os.environ, "PYTHONPATH": str(site)}
    return environment, elsewhere, site


def test_the_installed_package_has_every_module_and_mathjax(installed):
    """A non-editable install ships every package of course/ (found by discovery, so a new
    folder needs no edit of pyproject.toml) and the MathJax files of the handouts."""
    _, _, site = installed
    source = ROOT / "course"
    expected = {path.relative_to(source).as_posix() for path in
                [*source.rglob("*.py"), *(source / "vendor" / "mathjax").iterdir()]
                if "__pycache__" not in path.parts}
    shipped = {path.relative_to(site / "course").as_posix() for path in (site / "course").rglob("*")
               if path.is_file()}
    assert {"checks/engine.py", "exercises/__main__.py", "grading/batch.py",
            "vendor/mathjax/tex-svg-full.js"} <= expected
    assert sorted(expected - shipped) == []


def _run_installed(installed, *args):
    environment, elsewhere, _ = installed
    return subprocess.run([sys.executable, "-m", *args], cwd=elsewhere, env=environment,
                          capture_output=True, text=True, timeout=300)


def test_installed_package_runs_its_own_code(installed):
    result = _run_installed(installed, "course.exercises", "--help")
    environment, elsewhere, site = installed
    located = subprocess.run([sys.executable, "-c", "import course; print(course.__file__)"],
                             cwd=elsewhere, env=environment, capture_output=True, text=True)
    assert located.stdout.strip().startswith(str(site))
    assert result.returncode == 0


@pytest.mark.parametrize("command", [["check"], ["build"], ["copy"]])
def test_installed_exercises_say_what_is_missing(installed, command):
    result = _run_installed(installed, "course.exercises", *command)
    assert result.returncode == 2, result.stdout + result.stderr
    assert "up to date" not in result.stdout and "wrote" not in result.stdout
    assert "no exercise sources" in result.stderr or "no student notebooks" in result.stderr
    assert "--root" in result.stderr or "--student" in result.stderr


def test_installed_exercises_check_the_named_checkout(installed):
    result = _run_installed(installed, "course.exercises", "check", "--root", str(ROOT))
    assert result.returncode == 0, result.stderr
    assert "up to date" in result.stdout


def test_installed_export_says_what_is_missing(installed):
    _, elsewhere, _ = installed
    result = _run_installed(installed, "course.export", "site")
    assert result.returncode == 2
    assert "notebooks" in result.stderr and "does not exist" in result.stderr
    assert "--notebooks" in result.stderr  # says how to name the folder
    assert "Traceback" not in result.stderr
    assert not (elsewhere / "site").exists()


@pytest.mark.skipif(os.environ.get("CI", "").lower() not in ("1", "true", "yes"),
                    reason="CI only: locally a student may have typed in them, which is fine")
def test_committed_generated_notebooks_are_not_edited():
    assert exercises.edited_notebooks() == []
