"""The exercise build: markers turn one source into a student and a solution version,
the committed generated notebooks are not stale, and the sets cover every topic."""

from __future__ import annotations

import os
import re

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from course import exercises
from course.exercises import folders

TOPICS = ["01_point_onto_plane", "02_segment_onto_plane", "03_perspective", "04_sphere",
          "05_ray_sphere"]


def notebook_of(*cells):
    notebook = new_notebook()
    notebook.cells = list(cells)
    return notebook


def hidden(source):
    cell = new_code_cell(source)
    cell.metadata["tags"] = [exercises.HIDDEN_TESTS_TAG]
    return cell


SOURCE = notebook_of(
    new_markdown_cell("# Set 9\n\nText."),
    new_code_cell("a = 19 / 3  ### SOLUTION"),
    new_code_cell("v, a = [0, 0, -1], 3  ### SOLUTION"),
    new_code_cell("def f(P):\n    ### BEGIN SOLUTION\n    x = 2 * P\n    return x\n    ### END SOLUTION"),
    new_markdown_cell("Why:\n<!-- BEGIN SOLUTION -->\nbecause v̂ is a unit vector.\n<!-- END SOLUTION -->"),
    hidden("assert f(1) == 2"),
)


def test_student_version_replaces_solutions_with_placeholders():
    student = exercises.student_version(SOURCE)
    sources = [cell.source for cell in student.cells]
    assert sources[1] == "a = ...  # your answer here"
    assert sources[2] == "v, a = ..., ...  # your answer here"
    assert sources[3] == "def f(P):\n    ...  # your code here"
    assert sources[4] == "Why:"
    assert len(student.cells) == 5  # the hidden tests are gone
    assert all("SOLUTION" not in source for source in sources)


def test_student_placeholders_run_and_give_ellipsis_or_none():
    namespace = {}
    for cell in exercises.student_version(SOURCE).cells:
        if cell.cell_type == "code":
            exec(cell.source, namespace)
    assert namespace["a"] is Ellipsis and namespace["v"] is Ellipsis
    assert namespace["f"](1) is None


def test_solution_version_strips_markers_and_keeps_hidden_tests():
    solution = exercises.solution_version(SOURCE)
    sources = [cell.source for cell in solution.cells]
    assert sources[0].startswith("# Set 9 (solutions)\n")
    assert sources[1] == "a = 19 / 3"
    assert sources[3] == "def f(P):\n    x = 2 * P\n    return x"
    assert "because v̂ is a unit vector." in sources[4] and "<!--" not in sources[4]
    assert sources[5] == "assert f(1) == 2"
    namespace = {}
    for cell in solution.cells:
        if cell.cell_type == "code":
            exec(cell.source, namespace)


def test_build_keeps_cell_ids_and_does_not_touch_the_source():
    before = nbformat.writes(SOURCE)
    student = exercises.student_version(SOURCE)
    assert [cell.id for cell in student.cells] == [cell.id for cell in SOURCE.cells[:5]]
    assert nbformat.writes(SOURCE) == before


@pytest.mark.parametrize("source", [
    "### BEGIN SOLUTION\nx = 1",
    "x = 1\n### END SOLUTION",
    "### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION",
    "print(1)  ### SOLUTION",
], ids=["unclosed", "unopened", "nested", "inline-without-assignment"])
def test_broken_markers_are_refused_with_the_cell(source):
    with pytest.raises(exercises.MarkerError, match="cell 0"):
        exercises.student_version(notebook_of(new_code_cell(source)), "broken.ipynb")


def test_committed_notebooks_are_not_stale():
    assert exercises.stale_notebooks() == []


