"""Tests of course.culling and of the culled ray tracer: the same pictures, bit for bit.

Culling may only drop (ray, sphere) pairs that cannot meet. The reference is the
brute-force tracer (``accelerate=False``: every ray against every sphere) and, for the
culling functions alone, the exact test of course.numeric run on every pair.
"""

from __future__ import annotations

import numpy as np
import pytest

from course import culling
from course import raytrace as rt
from course.numeric import ray_sphere_roots


def _same_hits(first: rt.Hits, second: rt.Hits) -> bool:
    return all(np.array_equal(a, b, equal_nan=True) for a, b in zip(first, second))


def scattered_scene(seed: int, count: int, light=(-4.0, 6.0, 5.0)) -> rt.Scene:
    """Spheres all around the camera: in front, beside, behind, straddling its plane, big and
    small, some of them mirrors; the light may sit among them."""
    rng = np.random.default_rng(seed)
    camera = rt.Camera(E=(0.0, 1.6, 6.0), screen=(0.0, 0.0, 1.0, -5.0), width=1.6)
    centres = rng.uniform([-6.0, -1.0, -8.0], [6.0, 5.0, 9.0], (count, 3))
    radii = rng.uniform(0.02, 0.8, count)
    spheres = [rt.Sphere(centre=tuple(c), r=float(r), colour=tuple(rng.uniform(0.1, 1.0, 3)),
                         mirror=float(rng.choice([0.0, 0.0, 0.7])))
               for c, r in zip(centres, radii)]
    ground = rt.PlaneSurface(plane=(0.0, 1.0, 0.0, 1.0), colour=(0.8, 0.8, 0.7), checker=1.0,
                             mirror=0.3)
    return rt.Scene(camera=camera, light=rt.Light(position=light), spheres=spheres, planes=[ground])


@pytest.mark.parametrize("count", [1, 8, 60, 400])
def test_culled_trace_equals_brute_force_bit_for_bit_on_random_scenes(count):
    scene = rt.many_spheres_scene(count, seed=count)
    assert _same_hits(rt.trace(scene, 96, 54), rt.trace(scene, 96, 54, accelerate=False))


@pytest.mark.parametrize("seed, light", [(1, (-4.0, 6.0, 5.0)), (2, (0.5, 1.5, 0.0)), (3, (0.0, 1.6, 4.0))],
                         ids=["light-above", "light-among-the-spheres", "light-behind-the-camera"])
def test_culled_render_equals_brute_force_bit_for_bit_with_spheres_all_around(seed, light):
    scene = scattered_scene(seed, 120, light)
    assert _same_hits(rt.trace(scene, 64, 36), rt.trace(scene, 64, 36, accelerate=False))
    culled = rt.render(scene, 64, 36, tile_rays=700)
    brute = rt.render(scene, 64, 36, tile_rays=700, accelerate=False)
    assert np.array_equal(culled, brute)


def test_culled_render_of_many_spheres_equals_brute_force_bit_for_bit():
    scene = rt.many_spheres_scene(300, seed=7)
    assert np.array_equal(rt.render(scene, 80, 45), rt.render(scene, 80, 45, accelerate=False))


def test_few_spheres_take_the_per_sphere_path_and_still_agree():
    scene = rt.lecture_scene()
    assert len(scene.spheres) < rt.CULL_FROM_SPHERES
    assert np.array_equal(rt.render(scene, 64, 36), rt.render(scene, 64, 36, accelerate=False))


def _hitting_pairs(origins, directions, centres, radii):
    """Every (ray, sphere) the exact test reports as a hit in front of the origin."""
    pairs = set()
    for k, (centre, r) in enumerate(zip(centres, radii)):
        _, t1, t2, _ = ray_sphere_roots((origins - centre[:, None]).T, directions.T, r)
        with np.errstate(invalid="ignore"):
            pairs |= {(int(j), k) for j in np.flatnonzero(t2 > 0)}
    return pairs


def _random_rays(rng, count, spread):
    axis = rng.normal(size=3)
    directions = axis[:, None] / np.linalg.norm(axis) + spread * rng.normal(size=(3, count))
    return directions / np.linalg.norm(directions, axis=0)


