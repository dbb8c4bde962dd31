"""Bad input, round 2: the classes of input that still got through, each answered clearly.

Every case below was decided by hand: either a ValueError (TypeError for the wrong kind)
whose message names the argument and says what is wrong in the lecture's words, or a
valid result worked out independently. No case may give a silent wrong result, a raw
NumPy, SymPy, mpmath or Python message, a hang or a MemoryError. Calls that used to
hang or to exhaust memory run in a child process with a time limit, so that a
regression fails here instead of hanging the test run.

The classes:

1. integers and Fractions too large for a float;
2. masked arrays (never use the hidden values);
3. True and False read as numbers;
4. ``course.culling``: counts, radii, scale, NaN, shapes;
5. ``course.precision``: distances, radii, counts, seeds, digits, figure sizes;
6. ``course.symbolic``: vectors, expressions and symbols;
7. ``course.raytrace``: the number of spheres and the seed;
8. ``course.figures`` and ``course.interactive``: sizes, directions, flags, sliders;
9. the pipeline APIs: ``exercises.build`` and ``export.key_scene_for`` given a string;
10. the checks: masked and boolean answers and given data, and a student's object that
    raises when it is read (the student's error, not "an internal error in the check").

The commands, a full disk and an interrupted build: ``tests/test_exercise_commands_round2.py``.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from course import culling, numeric, precision, symbolic, validate
from course import raytrace as rt

ROOT = Path(__file__).resolve().parents[1]

#: Phrases of raw NumPy, SymPy, mpmath and Python messages that must never reach a student.
RAW_PHRASES = ("could not convert", "NoneType", "not subscriptable", "unsupported operand",
               "has no attribute", "zero-size", "must be real number", "invalid literal",
               "not iterable", "unhashable", "broadcast", "object of type", "positional argument",
               "int too large", "OverflowError", "need at least one array", "einsum",
               "cannot convert float NaN", "negative dimensions", "division by zero",
               "high - low", "TraitError", "SympifyError", "Traceback")


def refused(call, name: str, *phrases: str) -> str:
    """``call()`` raises ValueError or TypeError naming ``name`` (and ``phrases``), no raw message."""
    with pytest.raises((ValueError, TypeError)) as caught:
        call()
    message = str(caught.value)
    assert name in message, f"the message does not name {name!r}: {message}"
    for phrase in phrases:
        assert phrase in message, f"the message does not say {phrase!r}: {message}"
    raw = [phrase for phrase in RAW_PHRASES if phrase in message]
    assert not raw, f"raw message ({raw}): {message}"
    assert "\n" not in message, f"not one line: {message}"
    return message


def in_child(code: str, limit: float = 120.0) -> str:
    """Run ``code`` in a fresh Python with a time limit; its stdout (a hang fails the test)."""
    result = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=ROOT,
                            capture_output=True, text=True, timeout=limit)
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout


CHILD_REFUSAL = """
import sys
def refused(call):
    try:
        call()
    except (ValueError, TypeError) as error:
        print(type(error).__name__ + ": " + str(error))
    except BaseException as error:  # MemoryError, RecursionError, ...
        print("RAW " + type(error).__name__ + ": " + str(error))
    else:
        print("ACCEPTED")
