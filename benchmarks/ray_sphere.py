"""Throughput of ``intersect_ray_sphere`` against trimesh + embreex on a tessellated sphere.

One sphere, 1920×1080 primary rays from one eye through the pixels of a screen, the full
result (case, t1, t2, P1, P2, t_visible). The reference is trimesh's Embree ray
intersector on an icosphere of the same centre and radius, asked for the first hit
point of every ray (``intersects_location(..., multiple_hits=False)``), and, for
completeness, for the first triangle only (``intersects_first``). Both run on the same
rays in the same process, interleaved, so that a busy machine slows both alike; the
best of the repeats is reported with the spread, and the ratio of bests is the result.

The analytic hits are exact (on the sphere up to rounding); the mesh's hits lie on
flat triangles, up to r·(1 − cos(half the edge angle)) inside the sphere. The script
prints that gap and how many rays the two disagree on (near the silhouette).

Run with the benchmark extra installed (trimesh, embreex)::

    .venv/bin/python benchmarks/ray_sphere.py
    .venv/bin/python benchmarks/ray_sphere.py --quick     # 640×360, 3 repeats
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from course.numeric import intersect_ray_sphere  # noqa: E402

#: The goal: the analytic intersection at least this many times trimesh's throughput.
GOAL_RATIO = 2.0


def primary_rays(width: int, height: int, eye, centre, field_of_view_degrees: float = 40.0):
    """Unit directions v̂ from the eye through the centre of every pixel, shape (width·height, 3).

    The screen is perpendicular to the line from the eye to the sphere's centre, one unit
    in front of the eye; pixel rows run top to bottom.
    """
    eye = np.asarray(eye, dtype=float)
    forward = np.asarray(centre, dtype=float) - eye
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half_width = np.tan(np.radians(field_of_view_degrees) / 2)
    half_height = half_width * height / width
    columns = ((np.arange(width) + 0.5) / width * 2 - 1) * half_width
    rows = (1 - (np.arange(height) + 0.5) / height * 2) * half_height
    x, y = np.meshgrid(columns, rows)
    directions = forward + x[..., None] * right + y[..., None] * up
    directions = directions.reshape(-1, 3)
    return directions / np.linalg.norm(directions, axis=1)[:, None]


def run(width: int = 1920, height: int = 1080, repeats: int = 7, subdivisions: int = 5) -> dict:
    """Time both methods on the same rays; return rays/s, ratios and agreement numbers."""
    import trimesh
    from trimesh.ray.ray_pyembree import RayMeshIntersector

    eye = np.array([0.5, 0.3, -10.0])
    centre = np.array([0.0, 0.0, 0.0])
    radius = 1.5
    directions = primary_rays(width, height, eye, centre)
    origins = np.broadcast_to(eye, directions.shape).copy()
    count = len(directions)

    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    mesh.apply_translation(centre)
    intersector = RayMeshIntersector(mesh)
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
    embree = rtcore_scene.EmbreeScene()
    TriangleMesh(scene=embree, vertices=mesh.vertices.astype(np.float32),
                 indices=mesh.faces.astype(np.int32))
    o32 = origins.astype(np.float32)
    d32 = directions.astype(np.float32)

    methods: dict[str, Callable[[], object]] = {
        "numeric.intersect_ray_sphere": lambda: intersect_ray_sphere(eye, directions, centre, radius),
        "trimesh+embreex intersects_location":
            lambda: intersector.intersects_location(origins, directions, multiple_hits=False),
        "trimesh+embreex intersects_first": lambda: intersector.intersects_first(origins, directions),
        "raw Embree run, ids only": lambda: embree.run(o32, d32),
        "raw Embree run, output=1": lambda: embree.run(o32, d32, output=1),
    }
    for method in methods.values():  # warm-up: Embree builds its BVH on the first call
        method()
    timings: dict[str, list[float]] = {name: [] for name in methods}
    for _ in range(repeats):
        for name, method in methods.items():
            start = time.perf_counter()
            method()
            timings[name].append(time.perf_counter() - start)

    ours = intersect_ray_sphere(eye, directions, centre, radius)
    locations, ray_index, _ = intersector.intersects_location(origins, directions, multiple_hits=False)
    mesh_hit = np.zeros(count, dtype=bool)
    mesh_hit[ray_index] = True
    analytic_hit = ~np.isnan(ours.t_visible)
    on_both = analytic_hit[ray_index]
    gap_to_mesh = np.linalg.norm(ours.P1[ray_index][on_both] - locations[on_both], axis=1)
    surface_error = np.abs(np.linalg.norm(ours.P1[analytic_hit] - centre, axis=1) - radius)

    edge = mesh.edges_unique_length.max()
    half_angle = np.arcsin(min(1.0, edge / (2 * radius)))
    # One statistic throughout the benchmarks: the best of the repeats, with the spread.
    seconds = {name: min(values) for name, values in timings.items()}
    ours_seconds = seconds["numeric.intersect_ray_sphere"]
    return {
        "rays": count,
        "faces": len(mesh.faces),
        "seconds": seconds,
        "best_seconds": {name: min(values) for name, values in timings.items()},
        "spread": {name: (max(values) - min(values)) / min(values) for name, values in timings.items()},
        "rays_per_second": {name: count / value for name, value in seconds.items()},
        "ratio_location": seconds["trimesh+embreex intersects_location"] / ours_seconds,
        "ratio_first": seconds["trimesh+embreex intersects_first"] / ours_seconds,
        "hits": int(analytic_hit.sum()),
        "disagreeing_rays": int(np.count_nonzero(mesh_hit != analytic_hit)),
        "median_gap_to_mesh": float(np.median(gap_to_mesh)) if gap_to_mesh.size else float("nan"),
        "mesh_sag": float(radius * (1 - np.cos(half_angle))),
        "max_surface_error": float(surface_error.max()),
        "radius": radius,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1920)
    parser.add_argument("--height", type=int, default=1080)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--subdivisions", type=int, default=5,
                        help="icosphere subdivisions of the trimesh sphere (5: 20480 faces)")
    parser.add_argument("--quick", action="store_true", help="640×360 rays, 3 repeats")
    args = parser.parse_args(argv)
    if args.quick:
        args.width, args.height, args.repeats = 640, 360, 3
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    result = run(args.width, args.height, args.repeats, args.subdivisions)

    print(f"ray-sphere: {result['rays']} primary rays ({args.width}×{args.height}), one sphere, "
          f"best of {args.repeats} interleaved repeats (spread = (worst − best)/best)")
    for name, seconds in result["seconds"].items():
        print(f"  {name:40s} {seconds * 1e3:8.1f} ms  {result['rays_per_second'][name] / 1e6:7.1f} M rays/s"
              f"  (spread {result['spread'][name]:.0%})")
    verdict = "met" if result["ratio_location"] >= GOAL_RATIO else "MISSED"
    print(f"  ratio vs trimesh hit points (intersects_location): {result['ratio_location']:.2f}× "
          f"(goal ≥ {GOAL_RATIO:g}×: {verdict})")
    print(f"  ratio vs trimesh first triangle (intersects_first): {result['ratio_first']:.2f}×")
    best = result["best_seconds"]
    for name in ("numeric.intersect_ray_sphere",):
        print(f"  best of {args.repeats}: {name} / raw Embree output=1 = "
              f"{best[name] / best['raw Embree run, output=1']:.2f}, / ids only = "
              f"{best[name] / best['raw Embree run, ids only']:.2f}")
    print(f"  icosphere: {result['faces']} faces, sag up to {result['mesh_sag']:.2e} "
          f"(r = {result['radius']:g}); analytic hits: {result['hits']} "
          f"({result['hits'] / result['rays']:.0%} of the rays), rays the two disagree on "
          f"(silhouette): {result['disagreeing_rays']}")
    print(f"  median |P1 − mesh hit|: {result['median_gap_to_mesh']:.1e}; "
          f"largest ||P1 − centre| − r| of the analytic hits: {result['max_surface_error']:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
