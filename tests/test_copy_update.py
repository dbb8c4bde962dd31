"""``copy`` brings the lecturer's corrections into a student's copy and keeps every answer.

Each test builds a small exercise set with the real builder, makes the student's copy
with the real ``copy`` command, types answers into it as a student does in JupyterLab
(edit the cell's text, save), lets the lecturer change the source and rebuild, and runs
``copy`` again. The answers typed are compared byte for byte with what the copy holds
afterwards; the given data with the lecturer's new data.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from hypothesis import given, settings, strategies as st
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from course import exercises
from course.exercises import builder
from course.exercises import update as exercises_update

ROOT = Path(__file__).resolve().parents[1]

# What a student types, with the oddities of real typing: a helper line above the answer,
# a comment, trailing spaces, a unicode name in a comment, a two-line function body.
TYPED_1_1 = "a_warm_up = 5 - 2   # the height above z = 2  "
TYPED_1_2 = ["n = np.array([2, 1, 2])  # ‖n‖ = 3", "a_long_normal = (n @ np.array(P) - 6) / 3"]
TYPED_BODY = ["    P = np.asarray(P, dtype=float)", "    return P - (P[2] - 2) * np.array([0, 0, 1])"]
TYPED_1_3 = "a_removed = 7 / 3"


def _cell(cell_id: str, cell):
    cell.id = cell_id
    return cell


def _source(data_1_1="(1, 2, 5), (0, 0, 1, -2)", text_1_2="The plane 2x + y + 2z − 6 = 0.",
            with_1_3=True, with_1_4=False, answer_1_1="a_warm_up"):
    cells = [
        _cell("s-00", new_markdown_cell("# Exercises 9: a test set\n\nRun the cells from the top.")),
        _cell("s-01", new_code_cell("import numpy as np\n\nfrom course import checks")),
        _cell("s-02", new_markdown_cell("## 1.1 Warm-up\n\nWhat is a?")),
        _cell("s-03", new_code_cell(f"P, plane = {data_1_1}\n{answer_1_1} = 3  ### SOLUTION\n"
                                    f"checks.distance_to_plane({answer_1_1}, P, plane)")),
        _cell("s-04", new_markdown_cell(f"## 1.2 A long normal\n\n{text_1_2}")),
        _cell("s-05", new_code_cell("P, plane = (4, 5, 6), (2, 1, 2, -6)\n"
                                    "a_long_normal = 19 / 3  ### SOLUTION\n"
                                    "checks.distance_to_plane(a_long_normal, P, plane)")),
    ]
    if with_1_3:
        cells += [
            _cell("s-06", new_markdown_cell("## 1.3 The sign rule\n\nGive a.")),
            _cell("s-07", new_code_cell("P, plane = (2, 2, 2), (1, 2, 2, -3)\n"
                                        "a_removed = 7 / 3  ### SOLUTION\n"
                                        "checks.distance_to_plane(a_removed, P, plane)")),
        ]
    if with_1_4:
        cells += [
            _cell("s-12", new_markdown_cell("## 1.4 A new exercise\n\nOne more.")),
            _cell("s-13", new_code_cell("P, plane = (0, 0, 4), (0, 0, 1, 0)\n"
                                        "a_new = 4  ### SOLUTION\n"
                                        "checks.distance_to_plane(a_new, P, plane)")),
        ]
    cells += [
        _cell("s-08", new_markdown_cell("## 1.5 Your own function\n\nWrite `project_point`.")),
        _cell("s-09", new_code_cell("def project_point(P, plane):\n    ### BEGIN SOLUTION\n"
                                    "    return P\n    ### END SOLUTION")),
        _cell("s-10", new_code_cell("checks.project_point_function(project_point)")),
        _cell("s-11", new_markdown_cell("## Summary\n\nDone.")),
    ]
    notebook = new_notebook(cells=cells)
    notebook.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                       "language": "python"}
    return notebook


class Workbook:
    """A workbook folder with one exercise set, built, and the student's copy made."""

    def __init__(self, root: Path):
        self.root = root
        self.folders = {"source_dir": root / "exercises" / "source",
                        "solutions_dir": root / "notebooks" / "exercises" / "solutions",
                        "student_dir": root / "notebooks" / "exercises" / "student"}
        self.folders["source_dir"].mkdir(parents=True)
        self.mine = root / "notebooks" / "my_exercises"
        self.copy_path = self.mine / "09_set.ipynb"

    def lecturer_writes(self, **changes) -> None:
        nbformat.write(_source(**changes), self.folders["source_dir"] / "09_set.ipynb")
        exercises.build(execute=False, **self.folders)

    def copy(self) -> list[exercises_update.CopyReport]:
        return exercises_update.update_copies(self.mine, self.folders["student_dir"])

    def student_types(self, cell_id: str, placeholder: str, typed: list[str] | str) -> None:
        notebook = nbformat.read(self.copy_path, as_version=4)
        cell = self.cell(cell_id, notebook)
        lines = cell.source.split("\n")
        index = next(i for i, line in enumerate(lines) if line.strip() == placeholder.strip()
                     or line.startswith(placeholder))
        lines[index:index + 1] = [typed] if isinstance(typed, str) else typed
        cell.source = "\n".join(lines)
        nbformat.write(notebook, self.copy_path)

    def notebook(self) -> nbformat.NotebookNode:
        return nbformat.read(self.copy_path, as_version=4)

    def cell(self, cell_id: str, notebook=None):
        notebook = notebook or self.notebook()
        return next(cell for cell in notebook.cells if cell.get("id") == cell_id)

    def backups(self) -> list[Path]:
        return sorted((self.mine / exercises_update.BACKUP_FOLDER).glob("*.ipynb"))


