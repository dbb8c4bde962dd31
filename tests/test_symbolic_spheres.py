"""Tests of the sphere half of course.symbolic: the derivations, checked independently.

Each check redoes the step in the test (differentiating, substituting, expanding) or
evaluates the result on exact numbers, instead of trusting the derivation's own proof
fields; the proof fields are then checked to say the same.
"""

from __future__ import annotations

import sympy as sp
import pytest

from course import symbolic as S

X = sp.Matrix([S.x, S.y, S.z])
centre = sp.Matrix([S.h, S.k, S.l_centre])
slide_u_r = sp.Matrix([sp.sin(S.theta) * sp.cos(S.phi), sp.sin(S.theta) * sp.sin(S.phi), sp.cos(S.theta)])


def vanishes(expression) -> bool:
    if isinstance(expression, sp.MatrixBase):
        return all(vanishes(entry) for entry in expression)
    return sp.simplify(sp.expand_trig(expression)) == 0


# --------------------------------------------------------------------------------------
# The sphere: implicit and parametric forms
# --------------------------------------------------------------------------------------


def test_implicit_form_is_the_slides_equation():
    implicit = S.sphere_implicit()
    expected = (S.x - S.h) ** 2 + (S.y - S.k) ** 2 + (S.z - S.l_centre) ** 2 - S.r**2
    assert sp.expand(implicit.lhs - implicit.rhs - expected) == 0


def test_parametric_form_is_centre_plus_r_u_r_and_satisfies_the_implicit_form():
    P = S.sphere_parametric()
    assert vanishes(P - (centre + S.r * slide_u_r))
    implicit = S.sphere_implicit()
    on_sphere = (implicit.lhs - implicit.rhs).subs({S.x: P[0], S.y: P[1], S.z: P[2]}, simultaneous=True)
    assert sp.trigsimp(sp.expand(on_sphere)) == 0


# --------------------------------------------------------------------------------------
# The spherical basis
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def basis():
    return S.spherical_basis()


def test_u_r_is_the_slides_outward_normal(basis):
    assert vanishes(basis.u_r - slide_u_r)


def test_basis_is_the_normalised_partial_derivatives(basis):
    P = S.sphere_parametric()
    d_theta = P.diff(S.theta)
    d_phi = P.diff(S.phi)
    # |∂P/∂θ| = r and |∂P/∂φ| = r·sin θ (0 < θ < π), computed here from the derivatives.
    assert sp.trigsimp(sp.expand(d_theta.dot(d_theta))) == S.r**2
    assert vanishes(d_phi.dot(d_phi) - (S.r * sp.sin(S.theta)) ** 2)
    assert vanishes(basis.u_theta - d_theta / S.r)
    assert vanishes(basis.u_phi - d_phi / (S.r * sp.sin(S.theta)))
    assert vanishes(sp.Matrix(basis.scale_factors) - sp.Matrix([1, S.r, S.r * sp.sin(S.theta)]))


def test_basis_is_proven_orthonormal_and_right_handed(basis):
    frame = [basis.u_r, basis.u_theta, basis.u_phi]
    gram = sp.Matrix(3, 3, lambda i, j: frame[i].dot(frame[j]))
    assert vanishes(gram - sp.eye(3))
    assert vanishes(basis.u_r.cross(basis.u_theta) - basis.u_phi)
    assert vanishes(basis.u_theta.cross(basis.u_phi) - basis.u_r)
    # and the derivation's own proof fields say the same
    assert basis.gram == sp.eye(3)
    assert basis.handedness == sp.zeros(3, 1)


@pytest.mark.parametrize(
    ("theta", "phi", "u_r", "u_theta", "u_phi"),
    [
        (sp.pi / 2, 0, (1, 0, 0), (0, 0, -1), (0, 1, 0)),
        (sp.pi / 2, sp.pi / 2, (0, 1, 0), (0, 0, -1), (-1, 0, 0)),
        (sp.pi / 4, 0, (sp.sqrt(2) / 2, 0, sp.sqrt(2) / 2), (sp.sqrt(2) / 2, 0, -sp.sqrt(2) / 2), (0, 1, 0)),
    ],
    ids=["equator-x", "equator-y", "45-degrees"],
)
def test_basis_at_textbook_points(basis, theta, phi, u_r, u_theta, u_phi):
    values = {S.theta: theta, S.phi: phi}
    for derived, expected in ((basis.u_r, u_r), (basis.u_theta, u_theta), (basis.u_phi, u_phi)):
        assert sp.simplify(derived.subs(values) - sp.Matrix(expected)) == sp.zeros(3, 1)


def test_swapping_theta_and_phi_makes_the_basis_left_handed():
    """The convention trap: φ polar and θ azimuth gives û_r × û_θ = −û_φ."""
    swapped = S.spherical_basis(S.phi, S.theta)
    assert vanishes(swapped.u_r.cross(swapped.u_theta) + swapped.u_phi)
    assert not vanishes(swapped.handedness)
    # Still orthonormal: only the orientation is lost.
    assert swapped.gram == sp.eye(3)


# --------------------------------------------------------------------------------------
# The tangent plane
# --------------------------------------------------------------------------------------