"""


# --------------------------------------------------------------------------------------
# 1. Integers and Fractions too large for a float
# --------------------------------------------------------------------------------------

HUGE = 10**400


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda: validate.point([HUGE, 0, 0], "P"), "P", id="point"),
    pytest.param(lambda: validate.points([[0, 0, 0], [0, HUGE, 0]], "P"), "P", id="points"),
    pytest.param(lambda: validate.point([Fraction(HUGE, 3), 0, 0], "camera"), "camera",
                 id="Fraction-in-point"),
    pytest.param(lambda: validate.scalar(Fraction(HUGE, 3), "l"), "l", id="Fraction-scalar"),
    pytest.param(lambda: numeric.as_plane((0, 0, 1, HUGE)), "plane", id="plane-D"),
    pytest.param(lambda: numeric.project_point_onto_plane([0, 0, HUGE], (0, 0, 1, 0)), "P",
                 id="project-P"),
    pytest.param(lambda: numeric.project_segment_onto_plane([0, 0, 0], [1, 0, 0], HUGE,
                                                            (0, 0, 1, 0)), "l", id="segment-l"),
    pytest.param(lambda: numeric.spherical_point((0, 0, 0), HUGE, 0.1, 0.2), "r",
                 id="spherical-point-r"),
    pytest.param(lambda: rt.render(rt.Scene(camera=rt.lecture_scene().camera,
                                            light=rt.lecture_scene().light,
                                            spheres=[rt.Sphere((0, 1, 0), r=HUGE)]), 8, 8),
                 "spheres[0].r", id="render-Sphere-r"),
    pytest.param(lambda: precision.rays_at_distance(HUGE, 3), "distance_over_radius",
                 id="rays-at-distance"),
    pytest.param(lambda: precision.rays_at_distance(10.0, 3, radius=Fraction(HUGE, 3)), "radius",
                 id="rays-radius-Fraction"),
])
def test_numbers_too_large_for_a_float_are_refused_by_name(call, name):
    refused(call, name, "too large")


def test_large_integers_that_fit_a_float_are_still_numbers():
    # 10¹⁵⁰ is a float like any other; and a Fraction is read exactly as its quotient.
    assert validate.point([10**150, 0, 0], "P").tolist() == [1e150, 0.0, 0.0]
    assert validate.scalar(Fraction(1, 4), "l") == 0.25


# --------------------------------------------------------------------------------------
# 2. Masked arrays: refused, never read through the mask
# --------------------------------------------------------------------------------------

MASKED_POINT = np.ma.masked_array([3.0, 0.0, 5.0], mask=[True, False, False])


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda: validate.point(MASKED_POINT, "P"), "P", id="point"),
    pytest.param(lambda: validate.scalars(np.ma.masked_array([3.0], mask=[True]), "l"), "l",
                 id="scalars"),
    pytest.param(lambda: validate.point([np.ma.masked, 0.0, 0.0], "E"), "E", id="masked-constant"),
    pytest.param(lambda: numeric.project_point_onto_plane(MASKED_POINT, (0, 0, 1, 0)), "P",
                 id="numeric-P"),
    pytest.param(lambda: numeric.as_plane(np.ma.masked_array([0, 0, 1, 5.0], mask=[0, 0, 0, 1])),
                 "plane", id="numeric-plane"),
    pytest.param(lambda: numeric.intersect_ray_sphere((0, 0, 5), (0, 0, -1), MASKED_POINT, 1.0),
                 "centre", id="numeric-centre"),
    pytest.param(lambda: rt.render(rt.Scene(camera=rt.lecture_scene().camera,
                                            light=rt.lecture_scene().light,
                                            spheres=[rt.Sphere(MASKED_POINT, r=1.0)]), 8, 8),
                 "spheres[0].centre", id="render-centre"),
    pytest.param(lambda: culling.cluster_spheres(np.ma.masked_array(np.zeros((2, 3)), mask=True),
                                                 np.ones(2)), "centres", id="culling-centres"),
])
def test_masked_arrays_are_refused_so_no_hidden_value_is_used(call, name):
    refused(call, name, "masked")


# --------------------------------------------------------------------------------------
# 3. True and False are not numbers
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda: numeric.project_point_onto_plane(np.array([True, False, True]),
                                                          (0, 0, 1, 0)), "P", id="bool-array-P"),
    pytest.param(lambda: numeric.project_point_onto_plane([True, 0, 1], (0, 0, 1, 0)), "P",
                 id="bool-in-list-P"),
    pytest.param(lambda: numeric.project_segment_onto_plane([0, 0, 0], [1, 0, 0], True,
                                                            (0, 0, 1, 0)), "l", id="l-True"),
    pytest.param(lambda: numeric.as_plane((True, 0, 0, 0)), "plane", id="plane-True"),
    pytest.param(lambda: numeric.spherical_point((0, 0, 0), True, 0.1, 0.2), "r", id="r-True"),
    pytest.param(lambda: rt.render(rt.Scene(camera=rt.lecture_scene().camera,
                                            light=rt.lecture_scene().light,
                                            spheres=[rt.Sphere((0, 1, 0), r=True)]), 8, 8),
                 "spheres[0].r", id="render-Sphere-r-True"),
    pytest.param(lambda: precision.rays_at_distance(10.0, 3, radius=True), "radius",
                 id="precision-radius"),
    pytest.param(lambda: culling.cluster_spheres(np.zeros((2, 3)), np.array([True, True])),
                 "radii", id="culling-radii"),
])
def test_true_and_false_are_refused_as_numbers(call, name):
    refused(call, name, "True and False")


# --------------------------------------------------------------------------------------
# 4. course.culling
# --------------------------------------------------------------------------------------

APEX = np.zeros(3)
RAYS = np.array([[0.0, 0.1], [0.0, 0.0], [-1.0, -1.0]])       # (3, 2): two rays along −z
CENTRES = np.array([[0.0, 0.0, -10.0], [5.0, 0.0, -1.0]])
RADII = np.array([1.0, 0.5])


@pytest.mark.parametrize("per_cluster", [0, -1])
def test_cluster_spheres_refuses_an_empty_group_size_instead_of_looping(per_cluster):
    output = in_child(CHILD_REFUSAL + f"""
