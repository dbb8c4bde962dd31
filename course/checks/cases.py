"""For graders: the function exercises judged on other cases than the practice ones.

:func:`cases_replaced` lets :mod:`course.grading.autograder` run a student's function on
the autograder's graded cases with the same reading, traps and hints as the practice cases.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence

from course.checks import perspective, planes, rays, segments, spheres
from course.checks.engine import Case, _Case

__all__ = ["FUNCTION_CHECKS", "cases_replaced"]


# The module and lister of each function exercise's practice cases, by the check's name.
_PRACTICE_CASE_LISTERS = {
    "project_point_function": (planes, "_project_point_cases"),
    "image_length_function": (segments, "_image_length_cases"),
    "perspective_point_function": (perspective, "_perspective_cases"),
    "sphere_point_function": (spheres, "_sphere_cases"),
    "visible_distance_function": (rays, "_visible_cases"),
}

#: The checks whose answer is a function, run on cases.
FUNCTION_CHECKS = tuple(_PRACTICE_CASE_LISTERS)


@contextlib.contextmanager
def cases_replaced(check: str, cases: Sequence[Case]) -> Iterator[None]:
    """Within, the function exercise ``check`` runs a student's function on ``cases``.

    For a grader (``course.grade``): the graded cases of its autograder, which students
    do not have, judged with the same reading, traps and hints as the practice cases
    listed in the sets' modules. Not thread-safe: one check at a time.
    """
    if check not in _PRACTICE_CASE_LISTERS:
        raise ValueError(f"{check!r} is not a function exercise; those are {', '.join(FUNCTION_CHECKS)}")
    if not cases or not all(isinstance(case, _Case) for case in cases):
        raise TypeError("cases must be a non-empty sequence of checks.Case")
    module, name = _PRACTICE_CASE_LISTERS[check]
    namespace = vars(module)
    practice = namespace[name]
    namespace[name] = lambda: list(cases)
    try:
        yield
    finally:
        namespace[name] = practice
