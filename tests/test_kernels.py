"""intersect_ray_sphere block by block (course.numeric.RAYS_PER_BLOCK) against one pass of the
clear formula over all rays, bit for bit; and intersect_ray_sphere at every representable scale.

The expectations at extreme scales come from the hand-worked ×1 case: an eye 5 in front of
the unit sphere, looking at its centre, meets it at t = 4 and t = 6 (P1 = (0, 0, −1),
P2 = (0, 0, 1)). Scaling every length by s scales t, P1 and P2 by s exactly when s is a
power of two, and to within one rounding otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest

from course import numeric
from course.numeric import intersect_ray_sphere


def _same(first, second) -> bool:
    return all(np.array_equal(a, b) if np.asarray(a).dtype.kind == "U"
               else np.array_equal(a, b, equal_nan=True) for a, b in zip(first, second))


def _one_pass(eye, d, centre, r):
    """The clear formula over all rays at once: numeric.ray_sphere_hits in one call."""
    code, t1, t2, P1, P2, t_visible, discriminant = numeric.ray_sphere_hits(
        np.asarray(eye, dtype=float), d, np.asarray(centre, dtype=float), r)
    case = np.array(["none", "tangent", "two"])[code]
    return numeric.RaySphereIntersection(case, t1, t2, P1, P2, t_visible, discriminant)


def _rays(seed: int, count: int, distance: float, r: float, grazing: bool, at_origin: bool = False):
    rng = np.random.default_rng(seed)
    centre = np.zeros(3) if at_origin else rng.uniform(-1, 1, 3) * distance * 0.1
    eye = centre + rng.normal(size=3) * distance
    towards = centre - eye
    aim = centre + rng.normal(size=(count, 3)) * r * 1.3
    if grazing:
        # Rays aimed past the centre at exactly r (a tangent) and a hair off it.
        sideways = np.cross(towards / np.max(np.abs(towards)), rng.normal(size=(count, 3)))
        sideways /= np.linalg.norm(sideways, axis=1)[:, None]
        aim = centre + sideways * r * (1 + rng.choice([0.0, 1e-12, -1e-12, 1e-5, -1e-5], count))[:, None]
    return eye, _exact_units(aim - eye), centre, r


def _exact_units(d):
    """Unit rows whose length is exactly 1.0 in float64, so that intersect_ray_sphere uses them
    as they are (it normalises otherwise) and both paths see the same v̂."""
    d = d / np.max(np.abs(d), axis=1)[:, None]
    for _ in range(3):
        d = d / np.sqrt(np.einsum("ij,ij->i", d, d))[:, None]
    return d[np.sqrt(np.einsum("ij,ij->i", d, d)) == 1.0]


@pytest.mark.parametrize("distance, r", [(5.0, 1.0), (1e6, 0.1), (1e-3, 1e-4), (3e200, 1e199),
                                         (4e-300, 1e-301)],
                         ids=["near", "far-small", "tiny", "huge", "subnormal-squares"])
@pytest.mark.parametrize("grazing", [False, True], ids=["spread", "grazing"])
def test_blocked_kernel_equals_the_clear_formula_bit_for_bit(distance, r, grazing, monkeypatch):
    eye, d, centre, radius = _rays(1, 5000, distance, r, grazing)
    clear = _one_pass(eye, d, centre, radius)
    monkeypatch.setattr(numeric, "RAYS_PER_BLOCK", 777)
    blocked = intersect_ray_sphere(eye, d, centre, radius)
    assert _same(clear, blocked)
    assert set(np.unique(clear.case)) >= ({"two", "none"} if not grazing else {"two"})


def test_blocked_kernel_equals_the_clear_formula_with_one_eye_per_ray(monkeypatch):
    rng = np.random.default_rng(2)
    eyes = rng.uniform(-10, 10, (3000, 3))
    d = _exact_units(rng.normal(size=(3000, 3)))
    eyes = eyes[:len(d)]
    clear = _one_pass(eyes, d, [0.5, -0.2, 0.1], 3.0)
    monkeypatch.setattr(numeric, "RAYS_PER_BLOCK", 500)
    assert _same(clear, intersect_ray_sphere(eyes, d, [0.5, -0.2, 0.1], 3.0))


@pytest.mark.parametrize("s", [2.0 ** 530, 2.0 ** -1000, 2.0 ** -530], ids=["2^530", "2^-1000", "2^-530"])
def test_far_outside_the_float_range_of_squares_t_and_points_scale_exactly(s):
    hit = intersect_ray_sphere([0, 0, -5 * s], [0, 0, 1], [0, 0, 0], s)
    assert hit.case == "two"
    assert (hit.t1, hit.t2, hit.t_visible) == (4 * s, 6 * s, 4 * s)
    assert hit.P1.tolist() == [0.0, 0.0, -s] and hit.P2.tolist() == [0.0, 0.0, s]


@pytest.mark.parametrize("s", [1e160, 1e-300, 1e-160], ids=["1e160", "1e-300", "1e-160"])
def test_the_issue_scales_give_the_right_answer(s):
    hit = intersect_ray_sphere([0, 0, -5 * s], [0, 0, 1], [0, 0, 0], s)
    assert hit.case == "two"
    # Within one rounding of 4s and 6s (5·s and s are each rounded once from the decimals).
    assert hit.t1 == pytest.approx(4 * s, rel=4e-16) and hit.t2 == pytest.approx(6 * s, rel=4e-16)
    assert np.allclose(hit.P1, [0, 0, -s], rtol=4e-16, atol=0)


def test_a_grazing_ray_at_1e160_is_tangent_and_a_miss_is_none():
    s = 1e160
    tangent = intersect_ray_sphere([s, 0, -5 * s], [0, 0, 1], [0, 0, 0], s)
    miss = intersect_ray_sphere([1.1 * s, 0, -5 * s], [0, 0, 1], [0, 0, 0], s)
    assert tangent.case == "tangent" and tangent.t1 == tangent.t2 == pytest.approx(5 * s, rel=1e-15)
    assert miss.case == "none" and np.isnan(miss.t1)


@pytest.mark.parametrize("distance", [1e3, 1e7, 1e10])
def test_hit_points_lie_on_the_sphere_to_a_few_ulp_of_r_however_far_the_eye(distance):
    # A sphere of r = 0.1 at the origin, seen from far away (the issue's example at 1e7).
    eye, d, centre, r = _rays(3, 2000, distance, 0.1, False, at_origin=True)
    hit = intersect_ray_sphere(eye, d, centre, r)
    seen = hit.case == "two"
    assert seen.sum() > 100
    for P in (hit.P1[seen], hit.P2[seen]):
        off_surface = np.abs(np.linalg.norm(P, axis=1) - r) / r
        assert off_surface.max() <= 4e-16


def test_points_are_the_reprojection_of_every_ray_that_meets_and_nan_for_the_rest(monkeypatch):
    # Only the rays that meet the sphere are re-projected. From E = (0, 0, −5) the unit
    # sphere at the origin subtends sin α = 1/5: rays at α are tangents, and random rays
    # around the axis hit and miss, so both the rows computed and those left NaN are checked.
    eye, centre, r = np.array([0.0, 0.0, -5.0]), np.zeros(3), 1.0
    rng = np.random.default_rng(4)
    spread = rng.normal(size=(3000, 3)) * [0.25, 0.25, 0.0] + [0.0, 0.0, 1.0]
    around = rng.uniform(0.0, 2.0 * np.pi, 200)
    tangents = np.stack([0.2 * np.cos(around), 0.2 * np.sin(around), np.full(200, np.sqrt(0.96))], axis=1)
    d = _exact_units(np.concatenate([spread, tangents]))
    monkeypatch.setattr(numeric, "RAYS_PER_BLOCK", 640)
    hit = intersect_ray_sphere(eye, d, centre, r)
    met = hit.case != "none"
    assert 100 < met.sum() < len(d) - 100 and np.any(hit.case == "tangent")
    for t, P in ((hit.t1, hit.P1), (hit.t2, hit.P2)):
        # (h, k, l) + r·(P − (h, k, l))/|P − (h, k, l)| with P = E + t·v̂, in the kernel's order.
        offset = [(t * d[:, axis] + (eye[axis] - centre[axis])) / r for axis in range(3)]
        length = np.sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2])
        expected = np.stack([(offset[axis] / length) * r + centre[axis] for axis in range(3)], axis=1)
        assert np.array_equal(P[met], expected[met])
        assert np.all(np.isnan(P[~met]))
