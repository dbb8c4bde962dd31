"""Tests of course.figures: what each scene shows, and how it looks.

Two kinds of test:

* Content: the points, rays and patches a scene records in ``figure.items`` are
  checked against geometry derived here independently (textbook values in exact
  fractions, and properties such as "P₁ lies on the plane and P₁ − P is parallel to
  n"), so that a wrong picture fails even when it looks plausible.
* Pictures: every scene is rendered off-screen at the fixed window size and compared
  with ``tests/reference_images/<scene>.png`` by :func:`pyvista.compare_images`
  (VTK's image difference: the per-pixel colour error above VTK's noise threshold,
  averaged over the image). Two renders on one machine give identical PNGs (error 0);
  moving one point of a scene by 2 % of its size gives about 1000. The threshold,
  :data:`IMAGE_ERROR_THRESHOLD` = 150, leaves room for another Mesa version's rounding
  of edges and text, and catches any change a reader would see.

A missing reference image fails. To (re)create the references after an intended
change of a scene, run::

    COURSE_REGENERATE_FIGURES=1 python -m pytest tests/test_figures.py

and look at every PNG in ``tests/reference_images/`` before committing them.
"""

from __future__ import annotations

import os
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

from course import figures, numeric

REFERENCE_DIR = Path(__file__).parent / "reference_images"
REGENERATE = os.environ.get("COURSE_REGENERATE_FIGURES") == "1"
IMAGE_ERROR_THRESHOLD = 150.0
# Geometry in these scenes is of size ~1–10; float64 rounding stays far below this.
CLOSE = 1e-9

# Fixed inputs of every scene, by the name of its reference image.
SCENES = {
    "point_onto_plane": lambda: figures.point_onto_plane([4.0, 5.0, 6.0], (1, 2, 2, -6)),
    "point_onto_plane_two_sides": lambda: figures.point_onto_plane(
        [[1.0, 0.5, 2.0], [-1.0, 1.5, -1.5]], (0, 0, 1, 0)),
    "segment_onto_plane": lambda: figures.segment_onto_plane(
        [0.0, 0.0, 2.0], [3.0, 0.0, 4.0], 5.0, (0, 0, 1, 0)),
    "perspective_segment": lambda: figures.perspective(
        [1.0, 0.5, 4.0], [1.0, 0.0, 0.0], 2.0, [0.0, 0.0, 0.0], (0, 0, 1, -1)),
    "perspective_point": lambda: figures.perspective(
        [1.0, 0.5, 4.0], None, None, [0.0, 0.0, 0.0], (0, 0, 1, -1)),
    "camera_screen_rays": lambda: figures.camera_screen_rays(
        [0.0, 0.0, 0.0], (0, 0, 1, -1),
        [[x, y, 1.0] for y in (-0.25, 0.0, 0.25) for x in (-0.3, 0.0, 0.3)],
        spheres=[([0.0, 0.0, 4.0], 1.0)], planes=[(0, 1, 0, 1.2)]),
    "sphere": lambda: figures.sphere([1.0, 2.0, 3.0], 2.0),
    "sphere_basis": lambda: figures.sphere_basis([0.0, 0.0, 0.0], 1.0, 0.9, 0.7),
    "ray_sphere": lambda: figures.ray_sphere([0.0, 0.0, -5.0], [0.0, 0.0, 1.0],
                                             [0.0, 0.0, 0.0], 1.0),
    "ray_sphere_cases": lambda: figures.ray_sphere(
        [0.0, -4.0, 0.0],
        [[0.0, 1.0, 0.1], [0.0, 15 ** 0.5, 1.0], [0.0, 1.0, 0.6]],
        [0.0, 0.0, 0.0], 1.0),
    "ray_sphere_distance": lambda: figures.ray_sphere_distance(
        [0.6, 0.0, -2.5], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0], 1.0),
}


@pytest.fixture(scope="module")
def scene():
    """Build each scene once per module (rendering is the slow part); close them after."""
    built: dict[str, figures.CourseFigure] = {}

    def get(name: str) -> figures.CourseFigure:
        if name not in built:
            built[name] = SCENES[name]()
        return built[name]

    yield get
    for figure in built.values():
        figure.close()


def point(figure, name):
    item = figure.items[name]
    assert item.kind == "point"
    return item.geometry


def on_plane(X, plane):
    A, B, C, D = plane
    return abs(A * X[0] + B * X[1] + C * X[2] + D) / np.linalg.norm([A, B, C]) < CLOSE


def parallel(a, b):
    return np.linalg.norm(np.cross(a, b)) < CLOSE * max(1.0, np.linalg.norm(a) * np.linalg.norm(b))


# --------------------------------------------------------------------------------------
# Pictures
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(SCENES))
def test_scene_matches_reference_image(scene, name, tmp_path):
    reference = REFERENCE_DIR / f"{name}.png"
    if REGENERATE:
        REFERENCE_DIR.mkdir(exist_ok=True)
        scene(name).screenshot(str(reference))
        return
    assert reference.is_file(), (
        f"no reference image {reference.name}; create it with COURSE_REGENERATE_FIGURES=1 "
        "(see the module docstring) and look at it before committing"
    )
    image = scene(name).screenshot(str(tmp_path / f"{name}.png"), return_img=True)
    assert image.shape[:2] == (figures.STYLE.window_size[1], figures.STYLE.window_size[0])
    error = pv.compare_images(str(tmp_path / f"{name}.png"), str(reference))
    assert error < IMAGE_ERROR_THRESHOLD, f"{name}: image error {error:.0f} vs the reference"


