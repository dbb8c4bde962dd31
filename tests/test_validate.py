"""Bad input, answered in the lecture's words by every public function; and valid edge inputs.

Three parts:

1. ``course.validate`` itself: each check against each class of bad input (strings,
   None, complex numbers, wrong shapes, NaN and inf, degenerate geometry).
2. A battery that feeds every argument of every public function of ``course.numeric``,
   ``course.figures``, ``course.raytrace`` and ``course.interactive`` every class of
   bad input for its kind, and requires a ValueError or TypeError that names the
   argument and is no raw NumPy or Python message. The tables of bad inputs that used
   to live beside each module's tests are here too.
3. Valid inputs at the edges of float64 and of the limits, with expectations worked
   out by hand.
"""

from __future__ import annotations

import ast
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from course import figures, interactive, numeric, validate
from course import raytrace as rt
from course._display import WINDOW_VARIABLE, offscreen_window, select_offscreen_window
from course.numeric import (intersect_ray_sphere, perspective_project_point,
                            perspective_project_segment, project_point_onto_plane,
                            project_segment_onto_plane, spherical_basis, spherical_point,
                            tangent_plane, vanishing_point)
from course.tolerances import EPS

ROOT = Path(__file__).resolve().parents[1]

#: Phrases of raw NumPy and Python messages that must never reach a student.
RAW_PHRASES = ("could not convert", "NoneType", "not subscriptable", "unsupported operand",
               "has no attribute", "index", "axis", "zero-size", "must be real number",
               "argument must be", "invalid literal", "not iterable", "unhashable",
               "broadcast", "object of type", "takes", "positional argument")


def assert_refused(call, name: str) -> None:
    """``call()`` raises ValueError or TypeError naming ``name``, with no raw message."""
    with pytest.raises((ValueError, TypeError)) as caught:
        call()
    message = str(caught.value)
    assert name in message, f"the message does not name {name!r}: {message}"
    raw = [phrase for phrase in RAW_PHRASES if phrase in message]
    assert not raw, f"raw message ({raw}): {message}"


# --------------------------------------------------------------------------------------
# 1. course.validate
# --------------------------------------------------------------------------------------

NOT_REAL = [pytest.param("abc", id="string"), pytest.param("1.5", id="numeric-string"),
            pytest.param(None, id="None"), pytest.param(1 + 2j, id="complex"),
            pytest.param([1.0, 2.0j, 3.0], id="complex-array"),
            pytest.param([1.0, None, 3.0], id="None-inside"),
            pytest.param([1.0, "a", 3.0], id="string-inside"),
            pytest.param([[1.0, 2.0, 3.0], [1.0]], id="ragged")]
BAD_POINT_SHAPES = [pytest.param(np.zeros((0, 3)), id="(0,3)"), pytest.param([1.0, 2.0], id="(2,)"),
                    pytest.param(np.zeros((3, 3, 3)), id="(3,3,3)"),
                    pytest.param(np.zeros((2, 2)), id="(2,2)"), pytest.param(1.0, id="scalar")]
NOT_FINITE = [pytest.param([math.nan, 0.0, 0.0], id="NaN"), pytest.param([0.0, math.inf, 0.0], id="inf"),
              pytest.param([0.0, 0.0, -math.inf], id="-inf")]


@pytest.mark.parametrize("value", NOT_REAL + BAD_POINT_SHAPES + NOT_FINITE)
def test_points_refuses_every_class_of_bad_input(value):
    assert_refused(lambda: validate.points(value, "P"), "P")


@pytest.mark.parametrize("value", NOT_REAL + BAD_POINT_SHAPES + NOT_FINITE
                         + [pytest.param([[1.0, 2.0, 3.0]], id="(1,3)")])
def test_point_refuses_every_class_of_bad_input_and_many_points(value):
    assert_refused(lambda: validate.point(value, "camera"), "camera")


@pytest.mark.parametrize("value", NOT_REAL + BAD_POINT_SHAPES + NOT_FINITE
                         + [pytest.param([0.0, 0.0, 0.0], id="zero"),
                            pytest.param([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]], id="zero-row")])
def test_directions_refuse_every_class_of_bad_input(value):
    assert_refused(lambda: validate.directions(value, "u"), "u")


@pytest.mark.parametrize("value", [
    pytest.param("abc", id="string"), pytest.param(None, id="None"),
    pytest.param((1j, 0, 1, 0), id="complex"), pytest.param((0, 0, 1), id="three"),
    pytest.param(np.zeros((4, 4)), id="(4,4)"), pytest.param((math.nan, 0, 1, 0), id="NaN"),
    pytest.param((0, 0, 1, math.inf), id="inf"), pytest.param((0, 0, 0, 1), id="no-normal"),
    pytest.param((1e-200, 0, 0, 1e200), id="beyond-float64")])
def test_plane_coefficients_refuse_every_class_of_bad_input(value):
    assert_refused(lambda: validate.plane_coefficients(value, "plane"), "plane")


@pytest.mark.parametrize("value", [
    pytest.param("one", id="string"), pytest.param(None, id="None"), pytest.param(1j, id="complex"),
    pytest.param(True, id="bool"), pytest.param([1.0, 2.0], id="array"),
    pytest.param(math.nan, id="NaN"), pytest.param(math.inf, id="inf"),
    pytest.param(0.0, id="zero"), pytest.param(-1.0, id="negative")])
def test_positive_refuses_every_class_of_bad_input(value):
    assert_refused(lambda: validate.positive(value, "r"), "r")


@pytest.mark.parametrize("value", [pytest.param(-0.5, id="negative"), pytest.param(1.5, id="above-1"),
                                   pytest.param("0.5", id="string"), pytest.param(None, id="None")])
def test_fraction_refuses_values_outside_0_1(value):
    assert_refused(lambda: validate.fraction(value, "mirror"), "mirror")


@pytest.mark.parametrize("value", [pytest.param((1.5, 0, 0), id="above-1"), pytest.param((0, 0), id="two"),
                                   pytest.param("red", id="string"), pytest.param(None, id="None"),
                                   pytest.param((math.nan, 0, 0), id="NaN")])
def test_colour_refuses_what_is_no_colour(value):
    assert_refused(lambda: validate.colour(value, "colour"), "colour")


@pytest.mark.parametrize("width, height", [(0, 4), (4, -1), (2.5, 4), (True, 4), ("8", 4), (None, 4),
                                           (10000, 10000)],
                         ids=["zero", "negative", "fraction", "bool", "string", "None", "too-large"])
def test_image_size_refuses_what_is_no_image_size(width, height):
    assert_refused(lambda: validate.image_size(width, height), "image")