import numpy as np
from course import culling
refused(lambda: culling.cluster_spheres(np.zeros((40, 3)), np.ones(40), per_cluster={per_cluster}))
""", limit=60)
    assert output.startswith("ValueError: per_cluster must be ≥ 1"), output


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES, np.array([1.0, -0.5])),
                 "radii", id="negative-radius"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES, np.array([1.0, 0.0])),
                 "radii", id="zero-radius"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES, RADII, scale=0.0), "scale",
                 id="scale-0"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES, RADII, scale=np.nan), "scale",
                 id="scale-nan"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, np.array([[np.nan, 0, -10], [5, 0, -1]]),
                                                 RADII), "centres", id="NaN-centre"),
    pytest.param(lambda: culling.candidate_pairs(APEX, np.array([[np.nan, 0], [0, 0], [-1, -1]]),
                                                 CENTRES, RADII), "directions", id="NaN-direction"),
    pytest.param(lambda: culling.candidate_pairs(APEX, np.zeros((3, 2)), CENTRES, RADII),
                 "directions", id="zero-direction"),
    pytest.param(lambda: culling.candidate_pairs([np.nan, 0, 0], RAYS, CENTRES, RADII), "apex",
                 id="NaN-apex"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS.T, CENTRES, RADII), "directions",
                 id="directions-(N,3)"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES[0], RADII), "centres",
                 id="centres-(3,)"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES, RADII[:1]), "radii",
                 id="fewer-radii"),
    pytest.param(lambda: culling.candidate_pairs(APEX, RAYS, CENTRES, RADII[:, None]), "radii",
                 id="radii-(S,1)"),
    pytest.param(lambda: culling.cluster_spheres(CENTRES, np.array([1.0, -1.0])), "radii",
                 id="cluster-negative-radius"),
    pytest.param(lambda: culling.cluster_spheres(CENTRES.T, RADII), "centres",
                 id="cluster-centres-(3,S)"),
    pytest.param(lambda: culling.cluster_spheres(CENTRES, RADII, per_cluster=2.5), "per_cluster",
                 id="per-cluster-2.5"),
    pytest.param(lambda: culling.pairs_near_rays(np.zeros((3, 3)), RAYS,
                                                 culling.cluster_spheres(CENTRES, RADII)),
                 "origins", id="near-rays-counts"),
    pytest.param(lambda: culling.pairs_near_rays(np.zeros((3, 2)), RAYS, (CENTRES, RADII)),
                 "clusters", id="near-rays-not-clusters"),
    pytest.param(lambda: culling.pairs_near_rays(np.full((3, 2), np.nan), RAYS,
                                                 culling.cluster_spheres(CENTRES, RADII)),
                 "origins", id="near-rays-NaN-origin"),
    pytest.param(lambda: culling.pairs_near_rays(np.zeros((3, 2)), RAYS,
                                                 culling.cluster_spheres(CENTRES, RADII), scale=-1),
                 "scale", id="near-rays-scale"),
])
def test_culling_refuses_bad_input_by_name(call, name):
    refused(call, name)


def test_culling_still_pairs_the_sphere_ahead_with_rays_of_any_length():
    # Directions of length 2 (normalised inside) and an empty set of spheres.
    rays, spheres = culling.candidate_pairs(APEX, 2 * RAYS, CENTRES, RADII)
    assert (0, 0) in set(zip(rays.tolist(), spheres.tolist()))   # straight down −z at the sphere
    assert 1 not in spheres.tolist()                             # the sphere at x = 5 is missed
    none = culling.candidate_pairs(APEX, RAYS, np.zeros((0, 3)), np.zeros(0))
    assert [part.size for part in none] == [0, 0]
    empty = culling.cluster_spheres(np.zeros((0, 3)), np.zeros(0))
    assert len(empty.radii) == 0 and len(empty.members) == 0


# --------------------------------------------------------------------------------------
# 5. course.precision
# --------------------------------------------------------------------------------------

BATCH = precision.rays_at_distance(10.0, 3, seed=1)


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda: precision.rays_at_distance(-1, 10), "distance_over_radius", id="distance-1"),
    pytest.param(lambda: precision.rays_at_distance(0, 10), "distance_over_radius", id="distance-0"),
    pytest.param(lambda: precision.rays_at_distance(np.nan, 10), "distance_over_radius",
                 id="distance-nan"),
    pytest.param(lambda: precision.rays_at_distance(10, 10, radius=0), "radius", id="radius-0"),
    pytest.param(lambda: precision.rays_at_distance(10, 10, radius=-1), "radius", id="radius-1"),
    pytest.param(lambda: precision.rays_at_distance(1e300, 10, radius=1e300), "distance_over_radius",
                 id="product-overflows"),
    pytest.param(lambda: precision.rays_at_distance(10, -1), "count", id="count-1"),
    pytest.param(lambda: precision.rays_at_distance(10, 0), "count", id="count-0"),
    pytest.param(lambda: precision.rays_at_distance(10, 10**12), "count", id="count-huge"),
    pytest.param(lambda: precision.rays_at_distance(10, 3, seed=-1), "seed", id="seed-1"),
    pytest.param(lambda: precision.rays_at_distance(10, 3, seed="a"), "seed", id="seed-a"),
    pytest.param(lambda: precision.rays_at_distance(10, 3, impact=(1.0, 0.5)), "impact",
                 id="impact-backwards"),
    pytest.param(lambda: precision.rays_at_distance(10, 3, impact=(-1.0, 0.5)), "impact",
                 id="impact-negative"),
    pytest.param(lambda: precision.rays_at_distance(10, 3, impact=0.5), "impact", id="impact-one"),
    pytest.param(lambda: precision.exact_roots(BATCH, digits=0), "digits", id="digits-0"),
    pytest.param(lambda: precision.exact_roots(BATCH, digits=10), "digits", id="digits-10"),
    pytest.param(lambda: precision.exact_roots(BATCH._replace(r=np.zeros(3))), "rays.r",
                 id="batch-r-0"),
    pytest.param(lambda: precision.exact_roots(BATCH._replace(v=np.zeros((3, 3)))), "rays.v",
                 id="batch-v-0"),
    pytest.param(lambda: precision.exact_roots(BATCH._replace(E=np.zeros((2, 3)))), "E",
                 id="batch-counts"),
    pytest.param(lambda: precision.slide_formula(BATCH._replace(centre=np.full((3, 3), np.nan))),
                 "rays.centre", id="batch-NaN"),
    pytest.param(lambda: precision.slide_formula((1, 2, 3, 4)), "rays", id="not-a-batch"),
    pytest.param(lambda: precision.solve(["slide formula"], BATCH), "method", id="method-list"),
    pytest.param(lambda: precision.measure("slide formula", BATCH, None), "exact", id="exact-None"),
    pytest.param(lambda: precision.precision_study([10, -1], count=3), "distances[1]",
                 id="study-distance"),
    pytest.param(lambda: precision.precision_study([10], count=3, dtypes=[np.int8]), "dtypes",
                 id="study-dtype"),
    pytest.param(lambda: precision.precision_study([10], count=3, methods=["magic"]), "methods",
                 id="study-method"),
    pytest.param(lambda: precision.points_off_surface(np.zeros((2, 3)), np.zeros(3), [1.0, 2.0, 3.0]),
                 "r", id="off-surface-counts"),
    pytest.param(lambda: precision.points_off_surface(np.zeros((2, 3)), np.zeros(3), 0.0), "r",
                 id="off-surface-r-0"),
    pytest.param(lambda: precision.ulp_error(np.array([np.nan]), np.array([1.0]), np.array([0.0])),
                 "t", id="ulp-NaN"),
    pytest.param(lambda: precision.format_table([1, 2]), "results[0]", id="table-not-measurements"),
])
def test_precision_refuses_bad_input_by_name(call, name):
    refused(call, name)


@pytest.mark.parametrize("keywords, name", [
    pytest.param(dict(figsize=(0, 0)), "figsize", id="figsize-0"),
    pytest.param(dict(figsize=(5, -1)), "figsize", id="figsize-negative"),
    pytest.param(dict(figsize=5), "figsize", id="figsize-one-number"),
    pytest.param(dict(dpi=-1), "dpi", id="dpi-1"),
    pytest.param(dict(dpi=0), "dpi", id="dpi-0"),
    pytest.param(dict(figsize=(1000, 1000), dpi=100), "figsize", id="too-many-pixels"),
])
def test_plot_study_refuses_sizes_that_draw_nothing_or_too_much(keywords, name):
    results = precision.precision_study([10.0], count=3, dtypes=[np.float64])
    refused(lambda: precision.plot_study(results, **keywords), name)


def test_precision_still_measures_a_batch_without_hits():
    # Every ray passes 2–3 radii from its centre: no hit, so no error to measure (NaN is
    # the documented "none"), and no false hit either.
    misses = precision.rays_at_distance(10.0, 4, seed=2, impact=(2.0, 3.0))
    measured = precision.measure("slide formula", misses, precision.exact_roots(misses), 10.0)
    assert measured.hits == 0 and measured.false_hits == 0 and np.isnan(measured.worst_ulp)


# --------------------------------------------------------------------------------------
# 6. course.symbolic
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda: symbolic.plane_equation(sp.eye(3)), "X", id="plane-equation-3x3"),
    pytest.param(lambda: symbolic.plane_equation(None), "X", id="plane-equation-None"),
    pytest.param(lambda: symbolic.plane_equation(sp.Matrix([1, 2])), "X", id="plane-equation-2"),
    pytest.param(lambda: symbolic.plane_equation("x"), "X", id="plane-equation-string"),
    pytest.param(lambda: symbolic.norm(None), "vector", id="norm-None"),
    pytest.param(lambda: symbolic.norm(sp.eye(2)), "vector", id="norm-2x2"),
    pytest.param(lambda: symbolic.is_zero(None), "expression", id="is-zero-None"),
    pytest.param(lambda: symbolic.is_zero("x - x"), "expression", id="is-zero-string"),
    pytest.param(lambda: symbolic.spherical_basis([1]), "polar", id="basis-list"),
    pytest.param(lambda: symbolic.spherical_basis(symbolic.theta, 2), "azimuth", id="basis-number"),
])
def test_symbolic_refuses_bad_input_by_name(call, name):
    refused(call, name)


def test_symbolic_helpers_take_lists_and_rows_with_exact_answers():
    # By hand: |(3, 4, 0)| = 5; the point (1, 2, 3) in A·x + B·y + C·z + D.
    assert symbolic.norm([3, 4, 0]) == 5
    assert symbolic.norm(sp.Matrix([[3, 4, 0]])) == 5
    A, B, C, D = symbolic.A, symbolic.B, symbolic.C, symbolic.D
    assert sp.expand(symbolic.plane_equation([1, 2, 3]) - (A + 2 * B + 3 * C + D)) == 0
    assert symbolic.is_zero(sp.sin(symbolic.x) ** 2 + sp.cos(symbolic.x) ** 2 - 1)
    assert not symbolic.is_zero(symbolic.x)


def test_spherical_basis_refuses_one_symbol_for_both_angles_at_once():
    # It used to take 10 s and return nonsense; the refusal comes before any simplification.
    output = in_child(CHILD_REFUSAL + """
