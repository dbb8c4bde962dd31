"""Tests of the sphere half of course.numeric, and of the precision study's reference.

Expected values come from hand-worked textbook cases, from exact SymPy roots of
integer scenes, from an mpmath reference at 50 digits (course.precision.exact_roots,
itself checked against SymPy here), and from geometric properties (a hit point lies
on the sphere, û_r is the normalised ∂P/∂r, …). None is copied from the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import example, given, settings
from hypothesis import strategies as st

from course import precision
from course import symbolic
from course.numeric import (
    intersect_ray_sphere,
    spherical_basis,
    spherical_point,
    tangent_plane,
)
from course.tolerances import EPS, TOL
from strategies import (
    integer_ray_sphere_scenes,
    rays_and_spheres,
    spheres,
)

angles = st.floats(-10.0, 10.0, allow_nan=False)
polar_angles = st.floats(0.0, math.pi, allow_nan=False)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A rotation matrix (orthonormal, determinant +1) drawn from the seeded rng."""
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


# --------------------------------------------------------------------------------------
# Spherical coordinates
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("theta", "phi", "expected"),
    [
        (0.0, 0.7, (1.0, 2.0, 5.0)),           # θ = 0: the north pole, (h, k, l + r)
        (math.pi, 0.7, (1.0, 2.0, 1.0)),       # θ = π: the south pole
        (math.pi / 2, 0.0, (3.0, 2.0, 3.0)),   # on the equator towards +x
        (math.pi / 2, math.pi / 2, (1.0, 4.0, 3.0)),  # on the equator towards +y
    ],
    ids=["north-pole", "south-pole", "equator-x", "equator-y"],
)
def test_spherical_point_textbook_values(theta, phi, expected):
    np.testing.assert_allclose(spherical_point([1.0, 2.0, 3.0], 2.0, theta, phi), expected,
                               atol=1e-15)


@given(spheres(), polar_angles, angles)
def test_spherical_point_satisfies_implicit_form(sphere, theta, phi):
    centre, r = sphere
    P = spherical_point(centre, r, theta, phi)
    distance = np.linalg.norm(P - centre)
    assert abs(distance - r) <= 8 * EPS * (r + np.abs(centre).max())


@given(polar_angles, angles)
def test_spherical_basis_is_orthonormal_and_right_handed(theta, phi):
    u_r, u_theta, u_phi = spherical_basis(theta, phi)
    frame = np.stack([u_r, u_theta, u_phi])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=4 * EPS)
    np.testing.assert_allclose(np.cross(u_r, u_theta), u_phi, atol=4 * EPS)


@given(st.floats(0.1, math.pi - 0.1), angles)
def test_spherical_basis_is_the_normalised_partial_derivatives(theta, phi):
    """û_θ and û_φ point along ∂P/∂θ and ∂P/∂φ, measured by central differences."""
    centre, r, step = np.array([1.0, -2.0, 0.5]), 3.0, 1e-6
    u_r, u_theta, u_phi = spherical_basis(theta, phi)
    d_theta = (spherical_point(centre, r, theta + step, phi)
               - spherical_point(centre, r, theta - step, phi)) / (2 * step)
    d_phi = (spherical_point(centre, r, theta, phi + step)
             - spherical_point(centre, r, theta, phi - step)) / (2 * step)
    np.testing.assert_allclose(d_theta / np.linalg.norm(d_theta), u_theta, atol=1e-8)
    np.testing.assert_allclose(d_phi / np.linalg.norm(d_phi), u_phi, atol=1e-8)
    np.testing.assert_allclose((spherical_point(centre, r, theta, phi) - centre) / r, u_r,
                               atol=1e-14)


def test_spherical_basis_matches_the_symbolic_derivation():
    basis = symbolic.spherical_basis()
    evaluate = sp.lambdify((symbolic.theta, symbolic.phi),
                           [basis.u_r, basis.u_theta, basis.u_phi], "numpy")
    rng = np.random.default_rng(4)
    for theta, phi in zip(rng.uniform(0.05, math.pi - 0.05, 20), rng.uniform(-4, 4, 20)):
        expected = [np.asarray(vector, dtype=float).ravel() for vector in evaluate(theta, phi)]
        for computed, exact in zip(spherical_basis(theta, phi), expected):
            np.testing.assert_allclose(computed, exact, atol=4 * EPS)


