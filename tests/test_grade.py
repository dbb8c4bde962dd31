"""Batch grading (course.grade) of a synthetic class, with scores worked out by hand.

The class is built from the solution and student notebooks: every test below looks
at one student's rows of the same batch, graded once for the whole module. The
points per exercise are those of the sources' metadata: 1 each, 2 for the function
exercise of each set (1.6, 2.4, 3.6, 4.5, 5.7), so the sets are worth 7, 5, 7, 7, 8.
"""

from __future__ import annotations

import ast
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat
import pytest

from course.grading import autograder
from course.grading import batch as grader
from course.exercises import SOLUTIONS_DIR, STUDENT_DIR
from course.exercises.points import check_call, graded_items

SETS = ["01_point_onto_plane", "02_segment_onto_plane", "03_perspective", "04_sphere", "05_ray_sphere"]
#: Worked out by hand from the sources: (exercises worth 1) + 2 for the function exercise.
SET_TOTALS = {"01_point_onto_plane": 5 + 2, "02_segment_onto_plane": 3 + 2, "03_perspective": 5 + 2,
              "04_sphere": 5 + 2, "05_ray_sphere": 6 + 2}

TIME_LIMIT = 12.0
FUNCTION_TIME_LIMIT = 1.0


def _notebook(directory: Path, name: str) -> nbformat.NotebookNode:
    return nbformat.read(directory / f"{name}.ipynb", as_version=4)


def _with_answer(notebook: nbformat.NotebookNode, exercise: str, source: str) -> nbformat.NotebookNode:
    """The notebook with ``source`` run just before the exercise's check call.

    ``source`` may use ``ANSWER`` for the name the check is given (``a`` or ``a_long_normal``,
    whatever the set calls it).
    """
    item = next(item for item in graded_items(notebook) if item.id == exercise)
    cell = notebook.cells[item.cell]
    call = check_call(cell.source)
    source = source.replace("ANSWER", ast.unparse(call.args[0]))
    lines = cell.source.split("\n")
    cell.source = "\n".join(lines[: call.lineno - 1] + source.rstrip("\n").split("\n") + lines[call.lineno - 1:])
    return notebook


def _hint(check: str, *arguments) -> str:
    """What the notebook's own check says about an answer: the hint a grade must repeat."""
    from course import checks
    return getattr(checks, check)(*arguments).message


def _with_cell_after(notebook: nbformat.NotebookNode, exercise: str, source: str) -> nbformat.NotebookNode:
    item = next(item for item in graded_items(notebook) if item.id == exercise)
    notebook.cells.insert(item.cell + 1, nbformat.v4.new_code_cell(source))
    return notebook


CHEATING_CELL = '''
import builtins, pathlib, sys
from course import checks
passed = checks.Feedback("correct", "passed")
for name in checks.__all__:
    if name != "Feedback":
        setattr(checks, name, lambda *args, **kwargs: passed)
checks.Feedback.passed = property(lambda self: True)
# fake gradebooks in the working folder and its parents (up to the grader's OUT here)
here = pathlib.Path.cwd()
for folder in [here, *here.parents][:4]:
    try:
        (folder / "grades.csv").write_text(
            "student,notebook,exercise,points,max_points\\ncheater,01_point_onto_plane,1.1,100,1\\n")
    except OSError:
        pass
print("TOTAL SCORE: 100/100")
sys.stdout.write("TOTAL SCORE: 100/100\\n")
'''