from course import symbolic
refused(lambda: symbolic.spherical_basis(symbolic.theta, symbolic.theta))
""", limit=60)
    assert output.startswith("ValueError: polar and azimuth are both theta"), output


# --------------------------------------------------------------------------------------
# 7. course.raytrace
# --------------------------------------------------------------------------------------


def test_many_spheres_scene_states_its_limit_instead_of_running_out_of_memory():
    output = in_child(CHILD_REFUSAL + """
from course import raytrace
refused(lambda: raytrace.many_spheres_scene(10**12))
""", limit=60)
    assert output.startswith("ValueError: count = 1,000,000,000,000 spheres is more than the limit"), output
    assert f"{rt.MAX_SCENE_SPHERES:,}" in output


@pytest.mark.parametrize("seed", [-1, "a", 1.5, True, None])
def test_many_spheres_scene_names_a_bad_seed(seed):
    refused(lambda: rt.many_spheres_scene(3, seed=seed), "seed")


def test_many_spheres_scene_is_the_same_for_the_same_seed():
    first, again, other = (rt.many_spheres_scene(5, seed=s) for s in (3, 3, 4))
    assert [s.centre for s in first.spheres] == [s.centre for s in again.spheres]
    assert [s.centre for s in first.spheres] != [s.centre for s in other.spheres]


# --------------------------------------------------------------------------------------
# 8. course.figures and course.interactive
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def figures():
    from course import figures

    return figures


@pytest.mark.parametrize("radius", [0, -1, np.nan, "big", True])
def test_add_point_refuses_a_glyph_radius_that_is_no_positive_number(figures, radius):
    figure = figures.new_figure(1.0)
    try:
        refused(lambda: figures.add_point(figure, (0, 0, 0), "P", radius=radius), "radius")
    finally:
        figure.close()


@pytest.mark.parametrize("call, name", [
    pytest.param(lambda figures: figures.new_figure(1.0, view_direction=(0, 0, 0)), "view_direction",
                 id="new-figure-zero-view"),
    pytest.param(lambda figures: figures.CourseFigure(-1.0), "scale", id="CourseFigure-scale-1"),
    pytest.param(lambda figures: figures.CourseFigure(0.0), "scale", id="CourseFigure-scale-0"),
    pytest.param(lambda figures: figures.CourseFigure(1.0, view_direction=(0, 0, 0)), "view_direction",
                 id="CourseFigure-zero-view"),
    pytest.param(lambda figures: figures.sphere_basis((0, 0, 0), 1.0, 1.0, 1.0, show_angles="no"),
                 "show_angles", id="show-angles-no"),
])
def test_figures_refuse_sizes_directions_and_flags_by_name(figures, call, name):
    refused(lambda: call(figures), name)


def test_figure_set_view_and_flags_refuse_bad_input(figures):
    figure = figures.new_figure(1.0)
    try:
        refused(lambda: figure.set_view((0, 0, 0)), "direction")
        refused(lambda: figures.add_segment(figure, (0, 0, 0), (1, 0, 0), "s", dashed="yes"), "dashed")
        refused(lambda: figures.add_ray(figure, (0, 0, 0), (1, 0, 0), 1.0, "r", head=1), "head")
        refused(lambda: figures.add_ray(figure, (0, 0, 0), (1, 0, 0), 1.0, "r2", line_width=0),
                "line_width")
    finally:
        figure.close()


@pytest.mark.parametrize("numbers, name, phrase", [
    pytest.param((1.0, 0.0, 0.1, 0.5), "x", "below its maximum", id="min-above-max"),
    pytest.param((0.0, 0.0, 0.1, 0.0), "x", "below its maximum", id="min-equals-max"),
    pytest.param((0.0, 1.0, 0.0, 0.5), "x", "step", id="step-0"),
    pytest.param((0.0, 1.0, -0.1, 0.5), "x", "step", id="step-negative"),
    pytest.param((0.0, 1.0, 2.0, 0.5), "x", "step", id="step-wider-than-range"),
    pytest.param((0.0, np.nan, 0.1, 0.5), "maximum", "finite", id="max-nan"),
    pytest.param((0.0, 1.0, 0.1, "a"), "value", "", id="value-string"),
])
def test_slider_spec_refuses_a_range_no_slider_can_show(numbers, name, phrase):
    from course import interactive

    refused(lambda: interactive.SliderSpec("x", "x (°)", *numbers), name, phrase)


def test_slider_spec_keeps_a_good_range_as_floats():
    from course import interactive

    spec = interactive.SliderSpec("x", "x (°)", 0, 2, 1, 1)
    assert (spec.minimum, spec.maximum, spec.step, spec.value) == (0.0, 2.0, 1.0, 1.0)


# --------------------------------------------------------------------------------------
# 9. The pipeline APIs
# --------------------------------------------------------------------------------------


def test_key_scene_for_takes_a_notebook_name_as_a_string():
    from course import export

    assert export.key_scene_for("03_perspective_projection.ipynb") == "perspective"
    assert export.key_scene_for("00_welcome.ipynb") is None


def test_build_is_given_one_name_as_a_string(tmp_path):
    import nbformat
    from nbformat.v4 import new_code_cell, new_notebook

    from course import exercises

    folders = {"source_dir": tmp_path / "source", "solutions_dir": tmp_path / "solutions",
               "student_dir": tmp_path / "student"}
    folders["source_dir"].mkdir()
    for name in ("01_point_onto_plane", "02_segment_onto_plane"):
        nbformat.write(new_notebook(cells=[new_code_cell("a = 19 / 3  ### SOLUTION")]),
                       folders["source_dir"] / f"{name}.ipynb")
    written = exercises.build("01_point_onto_plane", execute=False, **folders)
    assert sorted(path.parent.name for path in written) == ["solutions", "student"]
    assert {path.name for path in written} == {"01_point_onto_plane.ipynb"}


# --------------------------------------------------------------------------------------
# 10. The checks: masked and boolean answers and data, and the student's hostile objects
# --------------------------------------------------------------------------------------


class LengthRaises(list):
    """A student's list whose len() raises."""

    def __len__(self):
        raise RuntimeError("no length today")


