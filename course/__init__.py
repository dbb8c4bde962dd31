"""Course workbook for INFOGR lecture 4: primitives and projections in 3D.

Modules
-------
symbolic
    SymPy derivations of the lecture's formulas (the ray parameters a and b, t(l),
    the ray–sphere quadratic and its discriminant cases).
validate
    The input checks every module uses (NumPy only): points, directions, planes,
    spheres, angles, scalars, colours, fractions, image sizes.
numeric
    NumPy evaluation of the same formulas, vectorised, with input checks.
figures
    PyVista scenes of planes, rays, cameras and spheres (a package: style, labels,
    primitives, scenes).
raytrace, precision, interactive, export
    The ray tracer (notebook 07), the precision study (06), the slider explorers and
    the course page (08).
tolerances
    The one home for numerical tolerances.

The exercises and grading are packages of their own:

checks
    The exercises' checks: ✓ with a reason, ✗ with a hint, or "not answered yet"
    (an engine and one module per exercise set).
exercises
    ``python -m course.exercises build``: student and solution notebooks from one source.
grading
    The lecturer's tools: autograders, the student release, and ``python -m course.grade``.

Importing ``course`` loads nothing heavy; import the module you need.
"""

__version__ = "0.1.0"