@pytest.mark.parametrize("theta", [0.0, math.pi], ids=["north-pole", "south-pole"])
def test_spherical_basis_at_the_poles_is_still_a_right_handed_frame(theta):
    u_r, u_theta, u_phi = spherical_basis(theta, 1.1)
    frame = np.stack([u_r, u_theta, u_phi])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=4 * EPS)
    np.testing.assert_allclose(np.cross(u_r, u_theta), u_phi, atol=4 * EPS)


def test_spherical_functions_broadcast_over_angle_arrays():
    thetas = np.linspace(0.1, 3.0, 7)
    P = spherical_point([0.0, 0.0, 0.0], 2.0, thetas, 0.3)
    u_r, u_theta, u_phi = spherical_basis(thetas, 0.3)
    planes = tangent_plane([0.0, 0.0, 0.0], 2.0, thetas, 0.3)
    assert P.shape == u_r.shape == u_theta.shape == u_phi.shape == (7, 3)
    assert np.asarray(planes).shape == (7, 4)
    for row, theta in enumerate(thetas):
        np.testing.assert_allclose(P[row], spherical_point([0.0, 0.0, 0.0], 2.0, theta, 0.3))


@given(spheres(), polar_angles, angles, st.floats(-5, 5), st.floats(-5, 5))
def test_tangent_plane_contains_P_and_every_tangent_vector(sphere, theta, phi, a, b):
    centre, r = sphere
    A, B, C, D = tangent_plane(centre, r, theta, phi)
    normal = np.array([A, B, C])
    P = spherical_point(centre, r, theta, phi)
    _, u_theta, u_phi = spherical_basis(theta, phi)
    scale = r + np.abs(centre).max()
    # P lies on the plane, so does P + a·û_θ + b·û_φ, and the centre lies r below it.
    assert abs(normal @ P + D) <= 16 * EPS * scale
    assert abs(normal @ (P + a * u_theta + b * u_phi) + D) <= 16 * EPS * (scale + 10)
    assert abs((normal @ centre + D) + r) <= 16 * EPS * scale
    assert abs(np.linalg.norm(normal) - 1) <= 4 * EPS


# --------------------------------------------------------------------------------------
# Ray–sphere: named edge cases worked out by hand
# --------------------------------------------------------------------------------------

NAN = math.nan

# (E, v, centre, r, case, t1, t2, t_visible)
EDGE_CASES = {
    # |E − c| = 5 along the axis: the quadratic t² − 10t + 24 = 0 has t = 4, 6.
    "two": ((0, 0, -5), (0, 0, 1), (0, 0, 0), 1.0, "two", 4.0, 6.0, 4.0),
    # A non-unit v: t is still a distance along v̂.
    "two-long-v": ((0, 0, -5), (0, 0, 7), (0, 0, 0), 1.0, "two", 4.0, 6.0, 4.0),
    # The ray x = 1 grazes the unit sphere at (1, 0, 0), t = 5.
    "tangent": ((1, 0, -5), (0, 0, 1), (0, 0, 0), 1.0, "tangent", 5.0, 5.0, 5.0),
    # Oblique, with inexact v̂ = (0.6, 0.8, 0): f = (−22, −21, 0) has the component
    # (−4, 3, 0) of length 5 = r across v̂ and −30 along it, so t = 30 at (−3, 5, 3).
    "tangent-oblique": ((-21, -19, 3), (3, 4, 0), (1, 2, 3), 5.0, "tangent", 30.0, 30.0, 30.0),
    "miss": ((2, 0, -5), (0, 0, 1), (0, 0, 0), 1.0, "none", NAN, NAN, NAN),
    # The line x = 2 passes 2 radii from the centre, whichever way the ray points.
    "miss-away": ((2, 3, 0), (0, 1, 0), (0, 0, 0), 1.0, "none", NAN, NAN, NAN),
    # Inside: t1 < 0 behind the eye, the eye sees the exit point t2.
    "eye-inside": ((0, 0, 0.5), (0, 0, 1), (0, 0, 0), 1.0, "two", -1.5, 0.5, 0.5),
    "eye-at-centre": ((1, 1, 1), (1, 0, 0), (1, 1, 1), 2.0, "two", -2.0, 2.0, 2.0),
    # The eye on the surface, looking in: t = 0 is the eye itself (the rule is t > 0),
    # so it sees the far side at t = 2.
    "eye-on-sphere": ((0, 0, -1), (0, 0, 1), (0, 0, 0), 1.0, "two", 0.0, 2.0, 2.0),
    # Looking out: t1 = −2 and t2 = −0.0, both behind or at the eye: nothing visible.
    "eye-on-sphere-looking-out": ((0, 0, -1), (0, 0, -1), (0, 0, 0), 1.0, "two", -2.0, 0.0, NAN),
    # Along the tangent plane: it touches the sphere only at the eye, t = 0: nothing visible.
    "eye-on-sphere-tangent": ((0, 0, -1), (1, 0, 0), (0, 0, 0), 1.0, "tangent", 0.0, 0.0, NAN),
    # Both intersections behind the eye: b² − 4ac > 0 yet nothing is visible.
    "sphere-behind": ((0, 0, 5), (0, 0, 1), (0, 0, 0), 1.0, "two", -6.0, -4.0, NAN),
    # Far and small: 1e10 radii away along the axis, exact in float64.
    "far-small-sphere": ((0, 0, 0), (0, 0, 1), (0, 0, 1e7), 1e-3, "two",
                         1e7 - 1e-3, 1e7 + 1e-3, 1e7 - 1e-3),
}