def test_image_size_states_its_limit():
    side = int(math.isqrt(validate.MAX_IMAGE_PIXELS))
    assert validate.image_size(side, side) == (side, side)
    with pytest.raises(ValueError, match=f"{validate.MAX_IMAGE_PIXELS:,} pixels"):
        validate.image_size(side + 1, side)


def test_angles_refuse_complex_none_and_mismatched_shapes():
    assert_refused(lambda: validate.angles(1j, 0.0), "θ")
    assert_refused(lambda: validate.angles(0.0, None), "φ")
    assert_refused(lambda: validate.angles(np.zeros(3), np.zeros(4)), "θ")


def test_rows_broadcast_repeats_a_single_input_and_keeps_many():
    one = validate.points([1.0, 2.0, 3.0], "P")
    many = validate.points([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], "P")
    assert one.single and not many.single
    assert one.broadcast(3).tolist() == [[1.0, 2.0, 3.0]] * 3
    assert many.broadcast(2) is many.values
    lengths = validate.scalars(2.0, "l")
    assert lengths.broadcast(2).tolist() == [2.0, 2.0]
    values, single = one  # it unpacks like the (array, single) pair it replaces
    assert single and values.shape == (1, 3)


def test_real_numbers_from_sympy_are_accepted_exactly():
    import sympy as sp

    assert validate.point([sp.Rational(1, 2), sp.Integer(2), sp.sqrt(4)], "P").tolist() == [0.5, 2.0, 2.0]
    assert_refused(lambda: validate.point([sp.I, 0, 0], "P"), "P")


