"""Tests of course.interactive: the slider explorers.

Expected numbers come from geometry worked out by hand (a plane z = const, similar
triangles, a ray through the centre, a ray at the tangent angle), not from
course.numeric, which the explorers call.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from course import interactive

PIL = pytest.importorskip("PIL.Image")


@pytest.fixture
def point_explorer():
    explorer = interactive.explore_point_onto_plane(backend="static")
    yield explorer
    explorer.close()


@pytest.fixture
def perspective_explorer():
    explorer = interactive.explore_perspective(backend="static")
    yield explorer
    explorer.close()


@pytest.fixture
def sphere_explorer():
    explorer = interactive.explore_ray_sphere(backend="static")
    yield explorer
    explorer.close()


def _centre(explorer, part: str) -> np.ndarray:
    """Where a marker is drawn: the mean of its sphere's points."""
    return np.asarray(explorer.parts[part].mesh.points).mean(axis=0)


def _picture(explorer) -> np.ndarray:
    return np.asarray(PIL.open(io.BytesIO(explorer.view.value)).convert("RGB"))


# --------------------------------------------------------------------------------------
# A point onto a plane
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("x, y, z, offset", [(1.0, 2.0, 2.5, 0.0), (-2.0, 0.5, -1.5, 1.0),
                                             (0.0, 0.0, 0.5, 0.5)],
                         ids=["above", "below", "on-plane"])
def test_flat_plane_distance_is_height_difference(point_explorer, x, y, z, offset):
    # tilt 0: the plane is z = offset, so a = |z − offset| and P₁ = (x, y, offset).
    numbers = point_explorer.set(x=x, y=y, z=z, tilt=0.0, turn=37.0, offset=offset)
    assert numbers["a"] == pytest.approx(abs(z - offset), abs=1e-12)
    np.testing.assert_allclose(numbers["P1"], [x, y, offset], atol=1e-12)


def test_tilted_plane_foot_lies_on_plane_below_P(point_explorer):
    numbers = point_explorer.set(x=1.5, y=-2.0, z=2.0, tilt=60.0, turn=-45.0, offset=0.5)
    normal = np.array([numbers["A"], numbers["B"], numbers["C"]])
    P = np.array([1.5, -2.0, 2.0])
    P1 = numbers["P1"]
    assert normal @ P1 + numbers["D"] == pytest.approx(0.0, abs=1e-12)
    # P − P₁ is along the normal and as long as a.
    assert np.linalg.norm(np.cross(P - P1, normal)) == pytest.approx(0.0, abs=1e-12)
    assert np.linalg.norm(P - P1) == pytest.approx(numbers["a"], rel=1e-12)
    # tilt 60° from +z: the normal's z component is cos 60° = 1/2.
    assert numbers["C"] == pytest.approx(0.5, abs=1e-12)


def test_markers_move_to_P_and_its_foot(point_explorer):
    point_explorer.set(x=-1.0, y=1.0, z=2.0, tilt=0.0, offset=-0.5)
    np.testing.assert_allclose(_centre(point_explorer, "P"), [-1.0, 1.0, 2.0], atol=1e-6)
    np.testing.assert_allclose(_centre(point_explorer, "P1"), [-1.0, 1.0, -0.5], atol=1e-6)
    np.testing.assert_allclose(point_explorer.parts["ray"].mesh.points,
                               [[-1.0, 1.0, 2.0], [-1.0, 1.0, -0.5]], atol=1e-12)


def test_update_moves_actors_in_place(point_explorer):
    actors_before = dict(point_explorer.plotter.renderer.actors)
    meshes_before = {name: part.mesh for name, part in point_explorer.parts.items()}
    P_before = _centre(point_explorer, "P")
    picture_before = _picture(point_explorer)
    point_explorer.sliders["z"].value = -2.0  # as a dragged slider does
    actors_after = point_explorer.plotter.renderer.actors
    assert actors_after.keys() == actors_before.keys()
    for name, actor in actors_after.items():
        assert actor is actors_before[name]
    for name, part in point_explorer.parts.items():
        assert part.mesh is meshes_before[name]
    np.testing.assert_allclose(_centre(point_explorer, "P") - P_before,
                               [0.0, 0.0, -2.0 - P_before[2]], atol=1e-6)
    picture_after = _picture(point_explorer)
    assert picture_after.shape == (*reversed(interactive.WINDOW_SIZE), 3)
    assert np.any(picture_after != picture_before)


