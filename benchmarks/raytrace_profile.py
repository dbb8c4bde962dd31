"""Where the ray tracer's time goes, pass by pass, and how it compares with raw Embree.

Run it from the repository root with the benchmark extra installed (trimesh, embreex);
it is a script, not a test, and asserts nothing:

    .venv/bin/python benchmarks/raytrace_profile.py            # 1920×1080, several minutes
    .venv/bin/python benchmarks/raytrace_profile.py --quick    # 640×360, up to 1000 spheres

It prints four things, all from one run:

1. **A per-pass profile** of ``course.raytrace.render`` (shadows and one mirror bounce) for
   the lecture scene, 1000 random spheres and the RTIOW cover scene: the time spent in
   each pass (scene packing, primary rays, culling, shading, shadow rays, mirror rays,
   image assembly).
   The passes are timed by wrapping the module's private functions with a clock that
   charges each moment to the innermost pass running (exclusive times, so the rows add up
   to the render). The few hundred wrapped calls per render cost well under 1 %.
2. **Ratios against raw Embree** (embreex ``EmbreeScene.run``, no trimesh layer, float32,
   320 triangles a sphere) on the same primary rays: ``trace`` (depth, object, hit point and
   normal of every pixel) and ``render`` for 1, 100, 1000 and 10,000 random spheres
   (``raytrace.many_spheres_scene``) and the RTIOW cover scene, and
   ``numeric.intersect_ray_sphere`` on one sphere (``benchmarks/ray_sphere.py``). Each time
   is the best of N interleaved runs, printed with its spread (worst − best)/best and the
   process's CPU time (on a shared machine the CPU time is the steadier measure).
3. ``render`` with three ways of culling the mirror rays, on the RTIOW cover, 1000 and
   10,000 random spheres (1000 with ``--quick``), interleaved in the same run, and whether
   the images are identical: the bounding-volume hierarchy (``culling.sphere_hierarchy``
   and ``pairs_in_hierarchy``, now), the same hierarchy with the spheres far larger than
   the others inside the tree instead of roots of their own (``alone_above=None``), and
   the groups of neighbouring spheres that came before it (``culling.cluster_spheres`` and
   ``pairs_near_rays``).
4. The peak traced memory (tracemalloc) of one ``render`` and one ``trace`` of the lecture
   scene and of 10,000 random spheres (1000 with ``--quick``), and their ratio.
5. The machine's load at the start and the end, because wall times on a loaded machine
   grow with what else runs.

The RTIOW cover scene is the final picture of Peter Shirley's "Ray Tracing in One Weekend":
a ground sphere of radius 1000, a 22 × 22 grid of small spheres (radius 0.2) placed at
random in their cells, three large spheres, seen from (13, 2, 3) towards the origin with
a 20° vertical field of view. Its metal spheres become mirrors (``mirror`` 0.8) and its
glass spheres strong mirrors (0.9): this ray tracer has no refraction. The same seed gives
the same scene.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import platform
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from course import raytrace as rt  # noqa: E402

#: The seed of the RTIOW cover scene's random spheres.
RTIOW_SEED = 20261220


# --------------------------------------------------------------------------------------
# The RTIOW cover scene
# --------------------------------------------------------------------------------------


def rtiow_cover_scene(seed: int = RTIOW_SEED) -> rt.Scene:
    """The cover of "Ray Tracing in One Weekend": about 480 spheres on a ground sphere.

    >>> scene = rtiow_cover_scene()
    >>> 470 <= len(scene.spheres) <= 490, scene.spheres[0].r
    (True, 1000.0)
    """
    rng = np.random.default_rng(seed)
    spheres = [rt.Sphere(centre=(0.0, -1000.0, 0.0), r=1000.0, colour=(0.5, 0.5, 0.5))]
    for a in range(-11, 11):
        for b in range(-11, 11):
            choose = rng.random()
            centre = np.array([a + 0.9 * rng.random(), 0.2, b + 0.9 * rng.random()])
            if np.linalg.norm(centre - (4.0, 0.2, 0.0)) <= 0.9:
                continue
            if choose < 0.8:      # diffuse
                colour, mirror = tuple(float(c) for c in rng.random(3) * rng.random(3)), 0.0
            elif choose < 0.95:   # metal
                colour, mirror = tuple(float(c) for c in rng.uniform(0.5, 1.0, 3)), 0.8
            else:                 # glass, here a strong mirror
                colour, mirror = (0.95, 0.95, 0.95), 0.9
            spheres.append(rt.Sphere(tuple(float(c) for c in centre), 0.2, colour, mirror))
    spheres += [
        rt.Sphere((0.0, 1.0, 0.0), 1.0, (0.95, 0.95, 0.95), 0.9),
        rt.Sphere((-4.0, 1.0, 0.0), 1.0, (0.4, 0.2, 0.1), 0.0),
        rt.Sphere((4.0, 1.0, 0.0), 1.0, (0.7, 0.6, 0.5), 0.8),
    ]
    E = np.array([13.0, 2.0, 3.0])
    forward = -E / np.linalg.norm(E)                  # towards the origin
    screen = (*forward.tolist(), -float(forward @ E) - 1.0)   # 1 in front of E
    width = 2.0 * math.tan(math.radians(10.0)) * 16.0 / 9.0   # 20° high at 16:9
    return rt.Scene(camera=rt.Camera(E=tuple(E.tolist()), screen=screen, width=width),
                    light=rt.Light(position=(10.0, 20.0, 15.0)), spheres=spheres,
                    ambient=0.2, background=(0.7, 0.8, 1.0))


# --------------------------------------------------------------------------------------
# 1. The per-pass profile
# --------------------------------------------------------------------------------------

#: The rows of the profile, in the order a ray meets them.
PASSES = [
    ("scene packing", "check_scene, the scene as arrays, the sphere hierarchy (once per render)"),
    ("primary rays: directions", "v̂ for every pixel of a tile"),
    ("primary rays: nearest hit", "the spheres and planes each ray meets first (exact tests)"),
    ("culling: primary rays", "the pixel rectangles of the spheres (culling.PixelRectangles), or candidate_pairs from E"),
    ("shading", "hit points, normals, Lambert, checkerboard, spawn offsets"),
    ("shadow rays", "the test of the lit hits against the scene (exact tests)"),
    ("culling: shadow rays", "candidate_pairs from the light"),
    ("mirror rays: nearest hit", "the reflected rays' first hits"),
    ("culling: mirror rays", "course.culling.pairs_in_hierarchy"),
    ("mirror rays: shading + shadow rays", "what a mirror shows, its shadow rays and their culling"),
    ("mirror rays: reflect and mix", "r̂ = v̂ − 2(v̂·n̂)n̂, and the colours mixed"),
    ("image assembly", "tiles written into the image, clip to [0, 1], and all time outside the passes above"),
]


class PassClock:
    """Exclusive wall and CPU time per pass of course.raytrace, by wrapping its functions."""

    def __init__(self):
        self.wall = defaultdict(float)
        self.cpu = defaultdict(float)
        self._stack: list[list] = []     # [label, start wall, start cpu, children wall, children cpu]
        self._kind = ["primary"]         # "primary" or "mirror": which rays are being traced
        self._originals: dict = {}

    def _label(self, name: str) -> str:
        mirror = self._kind[-1] == "mirror"
        in_shadow_test = any(frame[5] == "_blocked" for frame in self._stack)
        if name in ("candidate_pairs", "pairs_near_rays", "pairs_in_hierarchy", "_primary_pairs",
                    "PixelRectangles.pairs"):
            if mirror:
                return "mirror rays: shading + shadow rays" if in_shadow_test else "culling: mirror rays"
            return "culling: shadow rays" if in_shadow_test else "culling: primary rays"
        if mirror:
            return "mirror rays: nearest hit" if name == "_nearest" else "mirror rays: shading + shadow rays"
        return {"_pack": "scene packing", "_tiles": "primary rays: directions",
                "_nearest": "primary rays: nearest hit", "_blocked": "shadow rays",
                "_render_rays": "mirror rays: reflect and mix"}.get(name, "shading")

    def _enter(self, name):
        self._stack.append([self._label(name), time.perf_counter(), time.process_time(), 0.0, 0.0, name])

    def _leave(self):
        label, wall, cpu, child_wall, child_cpu, _ = self._stack.pop()
        wall = time.perf_counter() - wall
        cpu = time.process_time() - cpu
        self.wall[label] += wall - child_wall
        self.cpu[label] += cpu - child_cpu
        if self._stack:
            self._stack[-1][3] += wall
            self._stack[-1][4] += cpu

    @staticmethod
    def _owner(name: str):
        """The object that holds ``name`` (a class for "Class.method") and the attribute."""
        if "." in name:
            owner, attribute = name.split(".")
            return getattr(rt, owner), attribute
        return rt, name

    def _wrap(self, name):
        owner, attribute = self._owner(name)
        function = getattr(owner, attribute)
        self._originals[name] = function

        if name == "_tiles":
            def tiles(*args, **kwargs):
                generator = function(*args, **kwargs)
                while True:
                    self._enter(name)
                    try:
                        item = next(generator)
                    except StopIteration:
                        return
                    finally:
                        self._leave()
                    yield item
            return tiles

        def wrapped(*args, **kwargs):
            mirror_level = name == "_render_rays" and not (args[4] if len(args) > 4 else kwargs["bounce"])
            if mirror_level:
                self._kind.append("mirror")
            self._enter(name)
            try:
                return function(*args, **kwargs)
            finally:
                self._leave()
                if mirror_level:
                    self._kind.pop()
        return wrapped

    def __enter__(self):
        for name in ("_pack", "_tiles", "_nearest", "candidate_pairs", "pairs_in_hierarchy",
                     "_primary_pairs", "PixelRectangles.pairs", "_surface",
                     "_shade", "_albedo", "_blocked", "_render_rays", "_spawn_offsets"):
            setattr(*self._owner(name), self._wrap(name))
        return self

    def __exit__(self, *exc):
        for name, function in self._originals.items():
            setattr(*self._owner(name), function)


def profile(scene: rt.Scene, width: int, height: int, repeats: int):
    """Per pass: (best wall, best CPU, worst wall) over ``repeats`` renders; and the totals."""
    rt.render(scene, 64, 36)
    runs = []
    for _ in range(repeats):
        with PassClock() as clock:
            start, start_cpu = time.perf_counter(), time.process_time()
            rt.render(scene, width, height)
            total, total_cpu = time.perf_counter() - start, time.process_time() - start_cpu
        timed = sum(clock.wall.values())
        timed_cpu = sum(clock.cpu.values())
        clock.wall["image assembly"] += total - timed
        clock.cpu["image assembly"] += total_cpu - timed_cpu
        runs.append((total, total_cpu, dict(clock.wall), dict(clock.cpu)))
    plain = best_of(lambda: rt.render(scene, width, height), repeats)
    return runs, plain


def print_profile(name: str, runs, plain, width: int, height: int):
    totals = [run[0] for run in runs]
    fastest = min(runs, key=lambda run: run[0])
    print(f"\n{name}, {width}×{height}, render with shadows and one mirror bounce, "
          f"{len(runs)} profiled runs (the fastest shown; min–max of each pass over all runs):")
    print(f"| pass | wall (fastest run) | share | CPU | min–max wall | what |")
    print("|---|---|---|---|---|---|")
    for label, what in PASSES:
        values = [run[2].get(label, 0.0) for run in runs]
        wall = fastest[2].get(label, 0.0)
        cpu = fastest[3].get(label, 0.0)
        print(f"| {label} | {wall:.3f} s | {wall / fastest[0]:.0%} | {cpu:.3f} s | "
              f"{min(values):.3f}–{max(values):.3f} s | {what} |")
    print(f"| **total** | {fastest[0]:.3f} s | 100 % | {fastest[1]:.3f} s | "
          f"{min(totals):.3f}–{max(totals):.3f} s | |")
    print(f"unprofiled render, best of {len(runs)}: {plain[0]:.3f} s (±{plain[1]:.0%}, CPU {plain[2]:.3f} s)")


# --------------------------------------------------------------------------------------
# 2. Against raw Embree
# --------------------------------------------------------------------------------------


def best_of(function, repeats: int):
    """(best wall, spread, best CPU) of ``repeats`` calls: spread = (worst − best)/best."""
    times, cpu = [], []
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        function()
        times.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return min(times), (max(times) - min(times)) / min(times), min(cpu)


def interleaved(functions: dict, repeats: int) -> dict:
    """best_of for several functions, run in turns so that a busy machine slows all alike."""
    times = {name: [] for name in functions}
    cpu = {name: [] for name in functions}
    for _ in range(repeats):
        for name, function in functions.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            function()
            times[name].append(time.perf_counter() - start)
            cpu[name].append(time.process_time() - start_cpu)
    return {name: (min(times[name]), (max(times[name]) - min(times[name])) / min(times[name]),
                   min(cpu[name])) for name in functions}


def embree_scene(scene: rt.Scene, ground_half_size: float = 1000.0):
    """The scene in an embreex EmbreeScene: 320-triangle icospheres, 81,920 for a sphere of
    r ≥ 100 (the RTIOW ground, which would otherwise sag by tens of units), and a square
    of side 2·ground_half_size for each plane y = c (the many-spheres ground)."""
    import trimesh
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    small = trimesh.creation.icosphere(subdivisions=2)
    large = trimesh.creation.icosphere(subdivisions=6)
    vertices, faces, offset = [], [], 0
    for sphere in scene.spheres:
        unit = large if sphere.r >= 100 else small
        vertices.append(unit.vertices * sphere.r + np.asarray(sphere.centre))
        faces.append(unit.faces + offset)
        offset += len(unit.vertices)
    for surface in scene.planes:
        A, B, C, D = surface.plane
        assert A == 0 and C == 0, "only ground planes y = c"
        y, s = -D / B, ground_half_size
        vertices.append(np.array([[-s, y, -s], [s, y, -s], [s, y, s], [-s, y, s]], dtype=float))
        faces.append(np.array([[0, 2, 1], [0, 3, 2]]) + offset)
        offset += 4
    embree = rtcore_scene.EmbreeScene()
    TriangleMesh(scene=embree, vertices=np.concatenate(vertices).astype(np.float32),
                 indices=np.concatenate(faces).astype(np.int32))
    return embree, sum(len(f) for f in faces)


def against_embree(name: str, scene: rt.Scene, width: int, height: int, repeats: int,
                   render_repeats: int | None = None):
    """trace, render and raw Embree on the scene's primary rays; render_repeats: N for render."""
    directions = rt.primary_rays(scene.camera, width, height).reshape(-1, 3)
    d32 = np.ascontiguousarray(directions, dtype=np.float32)
    o32 = np.ascontiguousarray(np.broadcast_to(np.asarray(scene.camera.E, dtype=np.float32), d32.shape))
    embree, triangles = embree_scene(scene)
    embree.run(o32, d32)                      # builds the BVH
    rt.trace(scene, 64, 36)
    functions = {
        "trace": lambda: rt.trace(scene, width, height),
        "embree_1": lambda: embree.run(o32, d32, output=1),
        "embree_ids": lambda: embree.run(o32, d32),
        "render": lambda: rt.render(scene, width, height),
    }
    if render_repeats is not None:
        render = functions.pop("render")
    result = interleaved(functions, repeats)
    if render_repeats is not None:
        result["render"] = best_of(render, render_repeats)
    result["name"], result["spheres"], result["triangles"] = name, len(scene.spheres), triangles
    print(f"  {name}: " + ", ".join(f"{key} {value[0]:.3f} s (±{value[1]:.0%}, CPU {value[2]:.3f} s)"
                                    for key, value in result.items() if isinstance(value, tuple)),
          flush=True)
    return result