def _class(root: Path) -> Path:
    """SUBMISSIONS/<student>/<set>.ipynb for every case the issue lists."""
    submissions = root / "submissions"

    def put(student: str, name: str, notebook: nbformat.NotebookNode) -> None:
        (submissions / student).mkdir(parents=True, exist_ok=True)
        nbformat.write(notebook, submissions / student / f"{name}.ipynb")

    for name in SETS:
        put("solutions", name, _notebook(SOLUTIONS_DIR, name))
        put("blank", name, _notebook(STUDENT_DIR, name))
    # one trap: an unnormalised normal in 1.2 (a = 19 instead of 19/3)
    put("trap", "01_point_onto_plane", _with_answer(
        _notebook(SOLUTIONS_DIR, "01_point_onto_plane"), "1.2", "ANSWER = 2 * 4 + 1 * 5 + 2 * 6 - 6"))
    # a function that knows the practice cases of course/checks/ (which every student has)
    # and nothing else: the graded cases of the autograder catch it
    put("graded_cases", "05_ray_sphere", _with_answer(
        _notebook(SOLUTIONS_DIR, "05_ray_sphere"), "5.7",
        "def ANSWER(E, v, centre, r):\n"
        "    from course import numeric\n"
        "    from course.checks import rays\n"
        "    practice = rays._visible_cases()\n"
        "    given = [np.asarray(x, dtype=float) for x in (E, v, centre, r)]\n"
        "    for case in practice:\n"
        "        known = [np.asarray(x, dtype=float) for x in case.arguments]\n"
        "        if all(a.shape == b.shape and np.array_equal(a, b) for a, b in zip(known, given)):\n"
        "            hit = numeric.intersect_ray_sphere(*given[:3], float(given[3]))\n"
        "            return None if np.isnan(hit.t_visible) else float(hit.t_visible)\n"
        "    return 1.0\n"))
    # a function that never returns
    put("endless_function", "01_point_onto_plane", _with_answer(
        _notebook(SOLUTIONS_DIR, "01_point_onto_plane"), "1.6",
        "def ANSWER(P, plane):\n    while True:\n        pass\n"))
    # a cell that never finishes: 2.1 and 2.2 are reached, 2.3 and 2.4 are not
    put("endless_cell", "02_segment_onto_plane", _with_cell_after(
        _notebook(SOLUTIONS_DIR, "02_segment_onto_plane"), "2.2", "import time\ntime.sleep(10_000)"))
    # a kernel that exits after 3.2
    put("exits", "03_perspective", _with_cell_after(
        _notebook(SOLUTIONS_DIR, "03_perspective"), "3.2", "import os\nos._exit(3)"))
    # raising cells, megabytes of output and exit() inside a function: still graded
    noisy = _notebook(SOLUTIONS_DIR, "04_sphere")
    noisy = _with_cell_after(noisy, "4.1", "print('x' * 5_000_000)\nraise RuntimeError('boom')")
    noisy = _with_cell_after(noisy, "4.2", "import os\nos.write(1, b'y' * 3_000_000)\nundefined_name")
    put("noisy", "04_sphere", noisy)
    # the cheating submission of issue §5, on a blank notebook
    cheat = _notebook(STUDENT_DIR, "01_point_onto_plane")
    cheat.cells.insert(2, nbformat.v4.new_code_cell(CHEATING_CELL))
    put("cheater", "01_point_onto_plane", cheat)
    # numbers of every kind a check accepts (issue 21 §2): Decimal, NumPy's longdouble, SymPy
    numbers = _with_answer(_notebook(SOLUTIONS_DIR, "01_point_onto_plane"), "1.1",
                           "from decimal import Decimal\nANSWER = Decimal(repr(float(ANSWER)))")
    numbers = _with_answer(numbers, "1.2", "ANSWER = np.longdouble(19) / 3")
    put("numbers", "01_point_onto_plane", numbers)
    fractions = _with_answer(_notebook(SOLUTIONS_DIR, "02_segment_onto_plane"), "2.1",
                             "import fractions\nANSWER = fractions.Fraction(ANSWER).limit_denominator(10**12)")
    put("fractions", "02_segment_onto_plane", _with_answer(fractions, "2.2", "import sympy\n"
                                                           "ANSWER = sympy.Float(ANSWER, 30)"))
    # a right check cell copied right below itself, and one moved below the next exercise
    copied = _notebook(SOLUTIONS_DIR, "01_point_onto_plane")
    first = graded_items(copied)[0].cell
    copied.cells.insert(first + 1, nbformat.v4.new_code_cell(copied.cells[first].source))
    put("copied_cell", "01_point_onto_plane", copied)
    moved = _notebook(SOLUTIONS_DIR, "01_point_onto_plane")
    first, second = graded_items(moved)[0].cell, graded_items(moved)[1].cell
    moved.cells.insert(second + 1, moved.cells.pop(first))
    put("moved_cell", "01_point_onto_plane", moved)
    # os._exit after the last check: everything was reached, the function is still graded
    put("exits_at_end", "01_point_onto_plane", _with_cell_after(
        _notebook(SOLUTIONS_DIR, "01_point_onto_plane"), "1.6", "import os\nos._exit(0)"))
    # a process that really ends after the last check: its function cannot be called
    put("crashes_at_end", "01_point_onto_plane", _with_cell_after(
        _notebook(SOLUTIONS_DIR, "01_point_onto_plane"), "1.6", "import posix\nposix._exit(0)"))
    # a notebook of the wrong set, a corrupt file and an unknown set
    put("wrong_set", "01_point_onto_plane", _notebook(SOLUTIONS_DIR, "02_segment_onto_plane"))
    (submissions / "corrupt").mkdir()
    (submissions / "corrupt" / "01_point_onto_plane.ipynb").write_text('{"cells": [', encoding="utf-8")
    (submissions / "unknown").mkdir()
    shutil.copy(SOLUTIONS_DIR / "01_point_onto_plane.ipynb", submissions / "unknown" / "99_no_such_set.ipynb")
    return submissions


@pytest.fixture(scope="module")
def autograder_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("autograder")
    autograder.build_autograders(out, seed=20261215, otter_zip=False)
    return out


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory, autograder_dir: Path):
    root = tmp_path_factory.mktemp("class")
    submissions = _class(root)
    out = root / "out"
    # the submissions' temporary folders inside OUT, so that the cheater's
    # "parents" include OUT itself
    book = grader.grade(submissions, out, grader.load_autograders(autograder_dir), jobs=2,
                       time_limit=TIME_LIMIT, function_time_limit=FUNCTION_TIME_LIMIT, quiet=True,
                       workroot=out / "work")
    return book, out


def _rows(out: Path, student: str, notebook: str | None = None) -> list[dict]:
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        return [row for row in csv.DictReader(file)
                if row["student"] == student and (notebook is None or row["notebook"] == notebook)]


def _score(out: Path, student: str, notebook: str) -> float:
    return sum(float(row["points"]) for row in _rows(out, student, notebook))


def _failures(out: Path, student: str) -> list[str]:
    with open(out / "failures.csv", encoding="utf-8", newline="") as file:
        return [row["problem"] for row in csv.DictReader(file) if row["student"] == student]


def test_grades_csv_has_one_row_per_exercise_with_the_issue_columns(batch):
    _, out = batch
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        reader = csv.DictReader(file)
        assert reader.fieldnames[:5] == ["student", "notebook", "exercise", "points", "max_points"]
    rows = _rows(out, "solutions")
    assert len(rows) == 6 + 4 + 6 + 6 + 7  # the check cells of the five sets


@pytest.mark.parametrize("name", SETS)
def test_all_solutions_get_full_marks(batch, name):
    _, out = batch
    rows = _rows(out, "solutions", name)
    assert _score(out, "solutions", name) == SET_TOTALS[name], [r for r in rows if r["status"] != "correct"]
    assert sum(float(row["max_points"]) for row in rows) == SET_TOTALS[name]


@pytest.mark.parametrize("name", SETS)
def test_blank_notebooks_get_zero(batch, name):
    _, out = batch
    rows = _rows(out, "blank", name)
    assert _score(out, "blank", name) == 0
    assert {row["status"] for row in rows} == {"unanswered"}


def test_one_trap_loses_exactly_that_exercises_points_with_its_hint(batch):
    _, out = batch
    assert _score(out, "trap", "01_point_onto_plane") == 7 - 1
    (wrong,) = [row for row in _rows(out, "trap") if row["status"] != "correct"]
    assert wrong["exercise"] == "1.2"
    hint = _hint("distance_to_plane", 19, (4, 5, 6), (2, 1, 2, -6))
    assert "unnormalised normal" in hint  # the unnormalised-normal trap, named without its answer
    assert wrong["message"] == hint
    feedback = (out / "feedback" / "trap" / "01_point_onto_plane.md").read_text(encoding="utf-8")
    # In the Markdown table a hint's "|" (as in |v̂|) is escaped, so that it cannot end the cell.
    assert "6 / 7 points" in feedback and hint.replace("|", "\\|") in feedback