def test_slider_move_updates_readout(point_explorer):
    point_explorer.set(tilt=0.0, offset=0.0, z=1.0)
    point_explorer.sliders["z"].value = 2.75
    assert point_explorer.numbers["a"] == pytest.approx(2.75)
    assert "2.750" in point_explorer.readout.value


# --------------------------------------------------------------------------------------
# Perspective
# --------------------------------------------------------------------------------------


def test_perspective_similar_triangles(perspective_explorer):
    # Camera (0, 0, 4), screen z = 0, P = (0.5, 0, −2): the screen is 4 of the 6 units
    # from the camera to P, so P₁ = camera + (4/6)(P − camera) = (1/3, 0, 0).
    numbers = perspective_explorer.set(camera_x=0.0, camera_y=0.0, camera_z=4.0, l=0.0)
    np.testing.assert_allclose(numbers["P1"], [1 / 3, 0.0, 0.0], atol=1e-12)
    assert numbers["a"] == pytest.approx(math.hypot(1 / 3, 4.0), rel=1e-12)
    assert numbers["t"] == pytest.approx(0.0, abs=1e-12)


def test_perspective_image_length_of_a_segment(perspective_explorer):
    # û = (1, 0.5, −1)/1.5 and l = 3: Q = P + (2, 1, −2) = (2.5, 1, −4). From the
    # camera (0, 0, 4) the screen is 4 of the 8 units down to Q: Q₁ = (1.25, 0.5, 0).
    numbers = perspective_explorer.set(camera_x=0.0, camera_y=0.0, camera_z=4.0, l=3.0)
    np.testing.assert_allclose(numbers["Q1"], [1.25, 0.5, 0.0], atol=1e-12)
    expected_t = math.hypot(1.25 - 1 / 3, 0.5)
    assert numbers["t"] == pytest.approx(expected_t, rel=1e-12)
    # Every line along û runs towards the point where camera + s·û meets z = 0:
    # 4 − s/1.5 = 0, so s = 6 and V = (0, 0, 4) + 6·(2/3, 1/3, −2/3) = (4, 2, 0).
    np.testing.assert_allclose(numbers["V"], [4.0, 2.0, 0.0], atol=1e-12)


def test_perspective_segment_behind_camera_is_explained():
    explorer = interactive.explore_perspective(u=(0.0, 0.0, 1.0), l=0.5, camera=(0, 0, 1),
                                               backend="static")
    try:
        numbers = explorer.set(l=4.0)  # Q = (0.5, 0, 2) is above the camera at z = 1
        assert math.isnan(numbers["t"])
        assert "camera" in numbers["message"]
        assert "camera" in explorer.readout.value
        numbers = explorer.set(l=1.0)
        assert numbers["message"] == ""
        assert not math.isnan(numbers["t"])
    finally:
        explorer.close()


# --------------------------------------------------------------------------------------
# A ray and a sphere
# --------------------------------------------------------------------------------------


def test_ray_through_centre(sphere_explorer):
    # Aimed straight at the centre from distance d: t = d ∓ r and b² − 4ac = 4r².
    numbers = sphere_explorer.set(aim_right=0.0, aim_up=0.0, distance=6.0, r=1.5)
    assert numbers["case"] == "two"
    assert numbers["t1"] == pytest.approx(4.5, rel=1e-12)
    assert numbers["t2"] == pytest.approx(7.5, rel=1e-12)
    assert numbers["discriminant"] == pytest.approx(4 * 1.5**2, rel=1e-12)


