"""The ray tracer at scale: course.raytrace against raw Embree and trimesh, 1 to 1000 spheres.

Run it from the repository root with the benchmark extra installed (trimesh, embreex);
it is a script, not a test, and asserts nothing:

    .venv/bin/python benchmarks/many_spheres.py            # 1920×1080, a few minutes
    .venv/bin/python benchmarks/many_spheres.py --quick    # 640×360, 1, 10 and 100 spheres

The scenes are ``course.raytrace.many_spheres_scene(n)``: n random spheres of radius
0.6/√n on the lecture's ground plane, seen by the lecture's camera. For each n, on the
same primary rays in the same process, interleaved so that a busy machine slows all
alike, it times

* ``course.raytrace.trace`` (culled, the default): depth, object, hit point and normal
  of every pixel, exact spheres, float64;
* the same with ``accelerate=False`` (every ray against every sphere), up to 100 spheres;
* raw Embree (embreex ``EmbreeScene.run``, no trimesh layer) on icospheres of 320
  triangles each plus a ground quad, float32: ids only (``output=0``) and with
  distance and normal (``output=1``);
* trimesh's ``intersects_first`` (triangle ids through embreex, with trimesh's Python
  layer), up to 100 spheres;
* ``course.raytrace.render``: the full picture with shadows and a mirror bounce.

Every time is the best of N runs, printed with the spread (worst − best)/best. The
growth exponent from n₁ to n₂ spheres is log(t₂/t₁)/log(n₂/n₁) (1 = linear in n).
It then measures, for the lecture scene and for 1000 spheres, the first render in a
fresh Python process against the best warm render in the same process (wall and CPU
time), and the peak traced memory (tracemalloc) of one render.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from course import raytrace as rt  # noqa: E402


def best_of(function, repeats: int):
    """(best, spread, best CPU) of ``repeats`` timed calls: spread = (worst − best)/best.

    The CPU time of this process (time.process_time) is printed beside the wall time:
    on a shared machine the wall time also counts the time other programs held the
    cores, the CPU time only this program's own work.
    """
    times, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        function()
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(times), (max(times) - min(times)) / min(times), min(cpu)


def embree_scene(scene: rt.Scene, ground_half_size: float = 1000.0):
    """The scene as triangles in an embreex EmbreeScene: icospheres and a ground quad."""
    import trimesh
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    unit = trimesh.creation.icosphere(subdivisions=2)   # 320 triangles
    vertices, faces = [], []
    offset = 0
    for sphere in scene.spheres:
        vertices.append(unit.vertices * sphere.r + np.asarray(sphere.centre))
        faces.append(unit.faces + offset)
        offset += len(unit.vertices)
    s = ground_half_size
    vertices.append(np.array([[-s, 0, -s], [s, 0, -s], [s, 0, s], [-s, 0, s]], dtype=float))
    faces.append(np.array([[0, 2, 1], [0, 3, 2]]) + offset)
    V = np.concatenate(vertices)
    F = np.concatenate(faces)
    embree = rtcore_scene.EmbreeScene()
    TriangleMesh(scene=embree, vertices=V.astype(np.float32), indices=F.astype(np.int32))
    return embree, trimesh.Trimesh(V, F, process=False)


def growth(n1, t1, n2, t2) -> float:
    return math.log(t2 / t1) / math.log(n2 / n1)


FRESH_SNIPPET = """
import json, sys, time
from course import raytrace as rt
scene = rt.lecture_scene() if {count} == 0 else rt.many_spheres_scene({count})
rt.render(scene, 16, 9)  # imports and first calls warmed, but no large render yet
wall, cpu = time.perf_counter(), time.process_time()
rt.render(scene, {width}, {height})
first = (time.perf_counter() - wall, time.process_time() - cpu)
warm = []
for _ in range({repeats}):
    wall, cpu = time.perf_counter(), time.process_time()
    rt.render(scene, {width}, {height})
    warm.append((time.perf_counter() - wall, time.process_time() - cpu))
