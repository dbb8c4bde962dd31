"""``python -m course.grade SUBMISSIONS --out OUT``: the lecturer's command that grades a folder.

The grader itself is :mod:`course.grading.batch`; this package only holds the command
(``__main__``), so that ``python -m course.grade`` works as it always has.
"""