@pytest.fixture
def workbook(tmp_path) -> Workbook:
    book = Workbook(tmp_path)
    book.lecturer_writes()
    assert [report.status for report in book.copy()] == ["new"]
    return book


def _answer_everything(book: Workbook) -> None:
    book.student_types("s-03", "a_warm_up = ...", TYPED_1_1)
    book.student_types("s-05", "a_long_normal = ...", TYPED_1_2)
    book.student_types("s-07", "a_removed = ...", TYPED_1_3)
    book.student_types("s-09", "    ...  # your code here", TYPED_BODY)


def _assert_answers_kept(book: Workbook) -> None:
    """Every typed line is in the copy, byte for byte and in the order typed."""
    assert TYPED_1_1 in book.cell("s-03").source.split("\n")
    lines = book.cell("s-05").source.split("\n")
    start = lines.index(TYPED_1_2[0])
    assert lines[start:start + 2] == TYPED_1_2
    body = book.cell("s-09").source.split("\n")
    assert body[0] == "def project_point(P, plane):" and body[1:] == TYPED_BODY


def test_a_new_copy_is_clean_and_records_the_lecturers_version(workbook):
    notebook = workbook.notebook()
    assert all(cell.get("outputs", []) == [] and cell.get("execution_count") is None
               for cell in notebook.cells if cell.cell_type == "code")
    assert exercises.BUILD_RECORD_KEY not in notebook.metadata
    record = notebook.metadata[exercises_update.COPY_RECORD_KEY]["cells"]
    assert record["s-03"] == "P, plane = (1, 2, 5), (0, 0, 1, -2)\na_warm_up = ...  # your " \
                             "answer here\nchecks.distance_to_plane(a_warm_up, P, plane)"


def test_the_real_student_notebooks_are_copied_without_outputs(tmp_path):
    reports = exercises_update.update_copies(tmp_path / "mine", exercises.STUDENT_DIR)
    assert [report.status for report in reports] == ["new"] * len(reports) and reports
    for report in reports:
        text = json.loads(report.copy.read_text(encoding="utf-8"))
        code = [cell for cell in text["cells"] if cell["cell_type"] == "code"]
        assert code and all(cell["outputs"] == [] and cell["execution_count"] is None
                            for cell in code), report.copy.name


def test_changed_data_reaches_the_copy_and_the_answers_survive(workbook):
    _answer_everything(workbook)
    # The student ran the cell: it showed ✓ for the data it had then.
    notebook = workbook.notebook()
    cell = workbook.cell("s-03", notebook)
    cell.outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "✓ a = 3"},
                                           execution_count=2)]
    cell.execution_count = 2
    nbformat.write(notebook, workbook.copy_path)
    before = workbook.copy_path.read_bytes()

    workbook.lecturer_writes(data_1_1="(1, 2, 6), (0, 0, 1, -2)")
    (report,) = workbook.copy()
    assert report.status == "updated"
    lines = workbook.cell("s-03").source.split("\n")
    assert lines[0] == "P, plane = (1, 2, 6), (0, 0, 1, -2)"  # the lecturer's new data
    assert lines[1:] == [TYPED_1_1, "checks.distance_to_plane(a_warm_up, P, plane)"]
    assert workbook.cell("s-03").outputs == []  # no old ✓ for the old data
    assert any(change.startswith("1.1: the given data or the check changed") for change in report.changes)
    _assert_answers_kept(workbook)
    assert TYPED_1_3 in workbook.cell("s-07").source
    # The old copy, as it was, is the backup.
    assert report.backup is not None and report.backup.read_bytes() == before