def test_validate_loads_numpy_only():
    code = ("import sys, course.validate; "
            "print(sorted(m for m in ('sympy', 'pyvista', 'vtk', 'course.numeric') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


# --------------------------------------------------------------------------------------
# 2. The battery: every argument of every public function, every class of bad input
# --------------------------------------------------------------------------------------

POINT_BAD = {"string": "abc", "None": None, "complex": [1j, 0.0, 0.0], "(0,3)": np.zeros((0, 3)),
             "(2,)": [1.0, 2.0], "(3,3,3)": np.zeros((3, 3, 3)), "NaN": [math.nan, 0.0, 0.0],
             "inf": [0.0, math.inf, 0.0]}
DIRECTION_BAD = {**POINT_BAD, "zero": [0.0, 0.0, 0.0]}
PLANE_BAD = {"string": "abc", "None": None, "complex": (1j, 0, 1, 0), "three": (0, 0, 1),
             "(4,4)": np.zeros((4, 4)), "NaN": (math.nan, 0, 1, 0), "inf": (0, 0, 1, math.inf),
             "no-normal": (0, 0, 0, 1)}
POSITIVE_BAD = {"string": "one", "None": None, "complex": 1j, "NaN": math.nan, "inf": math.inf,
                "zero": 0.0, "negative": -1.0, "(2,2)": np.ones((2, 2))}
LENGTH_BAD = {"string": "one", "None": None, "complex": 1j, "NaN": math.nan, "inf": math.inf,
              "negative": -1.0, "(2,2)": np.ones((2, 2))}
NUMBER_BAD = {"string": "one", "None": None, "complex": 1j, "NaN": math.nan, "inf": math.inf}
KINDS = {"point": POINT_BAD, "direction": DIRECTION_BAD, "plane": PLANE_BAD,
         "positive": POSITIVE_BAD, "length": LENGTH_BAD, "number": NUMBER_BAD}

P0, U0, PLANE0 = [1.0, 2.0, 3.0], [0.0, 1.0, 1.0], (0.0, 0.0, 1.0, 0.0)
CAMERA0, SCREEN0 = [0.0, 0.0, 0.0], (0.0, 0.0, 1.0, -1.0)
P_FRONT = [0.5, 0.5, 2.0]

#: function, its valid arguments, and per argument: (kind, the word its message uses)
PUBLIC_FUNCTIONS = {
    "numeric.project_point_onto_plane": (numeric.project_point_onto_plane, dict(P=P0, plane=PLANE0),
                                         dict(P=("point", "P"), plane=("plane", "plane"))),
    "numeric.perpendicular_ray": (numeric.perpendicular_ray, dict(P=P0, plane=PLANE0),
                                  dict(P=("point", "P"), plane=("plane", "plane"))),
    "numeric.project_segment_onto_plane": (
        numeric.project_segment_onto_plane, dict(P=P0, u=U0, l=1.0, plane=PLANE0),
        dict(P=("point", "P"), u=("direction", "u"), l=("length", "l"), plane=("plane", "plane"))),
    "numeric.perspective_ray": (numeric.perspective_ray, dict(P=P_FRONT, camera=CAMERA0, plane=SCREEN0),
                                dict(P=("point", "P"), camera=("point", "camera"), plane=("plane", "screen"))),
    "numeric.perspective_project_point": (
        numeric.perspective_project_point, dict(P=P_FRONT, camera=CAMERA0, plane=SCREEN0),
        dict(P=("point", "P"), camera=("point", "camera"), plane=("plane", "screen"))),
    "numeric.perspective_project_segment": (
        numeric.perspective_project_segment, dict(P=P_FRONT, u=[1.0, 0.0, 0.0], l=1.0, camera=CAMERA0,
                                                  plane=SCREEN0),
        dict(P=("point", "P"), u=("direction", "u"), l=("length", "l"), camera=("point", "camera"),
             plane=("plane", "screen"))),
    "numeric.vanishing_point": (numeric.vanishing_point, dict(u=[0.0, 1.0, 1.0], camera=CAMERA0, plane=SCREEN0),
                                dict(u=("direction", "u"), camera=("point", "camera"), plane=("plane", "screen"))),
    "numeric.camera_height": (numeric.camera_height, dict(camera=CAMERA0, plane=SCREEN0),
                              dict(camera=("point", "camera"), plane=("plane", "screen"))),
    "numeric.as_plane": (numeric.as_plane, dict(plane=PLANE0), dict(plane=("plane", "plane"))),
    "numeric.Plane.signed_distance": (lambda X: numeric.Plane(0, 0, 1, 0).signed_distance(X),
                                      dict(X=P0), dict(X=("point", "X"))),
    "numeric.spherical_basis": (numeric.spherical_basis, dict(theta=0.3, phi=0.2),
                                dict(theta=("number", "θ"), phi=("number", "φ"))),
    "numeric.spherical_point": (numeric.spherical_point, dict(centre=CAMERA0, r=1.0, theta=0.3, phi=0.2),
                                dict(centre=("point", "centre"), r=("positive", "r"),
                                     theta=("number", "θ"), phi=("number", "φ"))),
    "numeric.tangent_plane": (numeric.tangent_plane, dict(centre=CAMERA0, r=1.0, theta=0.3, phi=0.2),
                              dict(centre=("point", "centre"), r=("positive", "r"),
                                   theta=("number", "θ"), phi=("number", "φ"))),
    "numeric.intersect_ray_sphere": (
        numeric.intersect_ray_sphere, dict(E=[0.0, 0.0, -5.0], v=[0.0, 0.0, 1.0], centre=CAMERA0, r=1.0),
        dict(E=("point", "E"), v=("direction", "v"), centre=("point", "centre"), r=("positive", "r"))),
    "figures.point_onto_plane": (figures.point_onto_plane, dict(P=P0, plane=PLANE0),
                                 dict(P=("point", "P"), plane=("plane", "plane"))),
    "figures.segment_onto_plane": (
        figures.segment_onto_plane, dict(P=P0, u=U0, l=1.0, plane=PLANE0),
        dict(P=("point", "P"), u=("direction", "u"), l=("length", "l"), plane=("plane", "plane"))),
    "figures.perspective": (
        figures.perspective, dict(P=P_FRONT, u=[1.0, 0.0, 0.0], l=1.0, camera=CAMERA0, plane=SCREEN0),
        dict(P=("point", "P"), u=("direction", "u"), l=("length", "l"), camera=("point", "camera"),
             plane=("plane", "screen"))),
    "figures.camera_screen_rays": (
        figures.camera_screen_rays, dict(camera=CAMERA0, plane=SCREEN0, targets=[[0.0, 0.0, 1.0]]),
        dict(camera=("point", "camera"), plane=("plane", "screen"), targets=("point", "targets"))),
    "figures.sphere": (figures.sphere, dict(centre=CAMERA0, r=1.0),
                       dict(centre=("point", "centre"), r=("positive", "r"))),
    "figures.sphere_basis": (figures.sphere_basis, dict(centre=CAMERA0, r=1.0, theta=0.3, phi=0.2),
                             dict(centre=("point", "centre"), r=("positive", "r"),
                                  theta=("number", "θ"), phi=("number", "φ"))),
    "figures.ray_sphere": (
        figures.ray_sphere, dict(E=[0.0, 0.0, -5.0], v=[0.0, 0.0, 1.0], centre=CAMERA0, r=1.0),
        dict(E=("point", "E"), v=("direction", "v"), centre=("point", "centre"), r=("positive", "r"))),
    "figures.ray_sphere_distance": (
        figures.ray_sphere_distance, dict(E=[0.6, 0.0, -2.5], v=[0.0, 0.0, 1.0], centre=CAMERA0, r=1.0),
        dict(E=("point", "E"), v=("direction", "v"), centre=("point", "centre"), r=("positive", "r"))),
    "figures.dot_product_shadow": (
        figures.dot_product_shadow, dict(u=[1.0, 0.0, 0.0], v=[1.5, 2.0, 0.0]),
        dict(u=("direction", "u"), v=("point", "v"))),
    "figures.plane_patch": (figures.plane_patch, dict(plane=PLANE0, center=P0, size=2.0),
                            dict(plane=("plane", "plane"), center=("point", "center"),
                                 size=("positive", "size"))),
    "figures.new_figure": (figures.new_figure, dict(scale=1.0), dict(scale=("positive", "scale"))),
    "interactive.explore_point_onto_plane": (
        interactive.explore_point_onto_plane, dict(P=(1.0, 0.5, 2.0), tilt=20.0, turn=30.0, offset=0.0),
        dict(P=("point", "P"), tilt=("number", "tilt"), turn=("number", "turn"),
             offset=("number", "offset"))),
    "interactive.explore_perspective": (
        interactive.explore_perspective, dict(P=(0.5, 0.0, -2.0), u=(1.0, 0.5, -1.0), l=2.0,
                                              camera=(0.0, 0.0, 4.0)),
        dict(P=("point", "P"), u=("direction", "u"), l=("length", "l"), camera=("point", "camera"))),
    "interactive.explore_ray_sphere": (
        interactive.explore_ray_sphere, dict(E=(0.0, -6.0, 0.0), centre=(0.0, 0.0, 0.0), r=1.5,
                                             aim_right=0.0, aim_up=5.0),
        dict(E=("point", "E"), centre=("point", "centre"), r=("positive", "r"),
             aim_right=("number", "aim_right"), aim_up=("number", "aim_up"))),
}


#: Inputs a function documents as valid although they are bad for their kind elsewhere.
DOCUMENTED = {("figures.perspective", "u", "None"),  # u or l None draws P alone
              ("figures.perspective", "l", "None"),
              ("figures.plane_patch", "center", "None"),
              ("figures.add_arrow", "length", "None"),  # length None: |direction|
              ("figures.add_plane", "size", "None")}  # size None: twice the figure's scale  # centre None: nearest the origin


def _battery():
    for function_name, (function, valid, arguments) in PUBLIC_FUNCTIONS.items():
        for argument, (kind, word) in arguments.items():
            for bad_name, bad_value in KINDS[kind].items():
                if (function_name, argument, bad_name) in DOCUMENTED:
                    continue
                yield pytest.param(function, valid, argument, bad_value, word,
                                   id=f"{function_name}-{argument}-{bad_name}")


@pytest.mark.parametrize("function, valid, argument, bad_value, word", list(_battery()))
def test_every_public_function_refuses_bad_input_naming_the_argument(function, valid, argument,
                                                                      bad_value, word):
    arguments = dict(valid, **{argument: bad_value})
    assert_refused(lambda: function(**arguments), word)


@pytest.mark.parametrize("name, function, valid", [
    pytest.param(name, entry[0], entry[1], id=name) for name, entry in PUBLIC_FUNCTIONS.items()
    if not name.startswith("interactive")])
def test_the_batterys_valid_arguments_are_valid(name, function, valid):
    """Each refusal above comes from the bad argument alone: the valid call works."""
    result = function(**valid)
    if isinstance(result, pv_plotter_type()):
        result.close()


def pv_plotter_type():
    import pyvista as pv

    return pv.Plotter


#: The building blocks draw into a figure: function, valid arguments, kinds as above.
BUILDING_BLOCKS = {
    "add_point": (figures.add_point, dict(X=P0, label="P"), dict(X=("point", "P"))),
    "add_arrow": (figures.add_arrow, dict(start=P0, direction=U0, label="u", length=1.0),
                  dict(start=("point", "start"), direction=("direction", "direction"),
                       length=("positive", "length"))),
    "add_segment": (figures.add_segment, dict(A=P0, B=CAMERA0, label="l"),
                    dict(A=("point", "A"), B=("point", "B"))),
    "add_ray": (figures.add_ray, dict(origin=P0, direction=U0, length=1.0, label="v"),
                dict(origin=("point", "origin"), direction=("direction", "direction"),
                     length=("positive", "length"))),
    "add_plane": (figures.add_plane, dict(plane=PLANE0, size=2.0),
                  dict(plane=("plane", "plane"), size=("positive", "size"))),
    "add_camera": (figures.add_camera, dict(camera=CAMERA0, screen_plane=SCREEN0),
                   dict(camera=("point", "camera"), screen_plane=("plane", "screen"))),
}


def _block_battery():
    for block_name, (function, valid, arguments) in BUILDING_BLOCKS.items():
        for argument, (kind, word) in arguments.items():
            for bad_name, bad_value in KINDS[kind].items():
                if (f"figures.{block_name}", argument, bad_name) in DOCUMENTED:
                    continue
                yield pytest.param(function, valid, argument, bad_value, word,
                                   id=f"figures.{block_name}-{argument}-{bad_name}")


@pytest.fixture(scope="module")
def empty_figure():
    figure = figures.new_figure(4.0)
    yield figure
    figure.close()


@pytest.mark.parametrize("function, valid, argument, bad_value, word", list(_block_battery()))
def test_every_building_block_refuses_bad_input_naming_the_argument(empty_figure, function, valid,
                                                                     argument, bad_value, word):
    arguments = dict(valid, **{argument: bad_value})
    assert_refused(lambda: function(empty_figure, **arguments), word)


# The scene of the ray tracer: every field of every dataclass, every class of bad input.
SCENE_FIELDS = {
    "spheres[0].centre": (lambda s, v: setattr(s.spheres[0], "centre", v), "point"),
    "spheres[0].r": (lambda s, v: setattr(s.spheres[0], "r", v), "positive"),
    "spheres[0].colour": (lambda s, v: setattr(s.spheres[0], "colour", v), "point"),
    "spheres[0].mirror": (lambda s, v: setattr(s.spheres[0], "mirror", v), "number"),
    "planes[0].plane": (lambda s, v: setattr(s.planes[0], "plane", v), "plane"),
    "planes[0].colour": (lambda s, v: setattr(s.planes[0], "colour", v), "point"),
    "planes[0].checker": (lambda s, v: setattr(s.planes[0], "checker", v), "positive"),
    "camera.E": (lambda s, v: setattr(s.camera, "E", v), "point"),
    "camera.screen": (lambda s, v: setattr(s.camera, "screen", v), "plane"),
    "camera.width": (lambda s, v: setattr(s.camera, "width", v), "positive"),
    "camera.up": (lambda s, v: setattr(s.camera, "up", v), "direction"),
    "light.position": (lambda s, v: setattr(s.light, "position", v), "point"),
    "light.intensity": (lambda s, v: setattr(s.light, "intensity", v), "length"),
    "ambient": (lambda s, v: setattr(s, "ambient", v), "number"),
    "background": (lambda s, v: setattr(s, "background", v), "point"),
    "shadow_offset": (lambda s, v: setattr(s, "shadow_offset", v), "length"),
}


def _scene_battery():
    for field, (change, kind) in SCENE_FIELDS.items():
        for bad_name, bad_value in KINDS[kind].items():
            if field == "planes[0].checker" and bad_name == "None":
                continue  # None is a plain plane, no checkerboard
            yield pytest.param(change, bad_value, field, id=f"{field}-{bad_name}")


@pytest.mark.parametrize("change, bad_value, field", list(_scene_battery()))
def test_render_refuses_every_bad_scene_field_naming_it(change, bad_value, field):
    scene = rt.lecture_scene()
    change(scene, bad_value)
    assert_refused(lambda: rt.render(scene, 8, 4), field)


@pytest.mark.parametrize("build, word", [
    (lambda: rt.Scene(camera=None, light=rt.Light((0, 1, 0))), "camera"),
    (lambda: rt.Scene(camera=rt.lecture_scene().camera, light=(0, 1, 0)), "light"),
    (lambda: rt.Scene(camera=rt.lecture_scene().camera, light=rt.Light((0, 1, 0)),
                      spheres=[((0, 0, 0), 1.0)]), "spheres[0]"),
    (lambda: rt.Scene(camera=rt.lecture_scene().camera, light=rt.Light((0, 1, 0)),
                      planes=rt.PlaneSurface((0, 1, 0, 0))), "planes"),
    (lambda: "not a scene", "scene"),
], ids=["camera-None", "light-tuple", "sphere-tuple", "planes-not-a-list", "scene-string"])
def test_render_refuses_wrong_types_in_the_scene(build, word):
    assert_refused(lambda: rt.render(build(), 8, 4), word)


@pytest.mark.parametrize("arguments, word", [
    (dict(origins="abc", directions=[[0, 0, -1]]), "origins"),
    (dict(origins=[0, 1.6, 6], directions=[1.0, 2.0]), "directions"),
    (dict(origins=[0, 1.6, 6], directions=np.zeros((3, 3, 3))), "directions"),
    (dict(origins=[0, 1.6, 6], directions=np.zeros((0, 3))), "directions"),
    (dict(origins=[0, 1.6, 6], directions=[[0.0, 0.0, 0.0]]), "directions"),
    (dict(origins=[0, 1.6, 6], directions=[[0.0, math.nan, -1.0]]), "directions"),
    (dict(origins=[[0, 1.6, 6]] * 2, directions=[[0, 0, -1]] * 3), "origins"),
    (dict(origins=[0, 1.6, 6], directions=[[0, 0, -1]], t_min="0"), "t_min"),
], ids=["origins-string", "directions-(2,)", "directions-(3,3,3)", "directions-(0,3)",
        "directions-zero", "directions-NaN", "counts-disagree", "t_min-string"])
def test_nearest_hits_refuses_bad_rays(arguments, word):
    assert_refused(lambda: rt.nearest_hits(rt.lecture_scene(), **arguments), word)


@pytest.mark.parametrize("arguments, word", [
    (dict(points=[1.0, 2.0]), "points"),
    (dict(points=np.zeros((2, 3, 3))), "points"),
    (dict(points=[[0, 0, 0]], normals=[[1, 2]]), "normals"),
    (dict(points=[[0, 0, 0]] * 2, normals=[[0, 1, 0]] * 3), "points"),
    (dict(points=[[0, 0, 0]], normals=[[0, 1, 0]], offset=-1.0), "offset"),
], ids=["points-(2,)", "points-(2,3,3)", "normals-(1,2)", "counts-disagree", "offset-negative"])
def test_shadow_rays_blocked_refuses_bad_shapes(arguments, word):
    assert_refused(lambda: rt.shadow_rays_blocked(rt.lecture_scene(), **arguments), word)


@pytest.mark.parametrize("keyword, value", [("shadows", "yes"), ("bounce", None), ("tile_rays", 0),
                                            ("workers", 2.5), ("shadow_offset", -1.0)])
def test_render_refuses_bad_options(keyword, value):
    assert_refused(lambda: rt.render(rt.lecture_scene(), 8, 4, **{keyword: value}), keyword)


@pytest.mark.parametrize("call, word", [
    (lambda: rt.screen_frame(None, 8, 4), "camera"),
    (lambda: rt.pixel_centres(rt.lecture_scene().camera, 0, 4), "width"),
    (lambda: rt.primary_rays(rt.lecture_scene().camera, 4, "4"), "height"),
    (lambda: rt.trace(rt.lecture_scene(), 20000, 20000), "pixels"),
], ids=["frame-None", "centres-zero-width", "rays-string-height", "trace-too-large"])
def test_ray_tracer_entry_points_refuse_bad_sizes_and_cameras(call, word):
    assert_refused(call, word)


@pytest.mark.parametrize("call, word", [
    (lambda: interactive.backend(3), "backend"),
    (lambda: figures.use_backend(3), "backend"),
    (lambda: figures.new_figure("x"), "scale"),
    (lambda: figures.point_onto_plane(np.zeros((0, 3)), (0, 0, 1, 0)), "P"),
    (lambda: figures.point_onto_plane([0, 0, 1], (0, 0, 1, 0), labels="P"), "labels"),
    (lambda: figures.point_onto_plane([[0, 0, 1], [1, 0, 1]], (0, 0, 1, 0), labels=["A", "A"]),
     "labels"),
    (lambda: figures.point_onto_plane([[0, 0, 1], [1, 0, 1]], (0, 0, 1, 0), labels=["A", None]),
     "labels"),
], ids=["interactive-backend-number", "use-backend-number", "new-figure-string", "no-points",
        "labels-a-string", "labels-twice", "labels-None"])
def test_figures_and_explorers_refuse_wrong_kinds(call, word):
    assert_refused(call, word)


@pytest.mark.parametrize("keywords, word", [
    (dict(P=(10, 10, 10)), "x₀"), (dict(P=[[1, 1, 1], [2, 2, 2]]), "P"), (dict(tilt=90), "tilt"),
], ids=["P-outside", "P-many", "tilt-90"])
def test_point_explorer_refuses_start_values_its_sliders_cannot_show(keywords, word):
    assert_refused(lambda: interactive.explore_point_onto_plane(**keywords), word)


@pytest.mark.parametrize("keywords, word", [
    (dict(camera=(0, 0, 0)), "camera lies on its screen"), (dict(l=50), "length l"),
    (dict(camera=(0, 0, 9)), "z_c"),
], ids=["camera-on-screen", "l-50", "camera-too-far"])
def test_perspective_explorer_refuses_start_values_its_sliders_cannot_show(keywords, word):
    assert_refused(lambda: interactive.explore_perspective(**keywords), word)


def test_ray_explorer_refuses_a_radius_its_slider_cannot_show():
    assert_refused(lambda: interactive.explore_ray_sphere(r=5), "radius r")


def test_explorer_set_refuses_strings():
    explorer = interactive.explore_point_onto_plane()
    try:
        assert_refused(lambda: explorer.set(x="1"), "x")
        assert_refused(lambda: explorer.set(x=None), "x")
    finally:
        explorer.close()


# --------------------------------------------------------------------------------------
# The tables of bad inputs, by module, with the lecture's phrase each must contain
# --------------------------------------------------------------------------------------

GOOD_P = [1.0, 2.0, 3.0]
GOOD_U = [0.0, 1.0, 1.0]
PLANE_Z0 = (0.0, 0.0, 1.0, 0.0)
CAMERA = [0.0, 0.0, 0.0]
SCREEN_Z1 = (0.0, 0.0, 1.0, -1.0)  # z = 1, in front of a camera at the origin looking along +z

BAD_INPUTS = [
    pytest.param(lambda: project_point_onto_plane(GOOD_P, (0, 0, 0, 5)),
                 "needs (A, B, C) ≠ (0, 0, 0)", id="A=B=C=0"),
    pytest.param(lambda: perspective_project_point(GOOD_P, CAMERA, (0, 0, 0, 1)),
                 "needs (A, B, C) ≠ (0, 0, 0)", id="screen-A=B=C=0"),
    pytest.param(lambda: project_point_onto_plane([1.0, np.nan, 3.0], PLANE_Z0),
                 "NaN or inf", id="P-NaN"),
    pytest.param(lambda: project_point_onto_plane(GOOD_P, (0, 0, np.inf, 0)),
                 "NaN or inf", id="plane-inf"),
    pytest.param(lambda: project_segment_onto_plane(GOOD_P, [np.nan, 0, 1], 1.0, PLANE_Z0),
                 "NaN or inf", id="u-NaN"),
    pytest.param(lambda: project_segment_onto_plane(GOOD_P, GOOD_U, np.inf, PLANE_Z0),
                 "NaN or inf", id="l-inf"),
    pytest.param(lambda: perspective_project_point(GOOD_P, [0, -np.inf, 0], SCREEN_Z1),
                 "NaN or inf", id="camera-inf"),
    pytest.param(lambda: project_point_onto_plane([1.0, 2.0], PLANE_Z0),
                 "needs 3 coordinates", id="point-with-2-coordinates"),
    pytest.param(lambda: perspective_project_point(GOOD_P, [0.0, 0.0], SCREEN_Z1),
                 "needs 3 coordinates", id="camera-with-2-coordinates"),
    pytest.param(lambda: project_point_onto_plane(GOOD_P, (0, 0, 1)),
                 "needs exactly four", id="plane-with-3-coefficients"),
    pytest.param(lambda: perspective_project_point(GOOD_P, CAMERA, (0, 0, 1)),
                 "needs exactly four", id="screen-with-3-coefficients"),
    pytest.param(lambda: project_segment_onto_plane(GOOD_P, [0, 0, 0], 1.0, PLANE_Z0),
                 "zero vector", id="zero-direction-u"),
    pytest.param(lambda: perspective_project_segment(GOOD_P, [0, 0, 0], 1.0, CAMERA, SCREEN_Z1),
                 "zero vector", id="perspective-zero-direction-u"),
    pytest.param(lambda: project_segment_onto_plane(GOOD_P, GOOD_U, -1.0, PLANE_Z0),
                 "it is a length", id="negative-l"),
    pytest.param(lambda: perspective_project_point(GOOD_P, [5.0, 5.0, 1.0], SCREEN_Z1),
                 "camera lies on its screen", id="camera-on-screen"),
    pytest.param(lambda: perspective_project_point([4.0, 0.0, 0.0], CAMERA, SCREEN_Z1),
                 "parallel to the screen", id="ray-parallel-to-screen"),
    pytest.param(lambda: perspective_project_point(CAMERA, CAMERA, SCREEN_Z1),
                 "at the camera", id="P-at-camera"),
    pytest.param(lambda: perspective_project_point([1.0, 1.0, -2.0], CAMERA, SCREEN_Z1),
                 "behind the camera", id="P-behind-camera"),
    pytest.param(lambda: perspective_project_segment([0.0, 0.0, 2.0], [0, 0, -1], 3.0,
                                                     CAMERA, SCREEN_Z1),
                 "crosses the camera's plane", id="segment-crosses-camera-plane"),
    pytest.param(lambda: project_segment_onto_plane(np.zeros((3, 3)), GOOD_U, [1.0, 2.0], PLANE_Z0),
                 "disagree on how many", id="rows-disagree"),
    pytest.param(lambda: vanishing_point([1.0, 0.0, 0.0], CAMERA, SCREEN_Z1),
                 "parallel to the screen", id="no-vanishing-point-parallel"),
    pytest.param(lambda: vanishing_point([0.0, 0.0, -1.0], CAMERA, SCREEN_Z1),
                 "back past the camera", id="no-vanishing-point-backwards"),
]


@pytest.mark.parametrize("call, phrase", BAD_INPUTS)
def test_bad_input_raises_value_error_in_the_lectures_words(call, phrase):
    with pytest.raises(ValueError) as error:
        call()
    assert phrase in str(error.value)



@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: spherical_point([0, 0, 0], 0.0, 0.1, 0.2), "radius"),
        (lambda: spherical_point([0, 0, 0], -1.0, 0.1, 0.2), "radius"),
        (lambda: spherical_point([0, 0, 0], math.inf, 0.1, 0.2), "radius"),
        (lambda: spherical_point([0, 0], 1.0, 0.1, 0.2), "shape"),
        (lambda: spherical_point([0, 0, 0], 1.0, math.nan, 0.2), "NaN or inf"),
        (lambda: spherical_basis(np.zeros(3), np.zeros(4)), "shape"),
        (lambda: tangent_plane([0, 0, math.nan], 1.0, 0.1, 0.2), "NaN or inf"),
    ],
    ids=["r-zero", "r-negative", "r-inf", "centre-2d", "theta-nan", "angle-shapes", "centre-nan"],
)
def test_spherical_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()