@pytest.mark.parametrize("name", list(SCENES))
def test_no_label_is_cut_off(scene, name):
    boxes = scene(name).label_boxes()
    assert boxes, "every scene labels something"
    for text, (x0, x1, y0, y1) in boxes:
        assert -1 <= x0 < x1 <= 1 and -1 <= y0 < y1 <= 1, f"label {text!r} leaves the picture"


@pytest.mark.parametrize("name", list(SCENES))
def test_window_size_and_background_are_fixed(scene, name):
    figure = scene(name)
    assert tuple(figure.window_size) == figures.STYLE.window_size
    assert figure.background_color == pv.Color(figures.PALETTE.background)


# --------------------------------------------------------------------------------------
# Projection of a point onto a plane
# --------------------------------------------------------------------------------------


def test_point_onto_plane_shows_the_foot_of_the_perpendicular(scene):
    figure = scene("point_onto_plane")
    # Textbook: P = (4, 5, 6), plane x + 2y + 2z − 6 = 0: n·P + D = 20, n·n = 9, so
    # P₁ = P − (20/9)(1, 2, 2), in exact fractions.
    expected = [Fraction(4) - Fraction(20, 9), Fraction(5) - Fraction(40, 9),
                Fraction(6) - Fraction(40, 9)]
    P1 = point(figure, "P1")
    np.testing.assert_allclose(P1, [float(c) for c in expected], atol=CLOSE)
    assert on_plane(P1, (1, 2, 2, -6))
    assert figure.items["P1"].label == "P₁"
    assert figure.items["P1"].role == "projected"


def test_point_onto_plane_foot_is_numerics_p1(scene):
    figure = scene("point_onto_plane")
    np.testing.assert_array_equal(
        point(figure, "P1"), numeric.project_point_onto_plane([4.0, 5.0, 6.0], (1, 2, 2, -6)))


def test_perpendicular_ray_runs_from_p_along_the_normal_to_p1(scene):
    figure = scene("point_onto_plane")
    P, P1 = point(figure, "P"), point(figure, "P1")
    start, end = figure.items["ray P"].geometry
    np.testing.assert_allclose(start, P, atol=CLOSE)
    np.testing.assert_allclose(end, P1, atol=CLOSE)
    assert parallel(P1 - P, [1, 2, 2])
    arrow_start, arrow_tip = figure.items["v P"].geometry
    np.testing.assert_allclose(arrow_start, P, atol=CLOSE)
    assert (arrow_tip - arrow_start) @ (P1 - P) > 0, "v̂ points from P towards the plane"


def test_normal_arrow_stands_on_the_plane_along_n(scene):
    figure = scene("point_onto_plane")
    foot, tip = figure.items["n"].geometry
    assert on_plane(foot, (1, 2, 2, -6))
    assert parallel(tip - foot, [1, 2, 2]) and (tip - foot) @ [1, 2, 2] > 0


def test_sign_rule_flips_v_for_points_on_either_side(scene):
    figure = scene("point_onto_plane_two_sides")
    above = figure.items["v P"].geometry
    below = figure.items["v P'"].geometry
    direction_above = above[1] - above[0]
    direction_below = below[1] - below[0]
    assert direction_above[2] < 0 < direction_below[2]
    assert parallel(direction_above, direction_below)
    # Textbook: the feet on z = 0 keep x and y.
    np.testing.assert_allclose(point(figure, "P1"), [1.0, 0.5, 0.0], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "P'1"), [-1.0, 1.5, 0.0], atol=CLOSE)
    assert figure.items["P'1"].label == "P′₁"


def test_plane_patch_points_satisfy_the_plane_equation():
    plane = (1.0, -2.0, 0.5, 3.0)
    patch = figures.plane_patch(plane, center=[4.0, 1.0, -2.0], size=3.0)
    assert patch.n_points == 4 and patch.n_cells == 1
    for corner in patch.points:
        assert on_plane(np.asarray(corner, dtype=float), plane)
    corners = np.asarray(patch.points, dtype=float)
    sides = np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1)
    np.testing.assert_allclose(sides, 3.0, rtol=1e-6)  # a square of side 3 (float32 points)
    centre = corners.mean(axis=0)
    assert parallel(centre - np.array([4.0, 1.0, -2.0]), plane[:3]), (
        "the patch is centred at the projection of its center")


def test_plane_patch_without_center_is_centred_nearest_the_origin():
    patch = figures.plane_patch((0, 0, 2, -4), size=2.0)
    np.testing.assert_allclose(np.asarray(patch.points).mean(axis=0), [0, 0, 2], atol=1e-6)


def test_plane_in_scene_lies_on_the_plane(scene):
    figure = scene("point_onto_plane")
    for corner in figure.items["plane"].geometry:
        assert on_plane(corner, (1, 2, 2, -6))


# --------------------------------------------------------------------------------------
# Projection of a segment onto a plane
# --------------------------------------------------------------------------------------


