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
    assert "divide by √(A² + B² + C²)" in hint  # the unnormalised-normal trap
    assert wrong["message"] == hint
    feedback = (out / "feedback" / "trap" / "01_point_onto_plane.md").read_text(encoding="utf-8")
    assert "6 / 7 points" in feedback and hint in feedback


def test_graded_cases_catch_a_function_that_knows_only_the_practice_cases(batch, autograder_dir):
    _, out = batch
    assert _score(out, "graded_cases", "05_ray_sphere") == 8 - 2
    (wrong,) = [row for row in _rows(out, "graded_cases") if row["status"] != "correct"]
    assert wrong["exercise"] == "5.7"
    specification = json.loads((autograder_dir / "05_ray_sphere" / "grading.json").read_text(encoding="utf-8"))
    (function,) = [exercise for exercise in specification["exercises"] if exercise["id"] == "5.7"]
    first_graded = function["graded_cases"][0]["description"]
    assert wrong["message"].startswith(f"for {first_graded}, your function returned 1")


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
    assert "process ended" in rows["3.3"]["message"]
    assert any("process ended" in problem for problem in _failures(out, "exits"))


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
    result = subprocess.run([sys.executable, "-m", "course.grade", str(tmp_path), "--out", str(tmp_path / "out"),
                             "--autograder", str(autograder_dir), "--docker"],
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
