"""SymPy derivations of the lecture's formulas, in the lecture's letters.

Used in notebooks 01–06; each derivation's numeric and drawn homes are named in its
"See Also" (:mod:`course.numeric`, :mod:`course.figures`).

Every derivation is a function that returns SymPy objects (nothing is derived at
import time), so a notebook can display each step and a test can check it. Proofs
are differences that simplify to exactly zero, never printed forms compared by eye.

The lecture reuses letters, and so does this module, inside each derivation:

* in the projections, ``l`` is the length of the segment PQ and ``a``, ``b`` are the
  ray parameters of the rays that meet the plane at P₁ and Q₁;
* in the sphere, ``l`` is the z of the centre (h, k, l) and ``a``, ``b``, ``c`` are
  the coefficients of the quadratic a·t² + b·t + c = 0.

The two meanings are different SymPy symbols with the same printed letter: the
Python names say which is which (``l`` and ``l_centre``; ``a``, ``b`` and
``a_coef``, ``b_coef``, ``c_coef``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

__all__ = [
    # projections
    "x", "y", "z", "x_0", "y_0", "z_0", "A", "B", "C", "D", "v_x", "v_y", "v_z",
    "u_x", "u_y", "u_z", "w_x", "w_y", "w_z", "l", "x_c", "y_c", "z_c", "a", "b", "t",
    "P", "u", "n", "camera", "plane_equation",
    "PointOntoPlane", "point_onto_plane",
    "SegmentOntoPlane", "segment_onto_plane",
    "PerspectiveProjection", "perspective_projection",
    # spheres
    "h", "k", "l_centre", "r", "theta", "phi", "a_coef", "b_coef", "c_coef",
    "sphere_implicit", "sphere_parametric",
    "SphericalBasis", "spherical_basis",
    "tangent_plane",
    "RaySphere", "ray_sphere",
    # helpers
    "norm", "is_zero",
]

# --------------------------------------------------------------------------------------
# Symbols of the projections half: P = (x₀, y₀, z₀), plane A·x + B·y + C·z + D = 0,
# Q = P + l·û, camera (x_c, y_c, z_c), ray parameters a and b.
# --------------------------------------------------------------------------------------

x, y, z = sp.symbols("x y z", real=True)
x_0, y_0, z_0 = sp.symbols("x_0 y_0 z_0", real=True)
A, B, C, D = sp.symbols("A B C D", real=True)
v_x, v_y, v_z = sp.symbols("v_x v_y v_z", real=True)
u_x, u_y, u_z = sp.symbols("u_x u_y u_z", real=True)
w_x, w_y, w_z = sp.symbols("w_x w_y w_z", real=True)
l = sp.Symbol("l", nonnegative=True)
x_c, y_c, z_c = sp.symbols("x_c y_c z_c", real=True)
a, b, t = sp.symbols("a b t", real=True)

P = sp.Matrix([x_0, y_0, z_0])
u = sp.Matrix([u_x, u_y, u_z])
n = sp.Matrix([A, B, C])
camera = sp.Matrix([x_c, y_c, z_c])


def plane_equation(X: sp.Matrix) -> sp.Expr:
    """A·x + B·y + C·z + D evaluated at the point X: zero exactly when X is on the plane."""
    X = _vector(X, "X", length=3)
    return A * X[0] + B * X[1] + C * X[2] + D


def norm(vector: sp.Matrix) -> sp.Expr:
    """√(v·v), the length of a SymPy column vector."""
    vector = _vector(vector, "vector")
    return sp.sqrt(vector.dot(vector))


def is_zero(expression: sp.Expr | sp.Matrix) -> bool:
    """True when SymPy proves the expression (or every entry of a matrix) is exactly 0."""
    if isinstance(expression, sp.MatrixBase):
        return all(is_zero(entry) for entry in expression)
    return sp.simplify(_expression(expression, "expression")) == 0


def _expression(value, name: str) -> sp.Expr:
    """value as a SymPy expression; None, strings and what SymPy cannot read are refused."""
    if value is None or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a SymPy expression or matrix, not {value!r}")
    try:
        return sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError, ValueError):
        raise TypeError(f"{name} must be a SymPy expression or matrix, not {value!r}") from None


def _vector(value, name: str, length: int | None = None) -> sp.Matrix:
    """value as a SymPy column vector (a Matrix with one column or one row, or a list)."""
    if isinstance(value, sp.MatrixBase):
        matrix = sp.Matrix(value)
    elif isinstance(value, (list, tuple)):
        matrix = sp.Matrix([_expression(entry, f"{name}[{index}]") for index, entry in enumerate(value)])
    else:
        raise TypeError(f"{name} must be a vector: a SymPy Matrix of one column, or a list, "
                        f"not {value!r}")
    rows, columns = matrix.shape
    if min(rows, columns) != 1 or max(rows, columns) == 0:
        raise ValueError(f"{name} has shape {matrix.shape}; a vector has one column (or one row)")
    wanted = "" if length is None else f" of {length} entries (x, y, z)"
    if length is not None and len(matrix) != length:
        raise ValueError(f"{name} has {len(matrix)} entries; it must be a vector{wanted}")
    return matrix.reshape(len(matrix), 1)


# --------------------------------------------------------------------------------------
# A point onto a plane
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PointOntoPlane:
    """The slide "shoot a ray from P ⊥ to the plane, intersecting at P₁", step by step.

    Attributes
    ----------
    v_hat : Matrix
        v̂ = +(A, B, C)/√(A² + B² + C²) (the lecture allows ±).
    equation : Equality
        A(x₀ + a·v_x) + B(y₀ + a·v_y) + C(z₀ + a·v_z) + D = 0, for a general v̂.
    a_general : Expr
        Its solution a = −(A·x₀ + B·y₀ + C·z₀ + D)/(A·v_x + B·v_y + C·v_z).
    a : Expr
        The solution for v̂ = +n̂: a = −(A·x₀ + B·y₀ + C·z₀ + D)/√(A² + B² + C²).
    a_flipped : Expr
        The solution for −v̂, which is −a: the sign rule "if a < 0 use −v̂" makes the
        parameter |a|, the distance from P to the plane.
    distance : Expr
        |A·x₀ + B·y₀ + C·z₀ + D| / √(A² + B² + C²).
    P1 : Matrix
        P + a·v̂, the same point for either sign of v̂.
    """

    v_hat: sp.Matrix
    equation: sp.Equality
    a_general: sp.Expr
    a: sp.Expr
    a_flipped: sp.Expr
    distance: sp.Expr
    P1: sp.Matrix


@lru_cache(maxsize=None)
def point_onto_plane() -> PointOntoPlane:
    """Derive P₁, the orthogonal projection of P = (x₀, y₀, z₀) onto A·x + B·y + C·z + D = 0.

    See Also
    --------
    numeric.project_point_onto_plane, numeric.perpendicular_ray,
    figures.point_onto_plane; notebook 01
    """
    v = sp.Matrix([v_x, v_y, v_z])
    equation = sp.Eq(plane_equation(P + a * v), 0)
    (a_general,) = sp.solve(equation, a)
    v_hat = n / norm(n)
    substitute_plus = dict(zip((v_x, v_y, v_z), v_hat))
    substitute_minus = dict(zip((v_x, v_y, v_z), -v_hat))
    a_plus = sp.simplify(a_general.subs(substitute_plus))
    a_minus = sp.simplify(a_general.subs(substitute_minus))
    distance = sp.Abs(plane_equation(P)) / norm(n)
    P1 = sp.simplify(P + a_plus * v_hat)
    return PointOntoPlane(v_hat, equation, a_general, a_plus, a_minus, distance, P1)


# --------------------------------------------------------------------------------------
# A segment onto a plane
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SegmentOntoPlane:
    """Project PQ, Q = P + l·û, orthogonally: t as a function of l.

    Attributes
    ----------
    Q : Matrix
        P + l·û.
    equation_b : Equality
        A((x₀ + l·u_x) + b·v_x) + … + D = 0 with v̂ = +n̂.
    a, b : Expr
        The ray parameters of P₁ and Q₁.
    P1, Q1 : Matrix
    t_squared : Expr
        |Q₁ − P₁|², as derived.
    t : Expr
        l·√(|û|² − (û·n̂)²), the derived length in closed form for any û, which is
        l·√(1 − (û·n̂)²) for a unit û.
    t_unit : Expr
        l·√(1 − (û·n̂)²), the closed form the lecture expects.
    proof : Expr
        t_squared − t², simplified: exactly 0 for every û.
    unit_proof : Expr
        t² − t_unit², factored: l²·(|û|² − 1), zero when û is a unit vector.
    """

    Q: sp.Matrix
    equation_b: sp.Equality
    a: sp.Expr
    b: sp.Expr
    P1: sp.Matrix
    Q1: sp.Matrix
    t_squared: sp.Expr
    t: sp.Expr
    t_unit: sp.Expr
    proof: sp.Expr
    unit_proof: sp.Expr


@lru_cache(maxsize=None)
def segment_onto_plane() -> SegmentOntoPlane:
    """Derive t(l) for the orthogonal projection of PQ, Q = P + l·û, onto the plane.

    See Also
    --------
    numeric.project_segment_onto_plane, figures.segment_onto_plane; notebook 02
    """
    point = point_onto_plane()
    v_hat = point.v_hat
    Q = P + l * u
    equation_b = sp.Eq(plane_equation(Q + b * v_hat), 0)
    (b_solution,) = sp.solve(equation_b, b)
    b_solution = sp.simplify(b_solution)
    P1 = point.P1
    Q1 = sp.simplify(Q + b_solution * v_hat)
    difference = Q1 - P1
    t_squared = sp.simplify(difference.dot(difference))
    unit_normal_dot_u = u.dot(n) / norm(n)
    t_closed = l * sp.sqrt(u.dot(u) - unit_normal_dot_u**2)
    t_unit = l * sp.sqrt(1 - unit_normal_dot_u**2)
    proof = sp.simplify(t_squared - t_closed**2)
    unit_proof = sp.factor(sp.simplify(t_closed**2 - t_unit**2))
    return SegmentOntoPlane(Q, equation_b, point.a, b_solution, P1, Q1, t_squared,
                            t_closed, t_unit, proof, unit_proof)


# --------------------------------------------------------------------------------------
# Perspective projection from a camera onto a screen
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PerspectiveProjection:
    """Project P and PQ from the camera onto the screen A·x + B·y + C·z + D = 0.

    The workbook's own helper letters (not the lecture's; ``h`` is the sphere centre's x
    elsewhere) are p = P − camera, s = n·p (the signed depth of P, times |n|), μ = n·û and
    d_s = −(n·camera + D) (the signed depth of the screen, times |n|). Both depths are
    measured along n, so their signs depend on which way n points: the screen z = 2 seen
    from the origin, written as (0, 0, −1, 2), gives s = −3 for P at z = 3 and d_s = −2.
    What does not depend on it: P is in front of the camera ⇔ d_s·s > 0, and P₁ is P
    pulled towards the camera by the depth ratio d_s/s.

    Attributes
    ----------
    v_hat, w_hat : Matrix
        The unit directions from the camera to P and to Q (ŵ contains l).
    equation_a, equation_b : Equality
        A(x_c + a·v_x) + … + D = 0 and A(x_c + b·w_x) + … + D = 0.
    a, b : Expr
        Their solutions as derived, which simplify to a = d_s·|p|/s and b likewise for Q.
    P1, Q1 : Matrix
        camera + a·v̂ = camera + (d_s/s)·p and camera + b·ŵ.
    t_squared : Expr
        |Q₁ − P₁|² as derived.
    t : Expr
        The closed form |d_s|·l·|s·û − μ·p| / (|s|·|s + l·μ|): not linear in l unless μ = 0
        (û parallel to the screen) or s·û = μ·p (the segment lies along the line of sight
        through P, and t = 0 for every l).
    proof : Matrix
        The numerators of (Q₁ − P₁) − d_s·l·(s·û − μ·p)/(s·(s + l·μ)) over one
        denominator, expanded: exactly the zero vector, so t = |Q₁ − P₁| is the closed form.
    t_limit : Expr
        lim t(l) for l → ∞, derived from ``t`` under ``limit_condition`` (μ·s > 0, Q
        moves away from the camera's plane): |d_s|·|s·û − μ·p| / (s·μ), the distance from
        P₁ to the vanishing point. For μ·s < 0 there is no such limit: t grows without
        bound as l → −s/μ (``blow_up_length``), where Q reaches the camera's plane.
    vanishing_point : Matrix
        camera + (d_s/μ)·û, where every line along û runs to on the screen.
    second_derivative : Expr
        d²t/dl² of ``t_in_front``: −2·|d_s|·|s·û − μ·p|·μ / (s + l·μ)³. Its sign is
        −sign(μ·s): t is concave for a receding segment (μ·s > 0), convex for an
        approaching one (μ·s < 0), and it is zero for every l exactly when μ = 0 (t is
        linear) or s·û = μ·p (the segment lies along the line of sight through P: t ≡ 0).
    p, s, mu, screen_depth : Matrix, Expr, Expr, Expr
        The helpers p = P − camera, s = n·p, μ = n·û and d_s = −(n·camera + D).
    in_front_condition : Boolean
        d_s·s > 0 and s·(s + l·μ) > 0: P in front of the camera (on the screen's side of
        the camera's plane) and Q on the same side as P, so the whole segment is in front
        of the camera.
    same_side_condition : Relational
        s·(s + l·μ) > 0 alone: P and Q on the same side of the camera's plane, which is
        all that ``t_in_front`` needs. It does not look at the screen: for a segment
        entirely behind the camera it holds too.
    t_in_front : Expr
        ``t`` with |s|·|s + l·μ| replaced by s·(s + l·μ), exact under
        ``same_side_condition`` (and so under ``in_front_condition``).
    limit_condition : Relational
        μ·s > 0, the condition under which ``t_limit`` is the limit of t.
    blow_up_length : Expr
        −s/μ: for μ·s < 0 (an approaching segment) Q reaches the camera's plane there and
        t → ∞.
    """

    v_hat: sp.Matrix
    w_hat: sp.Matrix
    equation_a: sp.Equality
    equation_b: sp.Equality
    a: sp.Expr
    b: sp.Expr
    P1: sp.Matrix
    Q1: sp.Matrix
    t_squared: sp.Expr
    t: sp.Expr
    proof: sp.Expr
    t_limit: sp.Expr
    vanishing_point: sp.Matrix
    second_derivative: sp.Expr
    p: sp.Matrix
    s: sp.Expr
    mu: sp.Expr
    screen_depth: sp.Expr
    in_front_condition: sp.Rel
    t_in_front: sp.Expr
    limit_condition: sp.Rel
    blow_up_length: sp.Expr
    same_side_condition: sp.Rel = sp.true


@lru_cache(maxsize=None)
def perspective_projection() -> PerspectiveProjection:
    """Derive P₁, Q₁ and t(l) for the perspective projection of PQ, Q = P + l·û.

    See Also
    --------
    numeric.perspective_project_point, numeric.perspective_project_segment,
    numeric.vanishing_point, figures.perspective; notebook 03
    """
    v = sp.Matrix([v_x, v_y, v_z])
    w = sp.Matrix([w_x, w_y, w_z])
    p = P - camera
    Q = P + l * u
    q = Q - camera
    v_hat = p / norm(p)
    w_hat = q / norm(q)
    equation_a = sp.Eq(plane_equation(camera + a * v), 0)
    equation_b = sp.Eq(plane_equation(camera + b * w), 0)
    (a_general,) = sp.solve(equation_a, a)
    (b_general,) = sp.solve(equation_b, b)
    a_solution = a_general.subs(dict(zip((v_x, v_y, v_z), v_hat)))
    b_solution = b_general.subs(dict(zip((w_x, w_y, w_z), w_hat)))
    # Write |p| and |q| as positive symbols while multiplying out a·v̂ and b·ŵ: the
    # lengths cancel (a·v̂ = d_s·p/s), which keeps P₁ and Q₁ rational and SymPy fast.
    p_length, q_length = sp.symbols("|p| |q|", positive=True)
    a_times_v = (a_general.subs(dict(zip((v_x, v_y, v_z), p / p_length))) * p / p_length)
    b_times_w = (b_general.subs(dict(zip((w_x, w_y, w_z), q / q_length))) * q / q_length)
    P1 = camera + a_times_v.applyfunc(sp.together)
    Q1 = camera + b_times_w.applyfunc(sp.together)
    difference = Q1 - P1
    t_squared = difference.dot(difference)

    screen_depth = -(n.dot(camera) + D)
    s = n.dot(p)
    mu = n.dot(u)
    image_direction = s * u - mu * p
    t_closed = (sp.Abs(screen_depth) * l * norm(image_direction)
                / (sp.Abs(s) * sp.Abs(s + l * mu)))
    # Q₁ − P₁ = d_s·l·(s·û − μ·p) / (s·(s + l·μ)) as vectors, hence t = |Q₁ − P₁| above.
    # Over one denominator the difference is a polynomial identity in its numerator,
    # which expanding proves much faster than cancelling the rational function.
    proof = (difference - screen_depth * l * image_direction / (s * (s + l * mu))).applyfunc(
        lambda component: sp.expand(sp.numer(sp.together(component))))

    # The explicit assumption: P and Q on the same side of the camera's plane. Then
    # s and s + l·μ have one sign, and |s|·|s + l·μ| = s·(s + l·μ) exactly; t is smooth
    # in l there, so it can be differentiated and its limit taken without |·|.
    same_side_condition = sp.StrictGreaterThan(s * (s + l * mu), 0)
    # In front of the camera also needs P on the screen's side: d_s and s of one sign.
    in_front_condition = sp.And(sp.StrictGreaterThan(screen_depth * s, 0), same_side_condition)
    t_in_front = t_closed.xreplace({sp.Abs(s): s, sp.Abs(s + l * mu): s + l * mu})
    second_derivative = sp.together(sp.diff(t_in_front, l, 2))
    # l → ∞ stays in front of the camera only when μ·s > 0 (s + l·μ never changes sign).
    # Put l = 1/ε and let ε → 0: the rational part has no other l in it.
    epsilon = sp.Dummy("epsilon", positive=True)
    t_limit = sp.together(t_in_front.subs(l, 1 / epsilon)).subs(epsilon, 0)
    limit_condition = sp.StrictGreaterThan(mu * s, 0)
    (blow_up_length,) = sp.solve(s + l * mu, l)
    vanishing = camera + (screen_depth / mu) * u
    return PerspectiveProjection(v_hat, w_hat, equation_a, equation_b, a_solution, b_solution,
                                 P1, Q1, t_squared, t_closed, proof, t_limit, vanishing,
                                 second_derivative, p, s, mu, screen_depth, in_front_condition,
                                 t_in_front, limit_condition, blow_up_length, same_side_condition)


# --------------------------------------------------------------------------------------
# Symbols of the spheres half: centre (h, k, l), radius r, angles θ and φ,
# eye E = (x₀, y₀, z₀), ray v̂, quadratic a·t² + b·t + c = 0.
# --------------------------------------------------------------------------------------

h, k = sp.symbols("h k", real=True)
l_centre = sp.Symbol("l", real=True)  # the centre's z: the lecture's l, not a length
r = sp.Symbol("r", positive=True)
theta = sp.Symbol("theta", real=True)
phi = sp.Symbol("phi", real=True)
# The quadratic's a, b, c. Symbols with the same name and assumptions are the same
# symbol in SymPy, so an extra assumption keeps them apart from the ray parameters a, b.
a_coef, b_coef, c_coef = sp.symbols("a b c", real=True, quadratic_coefficient=True)


def sphere_implicit() -> sp.Equality:
    """(x − h)² + (y − k)² + (z − l)² = r², the implicit form."""
    return sp.Eq((x - h) ** 2 + (y - k) ** 2 + (z - l_centre) ** 2, r**2)


def _u_r() -> sp.Matrix:
    return sp.Matrix([sp.sin(theta) * sp.cos(phi), sp.sin(theta) * sp.sin(phi), sp.cos(theta)])


def sphere_parametric() -> sp.Matrix:
    """(h, k, l) + r·û_r(θ, φ), the parametric form through spherical coordinates.

    See Also
    --------
    numeric.spherical_point, figures.sphere; notebook 04
    """
    return sp.Matrix([h, k, l_centre]) + r * _u_r()


@dataclass(frozen=True)
class SphericalBasis:
    """û_r, û_θ, û_φ as normalised partial derivatives of the parametric form.

    Attributes
    ----------
    u_r, u_theta, u_phi : Matrix
    scale_factors : tuple of Expr
        |∂X/∂r| = 1, |∂X/∂θ| = r, |∂X/∂φ| = r·sin θ (for 0 < θ < π).
    gram : Matrix
        The 3×3 matrix of dot products, simplified: the identity exactly when the
        basis is orthonormal.
    handedness : Matrix
        û_r × û_θ − û_φ, simplified: zero exactly when the basis is right-handed.
    """

    u_r: sp.Matrix
    u_theta: sp.Matrix
    u_phi: sp.Matrix
    scale_factors: tuple[sp.Expr, sp.Expr, sp.Expr]
    gram: sp.Matrix
    handedness: sp.Matrix


def _unit_partial(X: sp.Matrix, symbol: sp.Symbol) -> tuple[sp.Matrix, sp.Expr]:
    derivative = X.diff(symbol)
    length = sp.sqrt(sp.trigsimp(sp.expand(derivative.dot(derivative))))
    # 0 < θ < π away from the poles, so |sin θ| = sin θ.
    length = sp.simplify(length).replace(sp.Abs, lambda argument: argument)
    return (derivative / length).applyfunc(sp.simplify), length


def spherical_basis(polar: sp.Symbol = theta, azimuth: sp.Symbol = phi) -> SphericalBasis:
    """Derive (û_r, û_θ, û_φ) and prove them orthonormal and right-handed.

    Parameters
    ----------
    polar, azimuth : Symbol
        Which symbol is the polar angle (from +z) and which the azimuth. The slide's
        convention is θ polar, φ azimuth; ``spherical_basis(phi, theta)`` swaps them,
        and the handedness check then fails: the basis turns left-handed.

    See Also
    --------
    numeric.spherical_basis, figures.sphere_basis; notebook 04
    """
    for name, angle in (("polar", polar), ("azimuth", azimuth)):
        if not isinstance(angle, sp.Symbol):
            raise TypeError(f"{name} must be a SymPy Symbol (theta or phi), not {angle!r}")
    if polar == azimuth:
        raise ValueError(f"polar and azimuth are both {polar}; the polar angle and the azimuth "
                         "must be two different symbols (θ and φ)")
    return _spherical_basis(polar, azimuth)


@lru_cache(maxsize=None)
def _spherical_basis(polar: sp.Symbol, azimuth: sp.Symbol) -> SphericalBasis:
    radius = sp.Symbol("rho", positive=True)
    X = sp.Matrix([h, k, l_centre]) + radius * sp.Matrix(
        [sp.sin(polar) * sp.cos(azimuth), sp.sin(polar) * sp.sin(azimuth), sp.cos(polar)])
    u_r, scale_r = _unit_partial(X, radius)
    # The basis is named after the slide's letters: û_θ follows θ, û_φ follows φ,
    # whichever of them is the polar angle in this call.
    if polar == theta:
        u_theta, scale_theta = _unit_partial(X, polar)
        u_phi, scale_phi = _unit_partial(X, azimuth)
    else:
        u_theta, scale_theta = _unit_partial(X, azimuth)
        u_phi, scale_phi = _unit_partial(X, polar)
    scale_factors = tuple(s.subs(radius, r) for s in (scale_r, scale_theta, scale_phi))
    frame = [u_r, u_theta, u_phi]
    gram = sp.Matrix(3, 3, lambda i, j: sp.simplify(frame[i].dot(frame[j])))
    handedness = (u_r.cross(u_theta) - u_phi).applyfunc(sp.simplify)
    return SphericalBasis(u_r, u_theta, u_phi, scale_factors, gram, handedness)


def tangent_plane():
    """The tangent plane at P(θ, φ): normal û_r through P, and why û_θ, û_φ lie in it.

    Returns
    -------
    equation : Equality
        û_r · ((x, y, z) − P) = 0.
    coefficients : tuple of Expr
        (A, B, C, D) with (A, B, C) = û_r and D = −û_r·P = −(û_r·(h, k, l) + r).
    tangent_check : Expr
        û_r · (a·û_θ + b·û_φ), simplified: exactly 0 for every a and b, so every
        such vector lies in the tangent plane.

    See Also
    --------
    numeric.tangent_plane, figures.sphere_basis; notebook 04
    """
    basis = spherical_basis()
    point = sphere_parametric()
    X = sp.Matrix([x, y, z])
    equation = sp.Eq(sp.simplify(basis.u_r.dot(X - point)), 0)
    D_value = sp.simplify(-basis.u_r.dot(point))
    coefficients = (basis.u_r[0], basis.u_r[1], basis.u_r[2], D_value)
    tangent_check = sp.simplify(basis.u_r.dot(a * basis.u_theta + b * basis.u_phi))
    return equation, coefficients, tangent_check


# --------------------------------------------------------------------------------------
# Ray–sphere intersection
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RaySphere:
    """Substitute the ray E + t·v̂ into the implicit form and solve for t.

    Attributes
    ----------
    quadratic : Expr
        The implicit form with the ray substituted, as a·t² + b·t + c (= 0).
    a, b, c : Expr
        a = v̂·v̂, b = 2·v̂·(E − centre), c = |E − centre|² − r².
    roots : tuple of Expr
        t = −b/2a − √(b² − 4ac)/2a and t = −b/2a + √(b² − 4ac)/2a.
    discriminant : Expr
        b² − 4ac.
    cases : dict
        "two": b² − 4ac > 0 (P1, P2); "tangent": b² − 4ac = 0 (P1 = P2);
        "none": b² − 4ac < 0 (no intersection).
    half_b : Expr
        b′ = b/2 = v̂·(E − centre).
    half_b_roots : tuple of Expr
        For a unit v̂ (a = 1): t = −b′ ∓ √(b′² − c).
    half_b_check : Expr
        (b² − 4ac)/4 − (b′² − a·c), exactly 0.
    rtg_identity : Expr
        (b′² − c) − (r² − |f − (f·v̂)v̂|²) with f = E − centre: it factors as
        (f·v̂)²·(|v̂|² − 1), so it is 0 for a unit v̂; the Ray Tracing Gems form.
    vieta : tuple of Expr
        t1 + t2 + b/a and t1·t2 − c/a, simplified: both exactly 0.
    """

    quadratic: sp.Expr
    a: sp.Expr
    b: sp.Expr
    c: sp.Expr
    roots: tuple[sp.Expr, sp.Expr]
    discriminant: sp.Expr
    cases: dict
    half_b: sp.Expr
    half_b_roots: tuple[sp.Expr, sp.Expr]
    half_b_check: sp.Expr
    rtg_identity: sp.Expr
    vieta: tuple[sp.Expr, sp.Expr]


@lru_cache(maxsize=None)
def ray_sphere() -> RaySphere:
    """Derive the lecture's quadratic a·t² + b·t + c = 0 and its discriminant cases.

    See Also
    --------
    numeric.intersect_ray_sphere, figures.ray_sphere; notebook 05
    """
    E = sp.Matrix([x_0, y_0, z_0])
    v = sp.Matrix([v_x, v_y, v_z])
    centre = sp.Matrix([h, k, l_centre])
    ray = E + t * v
    implicit = sphere_implicit()
    substituted = sp.expand(implicit.lhs.subs({x: ray[0], y: ray[1], z: ray[2]}) - implicit.rhs)
    polynomial = sp.Poly(substituted, t)
    a_value, b_value, c_value = (sp.factor(coefficient) for coefficient in polynomial.all_coeffs())
    f = E - centre
    a_value = sp.simplify(a_value)
    b_value = 2 * v.dot(f)
    c_value = f.dot(f) - r**2
    # Written in vector form for display; checked against the collected polynomial.
    for collected, vector_form in zip(polynomial.all_coeffs(), (v.dot(v), b_value, c_value)):
        if sp.expand(collected - vector_form) != 0:
            raise RuntimeError("the collected quadratic disagrees with its vector form")
    discriminant = b_coef**2 - 4 * a_coef * c_coef
    roots = (-b_coef / (2 * a_coef) - sp.sqrt(discriminant) / (2 * a_coef),
             -b_coef / (2 * a_coef) + sp.sqrt(discriminant) / (2 * a_coef))
    cases = {
        "two": sp.StrictGreaterThan(discriminant, 0),
        "tangent": sp.Eq(discriminant, 0),
        "none": sp.StrictLessThan(discriminant, 0),
    }
    half_b = sp.Symbol("b'", real=True)
    half_b_roots = (-half_b - sp.sqrt(half_b**2 - c_coef), -half_b + sp.sqrt(half_b**2 - c_coef))
    half_b_check = sp.expand(discriminant.subs(b_coef, 2 * half_b) / 4 - (half_b**2 - a_coef * c_coef))
    closest = f - f.dot(v) * v
    rtg_difference = sp.expand((v.dot(f)) ** 2 - c_value - (r**2 - closest.dot(closest)))
    rtg_identity = sp.factor(rtg_difference)
    vieta = (sp.simplify(roots[0] + roots[1] + b_coef / a_coef),
             sp.simplify(sp.expand(roots[0] * roots[1]) - c_coef / a_coef))
    return RaySphere(substituted, a_value, b_value, c_value, roots, discriminant, cases,
                     v.dot(f), half_b_roots, half_b_check, rtg_identity, vieta)