def test_segment_onto_plane_shows_t_of_the_textbook(scene):
    figure = scene("segment_onto_plane")
    # û = (3, 0, 4)/5, l = 5: Q = P + (3, 0, 4); onto z = 0 the image has length
    # t = l·√(1 − (û·n̂)²) = 5·√(1 − 16/25) = 3.
    np.testing.assert_allclose(point(figure, "Q"), [3.0, 0.0, 6.0], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "P1"), [0.0, 0.0, 0.0], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "Q1"), [3.0, 0.0, 0.0], atol=CLOSE)
    P1Q1 = figure.items["P1Q1"]
    assert P1Q1.label == "t"
    assert np.linalg.norm(P1Q1.geometry[1] - P1Q1.geometry[0]) == pytest.approx(3.0)
    assert figure.items["PQ"].label == "l"


def test_segment_rays_are_perpendicular_to_the_plane(scene):
    figure = scene("segment_onto_plane")
    for key in ("P", "Q"):
        start, end = figure.items[f"ray {key}"].geometry
        np.testing.assert_allclose(start, point(figure, key), atol=CLOSE)
        np.testing.assert_allclose(end, point(figure, key + "1"), atol=CLOSE)
        assert parallel(end - start, [0, 0, 1])
    u_start, u_tip = figure.items["u"].geometry
    assert parallel(u_tip - u_start, [3, 0, 4]) and (u_tip - u_start) @ [3, 0, 4] > 0


# --------------------------------------------------------------------------------------
# Perspective projection
# --------------------------------------------------------------------------------------


def test_perspective_images_of_the_textbook(scene):
    figure = scene("perspective_segment")
    # Camera at the origin, screen z = 1: X₁ = X / X_z. P = (1, 1/2, 4), Q = (3, 1/2, 4).
    np.testing.assert_allclose(point(figure, "P1"), [0.25, 0.125, 1.0], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "Q1"), [0.75, 0.125, 1.0], atol=CLOSE)
    P1Q1 = figure.items["P1Q1"].geometry
    assert np.linalg.norm(P1Q1[1] - P1Q1[0]) == pytest.approx(0.5)


def test_ray_through_p_passes_through_p1(scene):
    figure = scene("perspective_segment")
    camera = figure.items["camera"].geometry
    np.testing.assert_allclose(camera, [0, 0, 0])
    for key in ("P", "Q"):
        start, end = figure.items[f"ray {key}"].geometry
        np.testing.assert_allclose(start, camera, atol=CLOSE)
        for X in (point(figure, key), point(figure, key + "1")):
            along = X - start
            assert parallel(along, end - start) and along @ (end - start) > 0
            assert np.linalg.norm(along) <= np.linalg.norm(end - start) + CLOSE


def test_screen_rectangle_lies_on_the_screen_and_holds_the_images(scene):
    for name in ("perspective_segment", "perspective_point", "camera_screen_rays"):
        figure = scene(name)
        corners = figure.items["screen"].geometry
        assert corners.shape == (4, 3)
        for corner in corners:
            assert on_plane(corner, (0, 0, 1, -1))
        images = [item.geometry for key, item in figure.items.items()
                  if item.kind == "point" and (key in ("P1", "Q1") or key.startswith("pixel"))]
        assert images
        low, high = corners[:, :2].min(axis=0), corners[:, :2].max(axis=0)
        for image in images:
            assert np.all(low < image[:2]) and np.all(image[:2] < high)


def test_perspective_without_segment_shows_only_p(scene):
    figure = scene("perspective_point")
    assert {"P", "P1", "ray P", "v"} <= set(figure.items)
    assert not {"Q", "Q1", "PQ", "P1Q1", "w"} & set(figure.items)


def test_camera_screen_rays_stop_at_what_they_hit(scene):
    figure = scene("camera_screen_rays")
    hits = {key: item.geometry for key, item in figure.items.items() if key.startswith("hit")}
    # Which rays hit, derived here: the line s·d meets the sphere when the centre is
    # within r of it (|c × d|/|d| ≤ r), and the floor y = −1.2 when d_y < 0.
    expected = set()
    for key, item in figure.items.items():
        if key.startswith("pixel"):
            d = item.geometry
            near_sphere = np.linalg.norm(np.cross([0, 0, 4], d)) / np.linalg.norm(d) <= 1.0
            if near_sphere or d[1] < 0:
                expected.add(f"hit {key.split()[1]}")
    assert set(hits) == expected and len(expected) >= 5
    for key, X in hits.items():
        on_sphere = abs(np.linalg.norm(X - [0, 0, 4]) - 1.0) < 1e-9
        on_floor = abs(X[1] + 1.2) < 1e-9
        assert on_sphere or on_floor, key
    # The central pixel's ray runs along z into the sphere's front at z = 3.
    centre_key = next(key for key, item in figure.items.items()
                      if key.startswith("pixel") and np.allclose(item.geometry, [0, 0, 1]))
    index = centre_key.split()[1]
    np.testing.assert_allclose(hits[f"hit {index}"], [0, 0, 3], atol=CLOSE)


# --------------------------------------------------------------------------------------
# Spheres
# --------------------------------------------------------------------------------------