@pytest.mark.parametrize("spread", [0.05, 0.5, 5.0], ids=["narrow", "wide", "every-direction"])
@pytest.mark.parametrize("seed", range(4))
def test_candidate_pairs_keep_every_pair_that_meets(seed, spread):
    rng = np.random.default_rng(seed)
    apex = rng.uniform(-2, 2, 3)
    directions = _random_rays(rng, 3000, spread)
    centres = apex + rng.uniform(-6, 6, (200, 3))
    radii = rng.uniform(0.01, 1.0, 200)
    rays, spheres = culling.candidate_pairs(apex, directions, centres, radii, scale=8.0)
    expected = _hitting_pairs(apex[:, None], directions, centres, radii)
    assert expected, "the scene should have hits"
    assert expected <= set(zip(rays.tolist(), spheres.tolist()))


def test_candidate_pairs_keep_rays_that_graze_a_far_small_sphere():
    # Rays built to pass the centre at exactly r: the exact test calls them hits.
    rng = np.random.default_rng(5)
    centre = np.array([0.0, 0.0, -1e4])
    r = 1e-3
    sideways = rng.normal(size=(3, 400))
    sideways[2] = 0.0
    sideways *= r / np.linalg.norm(sideways, axis=0)
    directions = centre[:, None] + sideways
    directions /= np.linalg.norm(directions, axis=0)
    expected = _hitting_pairs(np.zeros((3, 1)), directions, centre[None], np.array([r]))
    rays, _ = culling.candidate_pairs(np.zeros(3), directions, centre[None], np.array([r]), 1e4)
    assert {j for j, _ in expected} <= set(rays.tolist())


def test_candidate_pairs_skip_spheres_behind_the_apex_and_cull_most_pairs():
    scene = rt.many_spheres_scene(1000)
    directions = rt.primary_rays(scene.camera, 192, 108).reshape(-1, 3).T
    centres = np.array([s.centre for s in scene.spheres])
    radii = np.array([s.r for s in scene.spheres])
    rays, _ = culling.candidate_pairs(np.asarray(scene.camera.E), directions, centres, radii, 8.0)
    # Each sphere of radius 0.019 covers a few pixels; brute force would test 1000 per ray.
    assert len(rays) < 0.05 * directions.shape[1] * len(radii)
    behind = np.array([[0.0, 1.6, 20.0]])
    none, _ = culling.candidate_pairs(np.asarray(scene.camera.E), directions, behind, np.array([1.0]))
    assert none.size == 0


@pytest.mark.parametrize("per_leaf", [1, 4, 9])
@pytest.mark.parametrize("seed", range(3))
def test_pairs_in_hierarchy_keep_every_pair_that_meets_once(seed, per_leaf):
    rng = np.random.default_rng(seed)
    origins = rng.uniform(-5, 5, (3, 2000))
    directions = _random_rays(rng, 2000, 3.0)
    centres = rng.uniform(-6, 6, (150, 3))
    radii = rng.uniform(0.01, 1.0, 150)
    radii[:2] = [40.0, 25.0]   # larger than LARGE_SPHERE_RATIO median radii: roots of their own
    tree = culling.sphere_hierarchy(centres, radii, per_leaf)
    rays, spheres = culling.pairs_in_hierarchy(origins, directions, tree, scale=60.0)
    pairs = list(zip(rays.tolist(), spheres.tolist()))
    expected = _hitting_pairs(origins, directions, centres, radii)
    assert expected
    assert expected <= set(pairs)
    assert len(pairs) == len(set(pairs))
    # Culled: far fewer pairs than every ray with every sphere.
    assert len(pairs) < 0.2 * 2000 * 150