@pytest.mark.parametrize("direction", ["aim_right", "aim_up"])
def test_tangent_angle_and_beyond(sphere_explorer, direction):
    # sin(angle) = r / d at the tangent: r = 1.5, d = 6 gives asin(1/4).
    tangent_degrees = math.degrees(math.asin(1.5 / 6.0))
    aims = {"aim_right": 0.0, "aim_up": 0.0, direction: tangent_degrees}
    numbers = sphere_explorer.set(distance=6.0, r=1.5, **aims)
    assert numbers["case"] == "tangent"
    # The grazing point is where the ray is closest to the centre: t = d·cos(angle).
    assert numbers["t1"] == pytest.approx(6.0 * math.cos(math.radians(tangent_degrees)))
    numbers = sphere_explorer.set(**{direction: tangent_degrees + 1.0})
    assert numbers["case"] == "none"
    assert numbers["discriminant"] < 0
    numbers = sphere_explorer.set(**{direction: tangent_degrees - 1.0})
    assert numbers["case"] == "two"


def test_hit_markers_hide_on_a_miss(sphere_explorer):
    sphere_explorer.set(aim_up=0.0, aim_right=0.0, distance=6.0, r=1.5)
    # The eye is at (0, −6, 0) looking at the centre: P1 is on the near side, P2 far.
    np.testing.assert_allclose(_centre(sphere_explorer, "P1"), [0.0, -1.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(_centre(sphere_explorer, "P2"), [0.0, 1.5, 0.0], atol=1e-6)
    assert sphere_explorer.parts["P1"].actor.GetVisibility()
    sphere_explorer.set(aim_up=30.0)
    assert not sphere_explorer.parts["P1"].actor.GetVisibility()
    assert not sphere_explorer.parts["P2"].actor.GetVisibility()


def test_radius_slider_resizes_sphere(sphere_explorer):
    sphere_explorer.set(r=2.5)
    surface = sphere_explorer.parts["sphere"].mesh
    distances = np.linalg.norm(np.asarray(surface.points), axis=1)
    np.testing.assert_allclose(distances, 2.5, rtol=1e-6)


# --------------------------------------------------------------------------------------
# The explorer's API and the backend choice
# --------------------------------------------------------------------------------------


def test_set_rejects_unknown_slider(point_explorer):
    with pytest.raises(ValueError, match="no slider 'w'"):
        point_explorer.set(w=1.0)


def test_set_rejects_value_outside_range(point_explorer):
    with pytest.raises(ValueError, match="outside its slider's range"):
        point_explorer.set(tilt=95.0)


def test_eye_inside_sphere_rejected():
    with pytest.raises(ValueError, match="outside the sphere"):
        interactive.explore_ray_sphere(E=(0.0, 0.5, 0.0), r=1.0)


def test_notebook_display_is_a_widget_with_stable_text(point_explorer):
    bundle = point_explorer._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert bundle["text/plain"] == "<A point onto a plane: sliders x, y, z, tilt, turn, offset>"


@pytest.mark.parametrize("value, expected", [("static", "static"), ("html", "static"),
                                             ("trame", "trame"), (" Client ", "client")])
def test_backend_by_name(value, expected):
    assert interactive.backend(value) == expected


@pytest.fixture
def restore_figure_backend():
    import pyvista as pv

    before = pv.global_theme.jupyter_backend
    yield
    pv.set_jupyter_backend(before)


@pytest.mark.usefixtures("restore_figure_backend")
def test_explorers_follow_the_figures_switch():
    from course import figures

    figures.use_backend("trame")
    assert interactive.backend() == "trame"
    figures.use_backend("static")
    assert interactive.backend() == "static"


def test_unknown_backend_named():
    with pytest.raises(ValueError, match="unknown figure backend 'matplotlib'"):
        interactive.backend("matplotlib")


def test_live_view_can_be_switched_off(monkeypatch):
    # With LIVE_EXPLORERS off a live backend falls back to the static picture.
    monkeypatch.setattr(interactive, "LIVE_EXPLORERS", False)
    explorer = interactive.explore_point_onto_plane(backend="trame")
    try:
        assert explorer.backend == "static"
        assert explorer.view.value[:8] == b"\x89PNG\r\n\x1a\n"
    finally:
        explorer.close()


def test_slider_moves_from_another_thread_run_on_the_explorer_thread():
    # As JupyterLab does: the widget message arrives on a kernel subshell thread.
    import asyncio
    import threading

    async def scenario():
        explorer = interactive.explore_ray_sphere(backend="static")
        rendered_on = []
        explorer.view.observe(lambda change: rendered_on.append(threading.current_thread()),
                              names="value")
        mover = threading.Thread(target=lambda: setattr(explorer.sliders["aim_up"], "value",
                                                         20.0))
        mover.start()
        mover.join()
        for _ in range(100):  # let the loop run the handed-over update
            if rendered_on:
                break
            await asyncio.sleep(0.01)
        explorer.close()
        return rendered_on

    rendered_on = asyncio.run(scenario())
    assert rendered_on == [threading.main_thread()]


def test_browser_echo_of_a_value_set_replaced_does_not_move_the_slider_back(point_explorer):
    """After Run All the browser sends the value it drew (rounded to its step grid) after
    set() has moved the slider on: that old value must not win."""
    point_explorer.set(x=1.0, y=0.5, z=2.0, tilt=0.0, offset=0.0)  # P = (1, 0.5, 2) over z = 0
    point_explorer.set(z=2.5)
    # What the browser's slider computes for 2.0 on its grid of 0.05 from −3.
    point_explorer.sliders["z"].value = 2.000000000000001
    assert point_explorer.sliders["z"].value == 2.5
    assert point_explorer.numbers["a"] == pytest.approx(2.5)
    # A real move afterwards counts.
    point_explorer.sliders["z"].value = 2.45
    assert point_explorer.numbers["a"] == pytest.approx(2.45)
    # And once the browser has caught up, a return to the old value is a real move too.
    point_explorer.sliders["z"].value = 2.0
    assert point_explorer.numbers["a"] == pytest.approx(2.0)


def test_explorer_controls_wrap_under_the_figure_when_narrow(point_explorer):
    """Figure and controls share a wrapping row; the controls never shrink below their
    numbers' width (the browser test measures it at 1280×720)."""
    _, row = point_explorer.widget.children
    assert row.layout.flex_flow == "row wrap"
    view, controls = row.children
    assert view is point_explorer.view
    assert controls.layout.flex.startswith("0 0")


def test_the_figure_takes_the_width_the_controls_leave(point_explorer):
    """The figure grows beside the controls between a minimum and its own width, and
    keeps its shape (the browser test measures the whole explorer at 1280×720)."""
    layout = point_explorer.view.layout
    assert layout.flex.startswith("1 1")
    assert layout.min_width == interactive.FIGURE_MIN_WIDTH
    assert str(interactive.WINDOW_SIZE[0]) in layout.max_width
    assert layout.height == "auto"


@pytest.mark.parametrize("number", [-0.0, -1e-12, -0.0004])
def test_no_negative_zero_in_the_numbers(number):
    # Each rounds to zero at three decimals: a reader sees "0.000", not "-0.000".
    assert interactive.format_number(number) == "0.000"
    assert interactive.format_number([number, 1.0, number]) == "(0.000, 1.000, 0.000)"
    assert interactive.format_number(-0.0005001) == "-0.001"  # a real negative stays


def test_a_flat_plane_through_the_origin_shows_D_as_zero(point_explorer):
    # tilt 0 and offset 0: the plane z = 0, D = −offset = −0.0 in floating point.
    point_explorer.set(tilt=0.0, offset=0.0)
    assert math.copysign(1.0, point_explorer.numbers["D"]) == -1.0  # the value is −0.0
    assert "-0.000" not in point_explorer.readout.value
    assert "<code>0.000</code>" in point_explorer.readout.value