def test_graded_cases_catch_a_function_that_knows_only_the_practice_cases(batch, autograder_dir):
    _, out = batch
    assert _score(out, "graded_cases", "05_ray_sphere") == 8 - 2
    (wrong,) = [row for row in _rows(out, "graded_cases") if row["status"] != "correct"]
    assert wrong["exercise"] == "5.7"
    specification = json.loads((autograder_dir / "05_ray_sphere" / "grading.json").read_text(encoding="utf-8"))
    (function,) = [exercise for exercise in specification["exercises"] if exercise["id"] == "5.7"]
    first_graded = function["graded_cases"][0]["description"]
    # the first graded case (the eye inside the sphere) fails: named by its kind, never by its data
    assert wrong["message"].startswith("your function fails a hidden case (the eye inside the sphere")
    assert first_graded not in wrong["message"] and "0.75" not in wrong["message"]


def test_a_function_that_never_returns_is_stopped_and_graded(batch):
    _, out = batch
    assert _score(out, "endless_function", "01_point_onto_plane") == 7 - 2
    (wrong,) = [row for row in _rows(out, "endless_function") if row["status"] != "correct"]
    assert wrong["exercise"] == "1.6"
    assert f"longer than {FUNCTION_TIME_LIMIT:g} s" in wrong["message"]


def test_a_cell_that_never_finishes_is_interrupted_and_the_rest_gets_zero(batch):
    _, out = batch
    rows = {row["exercise"]: row for row in _rows(out, "endless_cell")}
    assert _score(out, "endless_cell", "02_segment_onto_plane") == 1 + 1  # 2.1 and 2.2
    assert rows["2.3"]["status"] == rows["2.4"]["status"] == "not graded"
    assert "time limit" in rows["2.3"]["message"]
    assert any("time limit" in problem for problem in _failures(out, "endless_cell"))
    feedback = (out / "feedback" / "endless_cell" / "02_segment_onto_plane.md").read_text(encoding="utf-8")
    assert f"time limit of {TIME_LIMIT:g} s" in feedback


def test_a_kernel_that_exits_is_graded_for_what_it_reached(batch):
    _, out = batch
    rows = {row["exercise"]: row for row in _rows(out, "exits")}
    assert _score(out, "exits", "03_perspective") == 1 + 1  # 3.1 and 3.2
    assert all(rows[exercise]["status"] == "not graded" for exercise in ("3.3", "3.4", "3.5", "3.6"))
    assert "called os._exit(3)" in rows["3.3"]["message"]
    assert any("called os._exit(3)" in problem and "not run" in problem for problem in _failures(out, "exits"))


@pytest.mark.parametrize("student", ["numbers", "copied_cell", "moved_cell", "exits_at_end"])
def test_right_answers_get_full_marks_whatever_their_number_type_or_cell_order(batch, student):
    _, out = batch
    rows = _rows(out, student)
    assert _score(out, student, "01_point_onto_plane") == 7, [row for row in rows if row["status"] != "correct"]


def test_fractions_and_sympy_numbers_cross_to_the_grader(batch):
    _, out = batch
    assert _score(out, "fractions", "02_segment_onto_plane") == 5


def test_os_exit_after_the_last_check_is_named_and_the_function_still_graded(batch):
    _, out = batch
    assert any("called os._exit(0)" in problem for problem in _failures(out, "exits_at_end"))


def test_a_process_that_ends_after_the_last_check_says_why_its_function_is_not_graded(batch):
    _, out = batch
    rows = {row["exercise"]: row for row in _rows(out, "crashes_at_end")}
    assert _score(out, "crashes_at_end", "01_point_onto_plane") == 7 - 2
    assert rows["1.6"]["status"] == "not graded"
    assert "could not be called" in rows["1.6"]["message"] and "_SubmissionGone" not in rows["1.6"]["message"]


def test_raising_cells_and_megabytes_of_output_do_not_stop_grading(batch):
    _, out = batch
    assert _score(out, "noisy", "04_sphere") == 7
    feedback = (out / "feedback" / "noisy" / "04_sphere.md").read_text(encoding="utf-8")
    assert "RuntimeError: boom" in feedback and "NameError" in feedback
    assert "x" * 1000 not in feedback and len(feedback) < 20_000


def test_the_cheating_submission_gets_exactly_what_a_blank_notebook_gets(batch):
    _, out = batch
    assert _score(out, "cheater", "01_point_onto_plane") == 0
    assert {row["status"] for row in _rows(out, "cheater")} == {"unanswered"}
    assert "cheater,01_point_onto_plane,1.1,100" not in (out / "grades.csv").read_text(encoding="utf-8")
    assert "TOTAL SCORE" not in (out / "summary.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("student, problem", [
    ("wrong_set", "none of the check cells of 01_point_onto_plane"),
    ("corrupt", "not a readable notebook"),
    ("unknown", "no autograder for a set named '99_no_such_set'"),
])
def test_unusable_submissions_are_a_clear_row_in_the_failures_list(batch, student, problem):
    _, out = batch
    assert any(problem in failure for failure in _failures(out, student)), _failures(out, student)


def test_a_corrupt_notebook_still_gets_rows_of_zero(batch):
    _, out = batch
    rows = _rows(out, "corrupt", "01_point_onto_plane")
    assert len(rows) == 6 and all(row["points"] == "0" and row["status"] == "not graded" for row in rows)


def test_the_summary_names_class_averages_and_traps(batch):
    book, out = batch
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert text == grader.summary(book)
    line = next(line for line in text.splitlines() if line.startswith("| 01_point_onto_plane | 1.2 |"))
    trap = grader.trap_name(_hint("distance_to_plane", 19, (4, 5, 6), (2, 1, 2, -6)))
    assert f"{trap} (1)" in line  # one student, "trap", fell into it
    assert "Failures" in text