def test_sphere_scene_shows_centre_and_radius(scene):
    figure = scene("sphere")
    np.testing.assert_allclose(point(figure, "centre"), [1, 2, 3])
    start, end = figure.items["radius"].geometry
    assert figure.items["radius"].label == "r"
    np.testing.assert_allclose(start, [1, 2, 3])
    assert np.linalg.norm(end - start) == pytest.approx(2.0)
    np.testing.assert_allclose(figure.items["sphere"].geometry, [1, 2, 3, 2])


def test_sphere_basis_frame_at_p(scene):
    figure = scene("sphere_basis")
    theta, phi = 0.9, 0.7
    P = point(figure, "P")
    np.testing.assert_allclose(
        P, [np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], atol=CLOSE)
    frame = {}
    for key in ("u_r", "u_theta", "u_phi"):
        start, tip = figure.items[key].geometry
        np.testing.assert_allclose(start, P, atol=CLOSE)
        frame[key] = (tip - start) / np.linalg.norm(tip - start)
    np.testing.assert_allclose(frame["u_r"], P, atol=CLOSE)  # outward normal of the unit sphere
    gram = np.array([[a @ b for b in frame.values()] for a in frame.values()])
    np.testing.assert_allclose(gram, np.eye(3), atol=CLOSE)
    # Right-handed: û_r × û_θ = û_φ.
    np.testing.assert_allclose(np.cross(frame["u_r"], frame["u_theta"]), frame["u_phi"],
                               atol=CLOSE)
    for corner in figure.items["tangent plane"].geometry:
        assert abs((corner - P) @ frame["u_r"]) < CLOSE


def test_sphere_basis_angles_are_drawn_from_the_axes(scene):
    figure = scene("sphere_basis")
    theta_arc = figure.items["theta"].geometry
    phi_arc = figure.items["phi"].geometry
    z_hat = np.array([0.0, 0.0, 1.0])
    x_hat = np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(theta_arc[0] / np.linalg.norm(theta_arc[0]), z_hat, atol=CLOSE)
    np.testing.assert_allclose(phi_arc[0] / np.linalg.norm(phi_arc[0]), x_hat, atol=CLOSE)
    end = theta_arc[-1] / np.linalg.norm(theta_arc[-1])
    assert np.arccos(end @ z_hat) == pytest.approx(0.9)
    assert np.arctan2(phi_arc[-1][1], phi_arc[-1][0]) == pytest.approx(0.7)


def test_ray_sphere_draws_the_unseen_p2_in_the_unseen_style(scene):
    figure = scene("ray_sphere")
    # Textbook: E = (0, 0, −5) looking along +z at the unit sphere: t = 4 and t = 6,
    # so P1 = (0, 0, −1) and P2 = (0, 0, 1).
    P1, P2 = figure.items["P1"], figure.items["P2"]
    np.testing.assert_allclose(P1.geometry, [0, 0, -1], atol=CLOSE)
    np.testing.assert_allclose(P2.geometry, [0, 0, 1], atol=CLOSE)
    assert P1.role == "P" and P1.label == "P1"
    assert P2.role == "unseen" and "not visible" in P2.label
    start, end = figure.items["ray"].geometry
    np.testing.assert_allclose(end, P1.geometry, atol=CLOSE)  # it stops where the eye sees
    hidden = figure.items["hidden"]
    assert hidden.role == "unseen"
    np.testing.assert_allclose(hidden.geometry, [P1.geometry, P2.geometry], atol=CLOSE)


def test_ray_sphere_tangent_and_miss(scene):
    figure = scene("ray_sphere_cases")
    # Ray a: two hits; ray b grazes the unit sphere (sin α = r/|E| = 1/4); ray c misses.
    assert figure.items["P1a"].role == "P" and figure.items["P2a"].role == "unseen"
    tangent = figure.items["P1b"]
    assert "P2b" not in figure.items and tangent.label == "P1b = P2b"
    assert np.linalg.norm(tangent.geometry) == pytest.approx(1.0)
    # At the point of tangency the radius is perpendicular to the ray from E.
    assert (tangent.geometry - [0, -4, 0]) @ tangent.geometry == pytest.approx(0.0, abs=1e-9)
    assert "P1c" not in figure.items and "P2c" not in figure.items
    start, end = figure.items["ray c"].geometry
    assert np.linalg.norm(end - start) > 4.0, "a missing ray runs on past the sphere"


def test_ray_sphere_from_inside_marks_p1_behind_the_eye():
    figure = figures.ray_sphere([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0], 2.0)
    try:
        assert figure.items["P1"].role == "unseen" and "behind" in figure.items["P1"].label
        np.testing.assert_allclose(figure.items["P1"].geometry, [-2, 0, 0], atol=CLOSE)
        assert figure.items["P2"].role == "P"
        np.testing.assert_allclose(figure.items["P2"].geometry, [2, 0, 0], atol=CLOSE)
    finally:
        figure.close()


# --------------------------------------------------------------------------------------
# Input checks and set-up
# --------------------------------------------------------------------------------------


def test_use_backend_takes_the_environment_default(monkeypatch):
    try:
        monkeypatch.setenv("COURSE_FIGURES_BACKEND", "static")
        assert figures.use_backend() == "static"
        assert pv.global_theme.jupyter_backend == "static"
        monkeypatch.delenv("COURSE_FIGURES_BACKEND")
        assert figures.use_backend() == "static"
    finally:
        figures.use_backend("static")


