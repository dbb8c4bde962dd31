"""How long one slider move takes in each explorer of course.interactive.

An update is everything between a slider's new value and the new picture in the
view: the lecture's numbers, moving the actors, rendering, and (static backend)
encoding the PNG the ``ipywidgets.Image`` receives. The budget is 100 ms per
update, so that dragging a slider feels live.

Two references are measured in the same process, so that the numbers mean
something on any machine:

* the floor: rendering and encoding an empty window of the same size, the least
  any update can cost here;
* rebuilding: building the explorer again from scratch for the new slider value,
  which is what a naive "re-run the figure function" explorer would do.

Run it with::

    .venv/bin/python benchmarks/interactive.py            # static backend
    .venv/bin/python benchmarks/interactive.py --moves 60

It exits with status 1 when an explorer's 90th-percentile update exceeds the budget.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

# A plain script, not pytest: render off-screen through EGL without a display.
from course._display import select_offscreen_window  # noqa: E402

select_offscreen_window()
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from course import interactive  # noqa: E402

BUDGET_MS = 100.0
WARM_UP_MOVES = 5

#: For each explorer: how to build it and which slider to sweep over which range.
SWEEPS = {
    "point onto plane": (interactive.explore_point_onto_plane, "tilt", 0.0, 80.0),
    "perspective": (interactive.explore_perspective, "camera_x", -3.0, 3.0),
    "ray and sphere": (interactive.explore_ray_sphere, "aim_up", -40.0, 40.0),
}


def _milliseconds(seconds: list[float]) -> dict[str, float]:
    values = np.array(seconds) * 1000.0
    return {
        "median": float(np.median(values)),
        "p90": float(np.percentile(values, 90)),
        "max": float(values.max()),
    }


def time_floor(repeats: int) -> float:
    """Median ms to render and PNG-encode an empty window of the explorers' size."""
    import io

    import pyvista as pv
    from PIL import Image

    plotter = pv.Plotter(off_screen=True, window_size=interactive.WINDOW_SIZE)
    plotter.render_window.SetMultiSamples(interactive.MULTI_SAMPLES)
    plotter.set_background("white")
    plotter.screenshot(return_img=True)
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        plotter.render()
        pixels = plotter.screenshot(return_img=True)
        Image.fromarray(pixels).save(io.BytesIO(), format="png", compress_level=1)
        seconds.append(time.perf_counter() - start)
    plotter.close()
    return statistics.median(seconds) * 1000.0


def time_moves(build, slider: str, low: float, high: float, moves: int,
               backend: str) -> dict[str, float]:
    """Per-update ms while ``slider`` sweeps from ``low`` to ``high`` in ``moves`` steps."""
    explorer = build(backend=backend)
    widget = explorer.sliders[slider]
    # The first moves pay for compiling shaders and filling caches; they are not counted.
    for value in np.linspace(high, low, WARM_UP_MOVES):
        widget.value = float(value)
    seconds = []
    for value in np.linspace(low, high, moves):
        start = time.perf_counter()
        # Setting the value fires the same observer a dragged slider fires.
        widget.value = float(value)
        seconds.append(time.perf_counter() - start)
    explorer.close()
    return _milliseconds(seconds)


def time_rebuilds(build, slider: str, low: float, high: float, repeats: int) -> float:
    """Median ms to build the explorer anew for a slider value and render it once."""
    seconds = []
    for value in np.linspace(low, high, repeats):
        start = time.perf_counter()
        explorer = build(backend="static")
        explorer.set(**{slider: float(value)})
        seconds.append(time.perf_counter() - start)
        explorer.close()
    return statistics.median(seconds) * 1000.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=40, help="slider moves per explorer")
    parser.add_argument("--rebuilds", type=int, default=5, help="rebuilds for the reference")
    parser.add_argument("--backend", default="static", choices=["static"],
                        help="the live trame backends push to a browser; time them there")
    args = parser.parse_args(argv)

    floor = time_floor(args.moves)
    print(f"window {interactive.WINDOW_SIZE[0]}×{interactive.WINDOW_SIZE[1]}, "
          f"{interactive.MULTI_SAMPLES}× MSAA, backend {args.backend}")
    print(f"floor (empty window, render + PNG): {floor:6.1f} ms")
    print()
    header = (f"{'explorer':<18} {'median':>8} {'p90':>8} {'max':>8} {'rebuild':>9} "
              f"{'rebuild/update':>15} {'update/floor':>13}  budget {BUDGET_MS:.0f} ms")
    print(header)
    print("-" * len(header))
    failures = 0
    for name, (build, slider, low, high) in SWEEPS.items():
        update = time_moves(build, slider, low, high, args.moves, args.backend)
        rebuild = time_rebuilds(build, slider, low, high, args.rebuilds)
        within = update["p90"] <= BUDGET_MS
        failures += not within
        print(f"{name:<18} {update['median']:6.1f}ms {update['p90']:6.1f}ms "
              f"{update['max']:6.1f}ms {rebuild:7.1f}ms {rebuild / update['median']:14.1f}× "
              f"{update['median'] / floor:12.2f}×  {'ok' if within else 'OVER'}")
    print()
    print("update = one slider move, from the new value to the new PNG in the view (ms);")
    print("rebuild = a new explorer for that value; floor = an empty render + PNG.")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
