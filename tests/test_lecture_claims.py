"""The lecture's claims that were once stated wrongly, each pinned by its counter-example.

Every expected value here is worked out by hand (in the comments) or in exact SymPy
arithmetic, never copied from the code under test. Each test fails for the wrong version
of the claim it names.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from course import numeric
from course import raytrace as rt
from course import symbolic as sym

R = sp.Rational

# The screen z = 2 seen from a camera at the origin (notebook 03's scene).
CAMERA_AT_ORIGIN = {sym.x_c: 0, sym.y_c: 0, sym.z_c: 0}
SCREEN_Z2 = {sym.A: 0, sym.B: 0, sym.C: 1, sym.D: -2}


def _scene(P, u, screen=SCREEN_Z2):
    return {**CAMERA_AT_ORIGIN, **screen, sym.x_0: P[0], sym.y_0: P[1], sym.z_0: P[2],
            sym.u_x: u[0], sym.u_y: u[1], sym.u_z: u[2]}


@pytest.fixture(scope="module")
def perspective():
    return sym.perspective_projection()


# --------------------------------------------------------------------------------------
# "The whole segment is in front of the camera": s·(s + l·μ) > 0 does not say so
# --------------------------------------------------------------------------------------

BEHIND = _scene((1, 0, -3), (0, 0, -1))


def test_same_side_condition_holds_for_a_segment_entirely_behind_the_camera(perspective):
    # P = (1, 0, −3), û = (0, 0, −1): s = −3, μ = −1, s·(s + l·μ) = 3·(3 + l) > 0.
    for length in (R(0), R(1), R(50)):
        assert perspective.same_side_condition.subs(BEHIND).subs(sym.l, length) == sp.true


def test_in_front_condition_is_false_for_a_segment_entirely_behind_the_camera(perspective):
    # d_s = 2 and s = −3: d_s·s = −6 < 0, P (and all of PQ) is behind the camera.
    for length in (R(0), R(1), R(50)):
        assert perspective.in_front_condition.subs(BEHIND).subs(sym.l, length) == sp.false


def test_the_behind_segment_still_has_a_formula_t_and_a_negative_a(perspective):
    # t = 2·l·|(1, 0, 0)| / (3·(3 + l)) → 2/3, and a = d_s·|p|/s = 2·√10/(−3) < 0.
    t = perspective.t.subs(BEHIND)
    assert sp.simplify(t - 2 * sym.l / (3 * (3 + sym.l))) == 0
    assert sp.limit(t, sym.l, sp.oo) == R(2, 3)
    assert sp.simplify(perspective.a.subs(BEHIND) + 2 * sp.sqrt(10) / 3) == 0
    with pytest.raises(ValueError, match="behind the camera"):
        numeric.perspective_project_segment([1, 0, -3], [0, 0, -1], 1.0, [0, 0, 0], (0, 0, 1, -2))


def test_in_front_condition_holds_for_both_orientations_of_the_screen(perspective):
    # d_s·s and s·(s + l·μ) are unchanged when (A, B, C, D) changes sign.
    for flip in (1, -1):
        scene = _scene((2, -1, 3), (0, R(3, 5), R(4, 5)), {sym.A: 0, sym.B: 0, sym.C: flip, sym.D: -2 * flip})
        assert perspective.in_front_condition.subs(scene).subs(sym.l, 5) == sp.true


# --------------------------------------------------------------------------------------
# "t tends to the distance from P₁ to the vanishing point": only when μ·s > 0
# --------------------------------------------------------------------------------------


def test_t_is_linear_and_unbounded_for_a_direction_parallel_to_the_screen(perspective):
    # P = (2, −1, 3), û = (1, 0, 0), screen z = 2: μ = 0, d_s = 2, s = 3, so t = 2l/3.
    exact = sp.simplify(perspective.t.subs(_scene((2, -1, 3), (1, 0, 0))))
    assert sp.simplify(exact - 2 * sym.l / 3) == 0
    assert sp.limit(exact, sym.l, sp.oo) == sp.oo
    lengths = np.array([1.0, 30.0, 1e6])
    _, _, t = numeric.perspective_project_segment([2, -1, 3], [1, 0, 0], lengths, [0, 0, 0], (0, 0, 1, -2))
    np.testing.assert_allclose(t, 2 * lengths / 3, rtol=1e-12)
    with pytest.raises(ValueError, match="parallel"):
        numeric.vanishing_point([1, 0, 0], [0, 0, 0], (0, 0, 1, -2))


def test_t_grows_without_bound_for_an_approaching_segment():
    # P = (2, −1, 6), û = (0, 3/5, −4/5): s = 6, μ = −4/5, d_s = 2, and
    # s·û − μ·p = (0, 18/5, −24/5) + (8/5, −4/5, 24/5) = (8/5, 14/5, 0), of length √260/5.
    # (03.4): t = 2·l·(√260/5) / (6·(6 − 4l/5)) = l·√260 / (15·(6 − 0.8·l)), infinite at l = 7.5.
    lengths = np.array([7.0, 7.4, 7.49, 7.499])
    _, _, t = numeric.perspective_project_segment([2, -1, 6], [0, 0.6, -0.8], lengths,
                                                  [0, 0, 0], (0, 0, 1, -2))
    np.testing.assert_allclose(t, lengths * math.sqrt(260) / (15 * (6 - 0.8 * lengths)), rtol=1e-9)
    assert round(t[0], 1) == 18.8 and round(t[1], 1) == 99.4 and t[-1] > 10000
    with pytest.raises(ValueError, match="crosses the camera's plane"):
        numeric.perspective_project_segment([2, -1, 6], [0, 0.6, -0.8], 7.6, [0, 0, 0], (0, 0, 1, -2))


def test_segment_docstring_states_the_condition_of_the_limit():
    doc = numeric.perspective_project_segment.__doc__
    assert "μ·s > 0" in doc and "μ = 0" in doc and "μ·s < 0" in doc


# --------------------------------------------------------------------------------------
# "t″ = 0 for every l only when μ = 0": also for a segment along the line of sight
# --------------------------------------------------------------------------------------


def test_second_derivative_vanishes_for_a_segment_along_the_line_of_sight(perspective):
    # P = (0, 0, 3), û = (0, 0, 1): s·û = (0, 0, 3) = μ·p, so t ≡ 0 although μ = 1 ≠ 0.
    scene = _scene((0, 0, 3), (0, 0, 1))
    assert perspective.mu.subs(scene) == 1
    assert sp.simplify(perspective.t.subs(scene)) == 0
    assert sp.simplify(perspective.second_derivative.subs(scene)) == 0
    _, _, t = numeric.perspective_project_segment([0, 0, 3], [0, 0, 1], [1.0, 10.0], [0, 0, 0], (0, 0, 1, -2))
    np.testing.assert_allclose(t, 0.0, atol=1e-15)


# --------------------------------------------------------------------------------------
# "μ·s > 0: Q moves away from the camera": away from the camera's *plane*
# --------------------------------------------------------------------------------------


def test_q_can_move_away_from_the_camera_while_approaching_its_plane(perspective):
    # P = (0, 0, 3), û ∝ (1, 0, −0.1): |Q|² = l² − 0.6·l/√1.01 + 9 grows for l > 0.3/√1.01,
    # yet μ·s = −0.3/√1.01 < 0 and Q reaches the camera's plane at l = 30·√1.01 ≈ 30.15.
    u = np.array([1.0, 0.0, -0.1]) / math.sqrt(1.01)
    lengths = np.array([1.0, 10.0, 30.0])
    distances = np.linalg.norm(np.array([0, 0, 3.0]) + lengths[:, None] * u, axis=1)
    assert np.all(np.diff(distances) > 0)
    _, _, t = numeric.perspective_project_segment([0, 0, 3], u, lengths, [0, 0, 0], (0, 0, 1, -2))
    assert t[-1] > 50 * t[0]
    exact_u = (1 / sp.sqrt(R(101, 100)), 0, -R(1, 10) / sp.sqrt(R(101, 100)))
    blow_up = perspective.blow_up_length.subs(_scene((0, 0, 3), exact_u))
    assert sp.simplify(blow_up - 30 * sp.sqrt(R(101, 100))) == 0
    assert abs(float(blow_up) - 30.15) < 0.01


# --------------------------------------------------------------------------------------
# s and d_s are signed depths
# --------------------------------------------------------------------------------------


def test_depths_are_signed_and_their_product_and_ratio_are_not():
    # The screen z = 2 written as (0, 0, −1, 2): d_s = −2, and s = −3 for P = (2, −1, 3).
    assert numeric.screen_depth([0, 0, 0], (0, 0, -1, 2)) == -2.0
    assert numeric.screen_depth([0, 0, 0], (0, 0, 1, -2)) == 2.0
    assert numeric.camera_height([0, 0, 0], (0, 0, -1, 2)) == -2.0  # the old name still works
    P1_up = numeric.perspective_project_point([2, -1, 3], [0, 0, 0], (0, 0, 1, -2))
    P1_down = numeric.perspective_project_point([2, -1, 3], [0, 0, 0], (0, 0, -1, 2))
    # P₁ = camera + (d_s/s)·p = (2/3)·(2, −1, 3) either way.
    np.testing.assert_allclose(P1_up, [4 / 3, -2 / 3, 2.0], rtol=1e-15)
    np.testing.assert_allclose(P1_down, P1_up, rtol=1e-15)


# --------------------------------------------------------------------------------------
# The tangent plane's signed distance: height above the tangent plane, not the sphere
# --------------------------------------------------------------------------------------


def test_tangent_plane_height_is_not_the_height_above_the_sphere():
    # Notebook 04: r = 2 around (1, 2, 3) at θ = π/3, φ = π/4. X = P + 0.7·û_θ − 1.3·û_φ has
    # height 0 above the tangent plane but |X − centre| = √(4 + 0.49 + 1.69) = √6.18.
    centre, r, theta, phi = np.array([1.0, 2.0, 3.0]), 2.0, np.pi / 3, np.pi / 4
    plane = numeric.tangent_plane(centre, r, theta, phi)
    _, u_theta, u_phi = numeric.spherical_basis(theta, phi)
    X = numeric.spherical_point(centre, r, theta, phi) + 0.7 * u_theta - 1.3 * u_phi
    assert abs(plane.signed_distance(X)) < 1e-14
    above_sphere = np.linalg.norm(X - centre) - r
    assert abs(above_sphere - (math.sqrt(6.18) - 2)) < 1e-14
    assert round(above_sphere, 3) == 0.486
    assert "sphere's surface" not in numeric.tangent_plane.__doc__


# --------------------------------------------------------------------------------------
# Notebook 06: "a planet-sized sphere across the solar system" was off by ~100×
# --------------------------------------------------------------------------------------


def test_notebook_06_states_the_distance_of_10_to_the_8_earth_radii():
    import nbformat
    from pathlib import Path

    earth_radius_m, astronomical_unit_m, neptune_au = 6.371e6, 1.495978707e11, 30.07
    distance_au = 1e8 * earth_radius_m / astronomical_unit_m
    assert 4200 < distance_au < 4300 and distance_au / neptune_au > 100
    notebook = nbformat.read(Path(__file__).parent.parent / "notebooks"
                             / "06_when_the_textbook_formula_fails.ipynb", as_version=4)
    text = "\n".join(cell.source for cell in notebook.cells if cell.cell_type == "markdown")
    assert "across the solar system" not in text
    assert "4,300 AU" in text  # 4,259 AU, rounded


# --------------------------------------------------------------------------------------
# Notebook 06: the book's robust root pairs one sign with one formula
# --------------------------------------------------------------------------------------


def test_robust_roots_need_the_sign_of_b_in_both_formulas():
    # t² − 2t = 0 (A = 1, B = −2, C = 0): roots 0 and 2. With q = −(B + sgn B·√D)/2 = 2,
    # the roots are q/A = 2 and C/q = 0. The "∓" pairing 2C/(−B − √D) is 0/0.
    A, B, C = 1.0, -2.0, 0.0
    D = B * B - 4 * A * C
    q = -(B + math.copysign(math.sqrt(D), B)) / 2
    assert (q / A, C / q) == (2.0, 0.0)
    with np.errstate(invalid="ignore"):
        wrong = np.float64(2 * C) / np.float64(-B - math.sqrt(D))
    assert math.isnan(wrong)


# --------------------------------------------------------------------------------------
# One visibility rule, t > 0, in numeric and in the ray tracer
# --------------------------------------------------------------------------------------

# (E, v̂, centre, r, visible t): the eye on the sphere's surface.
EYE_ON_SURFACE = {
    # Looking in along the diameter: t = 0 is the eye itself; the far side is at t = 2r = 2.
    "looking-in": ((0, 0, -1), (0, 0, 1), (0, 0, 0), 1.0, 2.0),
    # Looking in obliquely: f·v̂ = −0.8, the chord is 2·0.8 = 1.6 long.
    "looking-in-oblique": ((0, 0, -1), (0, 0.6, 0.8), (0, 0, 0), 1.0, 1.6),
    # Off the origin, r = 3: the eye at the bottom of the sphere around (1, 2, 3), chord 6.
    "looking-in-offset": ((1, 2, 0), (0, 0, 1), (1, 2, 3), 3.0, 6.0),
    # Looking out: the roots are −2 and −0.0, nothing ahead.
    "looking-out": ((0, 0, -1), (0, 0, -1), (0, 0, 0), 1.0, math.nan),
    # Along the tangent plane: the ray touches the sphere only at the eye.
    "tangent": ((0, 0, -1), (1, 0, 0), (0, 0, 0), 1.0, math.nan),
    "tangent-oblique": ((0, 0, -1), (0.6, -0.8, 0), (0, 0, 0), 1.0, math.nan),
}


def _traced_t(E, v, centre, r):
    scene = rt.Scene(camera=rt.Camera(E=(0.0, 0.0, 10.0), screen=(0.0, 0.0, 1.0, -9.0), width=0.5),
                     light=rt.Light(position=(0.0, 50.0, 0.0)),
                     spheres=[rt.Sphere(centre=centre, r=r)])
    t, index = rt.nearest_hits(scene, np.asarray(E, dtype=float), np.asarray(v, dtype=float))
    return float(t[0]), int(index[0])


@pytest.mark.parametrize("name", list(EYE_ON_SURFACE), ids=list(EYE_ON_SURFACE))
def test_eye_on_the_surface_sees_the_same_in_numeric_and_in_the_ray_tracer(name):
    E, v, centre, r, expected = EYE_ON_SURFACE[name]
    hit = numeric.intersect_ray_sphere(E, v, centre, r)
    traced, index = _traced_t(E, v, centre, r)
    if math.isnan(expected):
        assert math.isnan(hit.t_visible), hit
        assert math.isnan(traced) and index == -1
    else:
        assert hit.t_visible == pytest.approx(expected, rel=1e-15)
        assert traced == pytest.approx(expected, rel=1e-15) and index == 0
        assert hit.t_visible == traced


def test_visible_t_is_never_zero_or_negative_zero():
    # The old rule "t ≥ 0" made the looking-out eye "see" t = −0.0 behind it.
    hit = numeric.intersect_ray_sphere([0, 0, -1], [0, 0, -1], [0, 0, 0], 1.0)
    assert hit.t2 == 0.0 and math.isnan(hit.t_visible)
    many = numeric.intersect_ray_sphere([0, 0, -1], [[0, 0, 1], [0, 0, -1], [1, 0, 0]], [0, 0, 0], 1.0)
    np.testing.assert_array_equal(many.t_visible, [2.0, np.nan, np.nan])


# --------------------------------------------------------------------------------------
# Notebook 05: d is the distance to the ray's line; (05.5) for a v of any length
# --------------------------------------------------------------------------------------


def test_miss_distance_is_to_the_line_not_the_ray():
    # E = (0, 0, 3) along +z: the centre of the unit sphere is on the line (d = 0 < r), so
    # b² − 4ac > 0, but the roots −3 ∓ 1 are both behind the eye.
    hit = numeric.intersect_ray_sphere([0, 0, 3], [0, 0, 1], [0, 0, 0], 1.0)
    assert (hit.case, hit.t1, hit.t2) == ("two", -4.0, -2.0)
    assert math.isnan(hit.t_visible)


def test_discriminant_is_4a_times_r2_minus_d2_for_any_v():
    quadratic = sym.ray_sphere()
    f = sp.Matrix([sym.x_0 - sym.h, sym.y_0 - sym.k, sym.z_0 - sym.l_centre])
    v = sp.Matrix([sym.v_x, sym.v_y, sym.v_z])
    d_squared = f.dot(f) - f.dot(v) ** 2 / v.dot(v)  # |f|² − (v̂·f)²
    difference = quadratic.b**2 - 4 * quadratic.a * quadratic.c - 4 * quadratic.a * (sym.r**2 - d_squared)
    assert sp.simplify(difference) == 0
    # Exercises 5.1–5.2: E = (0, 0, −5), v = (0, 0, 2), unit sphere: 400 − 384 = 16 = 4·4·1.
    values = {sym.x_0: 0, sym.y_0: 0, sym.z_0: -5, sym.v_x: 0, sym.v_y: 0, sym.v_z: 2,
              sym.h: 0, sym.k: 0, sym.l_centre: 0, sym.r: 1}
    a, b, c = (value.subs(values) for value in (quadratic.a, quadratic.b, quadratic.c))
    assert (a, b, c) == (4, -20, 24) and b**2 - 4 * a * c == 16 == 4 * a * (1 - d_squared.subs(values))