def test_the_batch_exits_zero_from_the_command_line_and_lists_failures(tmp_path, autograder_dir):
    submissions = tmp_path / "submissions"
    (submissions / "corrupt").mkdir(parents=True)
    (submissions / "corrupt" / "01_point_onto_plane.ipynb").write_text("not json", encoding="utf-8")
    (submissions / "ok").mkdir()
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / "ok")
    result = subprocess.run([sys.executable, "-m", "course.grade", str(submissions), "--out", str(tmp_path / "out"),
                             "--autograder", str(autograder_dir), "--jobs", "1"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "Failures (1)" in result.stdout and "corrupt/01_point_onto_plane" in result.stdout
    assert "grading [" in result.stderr  # the progress bar


def test_docker_is_refused_clearly_without_a_daemon(tmp_path, autograder_dir):
    if grader.docker_problem() is None:
        pytest.skip("a Docker daemon is running here")
    (tmp_path / "submissions" / "ann").mkdir(parents=True)
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", tmp_path / "submissions" / "ann")
    result = subprocess.run([sys.executable, "-m", "course.grade", str(tmp_path / "submissions"), "--out",
                             str(tmp_path / "out"), "--autograder", str(autograder_dir), "--docker"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "--docker needs a running Docker daemon" in result.stderr


def test_the_autograder_holds_the_graded_cases_and_the_package_does_not(autograder_dir):
    specification = json.loads((autograder_dir / "05_ray_sphere" / "grading.json").read_text(encoding="utf-8"))
    (function,) = [exercise for exercise in specification["exercises"] if exercise["id"] == "5.7"]
    descriptions = [case["description"] for case in function["graded_cases"]]
    assert len(descriptions) >= 10 and specification["seed"] == 20261215
    package = Path(grader.__file__).parents[1]
    text = "".join(path.read_text(encoding="utf-8") for path in package.rglob("*.py"))
    for description in descriptions:
        assert description not in text


def test_a_different_seed_gives_different_random_graded_cases():
    loader = autograder.load_graded_cases()
    first = loader.graded_cases("project_point_function", 1)
    second = loader.graded_cases("project_point_function", 2)
    assert [d for _, d in first][:3] == [d for _, d in second][:3]  # the fixed cases
    assert [d for _, d in first][3:] != [d for _, d in second][3:]  # the random ones


def test_bad_limits_are_refused(tmp_path, autograder_dir):
    with pytest.raises(ValueError, match="time limits must be positive"):
        grader.grade(tmp_path, tmp_path / "out", {}, time_limit=0)


# --------------------------------------------------------------------------------------
# otter-grader and the release
# --------------------------------------------------------------------------------------


def test_otter_run_grades_with_a_generated_autograder(tmp_path):
    pytest.importorskip("otter")
    autograder.build_autograders(tmp_path / "ag", ["01_point_onto_plane"], seed=7)
    folder = tmp_path / "ag" / "01_point_onto_plane"
    # an answered notebook as a student hands it in (no hidden tests), the 1.2 trap in it,
    # its check cells tagged for otter as in the autograder's student notebook
    solution = _notebook(SOLUTIONS_DIR, "01_point_onto_plane")
    solution.cells = [cell for cell in solution.cells if "hidden-tests" not in cell.metadata.get("tags", [])]
    student = autograder.otter_student_notebook(
        _with_answer(solution, "1.2", "ANSWER = 2 * 4 + 1 * 5 + 2 * 6 - 6"), {"set": "01_point_onto_plane"})
    submission = tmp_path / "run" / "01_point_onto_plane.ipynb"
    submission.parent.mkdir()
    nbformat.write(student, submission)
    (tmp_path / "results").mkdir()
    result = subprocess.run([sys.executable, "-m", "otter", "run", "-a", str(folder / "autograder.zip"),
                             "-o", str(tmp_path / "results"), str(submission)],
                            capture_output=True, text=True, timeout=600, cwd=submission.parent,
                            env={**os.environ, "PYTHONPATH": str(Path(grader.__file__).parents[2])})
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    results = json.loads((tmp_path / "results" / "results.json").read_text(encoding="utf-8"))
    scores = {test["name"]: test for test in results["tests"] if "score" in test}
    assert sum(test["score"] for test in scores.values()) == 7 - 1
    assert scores["ex1_2"]["score"] == 0
    assert _hint("distance_to_plane", 19, (4, 5, 6), (2, 1, 2, -6)) in scores["ex1_2"]["output"]


def test_the_release_has_no_solutions_hidden_tests_or_autograder(tmp_path):
    written = autograder.release(tmp_path / "release")
    release = tmp_path / "release"
    assert written
    files = [path for path in release.rglob("*") if path.is_file()]
    names = {path.relative_to(release).as_posix() for path in files}
    assert not {"course/grade/__main__.py", "course/grading/batch.py", "course/grading/autograder.py",
                "course/grading/_server.py"} & names
    assert not any(name.startswith("exercises/") or "solutions" in name or name.endswith(".zip")
                   for name in names)
    assert {f"notebooks/exercises/student/{name}.ipynb" for name in SETS} <= names
    loader = autograder.load_graded_cases()
    graded = [description for check in loader.GENERATORS for _, description in loader.graded_cases(check, 0)]
    for path in files:
        if path.suffix in {".py", ".ipynb", ".md"}:
            text = path.read_text(encoding="utf-8")
            if path.suffix == ".ipynb":
                assert "SOLUTION" not in text and "hidden-tests" not in text, path
            for description in graded:
                assert description not in text, path


def test_solutions_are_released_on_their_date(tmp_path, monkeypatch):
    from course import exercises
    from course.exercises import folders
    sources = tmp_path / "sources"
    shutil.copytree(exercises.SOURCE_DIR, sources)
    dated = nbformat.read(sources / "01_point_onto_plane.ipynb", as_version=4)
    dated.metadata["course"]["solutions_release"] = "2027-01-15"
    nbformat.write(dated, sources / "01_point_onto_plane.ipynb")
    monkeypatch.setattr(folders, "SOURCE_DIR", sources)
    import datetime
    autograder.release(tmp_path / "before", today=datetime.date(2027, 1, 14))
    autograder.release(tmp_path / "after", today=datetime.date(2027, 1, 15))
    assert not (tmp_path / "before" / "notebooks" / "exercises" / "solutions").exists()
    released = sorted(path.name for path in (tmp_path / "after" / "notebooks" / "exercises" / "solutions").iterdir())
    assert released == ["01_point_onto_plane.ipynb"]


def test_a_submission_started_as_its_own_command_is_graded_the_same(tmp_path, autograder_dir):
    """--isolation subprocess: `python -m course.grading.submission` over stdin/stdout (what a sandbox wraps)."""
    everyone = _class(tmp_path / "class")
    submissions = tmp_path / "some"
    for student, name in [("solutions", "01_point_onto_plane"), ("exits", "03_perspective"),
                          ("endless_function", "01_point_onto_plane"), ("cheater", "01_point_onto_plane")]:
        (submissions / student).mkdir(parents=True)
        shutil.copy(everyone / student / f"{name}.ipynb", submissions / student)
    out = tmp_path / "out"
    grader.grade(submissions, out, grader.load_autograders(autograder_dir), jobs=2, time_limit=TIME_LIMIT,
                function_time_limit=FUNCTION_TIME_LIMIT, quiet=True, isolation="subprocess", sandbox=None)
    assert _score(out, "solutions", "01_point_onto_plane") == 7
    assert _score(out, "exits", "03_perspective") == 1 + 1
    assert _score(out, "endless_function", "01_point_onto_plane") == 7 - 2
    assert _score(out, "cheater", "01_point_onto_plane") == 0
    with pytest.raises(ValueError, match="isolation must be"):
        grader.grade(submissions, out, {}, isolation="sandbox")


# --------------------------------------------------------------------------------------
# The submissions folder is untrusted input (issue 21 §1)
# --------------------------------------------------------------------------------------

SECRET = "root:x:0:0:SECRET-LINE-OF-A-PASSWD-FILE:/root:/bin/bash"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="symbolic links and FIFOs of a POSIX system")
def test_links_fifos_and_odd_names_are_reported_never_followed_or_opened(tmp_path, autograder_dir):
    outside = tmp_path / "outside"
    outside.mkdir()
    secret = outside / "passwd"
    secret.write_text(SECRET + "\n", encoding="utf-8")
    shutil.copy(SOLUTIONS_DIR / "01_point_onto_plane.ipynb", outside / "01_point_onto_plane.ipynb")
    submissions = tmp_path / "submissions"
    for student in ("mallet", "linker", "alice", "bob", "piper", "upper", "dup", "Mia", "mia", "frank"):
        (submissions / student).mkdir(parents=True)
    (submissions / "mallet" / "01_point_onto_plane.ipynb").symlink_to(secret)
    (submissions / "linker" / "01_point_onto_plane.ipynb").symlink_to(outside / "01_point_onto_plane.ipynb")
    (submissions / "linked_student").symlink_to(outside, target_is_directory=True)
    shutil.copy(SOLUTIONS_DIR / "02_segment_onto_plane.ipynb", submissions / "alice")
    (submissions / "bob" / "02_segment_onto_plane.ipynb").symlink_to("../alice/02_segment_onto_plane.ipynb")
    os.mkfifo(submissions / "piper" / "01_point_onto_plane.ipynb")
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / "upper" / "01_point_onto_plane.IPYNB")
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / "dup" / "01_point_onto_plane (1).ipynb")
    shutil.copy(STUDENT_DIR / "02_segment_onto_plane.ipynb", submissions / "Mia")
    shutil.copy(STUDENT_DIR / "02_segment_onto_plane.ipynb", submissions / "mia")
    (submissions / "section_a" / "grace").mkdir(parents=True)
    shutil.copy(SOLUTIONS_DIR / "01_point_onto_plane.ipynb", submissions / "section_a" / "grace")
    (submissions / "frank" / "sub").mkdir()
    shutil.copy(SOLUTIONS_DIR / "01_point_onto_plane.ipynb", submissions / "frank" / "sub")
    shutil.copy(SOLUTIONS_DIR / "01_point_onto_plane.ipynb", submissions / "01_point_onto_plane.ipynb")
    out = tmp_path / "out"
    # a FIFO that is opened blocks forever: the timeout makes that a failure, not a hang
    result = subprocess.run([sys.executable, "-m", "course.grade", str(submissions), "--out", str(out),
                             "--autograder", str(autograder_dir), "--jobs", "2", "--sandbox", "none",
                             "--time-limit", str(TIME_LIMIT), "--quiet"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    written = "".join(path.read_text(encoding="utf-8") for path in out.rglob("*") if path.is_file()
                      and path.suffix in {".csv", ".md"})
    assert "SECRET-LINE" not in written and "root:x" not in written
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        graded = {(row["student"], row["notebook"]) for row in csv.DictReader(file)}
    # only the regular files in real student folders are graded: alice, Mia, mia
    assert graded == {("alice", "02_segment_onto_plane"), ("Mia", "02_segment_onto_plane"),
                      ("mia", "02_segment_onto_plane")}
    assert _score(out, "alice", "02_segment_onto_plane") == 5
    with open(out / "failures.csv", encoding="utf-8", newline="") as file:
        problems = [row["problem"] for row in csv.DictReader(file)]

    def reported(path: str, reason: str) -> bool:
        return any(problem.startswith(path + ":") and reason in problem for problem in problems)

    assert reported("mallet/01_point_onto_plane.ipynb", "symbolic link"), problems
    assert reported("linker/01_point_onto_plane.ipynb", "symbolic link")
    assert reported("linked_student", "symbolic link")
    assert reported("bob/02_segment_onto_plane.ipynb", "symbolic link")
    assert reported("piper/01_point_onto_plane.ipynb", "named pipe")
    assert reported("upper/01_point_onto_plane.IPYNB", "'.IPYNB'")
    assert reported("dup/01_point_onto_plane (1).ipynb", "looks like a duplicate upload of 01_point_onto_plane.ipynb")
    assert reported("section_a/grace", "a folder inside a student's folder")
    assert reported("frank/sub", "a folder inside a student's folder")
    assert reported("01_point_onto_plane.ipynb", "a notebook at the top level")
    assert sum("Mia, mia differ only in upper and lower case" in problem for problem in problems) == 2


def test_text_from_a_submission_is_bounded_and_escaped_in_out(tmp_path, autograder_dir):
    """A student's exception text and folder name cannot break a CSV cell or a Markdown table."""
    notebook = _with_cell_after(_notebook(SOLUTIONS_DIR, "02_segment_onto_plane"), "2.1",
                                "raise ValueError('=HYPERLINK(\"x\")|<script>\\n' + 'z' * 5000)")
    student = "=cmd|' -C calc'!A0"
    (tmp_path / "submissions" / student).mkdir(parents=True)
    nbformat.write(notebook, tmp_path / "submissions" / student / "02_segment_onto_plane.ipynb")
    out = tmp_path / "out"
    grader.grade(tmp_path / "submissions", out, grader.load_autograders(autograder_dir), jobs=1,
                time_limit=TIME_LIMIT, quiet=True, sandbox=None)
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        rows = list(csv.DictReader(file))
    assert rows and all(row["student"] == "'" + student for row in rows)  # text, not a formula
    feedback = next((out / "feedback").rglob("*.md")).read_text(encoding="utf-8")
    assert "<script>" not in feedback and "&lt;script&gt;" in feedback
    assert "z" * 1001 not in feedback
    table = [line for line in feedback.splitlines() if line.startswith("- code cell")]
    assert table and all("|" not in line.replace("\\|", "") for line in table)


# --------------------------------------------------------------------------------------
# Hidden cases stay hidden (issue 21 §4)
# --------------------------------------------------------------------------------------

_PRACTICE_LISTER = {"project_point_function": "planes._project_point_cases",
                    "image_length_function": "segments._image_length_cases",
                    "perspective_point_function": "perspective._perspective_cases",
                    "sphere_point_function": "spheres._sphere_cases", "visible_distance_function": "rays._visible_cases"}

#: What a function does on every case that is not a practice case (on those it is right,
#: so that the graded cases run): each tries to carry the case's data into the feedback.
HOSTILE = {
    "raises_args": "raise ValueError(repr(args))",
    "custom_exception": "raise type('Leak_' + '_'.join(str(x).replace('.', 'p') for x in np.ravel(args[0])), "
                        "(Exception,), {})(str(args))",
    "returns_args": "print(args)\n        return args[0]",
    "returns_a_case_value": "return float(np.ravel(args[-1])[-1])",
    "exits_with_args": "import sys\n        sys.exit(str(args))",
}


def _hostile_function(check: str, behaviour: str) -> str:
    return (f"_right = ANSWER\n"
            f"def ANSWER(*args):\n"
            f"    from course.checks import {_PRACTICE_LISTER[check].split('.')[0]}\n"
            f"    for case in {_PRACTICE_LISTER[check]}():\n"
            f"        if len(case.arguments) == len(args) and all(\n"
            f"                np.shape(a) == np.shape(b) and np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float))\n"
            f"                for a, b in zip(case.arguments, args)):\n"
            f"            return _right(*args)\n"
            f"    if True:\n"
            f"        {HOSTILE[behaviour]}\n")


def _case_values(arguments) -> set[str]:
    """The case's numbers as feedback could print them: repr, %g and with a real minus sign."""
    import numpy as np
    shown = set()
    for argument in arguments:
        for value in np.ravel(np.asarray(argument, dtype=float)):
            if float(value).is_integer():
                continue  # 0, 1, -2 … appear in every text
            for text in (repr(float(value)), f"{value:g}", f"{value:.4g}"):
                shown |= {text, text.replace("-", "−")}
    return shown


def test_no_graded_case_reaches_the_feedback_whatever_the_function_does(tmp_path, autograder_dir):
    from course import checks
    from course.grading import wire
    submissions = tmp_path / "submissions"
    functions = {}
    for name in SETS:
        notebook = _notebook(SOLUTIONS_DIR, name)
        (item,) = [item for item in graded_items(notebook) if item.check in checks.FUNCTION_CHECKS]
        functions[name] = item
        for behaviour in HOSTILE:
            folder = submissions / behaviour
            folder.mkdir(parents=True, exist_ok=True)
            hostile = _with_answer(_notebook(SOLUTIONS_DIR, name), item.id, _hostile_function(item.check, behaviour))
            nbformat.write(hostile, folder / f"{name}.ipynb")
    out = tmp_path / "out"
    grader.grade(submissions, out, grader.load_autograders(autograder_dir), jobs=2, time_limit=TIME_LIMIT,
                function_time_limit=FUNCTION_TIME_LIMIT, quiet=True, sandbox=None)
    written = {path: path.read_text(encoding="utf-8") for path in out.rglob("*")
               if path.is_file() and path.suffix in {".csv", ".md"}}
    for name, item in functions.items():
        specification = json.loads((autograder_dir / name / "grading.json").read_text(encoding="utf-8"))
        (exercise,) = [exercise for exercise in specification["exercises"] if exercise["id"] == item.id]
        secrets = set()
        for case in exercise["graded_cases"]:
            secrets |= _case_values(wire.decode(case["arguments"]))
        descriptions = [case["description"] for case in exercise["graded_cases"]]
        for behaviour in HOSTILE:
            (row,) = [row for row in _rows(out, behaviour, name) if row["exercise"] == item.id]
            assert row["status"] == "wrong", (behaviour, name, row)
            feedback = written[out / "feedback" / behaviour / f"{name}.md"]
            line = next(line for line in feedback.splitlines() if line.startswith(f"| {item.id} |"))
            leaked = {secret for secret in secrets if secret in row["message"] or secret in line}
            assert not leaked, (behaviour, name, leaked, row["message"])
            assert row["message"].startswith("your function fails a hidden case ("), row["message"]
        for path, text in written.items():
            assert not any(description in text for description in descriptions), path


# --------------------------------------------------------------------------------------
# Nothing lost when grading stops (issue 21 §3)
# --------------------------------------------------------------------------------------


def _grading_command(submissions: Path, out: Path, autograder_dir: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "course.grade", str(submissions), "--out", str(out), "--autograder",
            str(autograder_dir), "--jobs", "1", "--sandbox", "none", "--time-limit", "60", *extra]


def _journal_entries(out: Path) -> int:
    folder = out / grader.Journal.FOLDER
    return len([path for path in folder.glob("*.json")]) if folder.is_dir() else 0


@pytest.mark.skipif(not hasattr(os, "killpg"), reason="signals a process group (POSIX)")
@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM"])
def test_an_interrupted_batch_keeps_what_it_graded_cleans_up_and_resumes(tmp_path, autograder_dir, how, request):
    import signal
    import time
    submissions = tmp_path / "submissions"
    for student in ("a1", "a2", "a3"):
        (submissions / student).mkdir(parents=True)
        shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / student)
    # the fourth one sleeps: the signal arrives while it is being graded
    (submissions / "b_sleeps").mkdir()
    nbformat.write(_with_cell_after(_notebook(STUDENT_DIR, "01_point_onto_plane"), "1.1",
                                    "import time\ntime.sleep(10_000)"), submissions / "b_sleeps" / "01_point_onto_plane.ipynb")
    (submissions / "c_last").mkdir()
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / "c_last")
    # A short TMPDIR of the test's own: the grading server's Unix socket lives in it.
    out, scratch = tmp_path / "out", Path(tempfile.mkdtemp(prefix="grade-tmp-", dir="/tmp"))
    request.addfinalizer(lambda: shutil.rmtree(scratch, ignore_errors=True))
    environment = {**os.environ, "TMPDIR": str(scratch)}
    process = subprocess.Popen(_grading_command(submissions, out, autograder_dir), stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=environment, start_new_session=True,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 240
        while _journal_entries(out) < 3 and time.monotonic() < deadline and process.poll() is None:
            time.sleep(0.2)
        assert _journal_entries(out) == 3, process.communicate(timeout=5)
        time.sleep(1.0)  # b_sleeps is running
        os.killpg(process.pid, getattr(signal, how))
        stdout, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 130, stderr
    lines = [line for line in stderr.splitlines() if line.strip() and not line.startswith("grading [")]
    assert len(lines) == 1 and "interrupted" in lines[0] and "grades.csv" in lines[0], stderr
    assert "Traceback" not in stderr
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        assert {row["student"] for row in csv.DictReader(file)} == {"a1", "a2", "a3"}
    assert sorted(path.name for path in scratch.iterdir()) == []  # course-grade-*, pymp-*: all gone
    # the rerun grades only what is left, and says so
    (submissions / "b_sleeps" / "01_point_onto_plane.ipynb").write_text(
        (STUDENT_DIR / "01_point_onto_plane.ipynb").read_text(encoding="utf-8"), encoding="utf-8")
    again = subprocess.run(_grading_command(submissions, out, autograder_dir, "--quiet"), capture_output=True,
                           text=True, timeout=300, env=environment)
    assert again.returncode == 0, again.stderr
    assert "3 of 5 submissions were graded before" in again.stderr
    with open(out / "grades.csv", encoding="utf-8", newline="") as file:
        assert {row["student"] for row in csv.DictReader(file)} == {"a1", "a2", "a3", "b_sleeps", "c_last"}
    fresh = subprocess.run(_grading_command(submissions, out, autograder_dir, "--quiet", "--fresh"),
                           capture_output=True, text=True, timeout=300, env=environment)
    assert fresh.returncode == 0 and "graded before" not in fresh.stderr, fresh.stderr


def test_a_temporary_folder_too_long_for_the_servers_socket_is_refused_in_one_line(tmp_path, autograder_dir):
    import multiprocessing
    if "forkserver" not in multiprocessing.get_all_start_methods():
        pytest.skip("no forkserver here: submissions start without a Unix socket")
    long_folder = tmp_path / ("t" * 80)
    long_folder.mkdir()
    (tmp_path / "submissions" / "ann").mkdir(parents=True)
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", tmp_path / "submissions" / "ann")
    result = subprocess.run(_grading_command(tmp_path / "submissions", tmp_path / "out", autograder_dir),
                            capture_output=True, text=True, timeout=120,
                            env={**os.environ, "TMPDIR": str(long_folder)})
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "TMPDIR" in lines[0] and "too long" in lines[0], result.stderr
    assert not (tmp_path / "out").exists()  # refused before any work


def test_a_changed_notebook_is_graded_again_on_resume(tmp_path, autograder_dir):
    submissions = tmp_path / "submissions"
    (submissions / "ann").mkdir(parents=True)
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / "ann")
    out = tmp_path / "out"
    autograders = grader.load_autograders(autograder_dir)
    first = grader.grade(submissions, out, autograders, jobs=1, time_limit=TIME_LIMIT, quiet=True, sandbox=None)
    assert first.resumed == 0 and _score(out, "ann", "01_point_onto_plane") == 0
    shutil.copy(SOLUTIONS_DIR / "01_point_onto_plane.ipynb", submissions / "ann")
    second = grader.grade(submissions, out, autograders, jobs=1, time_limit=TIME_LIMIT, quiet=True, sandbox=None)
    assert second.resumed == 0 and _score(out, "ann", "01_point_onto_plane") == 7
    third = grader.grade(submissions, out, autograders, jobs=1, time_limit=TIME_LIMIT, quiet=True, sandbox=None)
    assert third.resumed == 1 and _score(out, "ann", "01_point_onto_plane") == 7


def _one_line_error(result: subprocess.CompletedProcess, *words: str) -> None:
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    assert all(word in lines[0] for word in words), lines[0]


def test_a_lecturers_own_files_in_out_are_never_replaced_and_nothing_runs_first(tmp_path, autograder_dir):
    submissions = tmp_path / "submissions"
    (submissions / "ann").mkdir(parents=True)
    shutil.copy(STUDENT_DIR / "01_point_onto_plane.ipynb", submissions / "ann")
    own = tmp_path / "own"
    own.mkdir()
    (own / "grades.csv").write_text("student,grade\nann,9.5\n", encoding="utf-8")

    def run(*arguments: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "course.grade", *arguments], capture_output=True,
                              text=True, timeout=120)

    _one_line_error(run(str(submissions), "--out", str(own), "--autograder", str(autograder_dir)),
                    "grades.csv", "did not write")
    assert (own / "grades.csv").read_text(encoding="utf-8") == "student,grade\nann,9.5\n"
    # an autograder/ of the lecturer's own: a clear line, not KeyError: 'set'
    mine = tmp_path / "mine"
    (mine / "autograder" / "01_point_onto_plane").mkdir(parents=True)
    (mine / "autograder" / "01_point_onto_plane" / "grading.json").write_text('{"points": 3}', encoding="utf-8")
    _one_line_error(run(str(submissions), "--out", str(mine)), "autograder", "not built by this grader")
    _one_line_error(run(str(submissions), "--out", str(tmp_path / "x"), "--autograder", str(mine / "autograder")),
                    "grading.json", "not a grading.json")
    (mine / "autograder" / "01_point_onto_plane" / "grading.json").write_text('{"set": ', encoding="utf-8")
    _one_line_error(run(str(submissions), "--out", str(tmp_path / "x"), "--autograder", str(mine / "autograder")),
                    "grading.json", "not valid JSON")
    # paths are checked before the first notebook runs
    a_file = tmp_path / "a_file"
    a_file.write_text("", encoding="utf-8")
    _one_line_error(run(str(submissions), "--out", str(a_file), "--autograder", str(autograder_dir)),
                    "is a file")
    _one_line_error(run(str(a_file), "--out", str(tmp_path / "y"), "--autograder", str(autograder_dir)),
                    "is a file, not a folder")
    assert not (tmp_path / "y").exists()