@pytest.mark.parametrize("name", list(EDGE_CASES), ids=list(EDGE_CASES))
def test_intersect_ray_sphere_edge_cases(name):
    E, v, centre, r, case, t1, t2, t_visible = EDGE_CASES[name]
    hit = intersect_ray_sphere(E, v, centre, r)
    assert hit.case == case
    np.testing.assert_allclose([hit.t1, hit.t2, hit.t_visible], [t1, t2, t_visible],
                               rtol=4 * EPS, atol=4 * EPS * r)
    v_hat = np.asarray(v, dtype=float) / np.linalg.norm(v)
    for t, P in ((t1, hit.P1), (t2, hit.P2)):
        expected = np.full(3, NAN) if math.isnan(t) else np.asarray(E) + t * v_hat
        np.testing.assert_allclose(P, expected, rtol=4 * EPS, atol=8 * EPS * max(1.0, abs(t)))


def test_tangent_oblique_touches_at_the_hand_computed_point():
    hit = intersect_ray_sphere((-21, -19, 3), (3, 4, 0), (1, 2, 3), 5.0)
    np.testing.assert_allclose(hit.P1, [-3.0, 5.0, 3.0], atol=1e-13)
    assert hit.discriminant == 0.0


def test_discriminant_is_the_lectures_b2_minus_4ac_for_a_unit_v():
    # E = (0, 0, −5), v̂ = (0, 0, 1), r = 1: a = 1, b = −10, c = 24, b² − 4ac = 4.
    assert intersect_ray_sphere([0, 0, -5], [0, 0, 1], [0, 0, 0], 1.0).discriminant == 4.0


# --------------------------------------------------------------------------------------
# Exact SymPy roots of integer scenes
# --------------------------------------------------------------------------------------


def sympy_roots(E, u, d, centre, r):
    """Exact b′, Δ and roots t = −b′ ∓ √Δ for v̂ = u/d, from the lecture's a, b, c."""
    quadratic = symbolic.ray_sphere()
    values = {symbolic.x_0: E[0], symbolic.y_0: E[1], symbolic.z_0: E[2],
              symbolic.v_x: sp.Rational(u[0], d), symbolic.v_y: sp.Rational(u[1], d),
              symbolic.v_z: sp.Rational(u[2], d), symbolic.h: centre[0], symbolic.k: centre[1],
              symbolic.l_centre: centre[2], symbolic.r: r}
    a, b, c = (sp.nsimplify(coefficient.subs(values)) for coefficient in
               (quadratic.a, quadratic.b, quadratic.c))
    assert a == 1
    discriminant = b**2 - 4 * a * c
    if discriminant < 0:
        return discriminant, None, None
    return discriminant, (-b - sp.sqrt(discriminant)) / 2, (-b + sp.sqrt(discriminant)) / 2