@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (([0, 0, -5], [0, 0, 1], [0, 0, 0], 0.0), "radius"),
        (([0, 0, -5], [0, 0, 1], [0, 0, 0], -2.0), "radius"),
        (([0, 0, -5], [0, 0, 1], [0, 0, 0], math.nan), "radius"),
        (([0, 0, -5], [0, 0, 1], [0, 0, 0], math.inf), "radius"),
        (([0, 0, -5], [0, 0, 0], [0, 0, 0], 1.0), "zero vector"),
        (([0, 0, -5], [[0, 0, 1], [0, 0, 0]], [0, 0, 0], 1.0), r"zero vector \(row 1\)"),
        (([0, math.nan, -5], [0, 0, 1], [0, 0, 0], 1.0), "E contains NaN or inf"),
        (([0, 0, -5], [0, math.inf, 1], [0, 0, 0], 1.0), "v contains NaN or inf"),
        (([0, 0, -5], [0, 0, 1], [0, 0, math.nan], 1.0), "centre contains NaN or inf"),
        (([0, -5], [0, 0, 1], [0, 0, 0], 1.0), "E has shape"),
        (([0, 0, -5], [[0, 1], [1, 0]], [0, 0, 0], 1.0), "v has shape"),
        (([0, 0, -5], [0, 0, 1], [[0, 0, 0], [1, 1, 1]], 1.0), "centre must be one point"),
        (([[0, 0, -5]] * 3, [[0, 0, 1]] * 2, [0, 0, 0], 1.0), "disagree"),
        (([0, 0, -5], [0, 0, 1], [0, 0, 0], [1.0, 2.0]), "the radius"),
    ],
    ids=["r-zero", "r-negative", "r-nan", "r-inf", "zero-direction", "zero-direction-row",
         "E-nan", "v-inf", "centre-nan", "E-2d", "v-2d", "two-centres", "counts-disagree",
         "r-array"],
)
def test_intersect_ray_sphere_bad_input_raises_value_error(arguments, message):
    with pytest.raises(ValueError, match=message):
        intersect_ray_sphere(*arguments)