def test_pairs_in_hierarchy_keep_rays_along_the_axes_and_from_the_faces_of_boxes():
    # Directions with zero components (1/d = ±inf in the slab test) and origins on the
    # planes of box faces (0·inf = NaN) must keep every pair the exact test reports.
    # Spheres of radius 0.75 on a grid of spacing 1: rays along the axes through
    # half-integer points pass their centres at 0.71 and meet them.
    grid = np.array([[x, y, z] for x in range(4) for y in range(4) for z in range(4)], dtype=float)
    radii = np.full(len(grid), 0.75)
    tree = culling.sphere_hierarchy(grid, radii, 2)
    scale = 4.0
    # The corners of the boxes as the slab test widens them (by 1e-12 of the scale).
    corners = np.concatenate([tree.lows - 1e-12 * scale, tree.highs + 1e-12 * scale])
    rng = np.random.default_rng(8)
    starts = np.concatenate([corners[rng.integers(0, len(corners), 300)],
                             rng.integers(-2, 6, (300, 3)).astype(float) + 0.5])
    axes = np.eye(3)[rng.integers(0, 3, len(starts))] * rng.choice([-1.0, 1.0], (len(starts), 1))
    origins, directions = starts.T.copy(), axes.T.copy()
    rays, spheres = culling.pairs_in_hierarchy(origins, directions, tree, scale=scale)
    expected = _hitting_pairs(origins, directions, grid, radii)
    assert len(expected) > 100
    assert expected <= set(zip(rays.tolist(), spheres.tolist()))


def test_hierarchy_holds_every_sphere_once_inside_nested_boxes():
    rng = np.random.default_rng(6)
    centres = rng.normal(size=(333, 3)) * [5.0, 1.0, 2.0]
    radii = rng.uniform(0.05, 0.3, 333)
    radii[7] = 30.0
    tree = culling.sphere_hierarchy(centres, radii, 4)
    leaves = np.flatnonzero(tree.children < 0)
    members = np.concatenate([tree.members[tree.starts[b]:tree.starts[b] + tree.counts[b]] for b in leaves])
    assert sorted(members.tolist()) == list(range(333))
    assert tree.counts[leaves].max() <= 4
    # The large sphere is a leaf and a root of its own; the tree's root holds the rest.
    alone = [b for b in tree.roots if tree.counts[b] == 1]
    assert len(tree.roots) == 2 and tree.members[tree.starts[alone[0]]] == 7
    for b in range(len(tree.lows)):
        inside = tree.members[tree.starts[b]:tree.starts[b] + tree.counts[b]]
        assert np.all(centres[inside] - radii[inside, None] >= tree.lows[b])
        assert np.all(centres[inside] + radii[inside, None] <= tree.highs[b])
        child = tree.children[b]
        if child >= 0:
            assert tree.counts[child] + tree.counts[child + 1] == tree.counts[b]
            assert tree.starts[child] == tree.starts[b]
            assert tree.starts[child + 1] == tree.starts[b] + tree.counts[child]


def test_pairs_in_hierarchy_refuse_bad_input_in_the_lecture_words():
    tree = culling.sphere_hierarchy(np.zeros((1, 3)), np.ones(1))
    with pytest.raises(ValueError, match="one origin per direction"):
        culling.pairs_in_hierarchy(np.zeros((3, 2)), np.ones((3, 3)), tree)
    with pytest.raises(ValueError, match="direction needs a non-zero length"):
        culling.pairs_in_hierarchy(np.zeros((3, 1)), np.zeros((3, 1)), tree)
    with pytest.raises(TypeError, match="SphereHierarchy"):
        culling.pairs_in_hierarchy(np.zeros((3, 1)), np.ones((3, 1)), culling.cluster_spheres(np.zeros((1, 3)), np.ones(1)))
    with pytest.raises(ValueError, match="per_leaf"):
        culling.sphere_hierarchy(np.zeros((1, 3)), np.ones(1), 0)
    empty = culling.sphere_hierarchy(np.empty((0, 3)), np.empty(0))
    rays, spheres = culling.pairs_in_hierarchy(np.zeros((3, 1)), np.ones((3, 1)), empty)
    assert rays.size == spheres.size == 0


@pytest.mark.parametrize("seed", range(4))
def test_pairs_near_rays_keep_every_pair_that_meets(seed):
    rng = np.random.default_rng(seed)
    origins = rng.uniform(-5, 5, (3, 2000))
    directions = _random_rays(rng, 2000, 3.0)
    centres = rng.uniform(-6, 6, (150, 3))
    radii = rng.uniform(0.01, 1.0, 150)
    clusters = culling.cluster_spheres(centres, radii, per_cluster=8)
    rays, spheres = culling.pairs_near_rays(origins, directions, clusters, scale=6.0)
    expected = _hitting_pairs(origins, directions, centres, radii)
    assert expected
    assert expected <= set(zip(rays.tolist(), spheres.tolist()))