@settings(max_examples=60, deadline=None)
@given(integer_ray_sphere_scenes())
@example(((-21, -19, 3), (3, 4, 0), 5, (1, 2, 3), 5))   # exact tangent
@example(((0, 0, 0), (0, 0, 1), 1, (0, 0, 0), 3))       # eye at the centre
def test_case_and_roots_match_exact_sympy_roots(scene):
    E, u, d, centre, r = scene
    discriminant, t1, t2 = sympy_roots(E, u, d, centre, r)
    hit = intersect_ray_sphere(E, u, centre, float(r))
    # Integer scenes have b² − 4ac = 0 or |b² − 4ac| ≥ 4/d², far outside any tolerance.
    expected_case = "two" if discriminant > 0 else "tangent" if discriminant == 0 else "none"
    assert hit.case == expected_case
    if t1 is None:
        assert math.isnan(hit.t1) and math.isnan(hit.t2) and math.isnan(hit.t_visible)
        return
    # The conditioning of a root near tangency: an error δ in Δ moves t by δ/(2√Δ).
    scale = float(abs(sp.N(t1))) + float(abs(sp.N(t2))) + 1
    allowed = 16 * EPS * scale * (1 + scale / max(float(sp.sqrt(discriminant)), 1e-300))
    assert abs(hit.t1 - float(sp.N(t1, 30))) <= allowed
    assert abs(hit.t2 - float(sp.N(t2, 30))) <= allowed
    visible = [t for t in (t1, t2) if t > 0]
    if visible:
        assert abs(hit.t_visible - float(sp.N(visible[0], 30))) <= allowed
    else:
        assert math.isnan(hit.t_visible)


def test_precision_reference_agrees_with_exact_sympy_roots():
    """course.precision.exact_roots (mpmath) against SymPy on integer rays with rational v̂."""
    scenes = [((0, 0, -5), (0, 0, 1), 1, (0, 0, 0), 1), ((3, -7, 2), (2, 3, 6), 7, (5, 1, 9), 6),
              ((-4, 8, 1), (-1, 4, 8), 9, (2, 2, 10), 4), ((10, 0, 0), (-4, 4, 7), 9, (0, 5, 5), 9)]
    for E, u, d, centre, r in scenes:
        rays = precision.RayBatch(np.array([E], float), np.array([u], float) / d,
                                  np.array([centre], float), np.array([r], float))
        exact = precision.exact_roots(rays)
        # v̂ = u/d is rounded to float64 in the batch; SymPy sees that rounded v̂ exactly.
        v_rounded = [sp.Rational(float(c)) for c in rays.v[0]]
        length = sp.sqrt(sum(c * c for c in v_rounded))
        f = [sp.Integer(E[i] - centre[i]) for i in range(3)]
        half_b = sum(f[i] * v_rounded[i] for i in range(3)) / length
        delta = half_b**2 - (sum(c * c for c in f) - r**2)
        assert int(exact.sign[0]) == int(sp.sign(sp.N(delta, 60)))
        if delta > 0:
            for high, low, root in ((exact.t1_high, exact.t1_low, -half_b - sp.sqrt(delta)),
                                    (exact.t2_high, exact.t2_low, -half_b + sp.sqrt(delta))):
                difference = sp.N(sp.Float(high[0], 60) + sp.Float(low[0], 60) - root, 60)
                assert abs(difference) < sp.Float(1e-28) * (1 + abs(sp.N(root)))


# --------------------------------------------------------------------------------------
# Precision: far and small spheres against the mpmath reference
# --------------------------------------------------------------------------------------

DISTANCES = [1e2, 1e4, 1e6, 1e8, 1e10]


def allowed_ulps(miss_over_r: np.ndarray) -> np.ndarray:
    """A few ulp, plus what the conditioning of the roots near tangency allows.

    An error of a few ulp of |f| in the closest approach moves Δ by ~ m·ε·|f| and t by
    that over 2√Δ: 2·m/√(1 − m²) ulps more for a ray passing m radii from the centre.
    """
    return 4 + 2 * miss_over_r / np.sqrt(1 - miss_over_r**2)


def one_call_per_ray(rays: precision.RayBatch):
    return [intersect_ray_sphere(E, v, centre, r) for E, v, centre, r in zip(*rays)]


