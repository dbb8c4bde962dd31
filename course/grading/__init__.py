"""Grading a class: the lecturer's tools, which students never need.

How a submitted notebook becomes a grade::

    exercises/source/        the exercise sources (the lecturer's, with solutions)
      → autograder           grading.json per set: checks, points, given data, graded cases
      → submission           the student's cells run in a fresh process of their own,
                             inside the sandbox where bubblewrap works
      → wire                 only the answers come back, as plain data
      → batch (the judge)    the same checks a student sees, on the grader's side
      → gradebook            grades.csv, feedback/, summary.md

The modules, lowest first: :mod:`~course.grading.wire` (answers as data),
:mod:`~course.grading.submission` (a submission's side, in its own process),
:mod:`~course.grading.sandbox` (the bubblewrap sandbox around that process),
:mod:`~course.grading.autograder` (``python -m course.exercises autograder`` and
``release``), :mod:`~course.grading.batch` (``python -m course.grade``: grading a
folder of submissions), and ``_server`` (what the process server imports once before
it forks a process per submission).
"""
