"""Self-checking exercises: each check says ✓ with a reason, or ✗ with what is wrong and a hint.

Used in the exercise notebooks ``notebooks/exercises/{student,solutions}/01–05``.

Every check takes the student's answer first and the exercise's given data after it,
computes the expected answer with :mod:`course.numeric` or :mod:`course.symbolic`
(one implementation of each formula), and returns a :class:`Feedback`, which a
notebook displays as one line of text. A check never raises because of what the
student passes: an unusable answer, or a student function that raises, loops or
calls ``exit()``, becomes ✗ feedback that says so. An unanswered placeholder ``...``
gives "not answered yet". A bug in a check itself is reported as an "internal error
in the check checks.<name>", never blamed on the answer or on the given data.

One exercise, one cell
----------------------
A verdict depends only on the exercise's own data, whatever order the cells were
run in (Run All, going back to an earlier exercise, ...). The exercise notebooks get
this by binding everything to the exercise itself:

* one code cell per exercise holds its given data, the answer line and the check
  call, e.g. ::

      P, camera, screen = (2, 4, 4), (0, 0, 0), (0, 0, 1, -1)
      P1_in_front = [0.5, 1, 1]  ### SOLUTION
      checks.perspective_point(P1_in_front, P, camera, screen)

  so running the cell always judges the answer against the data shown above it;
  the data is visible in one obvious place, where a lecturer edits it;
* every answer has a name of its own within its set (``P1_in_front``,
  ``P1_behind``, ...), and function exercises define functions with distinct
  names. A grader that runs the whole notebook top to bottom and then its hidden
  tests (as the solution notebooks' ``hidden-tests`` cell does, with the given
  data written out) therefore finds each exercise's answer unambiguously;
* checks of a function take no data from the notebook: their hidden cases live
  here.

Kinds of answer
---------------
* a finite real number: ``int``, ``float``, :class:`fractions.Fraction`,
  :class:`decimal.Decimal`, a NumPy or SymPy number. Infinities, NaN and numbers
  too large for a float (``10**400``, ``sp.oo``, ``sp.Float('1e400')``), also inside
  a list, are "not a finite number";
* a point or vector: three numbers as a list, tuple, NumPy array or SymPy Matrix;
* a SymPy expression, compared by meaning on the exercise's domain (θ ∈ [0, π],
  l ≥ 0, ...): the difference with the expected expression is evaluated at seeded
  random points (and, if that is inconclusive, simplified), never by its printed
  form; a symbol the student made with the same name as one of
  :mod:`course.symbolic` (e.g. their own ``sp.Symbol("l")``) counts as that symbol;
* ``None`` where the exercise asks "or None if there is nothing to see";
* a function, run on hidden cases listed in this module (edge cases, both
  orientations of every plane, ...) plus randomised cases drawn on every check
  from a fixed-seed generator. Each call gets fresh copies of its arguments, and
  each case runs under a time limit of :data:`TIME_LIMIT` seconds.

The time limit
--------------
The student's function runs in a daemon thread that the check waits for in short
slices (so Ctrl-C, "interrupt the kernel", still stops a check on every OS) up to
:data:`TIME_LIMIT` seconds per case. Past it the verdict is ✗ "your function took
longer than 2 s on …", and the thread is asked to stop by an asynchronous
exception (it ends an endless Python loop; a ``time.sleep`` or a long NumPy call ends
on its own, in the background). A thread, not a process or ``SIGALRM``: a function
defined in a notebook cannot be sent to another process on Windows or macOS (spawn
start method), and ``SIGALRM`` exists only on Unix and only in the main thread. The
limit is read from the environment variable ``COURSE_CHECK_TIME_LIMIT`` (seconds)
when the module is imported, and tests may set :data:`TIME_LIMIT` directly.

Each check knows the traps of its exercise: plausible wrong answers (computed from
the same given data) with a hint in the lecture's words. An answer that matches a
trap gets that hint; any other wrong answer gets a description of what is wrong
with it (not on the plane, not on the sphere, not linear in l, ...). A hint points
to the reason and the next step; only the ✓ message states the answer.

Example
-------
>>> distance_to_plane(19 / 3, P=(4, 5, 6), plane=(2, 1, 2, -6))
✓ a = 6.33333 is the distance from P to the plane (v̂ is the unit normal).
>>> distance_to_plane(19, P=(4, 5, 6), plane=(2, 1, 2, -6)).passed
False
>>> distance_to_plane(..., P=(4, 5, 6), plane=(2, 1, 2, -6))
… not answered yet: replace the ... with your answer and run the cell again.
"""

from course.checks.engine import (  # noqa: F401
    CLOSE, NOT_ANSWERED, NOT_WRITTEN, RELATIVE, TIME_LIMIT, Case, Feedback)
from course.checks.planes import (
    distance_to_plane, sign_rule, foot_of_perpendicular, a_expression, project_point_function)
from course.checks.segments import orthogonal_image_length, orthogonal_t_of_l, image_length_function
from course.checks.perspective import (
    perspective_point, perspective_t_of_l, perspective_image_length, perspective_point_function)
from course.checks.spheres import (
    sphere_point, outward_normal, spherical_basis_vector, tangent_plane, sphere_point_function)
from course.checks.rays import quadratic_coefficients, visible_distance, visible_distance_function
from course.checks.cases import FUNCTION_CHECKS, cases_replaced

__all__ = [
    "Feedback", "TIME_LIMIT",
    # 01 a point onto a plane
    "distance_to_plane", "sign_rule", "foot_of_perpendicular", "a_expression",
    "project_point_function",
    # 02 a segment onto a plane
    "orthogonal_image_length", "orthogonal_t_of_l", "image_length_function",
    # 03 perspective
    "perspective_point", "perspective_t_of_l", "perspective_image_length",
    "perspective_point_function",
    # 04 the sphere and spherical coordinates
    "sphere_point", "outward_normal", "spherical_basis_vector", "tangent_plane",
    "sphere_point_function",
    # 05 ray–sphere
    "quadratic_coefficients", "visible_distance", "visible_distance_function",
    # for graders
    "Case", "FUNCTION_CHECKS", "cases_replaced", "RELATIVE",
]
