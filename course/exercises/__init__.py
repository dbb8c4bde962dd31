"""The exercises: student and solution notebooks built from one source per set.

``exercises/source/NN_topic.ipynb`` (the lecturer's, with solution markers) becomes
``notebooks/exercises/solutions/`` and ``notebooks/exercises/student/``:

builder
    The student and solution versions, ``build``, the staleness check, the student's
    own copies (:mod:`course.exercises.builder`).
points
    Points per exercise, shown in the notebooks and used by the grader.
execute
    Running a notebook and storing its outputs (also ``scripts/execute_notebooks.py``).
folders
    Where the sources and the generated notebooks live.
``__main__``
    ``python -m course.exercises build|check|copy|autograder|release``: the command
    line, the one place that reaches the grading tools (:mod:`course.grading`).

The names below are the builder's and the folders'; ``main`` is the command line's.
"""

from course.exercises.builder import (  # noqa: F401 - BUILD_RECORD_KEY, HIDDEN_TESTS_TAG too
    BUILD_RECORD_KEY, HIDDEN_TESTS_TAG, EditedNotebookError, MarkerError, MissingFolderError, build,
    copy_for_student, edited_notebooks, edited_since_build, solution_version, stale_notebooks,
    student_version)
from course.exercises.folders import MY_EXERCISES_DIR, ROOT, SOLUTIONS_DIR, SOURCE_DIR, STUDENT_DIR

__all__ = [
    "ROOT", "SOURCE_DIR", "SOLUTIONS_DIR", "STUDENT_DIR", "MY_EXERCISES_DIR",
    "MarkerError", "MissingFolderError", "EditedNotebookError",
    "student_version", "solution_version", "build", "stale_notebooks", "edited_notebooks",
    "edited_since_build", "copy_for_student", "main",
]


def __getattr__(name: str):
    # The command line is loaded on first use: importing it here would load it twice under
    # `python -m course.exercises` (runpy warns), and the builder needs none of it.
    if name == "main":
        from course.exercises.__main__ import main
        return main
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