def mirror_ray_culling(width: int, height: int, repeats: int, scenes):
    """render with the mirror rays culled by the hierarchy (now), by the hierarchy with the
    large spheres inside the tree, and by the groups of neighbours (before), interleaved.

    The variants are swapped in as the functions ``course.raytrace`` builds and walks its
    index with; the images of all three must be identical.
    """
    import functools

    from course import culling

    variants = {
        "hierarchy (now)": (culling.sphere_hierarchy, culling.pairs_in_hierarchy),
        "hierarchy, large spheres in the tree": (
            functools.partial(culling.sphere_hierarchy, alone_above=None), culling.pairs_in_hierarchy),
        "groups of neighbours (before)": (culling.cluster_spheres, culling.pairs_near_rays),
    }
    print(f"\nmirror rays culled three ways, render {width}×{height}, interleaved, best of {repeats}:")
    for name, scene in scenes:
        images = {}

        def render(variant: str):
            rt.sphere_hierarchy, rt.pairs_in_hierarchy = variants[variant]
            try:
                images[variant] = rt.render(scene, width, height)
            finally:
                rt.sphere_hierarchy, rt.pairs_in_hierarchy = culling.sphere_hierarchy, culling.pairs_in_hierarchy

        result = interleaved({variant: functools.partial(render, variant) for variant in variants}, repeats)
        now = result["hierarchy (now)"]
        same = all(np.array_equal(images["hierarchy (now)"], image) for image in images.values())
        print(f"  {name}: " + "; ".join(
            f"{variant} {value[0]:.3f} s (±{value[1]:.0%}, CPU {value[2]:.3f} s, "
            f"{value[0] / now[0]:.2f}× now)" for variant, value in result.items())
            + f"; images {'identical' if same else 'DIFFERENT'}", flush=True)