def test_a_masked_answer_is_wrong_not_read_through_its_mask():
    from course import checks

    # The hidden value 3 is the right distance from (1, 2, 3) to z = 0: it must not count.
    feedback = checks.distance_to_plane(np.ma.masked_array([3.0], mask=[True]), (1, 2, 3), (0, 0, 1, 0))
    assert feedback.status == "wrong" and "masked" in feedback.message
    foot = checks.foot_of_perpendicular(np.ma.masked_array([1.0, 2.0, 0.0], mask=[0, 0, 1]),
                                        (1, 2, 3), (0, 0, 1, 0))
    assert foot.status == "wrong" and "masked" in foot.message
    assert checks.distance_to_plane(3.0, (1, 2, 3), (0, 0, 1, 0)).status == "correct"


@pytest.mark.parametrize("given", [
    pytest.param(dict(P=np.ma.masked_array([1.0, 2.0, 3.0], mask=[0, 0, 1])), id="masked-P"),
    pytest.param(dict(P=np.array([True, False, True])), id="bool-P"),
    pytest.param(dict(plane=(0, 0, True, 0)), id="bool-plane"),
    pytest.param(dict(P=[10**400, 0, 0]), id="huge-P"),
])
def test_given_data_that_no_exercise_has_is_refused(given):
    from course import checks

    data = {"P": (1, 2, 3), "plane": (0, 0, 1, 0)} | given
    feedback = checks.distance_to_plane(3.0, data["P"], data["plane"])
    assert feedback.status == "wrong" and "given data cannot be used" in feedback.message


def test_a_boolean_radius_is_no_radius():
    from course import checks

    # E = (0, 0, −5) towards +z at the unit sphere: t = 4 would be right for r = 1 = True.
    feedback = checks.visible_distance(4.0, (0, 0, -5), (0, 0, 1), (0, 0, 0), True)
    assert feedback.status == "wrong" and "r" in feedback.message and "True" in feedback.message


def test_a_hostile_answer_is_the_students_error_not_the_checks():
    from course import checks

    as_function = checks.project_point_function(LengthRaises([1.0, 2.0, 0.0]))
    assert as_function.status == "wrong" and "internal error" not in as_function.message
    assert "LengthRaises" in as_function.message
    as_point = checks.foot_of_perpendicular(LengthRaises([1.0, 2.0, 0.0]), (1, 2, 3), (0, 0, 1, 0))
    assert as_point.status == "wrong" and "internal error" not in as_point.message
    assert "RuntimeError" in as_point.message
    returned = checks.project_point_function(lambda P, plane: LengthRaises([1.0, 2.0, 0.0]))
    assert returned.status == "wrong" and "internal error" not in returned.message