def test_building_blocks_compose_a_figure():
    figure = figures.new_figure(scale=4.0)
    try:
        figures.add_plane(figure, (0, 0, 1, 0))
        figures.add_point(figure, [1.0, 2.0, 3.0], "P")
        figures.add_arrow(figure, [0, 0, 0], [0, 0, 1], "n̂", role="normal", name="n")
        figures.add_ray(figure, [0, 0, 3], [1, 0, -1], 2.0, "v̂", name="v")
        figures.add_segment(figure, [0, 0, 0], [1, 1, 0], "t", role="projected", name="t")
        with pytest.raises(ValueError, match="already has an item"):
            figures.add_point(figure, [0, 0, 0], "P")
        start, end = figure.items["v"].geometry
        assert np.linalg.norm(end - start) == pytest.approx(2.0)
        image = figure.screenshot(return_img=True)
        assert image.shape == (600, 800, 3)
        assert sorted(text for text, _ in figure.label_boxes()) == sorted(["P", "n̂", "v̂", "t"])
    finally:
        figure.close()


# --------------------------------------------------------------------------------------
# Layouts that reviewers found cluttered: labels apart, glyphs in proportion
# --------------------------------------------------------------------------------------


def screen_points(figure, points):
    """Where world points land in the picture (−1..1 across), by VTK's own projection."""
    figure.frame()
    width, height = figures.STYLE.window_size
    matrix = figure.camera.GetCompositeProjectionTransformMatrix(width / height, -1, 1)
    transform = np.array([[matrix.GetElement(row, column) for column in range(4)]
                          for row in range(4)])
    homogeneous = np.column_stack([np.asarray(points, dtype=float), np.ones(len(points))])
    projected = homogeneous @ transform.T
    return projected[:, :2] / projected[:, 3:4]


def overlapping_labels(figure):
    boxes = figure.label_boxes()
    pairs = []
    for index, (text_a, (ax0, ax1, ay0, ay1)) in enumerate(boxes):
        for text_b, (bx0, bx1, by0, by1) in boxes[index + 1:]:
            if ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1:
                pairs.append((text_a, text_b))
    return pairs


@pytest.fixture
def built():
    """Build one figure in a test and close it afterwards."""
    made = []

    def build(make):
        figure = make()
        made.append(figure)
        return figure

    yield build
    for figure in made:
        figure.close()


def perspective_close_screen():
    # A large scene (PQ 6 long, up to 8.8 from the camera) with the screen only 1.5
    # in front of the camera.
    return figures.perspective([2.0, -1.0, 4.0], [0.0, 0.6, 0.8], 6.0, [0.0, 0.0, 0.0],
                               (0, 0, 1, -1.5))


def test_perspective_arrows_stay_between_camera_and_a_close_screen(built):
    figure = built(perspective_close_screen)
    camera = figure.items["camera"].geometry
    screen_distance = 1.5  # the screen z = 1.5, the camera at the origin
    for key in ("v", "w"):
        start, tip = figure.items[key].geometry
        np.testing.assert_allclose(start, camera, atol=CLOSE)
        assert np.linalg.norm(tip - start) <= 0.5 * screen_distance + CLOSE, key


def convex_hull(points):
    """The corners of the convex hull of 2-D points, counter-clockwise (monotone chain)."""
    ordered = sorted(set(map(tuple, np.round(np.asarray(points, dtype=float), 12))))

    def turn(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def chain(sequence):
        kept = []
        for p in sequence:
            while len(kept) >= 2 and turn(kept[-2], kept[-1], p) <= 0:
                kept.pop()
            kept.append(p)
        return kept[:-1]

    return np.array(chain(ordered) + chain(ordered[::-1]))


def convex_disjoint(a, b):
    """Whether two convex polygons are apart: some edge normal separates them."""
    for polygon in (a, b):
        for edge in np.roll(polygon, -1, axis=0) - polygon:
            normal = np.array([-edge[1], edge[0]])
            if (a @ normal).max() < (b @ normal).min() or (b @ normal).max() < (a @ normal).min():
                return True
    return False


def arrowhead_outline(figure, key):
    """The outline on the screen of the front half of an arrow (its head)."""
    start, tip = figure.items[key].geometry
    points = np.asarray(figure.items[key].mesh.points, dtype=float)
    front = points[(points - start) @ (tip - start) > 0.5 * np.linalg.norm(tip - start) ** 2]
    return convex_hull(screen_points(figure, front))


def test_perspective_arrowheads_near_a_close_screen_are_apart(built):
    figure = built(perspective_close_screen)
    heads = {key: arrowhead_outline(figure, key) for key in ("v", "w")}
    assert convex_disjoint(heads["v"], heads["w"]), "the heads of v̂ and ŵ overlap"
    assert overlapping_labels(figure) == []
    for text, (x0, x1, y0, y1) in figure.label_boxes():
        box = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        for key, head in heads.items():
            assert convex_disjoint(box, head), f"label {text!r} lies on the head of {key}"


def test_w_along_the_view_shows_beyond_the_camera_glyph(built):
    # Q = (0, 0, 4) straight ahead: ŵ runs along the camera's axis, the direction the
    # camera's pyramid points in.
    figure = built(lambda: figures.perspective([1.0, 0.5, 4.0], [-1.0, -0.5, 0.0],
                                               float(np.sqrt(1.25)), [0.0, 0.0, 0.0],
                                               (0, 0, 1, -1)))
    start, tip = figure.items["w"].geometry
    np.testing.assert_allclose((tip - start) / np.linalg.norm(tip - start), [0, 0, 1],
                               atol=CLOSE)
    pyramid = np.asarray(figure.items["camera"].mesh.points, dtype=float)
    pyramid_length = float(np.max(pyramid[:, 2]) - np.min(pyramid[:, 2]))
    assert np.linalg.norm(tip - start) >= 3.0 * pyramid_length
    # And on the screen too: the tip of ŵ lies outside the pyramid's outline.
    tip_on_screen = screen_points(figure, [tip])[0]
    outline = screen_points(figure, pyramid)
    low, high = outline.min(axis=0), outline.max(axis=0)
    assert not np.all((low <= tip_on_screen) & (tip_on_screen <= high))


def test_point_onto_plane_feet_close_together_have_labels_apart(built):
    # Both points above z = 0, their feet 0.1 apart.
    figure = built(lambda: figures.point_onto_plane([[1.0, 0.5, 2.0], [1.1, 0.5, 1.0]],
                                                    (0, 0, 1, 0)))
    np.testing.assert_allclose(point(figure, "P1"), [1.0, 0.5, 0.0], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "P'1"), [1.1, 0.5, 0.0], atol=CLOSE)
    assert overlapping_labels(figure) == []


