"""The checks' texts say what is true for the data they judge (issue: the lecture exactly right).

Each test names the slip or the case, gives an answer worked out by hand, and asserts the
verdict and the words of its feedback: a hint that blames the wrong thing, states the
answer, or a ✓ text that holds only for other data fails here.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from course import checks
from course.symbolic import l

SCREEN = (0, 0, 1, -1)  # the screen z = 1 of exercise set 03, the camera at the origin


def _engine_function(name):
    """A private helper of the checks, wherever the checks package keeps it."""
    if hasattr(checks, name):
        return getattr(checks, name)
    import importlib
    import pkgutil

    for module in pkgutil.iter_modules(checks.__path__):
        found = getattr(importlib.import_module(f"{checks.__name__}.{module.name}"), name, None)
        if found is not None:
            return found
    raise AttributeError(name)


def verdict(feedback):
    return feedback.status, str(feedback)


# --------------------------------------------------------------------------------------
# _capitalised never changes the case of a symbol
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("hint", ["b² − 4ac > 0, but both roots are negative", "t1 < 0 is behind the eye",
                                  "t = l only when PQ is parallel", "û must be a unit vector",
                                  "θ measures from +z", "a = v̂·v̂ is 1 only for a unit v̂",
                                  "d_s is a signed depth", "|t1| is not a hit"])
def test_capitalised_keeps_every_symbol_as_it_is(hint):
    assert _engine_function("_capitalised")(hint) == hint


@pytest.mark.parametrize("hint, expected", [("your a has the wrong sign", "Your a has the wrong sign"),
                                            ("that is not t(l)", "That is not t(l)"),
                                            ("in float32 the slide formula", "In float32 the slide formula")])
def test_capitalised_starts_a_plain_word_with_a_capital(hint, expected):
    assert _engine_function("_capitalised")(hint) == expected


# --------------------------------------------------------------------------------------
# 4.4 tangent_plane: the sign slip D = +û_r·P is caught and named
# --------------------------------------------------------------------------------------

S3 = math.sqrt(3)
SPHERE_44 = dict(centre=(1, 2, 3), r=2, theta=math.pi / 3, phi=math.pi / 2)
# û_r = (0, √3/2, 1/2), P = (1, 2 + √3, 4): û_r·P = √3·(2 + √3)/2 + 2 = 3.5 + √3 ≈ 5.232.


def test_tangent_plane_sign_slip_gets_its_own_hint():
    status, text = verdict(checks.tangent_plane([0, S3 / 2, 0.5, 3.5 + S3], **SPHERE_44))
    assert status == "wrong"
    assert "wrong sign" in text and "through P" in text
    assert "reflection" not in text and "D = −û_r·P" not in text  # no answer handed over


def test_tangent_plane_through_the_centre_is_named():
    # û_r·(h, k, l) = √3 + 1.5: the plane with that D goes through the centre.
    status, text = verdict(checks.tangent_plane([0, S3 / 2, 0.5, -(1.5 + S3)], **SPHERE_44))
    assert status == "wrong" and "through the centre" in text


def test_tangent_plane_right_answer_still_passes():
    assert checks.tangent_plane([0, S3 / 2, 0.5, -(3.5 + S3)], **SPHERE_44).status == "correct"


# --------------------------------------------------------------------------------------
# 3.4 perspective_t_of_l: the ✓ text and the hint follow the case of the data
# --------------------------------------------------------------------------------------


def test_t_of_l_for_a_direction_parallel_to_the_screen_accepts_a_linear_answer():
    # P = (1, 0, 2), û = (1, 0, 0): μ = 0, d_s = 1, s = 2, so t = l/2 exactly.
    status, text = verdict(checks.perspective_t_of_l(l / 2, (1, 0, 2), (1, 0, 0), (0, 0, 0), SCREEN))
    assert status == "correct"
    assert "parallel to the screen" in text and "not linear" not in text
    assert "finite limit" not in text


def test_t_of_l_receding_says_less_than_twice():
    # P = (1, 0, 2), û = (0, 0, 1): s = 2, μ = 1, t = l/(2(2 + l)), concave.
    status, text = verdict(checks.perspective_t_of_l(l / 6, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN))
    assert status == "wrong" and "less than twice" in text and "μ·s > 0" in text
    right = l / (2 * (2 + l))
    status, text = verdict(checks.perspective_t_of_l(right, (1, 0, 2), (0, 0, 1), (0, 0, 0), SCREEN))
    assert status == "correct" and "finite limit" in text


def test_t_of_l_approaching_says_more_than_twice_and_unbounded():
    # P = (1, 0, 6), û = (0, 0, −1): s = 6, μ = −1, t = l/(6(6 − l)), convex, ∞ at l = 6.
    status, text = verdict(checks.perspective_t_of_l(l / 30, (1, 0, 6), (0, 0, -1), (0, 0, 0), SCREEN))
    assert status == "wrong" and "more than twice" in text and "less than twice" not in text
    right = l / (6 * (6 - l))
    status, text = verdict(checks.perspective_t_of_l(right, (1, 0, 6), (0, 0, -1), (0, 0, 0), SCREEN))
    assert status == "correct" and "without bound" in text and "finite limit" not in text
    assert "6" in text  # l → −s/μ = 6


def test_t_of_l_along_the_line_of_sight_is_zero():
    # P = (0, 0, 3), û = (0, 0, 1): s·û = μ·p, the image is the point P₁ for every l.
    status, text = verdict(checks.perspective_t_of_l(sp.Integer(0) * l, (0, 0, 3), (0, 0, 1), (0, 0, 0), SCREEN))
    assert status == "correct" and "0 for every l" in text


# --------------------------------------------------------------------------------------
# 1.3 sign_rule: the right v̂ with a of the wrong sign is not blamed on v̂
# --------------------------------------------------------------------------------------

# P = (4, 5, 6), the plane x + 2y + 2z − 7 = 0: n·P + D = 19 > 0, so the ray towards the
# plane is v̂ = −(1, 2, 2)/3 and a = 19/3.
SIGN_RULE = dict(P=(4, 5, 6), plane=(1, 2, 2, -7))


def test_sign_rule_right_v_wrong_sign_of_a_says_v_is_right():
    status, text = verdict(checks.sign_rule(-np.array([1, 2, 2]) / 3, -19 / 3, **SIGN_RULE))
    assert status == "wrong"
    assert "your v̂ is right" in text and "goes away from the plane" not in text


def test_sign_rule_right_v_wrong_sign_of_a_with_the_exercise_data():
    # Exercise 1.3: P = (2, 2, 2), x + 2y + 2z − 3 = 0, n·P + D = 7: v̂ = −n̂ and a = 7/3.
    status, text = verdict(checks.sign_rule(-np.array([1, 2, 2]) / 3, -7 / 3, P=(2, 2, 2), plane=(1, 2, 2, -3)))
    assert status == "wrong" and "your v̂ is right" in text and "goes away" not in text


def test_sign_rule_wrong_v_positive_a_says_the_ray_goes_away():
    status, text = verdict(checks.sign_rule(np.array([1, 2, 2]) / 3, 19 / 3, **SIGN_RULE))
    assert status == "wrong" and "goes away from the plane" in text


# --------------------------------------------------------------------------------------
# Hints point to the idea and the next step, not to the answer
# --------------------------------------------------------------------------------------


def test_unnormalised_normal_hint_does_not_hand_over_the_length():
    # P = (4, 5, 6), plane x + 2y + 2z − 7: n·P + D = 19, |n| = 3, a = 19/3; 19 is the slip.
    status, text = verdict(checks.distance_to_plane(19, **SIGN_RULE))
    assert status == "wrong" and "not a distance" in text
    assert "= 3" not in text


def test_non_unit_v_hint_does_not_say_multiply_by_the_length():
    # E = (0, 0, −5), v = (0, 0, 2): the root of the unnormalised quadratic is 2, the distance 4.
    status, text = verdict(checks.visible_distance(2, (0, 0, -5), (0, 0, 2), (0, 0, 0), 1))
    assert status == "wrong" and "unit v̂" in text
    assert "multiply t by |v|" not in text and "normalise v first" not in text


def test_left_handed_basis_hint_does_not_say_flip_its_sign():
    from course.symbolic import phi, theta
    u_theta = [sp.cos(theta) * sp.cos(phi), sp.cos(theta) * sp.sin(phi), -sp.sin(theta)]
    status, text = verdict(checks.spherical_basis_vector([-c for c in u_theta], "theta"))
    assert status == "wrong" and "left-handed" in text and "Flip its sign" not in text


def test_orthogonal_cosine_hint_does_not_quote_the_closed_form():
    # P = (0, 0, 3), û = (3/5, 0, 4/5), the plane z = 0, l = 5: t = 3; the cosine slip gives 4.
    status, text = verdict(checks.orthogonal_image_length(4, (0, 0, 3), (0.6, 0, 0.8), 5, (0, 0, 1, 0)))
    assert status == "wrong" and "cosine" in text and "√(1 − (û·n̂)²)" not in text


# --------------------------------------------------------------------------------------
# 5.x visible_distance: one rule, t > 0; the eye on the surface
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("E, v, answer, expected_status", [
    ((0, 0, -1), (0, 0, 1), 2, "correct"),      # looking in: the far side at t = 2
    ((0, 0, -1), (0, 0, 1), 0, "wrong"),        # t = 0 is the eye itself
    ((0, 0, -1), (0, 0, -1), None, "correct"),  # looking out: nothing
    ((0, 0, -1), (0, 0, -1), 0, "wrong"),
    ((0, 0, -1), (1, 0, 0), None, "correct"),   # along the tangent plane: nothing
], ids=["in-2", "in-0", "out-none", "out-0", "tangent-none"])
def test_visible_distance_for_an_eye_on_the_surface(E, v, answer, expected_status):
    feedback = checks.visible_distance(answer, E, v, (0, 0, 0), 1)
    assert feedback.status == expected_status, str(feedback)
    if expected_status == "wrong":
        assert "t = 0 is the eye itself" in str(feedback)


def test_visible_distance_texts_state_the_strict_rule():
    text = str(checks.visible_distance(4, (0, 0, -5), (0, 0, 1), (0, 0, 0), 1))
    assert "t > 0" in text and "t ≥ 0" not in text


def test_visible_distance_function_rejects_the_old_rule_t_at_least_0():
    def old_rule(E, v, centre, r):
        E, v, centre = (np.asarray(x, dtype=float) for x in (E, v, centre))
        v = v / np.linalg.norm(v)
        f = E - centre
        half_b = f @ v
        delta = float(r) ** 2 - (f - half_b * v) @ (f - half_b * v)
        if delta < 0:
            return None
        for t in (-half_b - math.sqrt(delta), -half_b + math.sqrt(delta)):
            if t >= 0:
                return float(t)
        return None

    feedback = checks.visible_distance_function(old_rule)
    assert feedback.status == "wrong" and "surface" in str(feedback)