@pytest.mark.parametrize("distance", DISTANCES, ids=[f"far-small-sphere-{d:.0e}" for d in DISTANCES])
@pytest.mark.parametrize("v_scale", [1.0, 3.7], ids=["unit-v", "long-v"])
def test_roots_within_a_few_ulp_and_hits_on_the_surface(distance, v_scale):
    rays = precision.rays_at_distance(distance, 60, seed=int(math.log10(distance)), impact=(0.0, 0.99))
    rays = rays._replace(v=rays.v * v_scale)
    exact = precision.exact_roots(rays)
    assert np.all(exact.sign == 1)
    hits = one_call_per_ray(rays)
    assert [hit.case for hit in hits] == ["two"] * len(hits)
    t1 = np.array([hit.t1 for hit in hits])
    t2 = np.array([hit.t2 for hit in hits])
    errors = np.maximum(precision.ulp_error(t1, exact.t1_high, exact.t1_low),
                        precision.ulp_error(t2, exact.t2_high, exact.t2_low))
    allowed = allowed_ulps(exact.miss_over_r)
    assert np.all(errors <= allowed), f"worst {errors.max():.1f} ulp (allowed {allowed[errors.argmax()]:.1f})"
    # P1 is rounded to float64 at |P1| ≈ distance·r: a few ulp of that is the best possible.
    P1 = np.array([hit.P1 for hit in hits])
    off = precision.points_off_surface(P1, rays.centre, rays.r)
    assert np.all(off <= 8 * EPS * distance), f"worst {off.max():.2e} radii off the surface"


GRAZE_DISTANCES = [10.0, 1e3, 1e6, 1e8, 1e10]
OFFSETS = {"tangent": (0.0, "tangent"), "outside-1e-5r": (1e-5, "none"), "inside-1e-5r": (-1e-5, "two")}


@pytest.mark.parametrize("distance", GRAZE_DISTANCES, ids=[f"{d:.0e}" for d in GRAZE_DISTANCES])
@pytest.mark.parametrize("offset_name", list(OFFSETS), ids=list(OFFSETS))
@pytest.mark.parametrize("eye", ["eye-anywhere", "eye-at-origin"])
def test_grazing_rays_report_tangent_and_near_misses_do_not(distance, offset_name, eye):
    """Rays built to pass at r·(1 + offset) from the centre, in random orientations."""
    offset, expected = OFFSETS[offset_name]
    rng = np.random.default_rng(10 * GRAZE_DISTANCES.index(distance) + list(OFFSETS).index(offset_name))
    cases = []
    for _ in range(40):
        rotation = random_rotation(rng)
        r = 10 ** rng.uniform(-3, 3)
        local_eye = np.array([r * (1 + offset), 0.0, -distance * r])
        if eye == "eye-at-origin":
            E, centre = np.zeros(3), -(rotation @ local_eye)
        else:
            centre = rng.uniform(-10, 10, 3) * r
            E = centre + rotation @ local_eye
        cases.append(intersect_ray_sphere(E, rotation @ [0.0, 0.0, 1.0], centre, r).case)
    assert cases == [expected] * len(cases), f"{cases.count(expected)} of {len(cases)} report {expected!r}"


def test_tangent_ray_reports_equal_roots_at_the_touching_point():
    rng = np.random.default_rng(5)
    for _ in range(20):
        rotation = random_rotation(rng)
        centre, r = rng.uniform(-5, 5, 3), rng.uniform(0.5, 2)
        E = centre + rotation @ [r, 0.0, -7.0]
        hit = intersect_ray_sphere(E, rotation @ [0.0, 0.0, 1.0], centre, r)
        touching = centre + rotation @ [r, 0.0, 0.0]
        assert hit.case == "tangent" and hit.t1 == hit.t2 and hit.discriminant == 0
        np.testing.assert_allclose(hit.t1, 7.0, rtol=1e-14)
        np.testing.assert_allclose(hit.P1, touching, atol=1e-13)


# --------------------------------------------------------------------------------------
# Properties
# --------------------------------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(rays_and_spheres())
def test_hit_points_lie_on_the_sphere_and_t_visible_is_the_first_t_ahead(scene):
    E, v, centre, r = scene
    hit = intersect_ray_sphere(E, v, centre, r)
    assert hit.case in ("two", "tangent", "none")
    if hit.case == "none":
        assert all(math.isnan(value) for value in (hit.t1, hit.t2, hit.t_visible))
        assert np.all(np.isnan(hit.P1)) and np.all(np.isnan(hit.P2))
        return
    assert hit.t1 <= hit.t2
    f_length = np.linalg.norm(E - centre)
    for t, P in ((hit.t1, hit.P1), (hit.t2, hit.P2)):
        # Rounding of E, centre and E + t·v̂; a grazing ray's touching point may lie
        # anywhere within the documented tangent band around the sphere.
        allowed = 32 * EPS * (np.abs(E).max() + np.abs(centre).max() + abs(t) + r)
        if hit.case == "tangent":
            allowed += TOL.tangent * r + TOL.rounding * f_length
        assert abs(np.linalg.norm(P - centre) - r) <= allowed
    ahead = [t for t in (hit.t1, hit.t2) if t > 0]
    if ahead:
        assert hit.t_visible == ahead[0] and hit.t_visible > 0
    else:
        assert math.isnan(hit.t_visible)