@pytest.mark.parametrize("length", [0.5, 1.0, 5.0], ids=["l=0.5", "l=1", "l=5"])
def test_segment_label_l_is_clear_of_the_arrow_u(built, length):
    figure = built(lambda: figures.segment_onto_plane([0.0, 0.0, 2.0], [3.0, 0.0, 4.0], length,
                                                      (0, 0, 1, 0)))
    (x0, x1, y0, y1), = [box for text, box in figure.label_boxes() if text == "l"]
    arrow = screen_points(figure, np.asarray(figure.items["u"].mesh.points, dtype=float))
    inside = ((x0 <= arrow[:, 0]) & (arrow[:, 0] <= x1)
              & (y0 <= arrow[:, 1]) & (arrow[:, 1] <= y1))
    assert not inside.any(), "the arrow û reaches into the label l"


def test_camera_screen_rays_draw_the_screen_of_the_given_size(built):
    # The lecture's camera of course.raytrace: E = (0, 1.6, 6), screen z = 5, up +y.
    width, height = 1.6, 0.9
    figure = built(lambda: figures.camera_screen_rays(
        [0.0, 1.6, 6.0], (0, 0, 1, -5), [[0.0, 1.6, 5.0], [0.5, 1.8, 5.0]],
        screen_size=(width, height), screen_up=[0.0, 1.0, 0.0]))
    corners = figure.items["screen"].geometry
    for corner in corners:
        assert on_plane(corner, (0, 0, 1, -5))
    # Centred on the foot (0, 1.6, 5), sides along x and y.
    expected = {(x, y) for x in (-0.8, 0.8) for y in (1.6 - 0.45, 1.6 + 0.45)}
    drawn = {(round(float(c[0]), 12) + 0.0, round(float(c[1]), 12) + 0.0) for c in corners}
    assert drawn == {(round(x, 12) + 0.0, round(y, 12) + 0.0) for x, y in expected}


def test_camera_screen_rays_miss_length(built):
    figure = built(lambda: figures.camera_screen_rays(
        [0.0, 0.0, 0.0], (0, 0, 1, -1), [[0.3, 0.0, 1.0], [0.0, 0.0, 1.0]],
        spheres=[([0.0, 0.0, 4.0], 1.0)], miss_length=7.5))
    lengths = {key: float(np.linalg.norm(item.geometry[1] - item.geometry[0]))
               for key, item in figure.items.items() if key.startswith("ray")}
    # The ray along z hits the sphere's front at distance 3; the one through
    # (0.3, 0, 1) passes the centre at 4·0.3/√1.09 ≈ 1.15 > r, so it misses.
    assert sorted(lengths.values()) == pytest.approx([3.0, 7.5])




def test_sphere_basis_draws_all_three_axes_through_the_centre(scene):
    figure = scene("sphere_basis")
    for name, axis in (("x axis", [1, 0, 0]), ("y axis", [0, 1, 0]), ("z axis", [0, 0, 1])):
        start, end = figure.items[name].geometry
        assert np.allclose(start, 0.0)  # the scene's centre is the origin
        assert parallel(end - start, np.array(axis, dtype=float)) and end @ axis > 1.0


def _relative_luminance(colour: str) -> float:
    """WCAG 2 relative luminance of a #RRGGBB colour (the standard's own formula)."""
    channels = [int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    linear = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in channels]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def _contrast(a: str, b: str) -> float:
    high, low = sorted((_relative_luminance(a), _relative_luminance(b)), reverse=True)
    return (high + 0.05) / (low + 0.05)