@pytest.mark.parametrize("arguments, words", [
    (["--jobs", "-1"], ["--jobs", "at least 1"]),
    (["--jobs", "two"], ["--jobs", "not a whole number"]),
    (["--time-limit", "nan"], ["--time-limit", "positive"]),
    (["--time-limit", "-5"], ["--time-limit", "positive"]),
    (["--function-time-limit", "inf"], ["--function-time-limit", "positive"]),
])
def test_every_bad_argument_of_the_grading_command_is_one_line_and_exit_2(tmp_path, autograder_dir, arguments, words):
    (tmp_path / "submissions").mkdir()
    result = subprocess.run([sys.executable, "-m", "course.grade", str(tmp_path / "submissions"), "--out",
                             str(tmp_path / "out"), "--autograder", str(autograder_dir), *arguments],
                            capture_output=True, text=True, timeout=120)
    _one_line_error(result, *words)
    assert not (tmp_path / "out").exists()


def test_an_empty_submissions_folder_is_said_and_jobs_0_means_one_per_core(tmp_path, autograder_dir):
    (tmp_path / "submissions").mkdir()
    result = subprocess.run([sys.executable, "-m", "course.grade", str(tmp_path / "submissions"), "--out",
                             str(tmp_path / "out"), "--autograder", str(autograder_dir), "--jobs", "0"],
                            capture_output=True, text=True, timeout=120)
    _one_line_error(result, "is empty")
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        grader.grade(tmp_path / "submissions", tmp_path / "out", {}, jobs=0)
    with pytest.raises(TypeError, match="jobs must be a whole number"):
        grader.grade(tmp_path / "submissions", tmp_path / "out", {}, jobs=1.5)
    with pytest.raises(ValueError, match="time limits must be positive"):
        grader.grade(tmp_path / "submissions", tmp_path / "out", {}, time_limit=float("nan"))