@pytest.mark.parametrize(
    "change, message",
    [
        (lambda s: s.spheres.append(rt.Sphere((0, 0, 0), 0.0)), "radius r must be a finite positive"),
        (lambda s: s.planes.append(rt.PlaneSurface((0, 0, 0, 1))), r"needs \(A, B, C\) ≠ \(0, 0, 0\)"),
        (lambda s: setattr(s, "camera", rt.Camera((0, 0, 5), (0, 0, 1, -5), 1.0)), "camera lies on its screen"),
        (lambda s: setattr(s, "camera", rt.Camera((0, 0, 6), (0, 0, 1, -5), 0.0)), "width of the screen"),
        (lambda s: setattr(s, "camera", rt.Camera((0, 0, 6), (0, 0, 1, -5), 1.0, up=(0, 0, 1))),
         "perpendicular to the screen"),
        (lambda s: setattr(s.spheres[0], "colour", (1.5, 0, 0)), r"must be in \[0, 1\]"),
        (lambda s: setattr(s.spheres[0], "mirror", 2.0), "between 0 and 1"),
    ],
    ids=["zero-radius", "no-normal", "camera-on-screen", "zero-width", "up-along-view",
         "colour-above-1", "mirror-above-1"],
)
def test_bad_scenes_are_rejected_in_the_lectures_words(change, message):
    scene = rt.lecture_scene()
    change(scene)
    with pytest.raises(ValueError, match=message):
        rt.render(scene, 8, 4)