def test_labels_of_unseen_points_read_on_white_and_on_the_sphere():
    # The sphere as drawn: its colour at the figures' opacity over the white background.
    sphere = np.array([int(figures.PALETTE.sphere[i:i + 2], 16) for i in (1, 3, 5)])
    alpha = figures.STYLE.sphere_opacity
    over_white = alpha * sphere + (1 - alpha) * 255
    sphere_drawn = "#" + "".join(f"{round(c):02x}" for c in over_white)
    darker_shaded = "#aac7d5"  # the darkest sphere pixel under a label in ray_sphere.png
    for background in ("#ffffff", sphere_drawn, darker_shaded):
        # WCAG AA for text of this size: 4.5:1.
        assert _contrast(figures.PALETTE.unseen_text, background) >= 4.5, background


def test_ray_sphere_distance_draws_the_right_triangle_of_0_6_0_8_and_1(scene):
    """E = (0.6, 0, −2.5) looking along +z at the unit sphere: the line x = 0.6, y = 0
    passes d = 0.6 from the centre; the foot is F = (0.6, 0, 0) and P1 = (0.6, 0, −0.8),
    so the half-chord is 0.8 = √(1 − 0.36) (worked by hand)."""
    figure = scene("ray_sphere_distance")
    np.testing.assert_allclose(point(figure, "F"), [0.6, 0.0, 0.0], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "P1"), [0.6, 0.0, -0.8], atol=CLOSE)
    np.testing.assert_allclose(point(figure, "P2"), [0.6, 0.0, 0.8], atol=CLOSE)
    centre, foot = figure.items["d"].geometry
    assert np.linalg.norm(foot - centre) == pytest.approx(0.6)
    start, end = figure.items["half-chord"].geometry
    assert np.linalg.norm(end - start) == pytest.approx(0.8)


@pytest.mark.parametrize("offset", [0.0, 0.3, 0.99, 1.5, 4.0])
def test_ray_sphere_distance_foot_is_perpendicular_and_pythagoras_holds(offset):
    E, v, centre, r = np.array([offset, 1.0, -4.0]), np.array([0.0, -0.25, 1.0]), np.zeros(3), 1.0
    figure = figures.ray_sphere_distance(E, v, centre, r)
    try:
        foot = point(figure, "F")
        v_hat = v / np.linalg.norm(v)
        assert abs((foot - centre) @ v_hat) < CLOSE  # the perpendicular's foot
        assert parallel(foot - E, v_hat)  # on the ray's line
        d = np.linalg.norm(foot - centre)
        if d <= r:
            P1 = point(figure, "P1")
            assert np.linalg.norm(P1 - foot) ** 2 + d**2 == pytest.approx(r**2)
        else:
            assert "P1" not in figure.items and "half-chord" not in figure.items
    finally:
        figure.close()


def test_dot_product_shadow_is_a_flat_matplotlib_figure():
    figure = figures.dot_product_shadow([2.0, 0.0, 0.0], [1.5, 2.0, 0.0])
    (axes,) = figure.axes
    assert axes.get_title() == "û·v = 1.500"  # û = x̂: the shadow is v's x
    with pytest.raises(ValueError, match="plane z = 0"):
        figures.dot_product_shadow([1.0, 0.0, 0.0], [1.0, 2.0, 3.0])


# --------------------------------------------------------------------------------------
# Which point is which: shapes, descriptions, and the flat plots' looks
# --------------------------------------------------------------------------------------


def test_the_ends_q_and_q1_are_cubes_and_p_p1_balls():
    figure = figures.segment_onto_plane([1.0, 0.5, 2.0], [1.0, 1.0, 1.0], 2.0, (0.0, 0.0, 1.0, 0.0))
    try:
        markers = {name: figure.items[name].marker for name in ("P", "Q", "P1", "Q1")}
        cube = figure.items["Q1"].mesh
    finally:
        figure.close()
    assert markers == {"P": "sphere", "P1": "sphere", "Q": "cube", "Q1": "cube"}
    # A cube: 6 faces, centred on Q₁.
    assert cube.n_cells == 6
    assert np.allclose(cube.center, figure.items["Q1"].geometry)


def test_an_unknown_marker_is_refused():
    figure = figures.new_figure(1.0)
    try:
        with pytest.raises(ValueError, match="marker must be one of sphere, cube"):
            figures.add_point(figure, [0, 0, 0], "P", marker="star")
    finally:
        figure.close()


@pytest.mark.parametrize("plane, expected", [
    ((0.0, 0.0, 1.0, -2.0), "z = 2"),
    ((0.0, 0.0, -3.0, 6.0), "z = 2"),
    ((2.0, 1.0, 2.0, -6.0), "2x + y + 2z − 6 = 0"),
    ((1.0, -1.0, 0.0, 0.0), "x − y = 0"),
])
def test_plane_equation_in_words(plane, expected):
    corners = figures.plane_patch(plane, size=3.0).points
    assert figures.primitives.plane_equation_text(corners) == expected


def test_a_figure_describes_its_points_and_where_they_lie():
    # P = (1, 2, 3) above z = 2: 1 above it, with its foot P₁ = (1, 2, 2) (by hand).
    figure = figures.point_onto_plane([1.0, 2.0, 3.0], (0.0, 0.0, 1.0, -2.0))
    try:
        text = figure.describe()
    finally:
        figure.close()
    assert text.startswith("3D figure: the plane z = 2;")
    assert "P at (1, 2, 3), 1 above the plane" in text
    assert "P₁ at (1, 2, 2), on the plane" in text
    assert "n̂" in text and "v̂" in text
    assert "the line from P to P₁" in text