def peak_memory(function) -> float:
    """The peak traced memory of one call, in MB (tracemalloc sees NumPy's arrays too)."""
    import tracemalloc

    tracemalloc.start()
    try:
        function()
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def print_peak_memory(width: int, height: int, count: int):
    lecture, many = rt.lecture_scene(), rt.many_spheres_scene(count)
    print(f"\npeak traced memory (tracemalloc), {width}×{height}:")
    print(f"| call | lecture scene (3 spheres) | {count:,} spheres | ratio |")
    print("|---|---|---|---|")
    for name in ("render", "trace"):
        function = getattr(rt, name)
        ours = peak_memory(lambda: function(lecture, width, height))
        theirs = peak_memory(lambda: function(many, width, height))
        print(f"| {name} | {ours:.0f} MB | {theirs:.0f} MB | {theirs / ours:.2f}× |", flush=True)


def one_sphere_kernel(width: int, height: int, repeats: int):
    path = Path(__file__).resolve().parent / "ray_sphere.py"
    specification = importlib.util.spec_from_file_location("benchmark_ray_sphere", path)
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module.run(width, height, repeats)


def machine_load() -> tuple[float, float, float]:
    """The load averages over 1, 5 and 15 minutes; NaN where the system has none (Windows)."""
    try:
        return os.getloadavg()
    except (AttributeError, OSError):
        return (math.nan, math.nan, math.nan)