def test_check_command_detects_a_changed_source(tmp_path, monkeypatch, capsys):
    source_dir = tmp_path / "exercises" / "source"
    source_dir.mkdir(parents=True)
    monkeypatch.setattr(folders, "ROOT", tmp_path)
    monkeypatch.setattr(folders, "SOURCE_DIR", source_dir)
    monkeypatch.setattr(folders, "SOLUTIONS_DIR", tmp_path / "notebooks" / "solutions")
    monkeypatch.setattr(folders, "STUDENT_DIR", tmp_path / "notebooks" / "student")
    nbformat.write(SOURCE, source_dir / "09_set.ipynb")

    assert exercises.main(["check"]) == 1  # nothing generated yet
    assert "missing" in capsys.readouterr().err
    exercises.build(execute=False)
    assert exercises.main(["check"]) == 0

    changed = nbformat.read(source_dir / "09_set.ipynb", as_version=4)
    changed.cells[1].source = "a = 6  ### SOLUTION"
    nbformat.write(changed, source_dir / "09_set.ipynb")
    assert exercises.main(["check"]) == 1
    err = capsys.readouterr().err
    assert "09_set.ipynb differs from its source" in err

    (source_dir / "09_set.ipynb").unlink()
    assert exercises.stale_notebooks() == [
        "notebooks/solutions/09_set.ipynb has no source in exercises/source/",
        "notebooks/student/09_set.ipynb has no source in exercises/source/",
    ]


def test_every_topic_has_a_source_and_both_versions():
    assert sorted(path.stem for path in exercises.SOURCE_DIR.glob("*.ipynb")) == TOPICS
    for topic in TOPICS:
        assert (exercises.SOLUTIONS_DIR / f"{topic}.ipynb").exists()
        assert (exercises.STUDENT_DIR / f"{topic}.ipynb").exists()


def _check_calls(notebook):
    pattern = re.compile(r"^checks\.\w+\(", re.MULTILINE)
    return [cell for cell in notebook.cells if cell.cell_type == "code"
            and HIDDEN not in cell.metadata.get("tags", []) and pattern.search(cell.source)]


HIDDEN = exercises.HIDDEN_TESTS_TAG


def test_at_least_three_exercises_per_topic_and_fifteen_in_all():
    counts = {topic: len(_check_calls(nbformat.read(exercises.STUDENT_DIR / f"{topic}.ipynb", as_version=4)))
              for topic in TOPICS}
    assert all(count >= 3 for count in counts.values()), counts
    assert sum(counts.values()) >= 15, counts


def _typed_in(path) -> bool:
    """Somebody typed in this generated notebook since it was built (outside CI only: in
    CI the committed notebooks are checked as they are)."""
    in_ci = os.environ.get("CI", "").lower() in ("1", "true", "yes")
    return not in_ci and exercises.edited_since_build(path)


def test_stored_outputs_show_every_check_passing_or_unanswered():
    for topic in TOPICS:
        for directory, symbol in ((exercises.SOLUTIONS_DIR, "✓"), (exercises.STUDENT_DIR, "… not answered yet")):
            if _typed_in(directory / f"{topic}.ipynb"):
                continue  # a student's answers change the outputs (tests/test_student_work.py)
            notebook = nbformat.read(directory / f"{topic}.ipynb", as_version=4)
            for cell in notebook.cells:
                assert all(output.output_type != "error" for output in cell.get("outputs", [])), topic
            for cell in _check_calls(notebook):
                shown = [output["data"]["text/plain"] for output in cell.outputs
                         if output.output_type == "execute_result"]
                assert shown and shown[0].startswith(symbol), (directory.name, topic, cell.source, shown)


def test_student_notebooks_hold_no_solution():
    for topic in TOPICS:
        if _typed_in(exercises.STUDENT_DIR / f"{topic}.ipynb"):
            continue  # a student typed the answers in; CI checks the committed notebooks
        solution_source = nbformat.read(exercises.SOURCE_DIR / f"{topic}.ipynb", as_version=4)
        student = nbformat.read(exercises.STUDENT_DIR / f"{topic}.ipynb", as_version=4)
        code = "\n".join(cell.source for cell in student.cells if cell.cell_type == "code")
        assert "SOLUTION" not in code
        assert all(HIDDEN not in cell.metadata.get("tags", []) for cell in student.cells)
        for cell in solution_source.cells:
            for line in cell.source.splitlines():
                if line.rstrip().endswith("### SOLUTION"):
                    answer = line.split("=", 1)[1].replace("### SOLUTION", "").strip()
                    # Short answers such as None or 2 occur elsewhere in any notebook.
                    if len(answer) > 5:
                        assert answer not in code, (topic, answer)
