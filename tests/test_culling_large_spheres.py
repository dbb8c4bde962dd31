"""A sphere far larger than the others gets a group of its own in culling.cluster_spheres.

Grouped with its neighbours, a ground sphere of radius 1000 (the RTIOW cover scene) makes
its group's bound ~2000 across, so every mirror ray is paired with all the small spheres
of that group. Alone, its bound is the sphere itself. The image must not change by a bit:
culling only decides which (ray, sphere) pairs get the exact test.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from course import culling
from course import raytrace as rt

ROOT = Path(__file__).resolve().parents[1]


def _rtiow_cover_scene() -> rt.Scene:
    """The benchmark's RTIOW cover scene (benchmarks/raytrace_profile.py)."""
    path = ROOT / "benchmarks" / "raytrace_profile.py"
    specification = importlib.util.spec_from_file_location("raytrace_profile_benchmark", path)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module.rtiow_cover_scene()


def ground_sphere_scene(seed: int) -> rt.Scene:
    """Small spheres, some mirrors, on a ground sphere of radius 500, seen from above."""
    rng = np.random.default_rng(seed)
    spheres = [rt.Sphere((0.0, -500.0, 0.0), 500.0, (0.5, 0.55, 0.5), mirror=0.2)]
    for number in range(60):
        r = float(rng.uniform(0.1, 0.3))
        spheres.append(rt.Sphere((float(rng.uniform(-4, 4)), r, float(rng.uniform(-4, 4))), r,
                                 tuple(float(c) for c in rng.uniform(0.2, 0.95, 3)),
                                 mirror=0.8 if number % 4 == 0 else 0.0))
    return rt.Scene(camera=rt.Camera(E=(0.0, 3.0, 8.0), screen=(0.0, -0.35, -1.0, 8.0), width=1.2),
                    light=rt.Light((4.0, 9.0, 6.0)), spheres=spheres)


def test_a_sphere_ten_times_the_median_radius_is_a_group_of_its_own():
    rng = np.random.default_rng(1)
    centres = np.vstack([[0.0, -1000.0, 0.0], rng.uniform(-5, 5, (99, 3))])
    radii = np.concatenate([[1000.0], rng.uniform(0.1, 0.3, 99)])
    clusters = culling.cluster_spheres(centres, radii)
    alone = [g for g in range(len(clusters.radii))
             if 0 in clusters.members[clusters.starts[g]:clusters.starts[g] + clusters.counts[g]]]
    assert len(alone) == 1 and clusters.counts[alone[0]] == 1
    assert clusters.radii[alone[0]] == 1000.0
    np.testing.assert_array_equal(clusters.centres[alone[0]], centres[0])
    # Every other group's bound stays the size of the small spheres' neighbourhood.
    others = np.delete(clusters.radii, alone[0])
    assert others.max() < 10.0
    assert sorted(clusters.members.tolist()) == list(range(100))


def test_without_a_large_sphere_the_groups_are_as_before():
    rng = np.random.default_rng(2)
    centres = rng.uniform(-3, 3, (200, 3))
    radii = rng.uniform(0.1, 0.5, 200)
    new = culling.cluster_spheres(centres, radii)
    old = culling.cluster_spheres(centres, radii, alone_above=None)
    for a, b in zip(new, old):
        np.testing.assert_array_equal(a, b)


def test_no_spheres_give_no_groups():
    clusters = culling.cluster_spheres(np.empty((0, 3)), np.empty(0))
    assert clusters.radii.shape == (0,) and clusters.members.shape == (0,)


@pytest.mark.parametrize("seed", [0, 1])
def test_render_with_a_ground_sphere_equals_brute_force_bit_for_bit(seed):
    scene = ground_sphere_scene(seed)
    culled = rt.render(scene, 64, 40)
    brute = rt.render(scene, 64, 40, accelerate=False)
    assert np.array_equal(culled, brute)


def test_rtiow_cover_equals_brute_force_bit_for_bit():
    scene = _rtiow_cover_scene()
    assert np.array_equal(rt.render(scene, 48, 27), rt.render(scene, 48, 27, accelerate=False))


def test_mirror_rays_of_the_rtiow_cover_meet_fewer_groups():
    """The point of the change: far fewer (mirror ray, sphere) pairs reach the exact test."""
    scene = _rtiow_cover_scene()
    centres = np.array([s.centre for s in scene.spheres], dtype=float)
    radii = np.array([s.r for s in scene.spheres])
    hits = rt.trace(scene, 96, 54)
    mirrors = np.array([s.mirror for s in scene.spheres] + [0.0])[hits.index] > 0
    P, n = hits.points[mirrors], hits.normals[mirrors]
    v = P - np.asarray(scene.camera.E)
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    reflected = v - 2.0 * np.einsum("ij,ij->i", v, n)[:, None] * n
    origins, directions = np.ascontiguousarray((P + 1e-9 * n).T), np.ascontiguousarray(reflected.T)
    counts = {}
    for alone_above in (None, culling.LARGE_SPHERE_RATIO):
        clusters = culling.cluster_spheres(centres, radii, alone_above=alone_above)
        rays, _ = culling.pairs_near_rays(origins, directions, clusters, scale=1000.0)
        counts[alone_above] = len(rays)
    # Measured: 0.66 of the pairs (the ground's 30 neighbours are no longer paired with
    # every mirror ray); grouped with them, the ground would keep the ratio at 1.
    assert counts[culling.LARGE_SPHERE_RATIO] < 0.75 * counts[None]
