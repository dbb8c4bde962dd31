"""How fast is course.raytrace, against three other ways to trace the same scene?

Run it from the repository root (it is a script, not a test; nothing is asserted):

    .venv/bin/python benchmarks/raytrace.py            # 1920×1080, about a minute
    .venv/bin/python benchmarks/raytrace.py --quick    # 640×360, a few seconds

It traces the lecture scene (course.raytrace.lecture_scene) in one run with

* course.raytrace: exact spheres and planes, vectorised NumPy, tiled;
* a per-pixel pure-Python loop over the same scene, with the same formulas in
  ``math`` (timed on a random sample of pixels and extrapolated);
* PyVista's ``PolyData.ray_trace`` (one ray per call) on tessellated spheres and a
  large ground quad (timed on a sample of rays and extrapolated);
* trimesh's ray queries through Embree (embreex) on the same mesh, for every pixel.

For each it prints primary rays per second, the full render time (shadows and one
mirror bounce), the ratio to course.raytrace, and, for the meshes, how far their hit
points are from the exact ones. Peak memory of course.raytrace is measured with
tracemalloc. The pure-Python loop doubles as a reference: the pixels it computes
are compared with course.raytrace's image.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import resource
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
from course._display import select_offscreen_window  # noqa: E402

select_offscreen_window()

from course import raytrace as rt  # noqa: E402

SEED = 20261214


# --------------------------------------------------------------------------------------
# A per-pixel pure-Python ray tracer of the same scene: the slow, plain reference
# --------------------------------------------------------------------------------------


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _along(a, t, d):
    return (a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2])


def _unit(a):
    length = math.sqrt(_dot(a, a))
    return (a[0] / length, a[1] / length, a[2] / length)


class PurePythonTracer:
    """One pixel at a time, tuples and ``math`` only: what a first ray tracer looks like.

    It follows the same rules as course.raytrace (nearest hit with t > 0, the Ray
    Tracing Gems roots, Lambert with ambient, shadow rays started ``shadow_offset`` off
    the surface, one mirror bounce, checkerboard planes), written out again per ray.
    With ``shadow_offset = None`` the step of a hit P = o + t·d̂ on surface k is
    SPAWN_OFFSET_ULPS·2⁻⁵²·(max|o| + t + s_k), s_k = max|centre| + r or |D|/|n|.
    """

    def __init__(self, scene: rt.Scene, width: int, height: int):
        frame = rt.screen_frame(scene.camera, width, height)
        self.width, self.height = width, height
        self.E = tuple(float(c) for c in frame.E)
        self.centre = tuple(float(c) for c in frame.centre)
        self.right = tuple(float(c) for c in frame.right)
        self.up = tuple(float(c) for c in frame.up)
        self.screen_width, self.screen_height = frame.width, frame.height
        self.spheres = [(tuple(map(float, s.centre)), float(s.r)) for s in scene.spheres]
        self.planes = []
        for surface in scene.planes:
            A, B, C, D = (float(c) for c in surface.plane)
            norm = math.sqrt(A * A + B * B + C * C)
            self.planes.append(((A, B, C), D, (A / norm, B / norm, C / norm)))
        self.surfaces = list(scene.spheres) + list(scene.planes)
        self.light = tuple(map(float, scene.light.position))
        self.intensity = float(scene.light.intensity)
        self.ambient = float(scene.ambient)
        self.background = tuple(map(float, scene.background))
        self.offset = None if scene.shadow_offset is None else float(scene.shadow_offset)
        self.sizes = ([max(abs(c) for c in centre) + r for centre, r in self.spheres]
                      + [abs(D) / math.sqrt(_dot(normal, normal)) for normal, D, _ in self.planes])

    def direction(self, row: int, col: int):
        across = ((col + 0.5) / self.width - 0.5) * self.screen_width
        down = (0.5 - (row + 0.5) / self.height) * self.screen_height
        P1 = tuple(self.centre[a] + across * self.right[a] + down * self.up[a] for a in range(3))
        return _unit(_sub(P1, self.E))

    @staticmethod
    def sphere_roots(origin, d, centre, r):
        f = _sub(origin, centre)
        half_b = _dot(f, d)
        g = _along(f, -half_b, d)
        miss = math.sqrt(_dot(g, g))
        delta = (r - miss) * (r + miss)
        if delta < 0:
            return None
        f_length = math.sqrt(_dot(f, f))
        c = (f_length - r) * (f_length + r)
        q = -(half_b + math.copysign(math.sqrt(delta), half_b))
        near = 0.0 if q == 0 else c / q
        return min(near, q), max(near, q)

    def first_hit(self, origin, d):
        best_t, best_k = math.inf, -1
        for k, (centre, r) in enumerate(self.spheres):
            roots = self.sphere_roots(origin, d, centre, r)
            if roots is None:
                continue
            t = roots[0] if roots[0] > 0 else roots[1]
            if 0 < t < best_t:
                best_t, best_k = t, k
        for k, (normal, D, _) in enumerate(self.planes):
            facing = _dot(normal, d)
            if facing == 0:
                continue
            t = -(_dot(normal, origin) + D) / facing
            if 0 < t < best_t:
                best_t, best_k = t, len(self.spheres) + k
        return best_t, best_k

    def blocked(self, origin, d, distance):
        for centre, r in self.spheres:
            roots = self.sphere_roots(origin, d, centre, r)
            if roots is not None and roots[1] > 0 and roots[0] < distance:
                return True
        for normal, D, _ in self.planes:
            facing = _dot(normal, d)
            if facing != 0 and 0 < -(_dot(normal, origin) + D) / facing < distance:
                return True
        return False

    def albedo(self, k, P):
        colour = tuple(map(float, self.surfaces[k].colour))
        plane_index = k - len(self.spheres)
        if plane_index >= 0 and self.surfaces[k].checker is not None:
            n = self.planes[plane_index][2]
            helper = (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0)
            first = _unit(_along(helper, -_dot(helper, n), n))
            second = (n[1] * first[2] - n[2] * first[1], n[2] * first[0] - n[0] * first[2],
                      n[0] * first[1] - n[1] * first[0])
            side = float(self.surfaces[k].checker)
            parity = math.floor(_dot(first, P) / side) + math.floor(_dot(second, P) / side)
            if parity % 2 == 1:
                colour = tuple(0.5 * c for c in colour)
        return colour

    def shade(self, origin, d, bounce=True):
        t, k = self.first_hit(origin, d)
        if k < 0:
            return self.background
        P = _along(origin, t, d)
        if k < len(self.spheres):
            centre, r = self.spheres[k]
            n = tuple((P[a] - centre[a]) / r for a in range(3))
        else:
            n = self.planes[k - len(self.spheres)][2]
        if _dot(n, d) > 0:
            n = (-n[0], -n[1], -n[2])
        to_light = _sub(self.light, P)
        cosine = _dot(n, to_light) / math.sqrt(_dot(to_light, to_light))
        brightness = 0.0
        if self.offset is None:
            step = rt.SPAWN_OFFSET_ULPS * 2.0 ** -52 * (max(abs(c) for c in origin) + t + self.sizes[k])
        else:
            step = self.offset
        if cosine > 0:
            start = _along(P, step, n)
            towards = _sub(self.light, start)
            distance = math.sqrt(_dot(towards, towards))
            if not self.blocked(start, _unit(towards), distance):
                brightness = cosine
        light = self.ambient + (1.0 - self.ambient) * self.intensity * brightness
        colour = tuple(c * light for c in self.albedo(k, P))
        mirror = float(self.surfaces[k].mirror)
        if bounce and mirror > 0:
            reflected = _along(d, -2.0 * _dot(d, n), n)
            seen = self.shade(_along(P, step, n), reflected, bounce=False)
            colour = tuple((1.0 - mirror) * c + mirror * s for c, s in zip(colour, seen))
        return tuple(min(1.0, max(0.0, c)) for c in colour)

    def pixel(self, row: int, col: int):
        return self.shade(self.E, self.direction(row, col))


# --------------------------------------------------------------------------------------
# The scene as a triangle mesh, for PyVista and trimesh
# --------------------------------------------------------------------------------------


def scene_mesh(scene: rt.Scene, subdivisions: int, plane_half_size: float = 1000.0):
    """Icospheres for the spheres and a square for each plane, with each face's object."""
    import trimesh

    parts, owners = [], []
    for k, sphere in enumerate(scene.spheres):
        ball = trimesh.creation.icosphere(subdivisions=subdivisions, radius=sphere.r)
        ball.apply_translation(sphere.centre)
        parts.append(ball)
        owners.append(np.full(len(ball.faces), k))
    frame_of = rt.screen_frame(scene.camera, 1, 1)  # only for a point near the camera
    for k, surface in enumerate(scene.planes):
        A, B, C, D = surface.plane
        normal = np.array([A, B, C], dtype=float)
        unit = normal / np.linalg.norm(normal)
        # The square is centred below the camera so that the view sees as much as possible.
        foot = frame_of.E - (normal @ frame_of.E + D) / (normal @ normal) * normal
        helper = np.array([1.0, 0, 0]) if abs(unit[0]) < 0.9 else np.array([0, 1.0, 0])
        first = helper - (helper @ unit) * unit
        first /= np.linalg.norm(first)
        second = np.cross(unit, first)
        corners = [foot + plane_half_size * (a * first + b * second)
                   for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        square = trimesh.Trimesh(vertices=np.array(corners), faces=[[0, 1, 2], [0, 2, 3]],
                                 process=False)
        parts.append(square)
        owners.append(np.full(2, len(scene.spheres) + k))
    mesh = trimesh.util.concatenate(parts)
    return mesh, np.concatenate(owners)


def exact_points(scene: rt.Scene, origin, directions):
    t, index = rt.nearest_hits(scene, origin, directions)
    return origin + t[:, None] * directions, index


def hit_error_summary(scene, origin, directions, mesh_points, mesh_index):
    """Largest distance from a mesh hit to the exact hit on the same object, in radii."""
    exact, index = exact_points(scene, origin, directions)
    same = (index == mesh_index) & (index >= 0)
    sphere_hits = same & (index < len(scene.spheres))
    radii = np.array([s.r for s in scene.spheres] + [1.0] * len(scene.planes))
    error = np.linalg.norm(mesh_points - exact, axis=1)
    worst = float(np.max(error[sphere_hits] / radii[index[sphere_hits]])) if sphere_hits.any() else 0.0
    disagree = int(np.count_nonzero(index != mesh_index))
    return worst, disagree


# --------------------------------------------------------------------------------------
# The methods
# --------------------------------------------------------------------------------------


def best_time(function, repeats: int):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def count_rays(scene, width, height):
    """How many rays a full render shoots: primary, shadow and mirror rays."""
    packed_hits = rt.trace(scene, width, height)
    hit = packed_hits.index >= 0
    mirrors = np.array([s.mirror for s in scene.spheres] + [p.mirror for p in scene.planes] + [0.0])
    bounced = int(np.count_nonzero(mirrors[packed_hits.index] > 0))
    lit = np.einsum("hwc,hwc->hw", packed_hits.normals,
                    np.asarray(scene.light.position) - np.nan_to_num(packed_hits.points)) > 0
    shadow = int(np.count_nonzero(hit & lit))
    # Each mirror ray may also cast a shadow ray; count it as one (an upper bound).
    return width * height, shadow + 2 * bounced


def run_course(scene, width, height, repeats):
    rt.render(scene, 64, 36)  # warm-up: imports, caches
    runs = {
        "trace": lambda: rt.trace(scene, width, height),
        "full": lambda: rt.render(scene, width, height),
        "small": lambda: rt.render(scene, 640, 360),
        "two_threads": lambda: rt.render(scene, width, height, workers=2),
    }
    # Interleaved and the best of several: on a shared machine other work slows single runs.
    best = {name: math.inf for name in runs}
    cpu = {name: math.inf for name in runs}
    for _ in range(repeats):
        for name, function in runs.items():
            start_cpu = time.process_time()
            best[name] = min(best[name], best_time(function, 1))
            cpu[name] = min(cpu[name], time.process_time() - start_cpu)
    tracemalloc.start()
    image = rt.render(scene, width, height)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return dict(best, cpu=cpu, peak=peak, image=image)


def run_python(scene, width, height, sample, image, repeats):
    rng = np.random.default_rng(SEED)
    rows = rng.integers(0, height, sample)
    cols = rng.integers(0, width, sample)
    tracer = PurePythonTracer(scene, width, height)

    def primary_only():
        for row, col in zip(rows.tolist(), cols.tolist()):
            tracer.first_hit(tracer.E, tracer.direction(row, col))

    pixels = []

    def full():
        pixels.clear()
        for row, col in zip(rows.tolist(), cols.tolist()):
            pixels.append(tracer.pixel(row, col))

    primary_time = best_time(primary_only, repeats)
    full_time = best_time(full, repeats)
    difference = np.max(np.abs(np.array(pixels) - image[rows, cols]), axis=1)
    # Where a hit lies on a checker line, rounding may pick either square.
    points = rt.trace(scene, width, height).points[rows, cols]
    on_line = np.zeros(sample, dtype=bool)
    for coordinate in (points[:, 0], points[:, 2]):
        on_line |= np.abs(coordinate - np.round(coordinate)) < 1e-9
    scale = width * height / sample
    return dict(primary_rate=sample / primary_time, full=full_time * scale,
                agree=int(np.count_nonzero(difference <= 1e-12)), sample=sample,
                differ_off_lines=int(np.count_nonzero((difference > 1e-12) & ~on_line)))


def run_pyvista(scene, width, height, sample, mesh, repeats):
    import pyvista as pv

    surface = pv.wrap(mesh)
    rng = np.random.default_rng(SEED + 1)
    pixels = rng.integers(0, width * height, sample)
    directions = rt.primary_rays(scene.camera, width, height).reshape(-1, 3)[pixels]
    E = np.asarray(scene.camera.E, dtype=float)
    far = 1e5
    surface.ray_trace(E, E + far * directions[0])  # builds its locator
    points = np.full((sample, 3), np.nan)
    cells = np.full(sample, -1)

    def trace_sample():
        for i, d in enumerate(directions):
            # first_point=True sometimes returns the far side of a sphere (the OBB tree
            # does not sort its hits), so take the nearest of all hits.
            hit_points, hit_cells = surface.ray_trace(E, E + far * d)
            if len(hit_points):
                nearest = int(np.argmin(np.linalg.norm(hit_points - E, axis=1)))
                points[i] = hit_points[nearest]
                cells[i] = hit_cells[nearest]

    elapsed = best_time(trace_sample, repeats)
    return dict(primary_rate=sample / elapsed, points=points, cells=cells, directions=directions,
                origin=E)


def run_trimesh(scene, width, height, mesh, owners, repeats):
    from trimesh.ray.ray_pyembree import RayMeshIntersector

    intersector = RayMeshIntersector(mesh)
    E = np.asarray(scene.camera.E, dtype=float)
    directions = rt.primary_rays(scene.camera, width, height).reshape(-1, 3)
    origins = np.broadcast_to(E, directions.shape)

    def primary():
        return intersector.intersects_id(origins, directions, multiple_hits=False,
                                         return_locations=True)

    intersector.intersects_any(origins[:10], directions[:10])  # warm-up
    primary_time = best_time(primary, repeats)
    triangles, rays, locations = primary()
    points = np.full(directions.shape, np.nan)
    points[rays] = locations
    index = np.full(len(directions), -1)
    index[rays] = owners[triangles]
    worst, disagree = hit_error_summary(scene, E, directions, points, index)

    def full():
        return mesh_render(scene, intersector, mesh, owners, origins, directions, bounce=True)

    full_time = best_time(full, repeats)
    return dict(primary_rate=len(directions) / primary_time, full=full_time, worst=worst,
                disagree=disagree, image=full().reshape(height, width, 3))


def mesh_render(scene, intersector, mesh, owners, origins, directions, bounce):
    """The same shading as course.raytrace, with hits and shadows from Embree (flat normals)."""
    light = np.asarray(scene.light.position, dtype=float)
    colours = np.array([s.colour for s in scene.spheres] + [p.colour for p in scene.planes],
                       dtype=float)
    mirrors = np.array([s.mirror for s in scene.spheres] + [p.mirror for p in scene.planes])
    image = np.tile(np.asarray(scene.background, dtype=float), (len(directions), 1))
    triangles, rays, points = intersector.intersects_id(origins, directions, multiple_hits=False,
                                                        return_locations=True)
    objects = owners[triangles]
    normals = mesh.face_normals[triangles]
    flip = np.einsum("ij,ij->i", normals, directions[rays]) > 0
    normals[flip] *= -1
    to_light = light - points
    to_light /= np.linalg.norm(to_light, axis=1, keepdims=True)
    cosine = np.einsum("ij,ij->i", normals, to_light)
    lit = cosine > 0
    # Embree works in float32: the shadow rays need a larger offset than 1e-6.
    starts = points[lit] + 1e-4 * normals[lit]
    shadowed = intersector.intersects_any(starts, light - starts)
    brightness = np.where(lit, cosine, 0.0)
    brightness[np.flatnonzero(lit)[shadowed]] = 0.0
    albedo = colours[objects]
    for k, surface in enumerate(scene.planes):
        if surface.checker is not None:
            # The squares of a ground plane y = c: along x and along −z, as in course.raytrace.
            on = objects == len(scene.spheres) + k
            parity = np.floor(points[on, 0] / surface.checker) + np.floor(-points[on, 2] / surface.checker)
            albedo[np.flatnonzero(on)[parity % 2 == 1]] *= 0.5
    shaded = albedo * (scene.ambient + (1 - scene.ambient) * scene.light.intensity * brightness)[:, None]
    if bounce:
        mirror = mirrors[objects]
        reflect = np.flatnonzero(mirror > 0)
        if reflect.size:
            d = directions[rays[reflect]]
            n = normals[reflect]
            reflected = d - 2 * np.einsum("ij,ij->i", d, n)[:, None] * n
            seen = mesh_render(scene, intersector, mesh, owners, points[reflect] + 1e-4 * n,
                               reflected, bounce=False)
            shaded[reflect] = (1 - mirror[reflect, None]) * shaded[reflect] + mirror[reflect, None] * seen
    image[rays] = shaded
    return np.clip(image, 0, 1)


# --------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1920)
    parser.add_argument("--height", type=int, default=1080)
    parser.add_argument("--quick", action="store_true", help="640×360 and small samples")
    parser.add_argument("--python-sample", type=int, default=20000,
                        help="pixels traced by the pure-Python loop")
    parser.add_argument("--pyvista-sample", type=int, default=2000,
                        help="rays traced by PyVista's ray_trace")
    parser.add_argument("--subdivisions", type=int, default=4,
                        help="icosphere subdivisions of the tessellated spheres")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if args.quick:
        args.width, args.height = 640, 360
        args.python_sample, args.pyvista_sample, args.repeats = 2000, 300, 2

    width, height = args.width, args.height
    scene = rt.lecture_scene()
    pixels = width * height
    primary_rays, secondary_rays = count_rays(scene, width, height)
    print(f"Lecture scene: {len(scene.spheres)} spheres, {len(scene.planes)} plane, shadows, "
          f"one mirror bounce; {width}×{height} = {pixels:,} primary rays, "
          f"{secondary_rays:,} shadow and mirror rays")
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, NumPy {np.__version__}; load average "
          f"{os.getloadavg()[0]:.1f} at the start")

    ours = run_course(scene, width, height, args.repeats)
    python = run_python(scene, width, height, args.python_sample, ours["image"], args.repeats)
    mesh, owners = scene_mesh(scene, args.subdivisions)
    pyvista = run_pyvista(scene, width, height, args.pyvista_sample, mesh, args.repeats)
    pv_index = np.where(pyvista["cells"] >= 0, owners[np.maximum(pyvista["cells"], 0)], -1)
    pv_worst, pv_disagree = hit_error_summary(scene, pyvista["origin"], pyvista["directions"],
                                              pyvista["points"], pv_index)
    embree = run_trimesh(scene, width, height, mesh, owners, args.repeats)

    our_rate = pixels / ours["trace"]
    all_rays = primary_rays + secondary_rays
    rows = [
        ("course.raytrace (exact, NumPy)", our_rate, ours["full"], "0 (exact)", "measured"),
        ("pure-Python loop (exact)", python["primary_rate"], python["full"], "0 (exact)",
         f"sampled {args.python_sample:,} pixels, extrapolated"),
        (f"PyVista ray_trace, one Python call per ray (mesh, {len(mesh.faces):,} faces)", pyvista["primary_rate"],
         all_rays / pyvista["primary_rate"],
         f"{pv_worst:.1e} r, {pv_disagree}/{args.pyvista_sample} rays differ",
         f"sampled {args.pyvista_sample:,} rays, extrapolated; render = all rays at that rate"),
        ("trimesh + embreex (same mesh)", embree["primary_rate"], embree["full"],
         f"{embree['worst']:.1e} r, {embree['disagree']:,}/{pixels:,} rays differ",
         "measured (float32 Embree, flat normals)"),
    ]
    print()
    header = (f"{'method':44s} {'primary rays/s':>15s} {'x course':>9s} {'full render':>12s} "
              f"{'x course':>9s}  {'max hit error (sphere radii)':32s} how")
    print(header)
    print("-" * len(header))
    for name, rate, full, error, how in rows:
        print(f"{name:44s} {rate / 1e6:12.3g} M {rate / our_rate:9.3g} {full:10.3g} s "
              f"{full / ours['full']:9.3g}  {error:32s} {how}")
    print()
    print(f"course.raytrace {width}×{height}: primary rays (trace: hits, points, normals) "
          f"{ours['trace']:.3f} s; full render {ours['full']:.3f} s (goal ≤ 2 s at 1920×1080), "
          f"CPU time {ours['cpu']['full']:.3f} s; 2 threads {ours['two_threads']:.3f} s")
    print(f"course.raytrace 640×360 full render: {ours['small']:.3f} s (goal ≤ 0.1 s), "
          f"CPU time {ours['cpu']['small']:.3f} s")
    print(f"(every time is the best of {args.repeats} runs; wall-clock times grow when other work "
          "shares the cores, CPU times much less)")
    print(f"course.raytrace peak memory during a {width}×{height} render (tracemalloc): "
          f"{ours['peak'] / 1e6:.0f} MB (goal ≤ 2 GB); the image alone is "
          f"{ours['image'].nbytes / 1e6:.0f} MB")
    print(f"process peak resident memory (all methods, getrusage): "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    print(f"pure-Python pixels vs course.raytrace: {python['agree']:,} of {python['sample']:,} "
          f"agree within 1e-12; of the others, {python['differ_off_lines']} are off the checker "
          "lines (on a line rounding may pick either square)")
    embree_difference = np.abs(embree["image"] - ours["image"]).max(axis=2)
    print(f"trimesh image vs course.raytrace: {np.mean(embree_difference > 1 / 255):.1%} of pixels "
          f"differ by more than 1/255 (facets, silhouettes, the finite ground square)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