def test_clusters_hold_every_sphere_once_inside_their_bounds():
    rng = np.random.default_rng(9)
    centres = rng.uniform(-3, 3, (100, 3))
    radii = rng.uniform(0.1, 0.5, 100)
    clusters = culling.cluster_spheres(centres, radii, per_cluster=7)
    assert sorted(clusters.members.tolist()) == list(range(100))
    assert clusters.counts.max() <= 7
    for g in range(len(clusters.radii)):
        members = clusters.members[clusters.starts[g]:clusters.starts[g] + clusters.counts[g]]
        reach = np.linalg.norm(centres[members] - clusters.centres[g], axis=1) + radii[members]
        assert np.all(reach <= clusters.radii[g] * (1 + 1e-12))


def test_a_sphere_beyond_the_range_of_squares_is_never_culled_away():
    # At 1e200 every square overflows; culling must then pair the sphere with every ray
    # (and warn about nothing). The ray tracer itself refuses such a scene
    # (SCENE_SIZE_LIMITS), so culling is tested on its own.
    scene = rt.many_spheres_scene(20, seed=3)
    scene.spheres.append(rt.Sphere(centre=(0.0, 1e200, -1e200), r=1e199))
    with pytest.raises(ValueError, match="scale the scene down"):
        rt.trace(scene, 48, 27)
    rays = rt.primary_rays(scene.camera, 48, 27).reshape(-1, 3).T
    with np.errstate(all="raise"):
        paired, spheres = culling.candidate_pairs(np.asarray(scene.camera.E), rays,
                                                  np.array([s.centre for s in scene.spheres]),
                                                  np.array([s.r for s in scene.spheres]), 1e200)
    assert np.count_nonzero(spheres == 20) == rays.shape[1]


# --------------------------------------------------------------------------------------
# The primary rays' pixel rectangles (culling.PixelRectangles)
# --------------------------------------------------------------------------------------


def _primary_directions(scene, width, height, within):
    """The screen frame and the (3, N) unit directions through every pixel, row after row."""
    frame = rt.screen_frame(scene.camera, width, height)
    across = ((np.arange(width) + within[0]) / width - 0.5) * frame.width
    down = (0.5 - (np.arange(height) + within[1]) / height) * frame.height
    directions = np.stack([(frame.centre[axis] - frame.E[axis] + frame.right[axis] * across[None, :]
                            + frame.up[axis] * down[:, None]).ravel() for axis in range(3)])
    return frame, directions / np.sqrt(np.einsum("ij,ij->j", directions, directions))


def _sphere_arrays(scene):
    return (np.array([s.centre for s in scene.spheres], dtype=float),
            np.array([s.r for s in scene.spheres], dtype=float))


@pytest.mark.parametrize("within", [(0.5, 0.5), (0.25, 0.75)], ids=["centre", "subpixel"])
@pytest.mark.parametrize("shift, size", [(0.0, 1.0), (1e6, 1.0), (0.0, 1e-6), (3e3, 1e3)],
                         ids=["as-is", "moved-1e6", "scaled-1e-6", "moved-and-scaled"])