@pytest.mark.parametrize("width, height", [(0, 4), (4, -1), (2.5, 4)], ids=["zero", "negative", "fraction"])
def test_image_size_must_be_whole_pixels(width, height):
    with pytest.raises(ValueError, match="whole number of pixels"):
        rt.render(rt.lecture_scene(), width, height)



@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: figures.point_onto_plane([1.0, 2.0], (0, 0, 1, 0)), "3 coordinates"),
        (lambda: figures.point_onto_plane([1.0, 2.0, 3.0], (0, 0, 0, 1)), "not a plane"),
        (lambda: figures.plane_patch((0, 0, 1, 0), size=-1.0), "positive"),
        (lambda: figures.perspective([1.0, 1.0, 2.0], None, None, [0, 0, 1], (0, 0, 1, -1)),
         "camera lies on its screen"),
        (lambda: figures.perspective([0.0, 0.0, -2.0], None, None, [0, 0, 0], (0, 0, 1, -1)),
         "behind the camera"),
        (lambda: figures.segment_onto_plane([0, 0, 1], [0, 0, 0], 1.0, (0, 0, 1, 0)),
         "zero vector"),
        (lambda: figures.sphere([0, 0, 0], -1.0), "radius"),
        (lambda: figures.ray_sphere([0, 0, -5], [0, 0, 1], [0, 0, 0], 0.0), "radius"),
        (lambda: figures.camera_screen_rays([0, 0, 0], (0, 0, 1, -1), [[0, 0, 1]],
                                            spheres=[([0, 0, 4],)]), "pair"),
        (lambda: figures.sphere_basis([0, 0, 0], 1.0, [0.1, 0.2], 0.0), "one finite angle"),
        (lambda: figures.ray_sphere([0, 0, -5], [[0, 0, 1], [0, 0, 0]], [0, 0, 0], 1.0),
         "zero vector"),
    ],
    ids=["P-2d", "zero-normal", "patch-size", "camera-on-screen", "behind-camera",
         "zero-u", "negative-r", "zero-r", "sphere-not-pair", "theta-array", "zero-v"],
)
def test_bad_input_raises_value_error(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_point_labels_must_match_the_points():
    with pytest.raises(ValueError, match="labels"):
        figures.point_onto_plane([[0, 0, 1], [0, 0, 2]], (0, 0, 1, 0), labels=["P"])



@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: figures.camera_screen_rays([0, 0, 0], (0, 0, 1, -1), [[0, 0, 1]],
                                            screen_size=(1.0, -1.0)), "positive"),
        (lambda: figures.camera_screen_rays([0, 0, 0], (0, 0, 1, -1), [[0, 0, 1]],
                                            screen_size=(1.0, 1.0), screen_up=[0, 0, 1]),
         "perpendicular to the screen"),
        (lambda: figures.camera_screen_rays([0, 0, 0], (0, 0, 1, -1), [[0, 0, 1]],
                                            miss_length=0.0), "miss_length"),
    ],
    ids=["negative-height", "up-along-normal", "zero-miss-length"],
)
def test_bad_screen_and_miss_arguments_raise_value_error(build, message):
    with pytest.raises(ValueError, match=message):
        build().close()