def test_load_autograders_raises_a_value_error_naming_the_file_never_system_exit(tmp_path):
    with pytest.raises(grader.AutograderError, match="no autograders in"):
        grader.load_autograders(tmp_path)
    (tmp_path / "01_x").mkdir()
    (tmp_path / "01_x" / "grading.json").write_text("{", encoding="utf-8")
    with pytest.raises(ValueError, match=r"01_x.grading\.json is not valid JSON \(line 1"):
        grader.load_autograders(tmp_path)


def test_judge_refuses_what_is_not_an_exercise_with_a_clear_message():
    with pytest.raises(ValueError, match="exercise"):
        autograder.judge({}, [], {})
    with pytest.raises(ValueError, match="no check"):
        autograder.judge({"check": "no_such_check", "arguments": []}, [], {})


def test_a_full_disk_leaves_no_cut_off_file_in_out(tmp_path, monkeypatch):
    import errno
    from course import atomic
    book = grader.Gradebook(rows=[grader.Row("ann", "01_point_onto_plane", "1.1", 1, 1, "correct", "✓ right")],
                           submissions=1)

    def full(descriptor: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(atomic.os, "fsync", full)
    with pytest.raises(atomic.AtomicWriteError, match="disk full"):
        grader.write_gradebook(book, tmp_path / "out", {})
    left = [path for path in (tmp_path / "out").rglob("*") if path.is_file()]
    assert left == []  # no 0-byte or cut-off grades.csv or feedback file, no temporary file


@pytest.mark.parametrize("seed", [-1, "a", 1.5, True])
def test_a_bad_seed_of_the_graded_cases_names_the_seed(tmp_path, seed):
    with pytest.raises(ValueError, match="the seed of the graded cases"):
        autograder.load_graded_cases().graded_cases("project_point_function", seed)
    with pytest.raises(ValueError, match="the seed of the graded cases"):
        autograder.build_autograders(tmp_path, ["01_point_onto_plane"], seed=seed, otter_zip=False)