def test_a_ray_sphere_figure_says_which_hit_is_hidden():
    # E = (0, −5, 0), v̂ = +y, unit sphere at 0: P1 = (0, −1, 0) seen, P2 = (0, 1, 0) not.
    figure = figures.ray_sphere([0.0, -5.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], 1.0)
    try:
        text = figure.describe()
    finally:
        figure.close()
    assert "a sphere of radius 1 centred at (0, 0, 0)" in text
    assert "P1 at (0, −1, 0)" in text
    assert "P2 (not visible) at (0, 1, 0)" in text
    assert "the line from E to P1" in text


def test_show_stores_the_description_as_the_pictures_alt_text(monkeypatch):
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display",
                        lambda picture, metadata=None: shown.append((picture, metadata)))
    figure = figures.point_onto_plane([1.0, 2.0, 3.0], (0.0, 0.0, 1.0, -2.0))
    figure.notebook = True  # as in a Jupyter kernel
    try:
        description = figure.describe()
        assert figure.show(jupyter_backend="static") is None
    finally:
        figure.close()
    (picture, metadata), = shown
    assert picture.size == figures.STYLE.window_size
    assert metadata == {"image/png": {"alt": description}}


def test_line_looks_differ_in_colour_dash_and_marker():
    from course.plot_style import LINE_LOOKS, OKABE_ITO

    for field in ("color", "linestyle", "marker"):
        values = [repr(getattr(look, field)) for look in LINE_LOOKS]
        assert len(set(values)) == len(values), field
    assert all(look.color in OKABE_ITO.values() for look in LINE_LOOKS)
    assert figures.line_look(len(LINE_LOOKS)) == figures.line_look(0)
    with pytest.raises(ValueError, match="index must be 0 or more"):
        figures.line_look(-1)
    with pytest.raises(TypeError, match="whole number"):
        figures.line_look(1.5)


def _protanope(colour: str) -> np.ndarray:
    """How a protanope sees #RRGGBB (Machado, Oliveira & Fernandes 2009, severity 1), 0..1."""
    rgb = np.array([int(colour[index:index + 2], 16) / 255 for index in (1, 3, 5)])
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    matrix = np.array([[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216],
                       [-0.003882, -0.048116, 1.051998]])
    return np.clip(matrix @ linear, 0, 1)


def _lab(linear: np.ndarray) -> np.ndarray:
    """CIE L*a*b* (D65) of linear sRGB, to measure how far apart two colours look (ΔE)."""
    to_xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                       [0.0193, 0.1192, 0.9505]])
    xyz = to_xyz @ linear / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 0.008856, np.cbrt(xyz), 7.787 * xyz + 16 / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def _protanope_difference(first: str, second: str) -> float:
    return float(np.linalg.norm(_lab(_protanope(first)) - _lab(_protanope(second))))


def test_the_first_four_line_colours_stay_apart_under_protanopia():
    """nb02's α = 0°, 30°, 60°, 90°: with matplotlib's default colours two of them merged."""
    colours = [look.color for look in figures.LINE_LOOKS[:4]]
    for first in range(4):
        for second in range(first + 1, 4):
            # ΔE ≥ 20: clearly different colours (ΔE ≈ 2 is just noticeable).
            assert _protanope_difference(colours[first], colours[second]) >= 20, (
                colours[first], colours[second])
    # The default cycle's orange (C1) and green (C2) look alike to a protanope.
    assert _protanope_difference("#FF7F0E", "#2CA02C") < 10


def test_describe_plot_names_titles_axes_and_each_line():
    import matplotlib.pyplot as plt

    figures.use_plot_style()
    figure, (left, right) = plt.subplots(1, 2)
    try:
        for index, alpha in enumerate((60, 90)):
            left.plot([0, 1], [0, np.cos(np.radians(alpha))], **figures.line_look(index).kwargs(),
                      label=f"α = {alpha}°")
        left.set(title="t(l)", xlabel="l", ylabel="t")
        right.plot([0, 1], [1, 0], label="cos α")  # the default cycle: the workbook's looks
        text = figures.describe_plot(figure)
        line = right.get_lines()[0]
    finally:
        plt.close(figure)
    assert text == ("2 plots side by side. Left: “t(l)”: t against l; lines: α = 60° (blue, "
                    "solid, circles); α = 90° (vermillion, dashed, squares). Right: lines: cos α "
                    "(blue, solid).")
    assert line.get_color().upper() == figures.LINE_LOOKS[0].color


def test_every_plot_shown_in_a_kernel_stores_its_description():
    import matplotlib.pyplot as plt
    from IPython.core.interactiveshell import InteractiveShell

    from IPython.core.pylabtools import select_figure_formats

    shell = InteractiveShell.instance()
    select_figure_formats(shell, {"png"})  # as the inline backend of a kernel does
    figures.use_plot_style()
    figure, axes = plt.subplots()
    try:
        axes.plot([0, 1], [0, 1], label="t")
        axes.set(title="t(l)")
        data, metadata = shell.display_formatter.format(figure)
    finally:
        plt.close(figure)
    assert "image/png" in data
    assert metadata["image/png"]["alt"] == "A plot: “t(l)”: lines: t (blue, solid)."