# --------------------------------------------------------------------------------------
# 3. Valid edge inputs: the right answer, worked out by hand
# --------------------------------------------------------------------------------------


def test_a_plane_built_directly_is_checked():
    with pytest.raises(ValueError, match=r"needs \(A, B, C\) ≠ \(0, 0, 0\)"):
        numeric.Plane(0, 0, 0, 1)
    with pytest.raises(ValueError, match="NaN or inf"):
        numeric.Plane(0, 0, math.nan, 1)
    with pytest.raises(ValueError, match="four numbers"):
        numeric.Plane("a", 0, 1, 0)


@pytest.mark.parametrize("factor", [1e-300, 1e-200, 1.0, 1e200, 1e300])
def test_a_plane_built_directly_measures_distance_at_any_scale(factor):
    """k·(1, 0, 0, 0) is the plane x = 0: the point (1, 2, 3) is 1 from it, n̂ = (1, 0, 0)."""
    plane = numeric.Plane(factor, 0.0, 0.0, 0.0)
    assert float(plane.signed_distance([1.0, 2.0, 3.0])) == 1.0
    assert plane.unit_normal.tolist() == [1.0, 0.0, 0.0]


def test_the_plane_z_equals_1e15_is_a_plane():
    """(0, 0, 1, −10¹⁵) is z = 10¹⁵: P = (1, 2, 3) projects to (1, 2, 10¹⁵), 10¹⁵ − 3 away."""
    assert project_point_onto_plane([1.0, 2.0, 3.0], (0, 0, 1, -1e15)).tolist() == [1.0, 2.0, 1e15]
    _, a = numeric.perpendicular_ray([1.0, 2.0, 3.0], (0, 0, 1, -1e15))
    assert a == 1e15 - 3.0


def test_a_point_near_1e308_projects_without_overflow():
    """P = (10³⁰⁸, 10³⁰⁸, 10³⁰⁸) lies along n = (1, 1, 1), so its foot on x + y + z = 0 is 0."""
    P1 = project_point_onto_plane([1e308] * 3, (1, 1, 1, 0))
    assert np.all(np.isfinite(P1))
    np.testing.assert_allclose(P1, [0.0, 0.0, 0.0], rtol=0, atol=8 * EPS * 1e308)
    v, a = numeric.perpendicular_ray([1e308] * 3, (1, 1, 1, 0))
    assert a == pytest.approx(math.sqrt(3) * 1e308, rel=4 * EPS)
    np.testing.assert_allclose(v, -np.ones(3) / math.sqrt(3), rtol=4 * EPS)


def test_a_plane_too_far_out_to_represent_is_refused_clearly():
    with pytest.raises(ValueError, match="beyond what float64 can represent"):
        numeric.as_plane((1e-200, 0, 0, 1e200))


def test_nearest_hits_with_a_non_unit_direction_sees_the_sphere_in_front():
    """Sphere (0, 0, −5), r = 1, and the floor y = −10: along (0, 0, −2) the sphere is 4 away."""
    scene = rt.Scene(camera=rt.Camera((0, 0, 1), (0, 0, 1, 0), 1.0), light=rt.Light((0, 5, 0)),
                     spheres=[rt.Sphere((0.0, 0.0, -5.0), 1.0)],
                     planes=[rt.PlaneSurface((0.0, 1.0, 0.0, 10.0))])
    t, index = rt.nearest_hits(scene, [0.0, 0.0, 0.0], [[0.0, 0.0, -2.0], [0.0, -3.0, 0.0]])
    assert index.tolist() == [0, 1]
    np.testing.assert_allclose(t, [4.0, 10.0], rtol=4 * EPS)


def test_the_ray_tracer_refuses_a_scene_beyond_its_size_limit():
    far = rt.Scene(camera=rt.Camera((0, 0, 1e200), (0, 0, 1, -0.9e200), 1e199),
                   light=rt.Light((0, 1e200, 0)), spheres=[rt.Sphere((0, 0, 0), 1e199)])
    with pytest.raises(ValueError, match="limit of 1e\\+150"):
        rt.render(far, 4, 4)
    tiny = rt.Scene(camera=rt.Camera((0, 0, 1e-200), (0, 0, 1, -0.9e-200), 1e-201),
                    light=rt.Light((0, 1e-200, 0)), spheres=[rt.Sphere((0, 0, 0), 1e-201)])
    with pytest.raises(ValueError, match="smaller than 1e-150"):
        rt.render(tiny, 4, 4)