def _at_least_one(text: str) -> int:
    try:
        number = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if number < 1:
        raise argparse.ArgumentTypeError(f"{number}: it must be at least 1")
    return number


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="640×360, up to 1000 spheres")
    parser.add_argument("--repeats", type=_at_least_one, default=None, help="N of best of N (default 3)")
    parser.add_argument("--slow-repeats", type=_at_least_one, default=None,
                        help="N for the RTIOW cover's renders (default: 1 at 1920×1080, else N)")
    parser.add_argument("--skip-profile", action="store_true")
    parser.add_argument("--skip-embree", action="store_true")
    parser.add_argument("--skip-mirror-culling", action="store_true")
    parser.add_argument("--skip-memory", action="store_true")
    args = parser.parse_args(argv)
    if not args.skip_embree:
        try:
            import embreex  # noqa: F401
            import trimesh  # noqa: F401
        except ImportError as missing:
            parser.error(f"{missing.name} is needed for the comparison with raw Embree: install the "
                         "benchmark extra (make benchmark), or pass --skip-embree")
    width, height = (640, 360) if args.quick else (1920, 1080)
    counts = [1, 100, 1000] if args.quick else [1, 100, 1000, 10000]
    repeats = args.repeats or 3
    slow_repeats = args.slow_repeats or (repeats if args.quick else 1)
    load_start = machine_load()
    print(f"ray tracer profile: {width}×{height}, best of {repeats}; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, NumPy {np.__version__}; "
          f"load average {load_start[0]:.1f} at the start")

    if not args.skip_profile:
        for name, scene, runs_wanted in (("lecture scene", rt.lecture_scene(), repeats),
                                         ("1000 random spheres", rt.many_spheres_scene(1000), repeats),
                                         ("RTIOW cover", rtiow_cover_scene(), slow_repeats)):
            runs, plain = profile(scene, width, height, runs_wanted)
            print_profile(f"{name} ({len(scene.spheres)} spheres)", runs, plain, width, height)

    if not args.skip_embree:
        print(f"\nagainst raw Embree on the same primary rays ({width}×{height}), interleaved:")
        rows = [against_embree(f"{n} spheres", rt.many_spheres_scene(n), width, height, repeats)
                for n in counts]
        rows.append(against_embree("RTIOW cover", rtiow_cover_scene(), width, height, repeats,
                                   render_repeats=slow_repeats))
        kernel = one_sphere_kernel(width, height, max(repeats, 3))
        print(f"\n(render of the RTIOW cover: best of {slow_repeats})")
        print(f"\n| {width}×{height}, best of {repeats} (spread), CPU | trace | raw Embree "
              "output=1 | trace / Embree (wall; CPU) | render | render / Embree (wall; CPU) | "
              "Embree ids only |")
        print("|---|---|---|---|---|---|---|")
        for row in rows:
            trace, embree, render, ids = row["trace"], row["embree_1"], row["render"], row["embree_ids"]
            print(f"| {row['name']} ({row['triangles']:,} triangles for Embree) "
                  f"| {trace[0]:.3f} s (±{trace[1]:.0%}), CPU {trace[2]:.3f} s "
                  f"| {embree[0]:.3f} s (±{embree[1]:.0%}), CPU {embree[2]:.3f} s "
                  f"| {trace[0] / embree[0]:.2f}×; {trace[2] / embree[2]:.2f}× "
                  f"| {render[0]:.3f} s (±{render[1]:.0%}) "
                  f"| {render[0] / embree[0]:.2f}×; {render[2] / embree[2]:.2f}× "
                  f"| {ids[0]:.3f} s (±{ids[1]:.0%}) |")
        ours = kernel["best_seconds"]["numeric.intersect_ray_sphere"]
        theirs = kernel["best_seconds"]["raw Embree run, output=1"]
        print(f"| one sphere: numeric.intersect_ray_sphere vs Embree ({kernel['faces']:,}-face "
              f"icosphere), best of {max(repeats, 3)} | {ours:.3f} s "
              f"(±{kernel['spread']['numeric.intersect_ray_sphere']:.0%}) | {theirs:.3f} s "
              f"(±{kernel['spread']['raw Embree run, output=1']:.0%}) | {ours / theirs:.2f}× | – | – "
              f"| {kernel['best_seconds']['raw Embree run, ids only']:.3f} s |")
        if len(rows) >= 3:
            by_n = {row["spheres"]: row["trace"][0] for row in rows[:-1]}
            growth = [f"n^{math.log(by_n[b] / by_n[a]) / math.log(b / a):.2f} ({a}→{b})"
                      for a, b in zip(counts[1:-1], counts[2:])]
            print("growth of trace: " + ", ".join(growth))
    if not args.skip_mirror_culling:
        mirror_ray_culling(width, height, slow_repeats + 1,
                           [("RTIOW cover", rtiow_cover_scene())]
                           + [(f"{n} random spheres", rt.many_spheres_scene(n)) for n in counts[2:]])
    if not args.skip_memory:
        print_peak_memory(width, height, counts[-1])
    load_end = machine_load()
    print(f"\nload average {load_start[0]:.1f} at the start, {load_end[0]:.1f} at the end "
          f"({os.cpu_count()} cores): measured under that load")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