def test_changed_text_reaches_the_copy(workbook):
    _answer_everything(workbook)
    workbook.lecturer_writes(text_1_2="The plane 2x + y + 2z − 6 = 0 has a normal of length 3.")
    (report,) = workbook.copy()
    assert workbook.cell("s-04").source.endswith("has a normal of length 3.")
    assert "1.2: the text changed" in report.changes
    _assert_answers_kept(workbook)


def test_an_added_exercise_arrives_unanswered_in_its_place(workbook):
    _answer_everything(workbook)
    workbook.lecturer_writes(with_1_4=True)
    (report,) = workbook.copy()
    ids = [cell.get("id") for cell in workbook.notebook().cells]
    assert ids.index("s-07") < ids.index("s-12") < ids.index("s-13") < ids.index("s-08")
    assert "a_new = ...  # your answer here" in workbook.cell("s-13").source
    assert "1.4: new in the lecturer's version" in report.changes
    _assert_answers_kept(workbook)


def test_a_removed_exercise_keeps_its_answer_marked_and_never_run(workbook):
    _answer_everything(workbook)
    workbook.lecturer_writes(with_1_3=False)
    (report,) = workbook.copy()
    notebook = workbook.notebook()
    ids = [cell.get("id") for cell in notebook.cells]
    assert "s-07" not in ids
    kept = [cell for cell in notebook.cells if exercises_update.KEPT_TAG in cell.metadata.get("tags", [])]
    note, raw = kept
    assert note.cell_type == "markdown" and "Kept from your earlier copy" in note.source
    assert raw.cell_type == "raw" and TYPED_1_3 in raw.source.split("\n")  # not run, not graded
    assert any(change.startswith("1.3: removed or renamed") for change in report.changes)
    # An unanswered exercise the lecturer removed is just gone: its heading was not typed in.
    assert "s-06" not in ids and "1.3: removed by the lecturer" in report.changes
    _assert_answers_kept(workbook)
    # The next update keeps the kept cells as they are.
    assert [r.status for r in workbook.copy()] == ["up to date"]


def test_a_renamed_answer_is_kept_marked(workbook):
    _answer_everything(workbook)
    workbook.lecturer_writes(answer_1_1="a_first")
    (report,) = workbook.copy()
    notebook = workbook.notebook()
    assert "a_first = ...  # your answer here" in workbook.cell("s-03", notebook).source
    raws = [cell for cell in notebook.cells if cell.cell_type == "raw"]
    assert [cell.source for cell in raws] == [TYPED_1_1]
    ids = [cell.get("id") for cell in notebook.cells]
    assert ids.index("s-03") < notebook.cells.index(raws[0]) < ids.index("s-04")
    assert any("no longer has your answer a_warm_up" in change for change in report.changes)


def test_cells_the_student_added_are_kept_where_they_were(workbook):
    _answer_everything(workbook)
    notebook = workbook.notebook()
    position = [cell.get("id") for cell in notebook.cells].index("s-03") + 1
    scratch = new_code_cell("import sympy as sp\nsp.sqrt(9)  # trying things")
    notes = new_markdown_cell("My notes: *a* is a **distance** only for a unit v̂.")
    notebook.cells[position:position] = [scratch, notes]
    nbformat.write(notebook, workbook.copy_path)

    workbook.lecturer_writes(data_1_1="(1, 2, 7), (0, 0, 1, -2)", with_1_3=False)
    workbook.copy()
    cells = workbook.notebook().cells
    ids = [cell.get("id") for cell in cells]
    assert ids[ids.index("s-03") + 1:ids.index("s-03") + 3] == [scratch.id, notes.id]
    assert cells[ids.index(scratch.id)].source == scratch.source
    assert cells[ids.index(notes.id)].source == notes.source
    _assert_answers_kept(workbook)