def test_a_scaled_scene_within_the_limits_is_seen_the_same():
    """k·scene shows the same objects at k times the depth, for k from 10⁻¹⁴⁰ to 10¹⁴⁰.

    (Compared by what each pixel hits, not by colour: near the horizon the checkerboard is
    finer than a pixel, and there rounding at any scale decides a pixel's colour.)
    """
    def scaled(k):
        scene = rt.lecture_scene()
        scene.camera = rt.Camera(tuple(k * c for c in scene.camera.E),
                                 (0.0, 0.0, 1.0, -5.0 * k), 1.6 * k)
        scene.light = rt.Light(tuple(k * c for c in scene.light.position))
        scene.spheres = [rt.Sphere(tuple(k * c for c in s.centre), k * s.r, s.colour, s.mirror)
                         for s in scene.spheres]
        scene.planes = [rt.PlaneSurface((0.0, 1.0, 0.0, 0.0), p.colour, p.mirror, k * p.checker)
                        for p in scene.planes]
        scene.shadow_offset = 1e-6 * k
        return rt.trace(scene, 32, 18)

    reference = scaled(1.0)
    for k in (1e-140, 1e-100, 1e100, 1e140):
        hits = scaled(k)
        assert np.array_equal(hits.index, reference.index)
        np.testing.assert_allclose(hits.t / k, reference.t, rtol=1e-12)


def test_default_labels_are_unique_for_any_count():
    for count in (1, 4, 5, 11, 12):
        labels = figures.labels.default_labels(count)
        feet = [label + "₁" for label in labels]
        names = [figures.labels.item_name(text) for text in labels + feet]
        assert len(set(names)) == 2 * count


def test_point_onto_plane_draws_eleven_points():
    P = [[float(i), 0.0, 1.0] for i in range(11)]
    figure = figures.point_onto_plane(P, (0, 0, 1, 0))
    try:
        assert "P(11)" in figure.items and "P(11)1" in figure.items and "P(1)1" in figure.items
    finally:
        figure.close()


def test_dashes_are_bounded_in_a_tiny_figure():
    figure = figures.new_figure(1e-6)
    try:
        item = figures.add_segment(figure, [0, 0, 0], [1, 0, 0], name="long", dashed=True)
        assert item.mesh.n_points <= 2 * figures.primitives.MAX_DASHES
    finally:
        figure.close()


def test_render_states_its_size_limit_instead_of_running_out_of_memory():
    with pytest.raises(ValueError, match="larger than the limit of 16,777,216 pixels"):
        rt.render(rt.lecture_scene(), 10000, 10000)


# --------------------------------------------------------------------------------------
# The layers: no module reaches into another's private names; the off-screen window
# --------------------------------------------------------------------------------------

SOURCES = sorted([*ROOT.glob("course/**/*.py"), *ROOT.glob("tests/*.py"), *ROOT.glob("scripts/*.py"),
                  *ROOT.glob("benchmarks/*.py"), ROOT / "conftest.py"])


def _own_package(path: Path) -> str | None:
    """``course.checks`` for a module in course/checks/ (any folder of course/), else None."""
    try:
        parts = path.resolve().relative_to(ROOT).parts
    except ValueError:
        return None
    return f"course.{parts[1]}" if len(parts) > 2 and parts[0] == "course" else None


def _private_reaches(path: Path) -> list[str]:
    """``from course.X import _name`` and ``X._name`` for a module X of the package.

    The modules of one folder of the package share their private names (the exercise
    sets of course/checks/ use the engine's ``_judge``); no other module may reach them.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    own_package = _own_package(path)
    modules: set[str] = set()
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("course"):
            if own_package is not None and (node.module + ".").startswith(own_package + "."):
                continue
            for alias in node.names:
                if alias.name.startswith("_") and not alias.name.startswith("__"):
                    found.append(f"{path.name}:{node.lineno}: from {node.module} import {alias.name}")
                modules.add(alias.asname or alias.name)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("course"):
                    modules.add(alias.asname or alias.name.split(".")[0])
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            base = node.value
            dotted = []
            while isinstance(base, ast.Attribute):
                dotted.append(base.attr)
                base = base.value
            if isinstance(base, ast.Name) and base.id in modules:
                found.append(f"{path.name}:{node.lineno}: {base.id}.{'.'.join(reversed(dotted + [node.attr]))}")
    return found


def test_no_module_reaches_into_another_modules_private_names():
    found = [reach for path in SOURCES for reach in _private_reaches(path)]
    assert found == []


def test_the_private_name_check_can_fail(tmp_path):
    sample = tmp_path / "sample.py"
    sample.write_text("from course.numeric import _as_points\nfrom course import figures\n"
                      "figures._LABEL_FONT\nfrom course.checks.engine import _judge\n", encoding="utf-8")
    assert len(_private_reaches(sample)) == 3


def test_the_layer_contract_holds():
    """import-linter checks the layers of pyproject.toml's [tool.importlinter] contracts."""
    code = ("import sys; from importlinter.cli import lint_imports; "
            f"sys.exit(lint_imports({str(ROOT / 'pyproject.toml')!r}, no_cache=True, no_logo=True))")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.parametrize("platform, environ, expected", [
    ("linux", {}, "vtkEGLRenderWindow"),
    ("linux", {"DISPLAY": ":0"}, None),
    ("linux", {"WAYLAND_DISPLAY": "wayland-0"}, None),
    ("linux", {"DISPLAY": ""}, "vtkEGLRenderWindow"),
    ("darwin", {}, None),
    ("win32", {}, None),
], ids=["linux-headless", "linux-X", "linux-wayland", "linux-empty-DISPLAY", "macos", "windows"])
def test_the_egl_window_is_chosen_only_on_headless_linux(platform, environ, expected):
    assert offscreen_window(platform, environ) == expected
    chosen = dict(environ)
    assert select_offscreen_window(platform, chosen) == expected
    assert chosen.get(WINDOW_VARIABLE) == expected


def test_the_egl_window_follows_the_running_platform(monkeypatch):
    monkeypatch.setattr(sys, "platform", "darwin")
    monkeypatch.delenv("DISPLAY", raising=False)
    assert offscreen_window() is None
    monkeypatch.setattr(sys, "platform", "linux")
    assert offscreen_window() == "vtkEGLRenderWindow"
    monkeypatch.setenv("DISPLAY", ":1")
    assert offscreen_window() is None


def test_a_window_chosen_by_the_user_is_kept():
    environ = {WINDOW_VARIABLE: "vtkOSOpenGLRenderWindow"}
    assert select_offscreen_window("linux", environ) == "vtkOSOpenGLRenderWindow"


def test_the_egl_guard_has_one_home():
    guarded = [path.name for path in SOURCES
               if "vtkEGLRenderWindow" in path.read_text(encoding="utf-8")
               and path.name not in ("_display.py", "test_validate.py")]
    assert guarded == []