@pytest.mark.parametrize("seed", range(3))
def test_pixel_rectangles_keep_every_pair_that_meets(seed, shift, size, within):
    scene = scattered_scene(seed, 150)
    moved = lambda p: tuple(float(size * x + shift) for x in p)  # noqa: E731
    camera = scene.camera
    A, B, C, D = camera.screen
    E = np.asarray(camera.E)
    # The same screen, through the moved and scaled foot of the perpendicular from E.
    foot = E - (np.dot((A, B, C), E) + D) / np.dot((A, B, C), (A, B, C)) * np.array([A, B, C])
    screen = (A, B, C, -float(np.dot((A, B, C), moved(foot))))
    scene = rt.Scene(camera=rt.Camera(moved(E), screen, camera.width * size),
                     light=scene.light,
                     spheres=[rt.Sphere(moved(s.centre), s.r * size) for s in scene.spheres])
    width, height = 72, 40
    frame, directions = _primary_directions(scene, width, height, within)
    centres, radii = _sphere_arrays(scene)
    scale = max(1.0, float(np.max(np.abs(frame.E))), float(np.max(np.abs(centres))))
    rectangles = culling.PixelRectangles(centres, radii, frame, width, height, within, scale)
    rays, spheres = rectangles.pairs(slice(0, height))
    expected = _hitting_pairs(frame.E[:, None], directions, centres, radii)
    assert expected, "the scene should have hits"
    assert expected <= set(zip(rays.tolist(), spheres.tolist()))
    # And by tiles of a few rows, the same pairs.
    tiled = set()
    for top in range(0, height, 7):
        tile_rays, tile_spheres = rectangles.pairs(slice(top, min(height, top + 7)))
        tiled |= set(zip((tile_rays + top * width).tolist(), tile_spheres.tolist()))
    assert tiled == set(zip(rays.tolist(), spheres.tolist()))


def test_pixel_rectangles_keep_rays_that_graze_small_far_spheres():
    # Spheres placed so that pixel rays pass them at exactly r (the exact test's knife edge).
    scene = rt.many_spheres_scene(10)
    width, height = 64, 36
    frame, directions = _primary_directions(scene, width, height, (0.5, 0.5))
    rng = np.random.default_rng(3)
    picked = rng.choice(width * height, 40, replace=False)
    distances = rng.uniform(2.0, 40.0, 40)
    radii = rng.uniform(1e-4, 0.05, 40)
    sideways = rng.normal(size=(3, 40))
    sideways -= np.sum(sideways * directions[:, picked], axis=0) * directions[:, picked]
    sideways *= radii / np.linalg.norm(sideways, axis=0)
    placed = frame.E[:, None] + distances * directions[:, picked] + sideways
    spheres = [rt.Sphere(tuple(c), float(r)) for c, r in zip(placed.T, radii)]
    scene = rt.Scene(camera=scene.camera, light=scene.light, spheres=spheres)
    centres, radii = _sphere_arrays(scene)
    scale = max(1.0, float(np.max(np.abs(frame.E))), float(np.max(np.abs(centres))))
    rays, found = culling.PixelRectangles(centres, radii, frame, width, height, (0.5, 0.5),
                                          scale).pairs(slice(0, height))
    expected = _hitting_pairs(frame.E[:, None], directions, centres, radii)
    assert expected <= set(zip(rays.tolist(), found.tolist()))


def test_pixel_rectangles_refuse_bad_input_in_the_lecture_words():
    frame = rt.screen_frame(rt.lecture_scene().camera, 16, 9)
    one = (np.zeros((1, 3)), np.ones(1))
    with pytest.raises(ValueError, match="within must be between 0 and 1"):
        culling.PixelRectangles(*one, frame, 16, 9, (0.5, 1.5))
    with pytest.raises(ValueError, match="whole number of pixels"):
        culling.PixelRectangles(*one, frame, 0, 9)
    with pytest.raises(ValueError, match="radius r > 0"):
        culling.PixelRectangles(np.zeros((1, 3)), np.zeros(1), frame, 16, 9)


def test_spheres_around_the_camera_are_tested_against_every_ray_and_keep_the_first_of_a_tie():
    # Two copies of a large sphere that holds the camera (paired with every ray, tested
    # sphere by sphere) and a copy of a small one (in its pixel rectangle): of equal t the
    # brute force reports the sphere that comes first, and so must the culled trace.
    scene = rt.many_spheres_scene(12, seed=4)
    E = scene.camera.E
    around = rt.Sphere(centre=(E[0] + 0.5, E[1], E[2] - 1.0), r=3.0)
    small = scene.spheres[2]
    scene.spheres[5:5] = [around]
    scene.spheres += [rt.Sphere(centre=small.centre, r=small.r), around]
    culled, brute = rt.trace(scene, 64, 36), rt.trace(scene, 64, 36, accelerate=False)
    assert _same_hits(culled, brute)
    assert 5 in culled.index and len(scene.spheres) - 1 not in culled.index
    assert np.array_equal(rt.render(scene, 48, 27), rt.render(scene, 48, 27, accelerate=False))