def test_given_data_the_student_edited_is_the_lecturers_again(workbook):
    workbook.student_types("s-03", "P, plane = (1, 2, 5)", "P, plane = (1, 2, 9), (0, 0, 1, -2)")
    workbook.student_types("s-03", "a_warm_up = ...", TYPED_1_1)
    workbook.student_types("s-10", "checks.project_point_function(project_point)",
                           "checks.project_point_function(lambda P, plane: P)")
    (report,) = workbook.copy()  # the lecturer changed nothing
    assert report.status == "updated"
    assert workbook.cell("s-03").source.split("\n") == [
        "P, plane = (1, 2, 5), (0, 0, 1, -2)", TYPED_1_1,
        "checks.distance_to_plane(a_warm_up, P, plane)"]
    assert workbook.cell("s-10").source == "checks.project_point_function(project_point)"
    replaced = [change for change in report.changes if "you had changed the lecturer's line" in change]
    assert len(replaced) == 2 and "(1, 2, 9)" in replaced[0]


def test_an_unfinished_copy_is_kept_as_a_backup_and_made_again(workbook):
    whole = workbook.copy_path.read_bytes()
    workbook.copy_path.write_bytes(whole[: len(whole) // 2])  # the disk filled up mid-write
    (report,) = workbook.copy()
    assert report.status == "unfinished copy replaced"
    assert report.backup.read_bytes() == whole[: len(whole) // 2]
    assert "-unfinished-" in report.backup.name
    fresh = workbook.notebook()
    nbformat.validate(fresh)
    assert "a_warm_up = ...  # your answer here" in workbook.cell("s-03", fresh).source
    # A file that is JSON but not a notebook is not the student's either.
    workbook.copy_path.write_text('{"cells": 3}', encoding="utf-8")
    assert workbook.copy()[0].status == "unfinished copy replaced"


def test_running_copy_twice_changes_nothing_the_second_time(workbook):
    _answer_everything(workbook)
    workbook.lecturer_writes(data_1_1="(1, 2, 6), (0, 0, 1, -2)", with_1_3=False, with_1_4=True,
                             text_1_2="New text.")
    assert [report.status for report in workbook.copy()] == ["updated"]
    after_first = workbook.copy_path.read_bytes()
    backups = workbook.backups()
    (second,) = workbook.copy()
    assert second.status == "up to date" and second.changes == [] and second.backup is None
    assert workbook.copy_path.read_bytes() == after_first
    assert workbook.backups() == backups


def test_an_untouched_copy_stays_byte_identical(workbook):
    before = workbook.copy_path.read_bytes()
    assert [report.status for report in workbook.copy()] == ["up to date"]
    assert workbook.copy_path.read_bytes() == before and workbook.backups() == []


def test_a_copy_made_before_copies_kept_a_record_is_updated_too(workbook):
    # The copy as the old `copy` command made it: the student notebook without its build record.
    old = nbformat.read(workbook.folders["student_dir"] / "09_set.ipynb", as_version=4)
    old.metadata.pop(exercises.BUILD_RECORD_KEY)
    nbformat.write(old, workbook.copy_path)
    _answer_everything(workbook)
    workbook.lecturer_writes(data_1_1="(1, 2, 6), (0, 0, 1, -2)")
    (report,) = workbook.copy()
    assert report.status == "updated"
    assert workbook.cell("s-03").source.split("\n")[0] == "P, plane = (1, 2, 6), (0, 0, 1, -2)"
    _assert_answers_kept(workbook)
    assert exercises_update.COPY_RECORD_KEY in workbook.notebook().metadata


def test_the_copy_command_reports_per_notebook(workbook):
    _answer_everything(workbook)
    workbook.lecturer_writes(data_1_1="(1, 2, 6), (0, 0, 1, -2)")
    result = subprocess.run([sys.executable, "-m", "course.exercises", "copy",
                             "--root", str(workbook.root)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith("notebooks/my_exercises/09_set.ipynb: updated (the old copy is "
                               "kept as notebooks/my_exercises/backups/09_set-")
    assert lines[1].startswith("  1.1: the given data or the check changed")
    again = subprocess.run([sys.executable, "-m", "course.exercises", "copy",
                            "--root", str(workbook.root)], capture_output=True, text=True,
                           timeout=120)
    assert again.stdout.splitlines()[0] == "notebooks/my_exercises/09_set.ipynb: up to date"


def test_the_copy_command_answers_a_missing_folder_in_one_line(tmp_path):
    result = subprocess.run([sys.executable, "-m", "course.exercises", "copy",
                             "--root", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "no student notebooks" in result.stderr


def test_the_placeholders_are_the_builders():
    assert builder.ANSWER_PLACEHOLDER.endswith(exercises_update.ANSWER_MARK)
    assert builder.CODE_PLACEHOLDER.endswith(exercises_update.CODE_MARK)
    assert exercises.BUILD_RECORD_KEY == exercises_update.BUILD_RECORD_KEY


def test_answer_slots_are_keyed_on_the_name_they_set():
    lines = ["P, plane = (1, 2, 5), (0, 0, 1, -2)", "v, a = ..., ...  # your answer here",
             "def f(P):", "    ...  # your code here", "checks.sign_rule(v, a, P, plane)"]
    assert exercises_update.answer_slots(lines) == {1: "answer v, a", 3: "body of f"}


# §1: every link a student follows opens their own copy, wherever the workbook runs.

LECTURES = {"01_point_onto_plane": "01_point_onto_plane", "02_segment_onto_plane": "02_segment_onto_plane",
            "03_perspective_projection": "03_perspective",
            "04_sphere_and_spherical_coordinates": "04_sphere", "05_ray_sphere_intersection": "05_ray_sphere"}


def _links(path: Path) -> list[str]:
    import re

    notebook = nbformat.read(path, as_version=4)
    text = "\n".join(cell.source for cell in notebook.cells if cell.cell_type == "markdown")
    return re.findall(r"\]\(([^)#]+\.ipynb)\)", text)


def test_every_exercise_link_opens_the_students_own_copy():
    student_sets = sorted(path.stem for path in exercises.STUDENT_DIR.glob("*.ipynb"))
    start = _links(ROOT / "notebooks" / "index.ipynb")
    assert sorted(link for link in start if "exercises" in link) == \
        [f"my_exercises/{name}.ipynb" for name in student_sets]
    for lecture, exercise_set in LECTURES.items():
        links = _links(ROOT / "notebooks" / f"{lecture}.ipynb")
        assert f"my_exercises/{exercise_set}.ipynb" in links, lecture
        assert not [link for link in links if link.startswith("exercises/")], lecture


def test_the_start_page_describes_the_one_cell_layout():
    notebook = nbformat.read(ROOT / "notebooks" / "index.ipynb", as_version=4)
    text = " ".join(" ".join(cell.source.split()) for cell in notebook.cells)
    assert "run the check below" not in text
    assert "Each exercise is one cell" in text and "then the check in the cell below it" in text


def _workbook_with_student_notebooks(root: Path) -> Path:
    import shutil

    shutil.copytree(exercises.STUDENT_DIR, root / "notebooks" / "exercises" / "student")
    return root


def test_the_start_pages_first_cell_makes_and_updates_the_copies(tmp_path):
    """On a hub nobody runs `make lab`: the start page's first code cell makes the copies."""
    root = _workbook_with_student_notebooks(tmp_path)
    notebook = nbformat.read(ROOT / "notebooks" / "index.ipynb", as_version=4)
    first_code = next(cell for cell in notebook.cells if cell.cell_type == "code")
    assert notebook.cells.index(first_code) <= 2  # right below the title
    script = tmp_path / "first_cell.ipy"
    script.write_text(first_code.source, encoding="utf-8")
    ipython = [sys.executable, "-m", "IPython", "--no-banner", "--quick", str(script)]
    # The kernel of a notebook runs in the notebook's folder.
    first = subprocess.run(ipython, cwd=root / "notebooks", capture_output=True, text=True, timeout=120)
    assert first.returncode == 0, first.stdout + first.stderr
    made = sorted(path.name for path in (root / "notebooks" / "my_exercises").glob("*.ipynb"))
    assert made == sorted(path.name for path in exercises.STUDENT_DIR.glob("*.ipynb"))
    assert "01_point_onto_plane.ipynb: new" in first.stdout
    again = subprocess.run(ipython, cwd=root / "notebooks", capture_output=True, text=True, timeout=120)
    assert "01_point_onto_plane.ipynb: up to date" in again.stdout and "Error" not in again.stdout


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="binder/start is a bash script")
def test_the_hubs_start_script_makes_the_copies_and_always_starts_the_server(tmp_path):
    import os

    root = _workbook_with_student_notebooks(tmp_path / "repo")
    environment = {**os.environ, "REPO_DIR": str(root),
                   "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    result = subprocess.run([str(ROOT / "binder" / "start"), "echo", "server started"],
                            env=environment, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == "server started"
    assert len(list((root / "notebooks" / "my_exercises").glob("*.ipynb"))) == 5
    # Without student notebooks the copy fails, says so, and the server starts all the same.
    empty = {**environment, "REPO_DIR": str(tmp_path / "empty")}
    broken = subprocess.run([str(ROOT / "binder" / "start"), "echo", "server started"],
                            env=empty, capture_output=True, text=True, timeout=120)
    assert broken.returncode == 0 and broken.stdout.splitlines()[-1] == "server started"
    assert "--root" in broken.stderr and "does not exist" in broken.stderr  # the reason, in one line


def test_notes_in_a_text_cell_stay_until_the_lecturer_changes_that_text(workbook):
    notebook = workbook.notebook()
    cell = workbook.cell("s-04", notebook)
    edited = cell.source + "\n\nMy note: divide by ‖n‖ = 3."
    cell.source = edited
    nbformat.write(notebook, workbook.copy_path)
    assert [report.status for report in workbook.copy()] == ["up to date"]
    assert workbook.cell("s-04").source == edited  # the lecturer did not change it: the student's

    workbook.lecturer_writes(text_1_2="The plane 2x + y + 2z − 6 = 0, corrected.")
    (report,) = workbook.copy()
    notebook = workbook.notebook()
    assert workbook.cell("s-04", notebook).source.endswith("corrected.")
    kept = [cell for cell in notebook.cells if cell.cell_type == "raw"]
    assert [cell.source for cell in kept] == [edited]
    assert any("you had edited this text" in change for change in report.changes)


# A property: whatever a student types as answer lines, the lecturer's changes of the given
# data bring the new data and leave those lines as they were typed, in order.


LECTURER_LINE_KEYS = {"=P,plane", "checks.distance_to_plane(", "checks.project_point_function("}


def _typed_line(indent: str = ""):
    text = st.text(st.characters(blacklist_categories=("Cs", "Cc", "Zl", "Zp")), min_size=1,
                   max_size=40)
    return text.map(lambda line: indent + line).filter(
        lambda line: line.strip() != "" and "..." not in line
        and exercises_update.line_key(line) not in LECTURER_LINE_KEYS
        and not line.lstrip().startswith(("def ", "P, plane", "checks.")))


def _versions(data: str):
    source = _source(data_1_1=data)
    student = exercises.student_version(source, "09_set.ipynb")
    student.metadata[exercises.BUILD_RECORD_KEY] = {"source": "09_set.ipynb"}
    return student


@settings(max_examples=60, deadline=None)
@given(answer=st.lists(_typed_line(), min_size=1, max_size=3),
       body=st.lists(_typed_line("    "), min_size=1, max_size=3),
       new_data=st.sampled_from(["(1, 2, 6), (0, 0, 1, -2)", "(3, 2, 1), (0, 1, 0, 0)"]))
def test_typed_answers_survive_any_data_change_byte_for_byte(answer, body, new_data):
    mine = exercises_update.fresh_copy(_versions("(1, 2, 5), (0, 0, 1, -2)"))
    cells = {cell.id: cell for cell in mine.cells}
    cells["s-03"].source = cells["s-03"].source.replace("a_warm_up = ...  # your answer here",
                                                        "\n".join(answer))
    cells["s-09"].source = cells["s-09"].source.replace("    ...  # your code here", "\n".join(body))
    merged, _ = exercises_update.merge_copy(mine, _versions(new_data))
    merged_cells = {cell.id: cell for cell in merged.cells}
    assert merged_cells["s-03"].source.split("\n") == [
        f"P, plane = {new_data}", *answer, "checks.distance_to_plane(a_warm_up, P, plane)"]
    assert merged_cells["s-09"].source.split("\n") == ["def project_point(P, plane):", *body]
    again, changes = exercises_update.merge_copy(merged, _versions(new_data))
    assert nbformat.writes(again) == nbformat.writes(merged) and changes == []


@pytest.mark.parametrize("problem, status", [
    ("disk full", 1), ("interrupted", 130)])
def test_a_full_disk_or_ctrl_c_leaves_each_copy_whole_and_says_so_in_one_line(
        workbook, monkeypatch, capsys, problem, status):
    from course import atomic

    _answer_everything(workbook)
    before = workbook.copy_path.read_bytes()
    workbook.lecturer_writes(data_1_1="(1, 2, 6), (0, 0, 1, -2)")

    def fails(path, notebook):
        if problem == "interrupted":
            raise KeyboardInterrupt
        raise atomic.AtomicWriteError(28, f"cannot write {path}: disk full")

    monkeypatch.setattr(exercises_update.atomic, "write_notebook", fails)
    assert exercises.main(["copy", "--root", str(workbook.root)]) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert ("disk full" in err) if status == 1 else err.startswith("interrupted:")
    assert workbook.copy_path.read_bytes() == before  # the student's copy as it was