@settings(max_examples=50, deadline=None)
@given(st.lists(rays_and_spheres(), min_size=1, max_size=12), st.booleans())
def test_many_rays_equal_single_calls_row_by_row(scenes, one_eye):
    _, _, centre, r = scenes[0]
    E = scenes[0][0] if one_eye else np.array([scene[0] for scene in scenes])
    v = np.array([scene[1] for scene in scenes])
    many = intersect_ray_sphere(E, v, centre, r)
    assert many.case.shape == many.t1.shape == many.t_visible.shape == (len(scenes),)
    assert many.P1.shape == many.P2.shape == (len(scenes), 3)
    # Row by row the same digits: assert_array_equal treats NaN as equal to NaN.
    for row in range(len(scenes)):
        one = intersect_ray_sphere(E if one_eye else E[row], v[row], centre, r)
        assert many.case[row] == one.case
        for field in ("t1", "t2", "t_visible", "discriminant"):
            np.testing.assert_array_equal(getattr(many, field)[row], getattr(one, field))
        np.testing.assert_array_equal(many.P1[row], one.P1)
        np.testing.assert_array_equal(many.P2[row], one.P2)


def test_hit_count_matches_the_solid_angle_of_the_sphere():
    """20000 random rays from one eye: the fraction that hits is the sphere's solid angle / 4π."""
    rng = np.random.default_rng(8)
    v = rng.normal(size=(20000, 3))
    E, centre, r = np.array([0.0, 0.0, -4.0]), np.zeros(3), 1.0
    hit = intersect_ray_sphere(E, v, centre, r)
    # The sphere covers the cone of half-angle asin(r/|E − c|): solid angle 2π(1 − cos α).
    cos_alpha = math.sqrt(1 - (r / 4) ** 2)
    expected = 20000 * (1 - cos_alpha) / 2
    visible = ~np.isnan(hit.t_visible)
    assert abs(np.count_nonzero(visible) - expected) < 4 * math.sqrt(expected)
    # The line of a ray pointing away meets the sphere too, behind the eye: twice as many "two".
    assert abs(np.count_nonzero(hit.case == "two") - 2 * expected) < 4 * math.sqrt(2 * expected)
    assert np.all(hit.t_visible[visible] > 0)


# --------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------
# The precision study of notebook 06: the lecture's claim, measured
# --------------------------------------------------------------------------------------


def test_slide_formula_fails_far_away_and_the_ray_tracing_gems_form_does_not():
    rays = precision.rays_at_distance(1e8, 300, seed=11)
    exact = precision.exact_roots(rays)
    slide = precision.measure("slide formula", rays, exact)
    stable = precision.measure("stable quadratic", rays, exact)
    gems = precision.measure("Ray Tracing Gems", rays, exact)
    assert slide.worst_radii_off > 0.5 and slide.false_misses > 0.05 * slide.hits
    # The stable quadratic cannot repair a discriminant that has already lost its digits.
    assert stable.false_misses == slide.false_misses and stable.worst_radii_off > 0.5
    assert gems.false_misses == gems.false_hits == 0
    assert gems.worst_radii_off < 8 * EPS * 1e8


def test_slide_formula_is_fine_nearby():
    rays = precision.rays_at_distance(3.0, 100, seed=12, impact=(0.0, 0.9))
    exact = precision.exact_roots(rays)
    for method in precision.METHODS:
        result = precision.measure(method, rays, exact)
        assert result.false_misses == result.false_hits == 0
        assert result.worst_radii_off < 1e-14


def test_float32_slide_formula_fails_sooner():
    rays = precision.rays_at_distance(1e4, 200, seed=13).astype(np.float32)
    exact = precision.exact_roots(rays)
    slide = precision.measure("slide formula", rays, exact)
    gems = precision.measure("Ray Tracing Gems", rays, exact)
    assert slide.false_misses > 0
    assert gems.false_misses == 0 and gems.worst_ulp < 8


def test_precision_rejects_an_unknown_method():
    rays = precision.rays_at_distance(10.0, 2)
    with pytest.raises(ValueError, match="method must be one of"):
        precision.solve("quadratic formula", rays)