def test_tangent_plane_has_normal_u_r_passes_through_P_and_contains_the_tangent_vectors(basis):
    equation, (A, B, C, D), tangent_check = S.tangent_plane()
    P = S.sphere_parametric()
    assert vanishes(sp.Matrix([A, B, C]) - slide_u_r)
    # P is on the plane, and so is P + a·û_θ + b·û_φ for every a, b.
    assert vanishes(A * P[0] + B * P[1] + C * P[2] + D)
    moved = P + S.a * basis.u_theta + S.b * basis.u_phi
    assert vanishes(A * moved[0] + B * moved[1] + C * moved[2] + D)
    assert vanishes(D + slide_u_r.dot(centre) + S.r)
    plane = equation.lhs - equation.rhs
    assert vanishes(plane.subs({S.x: P[0], S.y: P[1], S.z: P[2]}, simultaneous=True))
    assert tangent_check == 0


# --------------------------------------------------------------------------------------
# Ray–sphere
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ray_sphere():
    return S.ray_sphere()


def test_quadratic_coefficients_by_substituting_the_ray_here(ray_sphere):
    v = sp.Matrix([S.v_x, S.v_y, S.v_z])
    E = sp.Matrix([S.x_0, S.y_0, S.z_0])
    ray = E + S.t * v
    implicit = S.sphere_implicit()
    substituted = (implicit.lhs - implicit.rhs).subs({S.x: ray[0], S.y: ray[1], S.z: ray[2]},
                                                     simultaneous=True)
    a, b, c = sp.Poly(sp.expand(substituted), S.t).all_coeffs()
    assert sp.expand(ray_sphere.a - a) == 0
    assert sp.expand(ray_sphere.b - b) == 0
    assert sp.expand(ray_sphere.c - c) == 0
    assert sp.expand(ray_sphere.quadratic - substituted) == 0
    # In the lecture's symbols: a = |v|², b = 2 v·(E − centre), c = |E − centre|² − r².
    assert sp.expand(a - v.dot(v)) == 0
    assert sp.expand(b - 2 * v.dot(E - centre)) == 0
    assert sp.expand(c - ((E - centre).dot(E - centre) - S.r**2)) == 0


def test_roots_solve_the_quadratic(ray_sphere):
    a, b, c = S.a_coef, S.b_coef, S.c_coef
    for root in ray_sphere.roots:
        assert sp.simplify(sp.expand(a * root**2 + b * root + c)) == 0
    assert ray_sphere.vieta == (0, 0)
    assert sp.expand(ray_sphere.discriminant - (b**2 - 4 * a * c)) == 0


@pytest.mark.parametrize(
    ("numbers", "case"),
    [({"a": 1, "b": -10, "c": 24}, "two"), ({"a": 1, "b": -10, "c": 25}, "tangent"),
     ({"a": 1, "b": -10, "c": 26}, "none")],
    ids=["two", "tangent", "none"],
)
def test_the_three_discriminant_cases(ray_sphere, numbers, case):
    values = {S.a_coef: numbers["a"], S.b_coef: numbers["b"], S.c_coef: numbers["c"]}
    truth = {name: bool(condition.subs(values)) for name, condition in ray_sphere.cases.items()}
    assert truth == {name: name == case for name in ("two", "tangent", "none")}


def test_half_b_form_for_a_unit_v(ray_sphere):
    half_b = sp.Symbol("b'", real=True)
    assert ray_sphere.half_b_check == 0
    # With a = 1 and b = 2b′ the slide's roots are the half-b roots.
    for slide, half in zip(ray_sphere.roots, ray_sphere.half_b_roots):
        difference = slide.subs({S.a_coef: 1, S.b_coef: 2 * half_b}) - half
        assert sp.simplify(difference) == 0
    v = sp.Matrix([S.v_x, S.v_y, S.v_z])
    assert sp.expand(ray_sphere.half_b - v.dot(sp.Matrix([S.x_0, S.y_0, S.z_0]) - centre)) == 0


def test_ray_tracing_gems_discriminant_equals_the_slides_for_a_unit_v(ray_sphere):
    """(b′² − c) − (r² − |f − (f·v̂)v̂|²) vanishes on a rational unit v̂ = (2, 3, 6)/7."""
    unit = {S.v_x: sp.Rational(2, 7), S.v_y: sp.Rational(3, 7), S.v_z: sp.Rational(6, 7)}
    assert sp.expand(ray_sphere.rtg_identity.subs(unit)) == 0
    # and not for a v of another length: the identity needs a unit v̂
    assert sp.expand(ray_sphere.rtg_identity.subs({S.v_x: 1, S.v_y: 1, S.v_z: 0})) != 0


def test_exact_roots_on_the_lecture_example(ray_sphere):
    """E = (0, 0, −5), v̂ = (0, 0, 1), unit sphere at the origin: t = 4 and t = 6."""
    values = {S.x_0: 0, S.y_0: 0, S.z_0: -5, S.v_x: 0, S.v_y: 0, S.v_z: 1,
              S.h: 0, S.k: 0, S.l_centre: 0, S.r: 1}
    coefficients = {S.a_coef: ray_sphere.a.subs(values), S.b_coef: ray_sphere.b.subs(values),
                    S.c_coef: ray_sphere.c.subs(values)}
    assert [root.subs(coefficients) for root in ray_sphere.roots] == [4, 6]


# --------------------------------------------------------------------------------------
# Reused letters
# --------------------------------------------------------------------------------------


def test_reused_letters_are_different_symbols():
    """l (segment length) vs l (centre's z); a, b (ray parameters) vs a, b (coefficients)."""
    assert sp.latex(S.l) == sp.latex(S.l_centre) == "l"
    assert S.l != S.l_centre
    assert sp.latex(S.a_coef) == "a" and sp.latex(S.b_coef) == "b"
    assert S.a_coef != S.a
    assert S.b_coef != S.b