print(json.dumps(dict(first=first, warm=min(warm))))
"""


def fresh_and_warm(count: int, width: int, height: int, repeats: int, processes: int):
    """Best over ``processes`` fresh processes of (first render, best warm render)."""
    runs = []
    for _ in range(processes):
        code = FRESH_SNIPPET.format(count=count, width=width, height=height, repeats=repeats)
        output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                cwd=ROOT, check=True).stdout
        runs.append(json.loads(output.splitlines()[-1]))
    first = min(run["first"][0] for run in runs), min(run["first"][1] for run in runs)
    warm = min(run["warm"][0] for run in runs), min(run["warm"][1] for run in runs)
    return first, warm


def peak_memory(scene, width, height) -> float:
    """Peak traced memory (MB) of one render."""
    tracemalloc.start()
    rt.render(scene, width, height)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 1e6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="640×360, up to 100 spheres")
    parser.add_argument("--repeats", type=int, default=None)
    args = parser.parse_args(argv)
    width, height = (640, 360) if args.quick else (1920, 1080)
    counts = [1, 10, 100] if args.quick else [1, 10, 100, 1000]
    repeats = args.repeats or (3 if args.quick else 5)
    print(f"many spheres: {width}×{height} primary rays, best of {repeats} (spread), "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.1f}")

    camera = rt.lecture_scene().camera
    directions = rt.primary_rays(camera, width, height).reshape(-1, 3)
    d32 = np.ascontiguousarray(directions, dtype=np.float32)
    o32 = np.ascontiguousarray(np.broadcast_to(np.asarray(camera.E, dtype=np.float32), d32.shape))

    rows = []
    for count in counts:
        scene = rt.many_spheres_scene(count)
        embree, mesh = embree_scene(scene)
        row = {"n": count}
        rt.trace(scene, width, height)
        row["trace"] = best_of(lambda: rt.trace(scene, width, height), repeats)
        if count <= 100:
            row["brute"] = best_of(lambda: rt.trace(scene, width, height, accelerate=False),
                                   max(1, repeats // 2))
        embree.run(o32, d32)
        row["embree_ids"] = best_of(lambda: embree.run(o32, d32), repeats)
        row["embree_1"] = best_of(lambda: embree.run(o32, d32, output=1), repeats)
        if count <= 100:
            from trimesh.ray.ray_pyembree import RayMeshIntersector
            intersector = RayMeshIntersector(mesh)
            intersector.intersects_first(o32[:10], d32[:10])
            row["trimesh_first"] = best_of(lambda: intersector.intersects_first(o32, d32),
                                           max(1, repeats // 2))
        row["render"] = best_of(lambda: rt.render(scene, width, height), max(1, repeats // 2))
        rows.append(row)
        print(f"  n = {count}: " + ", ".join(
            f"{key} {value[0]:.3f} s (±{value[1]:.0%}, CPU {value[2]:.3f} s)"
            for key, value in row.items() if key != "n"),
            flush=True)

    labels = [
        ("trace", "course.raytrace.trace (culled)"),
        ("brute", "course.raytrace.trace, accelerate=False"),
        ("embree_ids", "raw Embree run, ids only"),
        ("embree_1", "raw Embree run, output=1 (distance, normal)"),
        ("trimesh_first", "trimesh intersects_first (ids)"),
        ("render", "course.raytrace.render (shadows + bounce)"),
    ]
    for which, title in ((0, "wall time"), (2, "CPU time")):
        print()
        print(f"| {width}×{height}, {title}, best of {repeats}" + (" (spread)" if which == 0 else "")
              + " | " + " | ".join(f"n = {row['n']}" for row in rows) + " | growth 1→100 | growth 100→1000 |")
        print("|---" * (len(rows) + 3) + "|")
        for key, label in labels:
            cells = [(f"{row[key][0]:.3f} s (±{row[key][1]:.0%})" if which == 0 else f"{row[key][2]:.3f} s")
                     if key in row else "–" for row in rows]
            by_n = {row["n"]: row[key][which] for row in rows if key in row}
            early = f"n^{growth(1, by_n[1], 100, by_n[100]):.2f}" if 1 in by_n and 100 in by_n else "–"
            late = f"n^{growth(100, by_n[100], 1000, by_n[1000]):.2f}" if 100 in by_n and 1000 in by_n else "–"
            print(f"| {label} | " + " | ".join(cells) + f" | {early} | {late} |")
        last = rows[-1]
        print(f"\nat n = {last['n']} ({title}): trace / raw Embree output=1 = "
              f"{last['trace'][which] / last['embree_1'][which]:.2f}, trace / ids only = "
              f"{last['trace'][which] / last['embree_ids'][which]:.2f}")

    print("\nfresh process vs warm (render, best over 3 processes; wall / CPU):")
    for count, name in ((0, "lecture scene"), (counts[-1], f"{counts[-1]} spheres")):
        (first_wall, first_cpu), (warm_wall, warm_cpu) = fresh_and_warm(count, width, height, 3, 3)
        print(f"  {name}: first {first_wall:.3f} s / {first_cpu:.3f} s CPU, warm {warm_wall:.3f} s / "
              f"{warm_cpu:.3f} s CPU: first/warm = {first_wall / warm_wall:.2f} (CPU {first_cpu / warm_cpu:.2f})")

    lecture_peak = peak_memory(rt.lecture_scene(), width, height)
    many_peak = peak_memory(rt.many_spheres_scene(counts[-1]), width, height)
    print(f"\npeak traced memory of one render: lecture scene {lecture_peak:.0f} MB, "
          f"{counts[-1]} spheres {many_peak:.0f} MB ({many_peak / lecture_peak:.2f}×)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
