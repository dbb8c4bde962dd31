"""Slider explorers: move P, tilt the plane, move the camera, aim the ray.

Used in notebook 08 (in the lecture hall); the exported explorer scene is built by
:mod:`course.export`.

Each explorer is a 3D scene with ipywidgets sliders under it and a read-out of the
lecture's numbers (a, t, b² − 4ac, the case) beside it. Moving a slider moves the
existing actors (the points of their meshes are overwritten) and renders again; the
scene is never rebuilt, which is what keeps an update well under 100 ms
(``benchmarks/interactive.py`` measures it).

The view follows the figure backend (see :func:`backend`):

* ``"static"`` (the default, used by the tests and nbval): the plotter renders
  off-screen and the view is an ``ipywidgets.Image`` that receives a new PNG after
  every move;
* ``"trame"``, ``"server"`` or ``"client"`` (trame-pyvista): the view is the trame
  viewer, which the student also rotates and zooms with the mouse; a slider move
  changes the meshes and pushes the new scene to it.

Every update runs on the thread that made the explorer (see ``Explorer._on_slider``):
JupyterLab delivers widget messages on a separate kernel thread, and an OpenGL
context used from two threads draws flipped or garbled pictures or crashes.

The same notebook cell works under every backend::

    from course import interactive
    interactive.explore_ray_sphere()

and so does driving an explorer from code, which is how a notebook states what a
slider position shows::

    explorer = interactive.explore_ray_sphere()
    explorer.set(aim_up=10.0)["case"]
"""

from __future__ import annotations

import asyncio
import html
import io
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from course._display import BACKEND_VARIABLE, select_offscreen_window

# Before VTK loads (see course._display).
select_offscreen_window()

import numpy as np  # noqa: E402
from numpy.typing import ArrayLike, NDArray  # noqa: E402

from course import numeric, validate  # noqa: E402

__all__ = [
    "BACKEND_VARIABLE",
    "LIVE_BACKENDS",
    "SliderSpec",
    "Explorer",
    "backend",
    "skip_vtk_wasm",
    "format_number",
    "explore_point_onto_plane",
    "explore_perspective",
    "explore_ray_sphere",
]

#: Backends whose view is a live trame viewer the mouse can rotate.
LIVE_BACKENDS = ("trame", "server", "client")
#: Backends an explorer can show itself in.
_KNOWN_BACKENDS = ("static", "html", *LIVE_BACKENDS)

#: Fixed window size, so that stored outputs and screenshots do not depend on the screen.
WINDOW_SIZE = (640, 480)
#: Whether explorers show themselves in the trame viewer under a live backend; with
#: False they keep the static view there (sliders and numbers work the same).
LIVE_EXPLORERS = True
#: How long a change may wait for the trame server's render thread before failing.
RENDER_TIMEOUT_SECONDS = 30.0
#: Multisample anti-aliasing of the explorers' render windows (see _new_plotter).
MULTI_SAMPLES = 0
#: Width of a slider (its name, the track and the read-out of its value).
SLIDER_WIDTH = "26em"
#: The controls column is never narrower than this: the widest row of numbers, e.g.
#: "P₁ = P + a·v̂  (-1.234, -1.234, -1.234)", fits in it.
CONTROLS_MIN_WIDTH = "27em"
#: The figure beside the controls: it takes the width they leave, between these two
#: (it keeps its shape, so its height follows). At 1280×720 with the file browser open
#: the notebook's outputs are about 850 px wide and 600 px tall: a figure of about
#: 470 × 350 px beside the controls keeps the whole explorer (figure, sliders and
#: numbers) on the screen at once. Where even the narrowest figure does not fit beside
#: the controls (a narrow window), the controls go under it.
FIGURE_MIN_WIDTH = "300px"
FIGURE_MAX_WIDTH = f"{WINDOW_SIZE[0]}px"
#: Two slider values closer than this many steps are one value up to rounding.
STALE_ECHO_TOLERANCE = 1e-6

def skip_vtk_wasm() -> None:
    """Keep trame from downloading VTK's WebAssembly build (see :func:`course.figures.skip_vtk_wasm`)."""
    from course.figures import skip_vtk_wasm as skip

    skip()


def backend(name: str | None = None) -> str:
    """The figure backend an explorer shows itself in.

    Parameters
    ----------
    name : str, optional
        ``"static"``, ``"html"``, ``"trame"``, ``"server"`` or ``"client"``. Without
        it, the backend of :func:`course.figures.use_backend` applies, which is the
        environment variable ``COURSE_FIGURES_BACKEND`` or else ``"static"``: one
        switch for every figure and explorer.

    Returns
    -------
    str
        ``"html"`` is a snapshot of a scene that cannot be updated from the kernel, so
        explorers show themselves as ``"static"`` there.

    Examples
    --------
    >>> backend("static"), backend("html")
    ('static', 'static')
    """
    if name is None:
        import pyvista as pv

        import course.figures  # noqa: F401  (its import applies COURSE_FIGURES_BACKEND)

        name = str(pv.global_theme.jupyter_backend)
    validate.instance(name, str, "backend", "the name of a figure backend, e.g. 'static'")
    chosen = name.strip().lower()
    if chosen not in _KNOWN_BACKENDS:
        raise ValueError(
            f"unknown figure backend {chosen!r}; choose one of {', '.join(_KNOWN_BACKENDS)} "
            f"(set {BACKEND_VARIABLE} or call course.figures.use_backend)"
        )
    return "static" if chosen == "html" else chosen


@dataclass(frozen=True)
class SliderSpec:
    """One slider: its name in the read-out, its range and where it starts."""

    name: str
    description: str
    minimum: float
    maximum: float
    step: float
    value: float

    def __post_init__(self) -> None:
        validate.instance(self.name, str, "name", "the slider's name in the read-out (a string)")
        validate.instance(self.description, str, "description", "the slider's label (a string)")
        for field in ("minimum", "maximum", "step", "value"):
            number = validate.finite(getattr(self, field), f"{self.name}: {field}")
            object.__setattr__(self, field, number)  # frozen: set once, here
        if not self.minimum < self.maximum:
            raise ValueError(f"{self.name}: the slider's minimum ({self.minimum:g}) must be below its "
                             f"maximum ({self.maximum:g})")
        if not 0 < self.step <= self.maximum - self.minimum:
            raise ValueError(f"{self.name}: step must be positive and at most maximum − minimum "
                             f"({self.maximum - self.minimum:g}), got {self.step:g}")


def _check_starts(specs: list[SliderSpec]) -> None:
    """Refuse a start value outside its slider, as :meth:`Explorer.set` does (a slider clips)."""
    for spec in specs:
        if not spec.minimum <= spec.value <= spec.maximum:
            raise ValueError(
                f"{spec.description} starts at {spec.value:g}, outside its slider's range "
                f"[{spec.minimum:g}, {spec.maximum:g}]; start inside it"
            )


# --------------------------------------------------------------------------------------
# Moving meshes in place: course.figures' moving primitives
# --------------------------------------------------------------------------------------


@dataclass
class _Surface:
    """A mesh that changes shape, e.g. the sphere when r moves."""

    mesh: object
    actor: object


def _primitives():
    """course.figures.primitives, imported when an explorer is built (it loads VTK)."""
    from course.figures import primitives

    return primitives


# --------------------------------------------------------------------------------------
# The explorer: sliders + scene + read-out
# --------------------------------------------------------------------------------------


def _three_decimals(number: float) -> str:
    """``number`` with three decimals, never a negative zero ("−0.000" reads as a sign error)."""
    text = f"{number:.3f}"
    return "0.000" if text == "-0.000" else text


def format_number(value) -> str:
    """A readout's text for ``value``: three decimals, a point as (x, y, z), NaN as "—".

    A number that rounds to zero shows as 0.000, never −0.000; text is HTML-escaped.
    """
    if isinstance(value, str):
        return html.escape(value)
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return "—" if np.isnan(array) else _three_decimals(float(array))
    if np.any(np.isnan(array)):
        return "—"
    return "(" + ", ".join(_three_decimals(float(x)) for x in array) + ")"


class Explorer:
    """A scene with sliders whose moves update the figure and the numbers in place.

    Build one with :func:`explore_point_onto_plane`, :func:`explore_perspective` or
    :func:`explore_ray_sphere`. Show it by ending a cell with it.

    Attributes
    ----------
    title : str
    sliders : dict of str to ipywidgets.FloatSlider
        By name, e.g. ``explorer.sliders["x"]``.
    numbers : dict
        The lecture's numbers for the current slider positions (see each explorer).
    plotter : pyvista.Plotter
        The one plotter of the scene; its actors move, they are never replaced.
    parts : dict
        The moving parts by name (``"P"``, ``"P1"``, ``"ray"``, ``"plane"``, …), each
        with ``.mesh`` (the pyvista mesh whose points move) and ``.actor``
        (hidden while its point does not exist, e.g. P1 when the ray misses).
    view : ipywidgets.Widget
        The picture: an ``Image`` under the static backend, the trame viewer otherwise.
    readout : ipywidgets.HTML
        The numbers as a small table.
    widget : ipywidgets.Box
        Everything together; this is what a notebook shows.
    """

    def __init__(self, title: str, specs: list[SliderSpec],
                 draw: Callable[[dict[str, float]], dict], plotter, *,
                 backend_name: str | None = None, number_labels: Mapping[str, str],
                 parts: Mapping[str, object]):
        import ipywidgets as widgets

        self.title = title
        self.parts = dict(parts)
        chosen = backend(backend_name)
        # See LIVE_EXPLORERS: under a live backend the explorer keeps its static view.
        self.backend = chosen if LIVE_EXPLORERS or chosen == "static" else "static"
        self.plotter = plotter
        self._draw = draw
        self._number_labels = dict(number_labels)
        self.sliders = {
            spec.name: widgets.FloatSlider(
                value=spec.value, min=spec.minimum, max=spec.maximum, step=spec.step,
                description=spec.description, continuous_update=True, readout_format=".2f",
                style={"description_width": "7em"},
                layout=widgets.Layout(width=SLIDER_WIDTH, max_width="100%"),
            )
            for spec in specs
        }
        # Values set() replaced that the browser may still send back (see _is_stale_echo).
        self._superseded: dict[str, list[float]] = {name: [] for name in self.sliders}
        self.readout = widgets.HTML(layout=widgets.Layout(width="auto", overflow="visible"))
        self.numbers: dict = {}
        self._holding = False
        self._live_viewer = None
        self._render_loop = None
        # The thread (and its event loop, inside a kernel) that owns the scene's
        # OpenGL context: every update runs there (see _on_slider).
        self._home_thread = threading.current_thread()
        try:
            self._home_loop = asyncio.get_running_loop()
        except RuntimeError:
            self._home_loop = None
        self._pending_lock = threading.Lock()
        self._update_pending = False
        self.view = self._make_view()
        self.update()
        for slider in self.sliders.values():
            slider.observe(self._on_slider, names="value")
        heading = widgets.HTML(f"<b>{html.escape(title)}</b>")
        # The controls keep their natural width (they never shrink and cut a number off)
        # and the figure takes the rest of the row (see FIGURE_MIN_WIDTH); the row wraps,
        # so that where even the narrowest figure does not fit beside the controls the
        # controls go under the figure.
        controls = widgets.VBox([*self.sliders.values(), self.readout],
                                layout=widgets.Layout(flex="0 0 auto", width="auto",
                                                      min_width=CONTROLS_MIN_WIDTH,
                                                      overflow="visible"))
        scene_and_controls = widgets.Box(
            [self.view, controls],
            layout=widgets.Layout(display="flex", flex_flow="row wrap",
                                  align_items="flex-start", width="100%",
                                  grid_gap="0.5em 1.5em", overflow="visible"))
        self.widget = widgets.VBox([heading, scene_and_controls],
                                   layout=widgets.Layout(overflow="visible"))

    # -- the view --------------------------------------------------------------------

    def _make_view(self):
        import ipywidgets as widgets

        if self.backend == "static":
            width, height = self.plotter.window_size
            # It grows into the width the controls leave beside it, up to its own size,
            # and keeps its shape (see FIGURE_MIN_WIDTH).
            return widgets.Image(format="png", width=width, height=height,
                                 layout=widgets.Layout(flex=f"1 1 {FIGURE_MIN_WIDTH}",
                                                       min_width=FIGURE_MIN_WIDTH,
                                                       max_width=f"min({FIGURE_MAX_WIDTH}, 100%)",
                                                       width="auto", height="auto"))
        try:
            from trame_pyvista import show_trame
        except ImportError:
            raise ValueError(
                f"the {self.backend!r} backend needs trame-pyvista: "
                "pip install 'pyvista[jupyter]', or use the 'static' backend"
            ) from None
        from trame_pyvista import jupyter as trame_jupyter

        skip_vtk_wasm()
        shown = show_trame(self.plotter, mode=self.backend)
        # Keep the viewer at the window's size beside the sliders (a flex box shrinks it).
        width, height = self.plotter.window_size
        shown.layout = widgets.Layout(width=f"{width}px", height=f"{height}px",
                                      min_width=f"{width}px")
        self._live_viewer = shown.viewer
        # Inside a kernel the trame server renders on a thread of its own. An OpenGL
        # context must not be used from two threads, so every later change of the
        # scene and every render is handed to that thread (see _on_render_thread).
        self._render_loop = trame_jupyter._server_event_loop
        return shown

    def _on_render_thread(self, work: Callable[[], object]):
        """Run ``work`` on the thread that renders this scene and return its result."""
        if self._render_loop is None:
            return work()

        async def run():
            return work()

        return asyncio.run_coroutine_threadsafe(run(), self._render_loop).result(
            timeout=RENDER_TIMEOUT_SECONDS)

    def _refresh_view(self) -> None:
        if self.backend == "static":
            self.view.value = self.png()
        else:
            self._on_render_thread(self._live_viewer.update)

    def png(self) -> bytes:
        """Render the scene and return it as PNG bytes (what the static view shows)."""
        from PIL import Image

        def render():
            self.plotter.render()
            return self.plotter.screenshot(return_img=True)

        pixels = self._on_render_thread(render)
        buffer = io.BytesIO()
        # Level 1: an update must stay fast; the image is shown, not stored.
        Image.fromarray(pixels).save(buffer, format="png", compress_level=1)
        return buffer.getvalue()

    # -- updates ---------------------------------------------------------------------

    def values(self) -> dict[str, float]:
        """The slider positions by name."""
        return {name: float(slider.value) for name, slider in self.sliders.items()}

    def update(self) -> dict:
        """Move the actors to the current slider positions, render, refresh the view.

        Returns
        -------
        dict
            The new :attr:`numbers`.
        """
        values = self.values()
        self.numbers = self._on_render_thread(lambda: self._draw(values))
        self.readout.value = self._readout_html()
        self._refresh_view()
        return self.numbers

    def _is_stale_echo(self, change) -> bool:
        """Whether a slider change from the browser is an old value coming back.

        The browser's slider, when it is first drawn (or receives a value), rounds the
        value to its own grid of steps and, if the float it computes differs from the
        model's (2.000000000000001 for 2.0), sends it to the kernel. After Run All that
        message was computed before the browser had seen the values that :meth:`set`
        gave the sliders in the next cells; it arrives after them and would move the
        slider back. So a change from the browser that lands (up to rounding) on a value
        ``set`` replaced is answered by sending the slider's value again, until the
        browser sends the current value or a value of its own (a real move). Only a
        click that lands exactly on such an old value, as the very first move after
        ``set``, is lost this way; the next one works.
        """
        slider = change["owner"]
        name = next((key for key, value in self.sliders.items() if value is slider), None)
        superseded = self._superseded.get(name)
        if not superseded:
            return False
        new, current = float(change["new"]), float(change["old"])
        rounding = STALE_ECHO_TOLERANCE * float(slider.step)
        if abs(new - current) > rounding and any(abs(new - old) <= rounding
                                                 for old in superseded):
            self._holding = True
            try:
                slider.value = current  # sent again: the browser shows the current value
            finally:
                self._holding = False
            return True
        superseded.clear()  # the browser has caught up, or the student moved the slider
        return False

    def _on_slider(self, change) -> None:
        if self._holding:
            return
        if self._is_stale_echo(change):
            return
        if self._home_loop is None or threading.current_thread() is self._home_thread:
            self.update()
            return
        # JupyterLab sends widget messages to a kernel subshell, which runs them on a
        # thread of its own. The scene's OpenGL context belongs to the thread that made
        # the explorer, and rendering from another thread gives flipped or garbled
        # pictures or crashes; so the update is handed to that thread's event loop.
        # Moves that arrive meanwhile are folded into one update, which reads the
        # sliders when it runs.
        with self._pending_lock:
            if self._update_pending:
                return
            self._update_pending = True
        self._home_loop.call_soon_threadsafe(self._pending_update)

    def _pending_update(self) -> None:
        with self._pending_lock:
            self._update_pending = False
        self.update()

    def set(self, **values: float) -> dict:
        """Move several sliders at once (one update) and return the new numbers.

        Raises
        ------
        ValueError
            For a slider name the explorer does not have, or a value outside its range
            (a slider would silently clip it).
        """
        unknown = sorted(set(values) - set(self.sliders))
        if unknown:
            raise ValueError(
                f"{self.title} has no slider {', '.join(map(repr, unknown))}; "
                f"its sliders are {', '.join(self.sliders)}"
            )
        checked = {name: validate.finite(value, name) for name, value in values.items()}
        for name, value in checked.items():
            slider = self.sliders[name]
            if not slider.min <= value <= slider.max:
                raise ValueError(
                    f"{name} = {value:g} is outside its slider's range "
                    f"[{slider.min:g}, {slider.max:g}]"
                )
        values = checked
        self._holding = True
        try:
            for name, value in values.items():
                slider = self.sliders[name]
                if float(slider.value) != float(value):
                    self._superseded[name].append(float(slider.value))
                slider.value = float(value)
        finally:
            self._holding = False
        return self.update()

    def _readout_html(self) -> str:
        rows = []
        for key, label in self._number_labels.items():
            if key in self.numbers:
                # nowrap: a point's three coordinates stay on one line, never cut.
                rows.append(f"<tr><td style='white-space:nowrap'>{label}</td>"
                            f"<td style='padding-left:1em; white-space:nowrap'>"
                            f"<code>{format_number(self.numbers[key])}</code></td></tr>")
        message = self.numbers.get("message")
        note = f"<p style='max-width:26em'>{html.escape(message)}</p>" if message else ""
        # Compact rows (no spacing between cells, a tight line height): the table sits
        # beside the figure, and all of it must be on a 1280×720 screen with the sliders.
        return (f"<table class='course-readout' style='border-collapse:collapse; "
                f"line-height:1.35'>{''.join(rows)}</table>{note}")

    def screenshot(self, path) -> None:
        """Save the current picture as a PNG file (to look at it, or for a handout)."""
        with open(path, "wb") as file:
            file.write(self.png())

    def close(self) -> None:
        """Release the render window (explorers in a test or a benchmark)."""
        for slider in self.sliders.values():
            slider.close()
        self.readout.close()
        self.widget.close()
        self._on_render_thread(self.plotter.close)

    # -- display in a notebook -----------------------------------------------------

    def _repr_mimebundle_(self, include=None, exclude=None):
        bundle = self.widget._repr_mimebundle_(include=include, exclude=exclude)
        # The widget's own text is a long repr of every child; a reader (and nbval)
        # is better served by one stable line.
        bundle["text/plain"] = f"<{self.title}: sliders {', '.join(self.sliders)}>"
        if self.backend == "static":
            # A picture for where no kernel runs the sliders: an HTML handout, a
            # notebook viewer. JupyterLab with a kernel shows the live widget instead.
            # (The trame view renders the scene itself; a screenshot would disturb it.)
            bundle["image/png"] = self.png()
        return bundle

    def __repr__(self) -> str:
        return f"<{self.title}: sliders {', '.join(self.sliders)}>"


def _new_plotter(view_from: ArrayLike, view_up: ArrayLike, bounds: ArrayLike):
    """An off-screen plotter looking along −``view_from`` at the box ``bounds``.

    ``bounds`` = (x_min, x_max, y_min, y_max, z_min, z_max) is everything a slider can
    reach, so that the camera never has to move while the student plays.
    """
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, window_size=WINDOW_SIZE, notebook=False)
    # No multisampling (PyVista's default is 8 samples): on a software renderer that
    # alone costs more than the rest of an update, and the lines stay readable.
    plotter.render_window.SetMultiSamples(MULTI_SAMPLES)
    plotter.set_background(_primitives().PALETTE.background)
    plotter.add_axes(line_width=3)
    box = np.asarray(bounds, dtype=float)
    focal = np.array([box[0] + box[1], box[2] + box[3], box[4] + box[5]]) / 2.0
    plotter.camera_position = [tuple(focal + np.asarray(view_from, dtype=float)),
                               tuple(focal), tuple(np.asarray(view_up, dtype=float))]
    plotter.renderer.ResetCamera(*box)
    plotter.camera.zoom(1.25)
    return plotter


def _tilted_normal(tilt_degrees: float, turn_degrees: float) -> NDArray[np.float64]:
    """n̂ tilted by ``tilt`` from +z towards the azimuth ``turn`` (degrees)."""
    tilt, turn = np.radians(tilt_degrees), np.radians(turn_degrees)
    return np.array([np.sin(tilt) * np.cos(turn), np.sin(tilt) * np.sin(turn), np.cos(tilt)])


# --------------------------------------------------------------------------------------
# 1. A point onto a plane
# --------------------------------------------------------------------------------------


def explore_point_onto_plane(P: ArrayLike = (1.0, 0.5, 2.0), *, tilt: float = 20.0,
                             turn: float = 30.0, offset: float = 0.0,
                             backend: str | None = None) -> Explorer:
    """Move P and tilt the plane; watch P₁ and the distance a.

    The plane has the unit normal n̂ = (A, B, C), tilted ``tilt`` degrees from +z
    towards the azimuth ``turn``, and D = −offset, so that it passes ``offset`` from
    the origin. The explorer shoots the ray from P perpendicular to the plane
    (:func:`course.numeric.perpendicular_ray`) and marks P₁ = P + a·v̂.

    Parameters
    ----------
    P : (3,) float
        Where P starts, each coordinate in [−3, 3].
    tilt, turn : float
        Degrees; tilt in [0, 80], turn in [−180, 180].
    offset : float
        In [−2, 2].
    backend : str, optional
        See :func:`backend`.

    Returns
    -------
    Explorer
        Sliders ``x``, ``y``, ``z`` (P), ``tilt``, ``turn``, ``offset``; numbers
        ``a`` (the distance from P to the plane), ``v`` (v̂), ``P1`` and the plane's
        ``A``, ``B``, ``C``, ``D``.
    """
    start = validate.point(P, "P")
    specs = [
        SliderSpec("x", "P: x₀", -3.0, 3.0, 0.05, float(start[0])),
        SliderSpec("y", "P: y₀", -3.0, 3.0, 0.05, float(start[1])),
        SliderSpec("z", "P: z₀", -3.0, 3.0, 0.05, float(start[2])),
        SliderSpec("tilt", "tilt (°)", 0.0, 80.0, 1.0, validate.finite(tilt, "tilt")),
        SliderSpec("turn", "turn (°)", -180.0, 180.0, 1.0, validate.finite(turn, "turn")),
        SliderSpec("offset", "offset −D", -2.0, 2.0, 0.05, validate.finite(offset, "offset")),
    ]
    _check_starts(specs)
    draw_with = _primitives()
    plotter = _new_plotter((1.0, -0.9, 0.6), (0.0, 0.0, 1.0), (-3, 3, -3, 3, -3, 3))
    patch = draw_with.MovingPlanePatch(plotter, "plane", size=6.0)
    marker_P = draw_with.MovingPoint(plotter, "P", 0.12)
    marker_P1 = draw_with.MovingPoint(plotter, "projected", 0.12)
    ray = draw_with.MovingSegment(plotter, "ray", width=5.0)
    labels = draw_with.MovingLabels(plotter, ["P", "P1"])

    def draw(values: dict[str, float]) -> dict:
        n_hat = _tilted_normal(values["tilt"], values["turn"])
        plane = numeric.Plane(*n_hat, -values["offset"])
        point = np.array([values["x"], values["y"], values["z"]])
        v, a = numeric.perpendicular_ray(point, plane)
        P1 = numeric.project_point_onto_plane(point, plane)
        # The patch is centred on the foot of the origin, so that it stays put while P moves.
        patch.move_to(plane, values["offset"] * n_hat)
        marker_P.move_to(point)
        marker_P1.move_to(P1)
        ray.move_to(point, P1)
        # Labels sit beside their points (to the right on the screen), not on the segment.
        beside = np.array([0.25, 0.25, 0.1])
        labels.move_to({"P": point + beside, "P1": P1 + beside})
        return {"A": plane.A, "B": plane.B, "C": plane.C, "D": plane.D,
                "v": v, "a": a, "P1": P1}

    return Explorer(
        "A point onto a plane", specs, draw, plotter, backend_name=backend,
        number_labels={"A": "A", "B": "B", "C": "C", "D": "D", "v": "v̂",
                       "a": "a (distance P to plane)", "P1": "P₁ = P + a·v̂"},
        parts={"plane": patch, "P": marker_P, "P1": marker_P1, "ray": ray},
    )


# --------------------------------------------------------------------------------------
# 2. Perspective: a segment seen from a camera
# --------------------------------------------------------------------------------------

#: The screen of the perspective explorer: z = 0, looked at from z > 0.
PERSPECTIVE_SCREEN = numeric.Plane(0.0, 0.0, 1.0, 0.0)


def explore_perspective(P: ArrayLike = (0.5, 0.0, -2.0), u: ArrayLike = (1.0, 0.5, -1.0),
                        l: float = 2.0, camera: ArrayLike = (0.0, 0.0, 4.0), *,
                        backend: str | None = None) -> Explorer:
    """Move the camera and stretch the segment PQ; watch its image P₁Q₁ on the screen.

    The screen is z = 0 (A = B = 0, C = 1, D = 0); P and Q = P + l·û lie behind
    it and the camera in front. Rays from the camera through P and Q meet the
    screen at P₁ (parameter a) and Q₁ (parameter b); t = |P₁Q₁|
    (:func:`course.numeric.perspective_project_segment`).

    Parameters
    ----------
    P : (3,) float
        The start of the segment (fixed in this explorer).
    u : (3,) float
        The direction û of the segment (normalised).
    l : float
        Where the length slider starts, in [0, 5].
    camera : (3,) float
        Where the camera starts: x_c, y_c in [−3, 3], z_c in [0.5, 6].
    backend : str, optional
        See :func:`backend`.

    Returns
    -------
    Explorer
        Sliders ``camera_x``, ``camera_y``, ``camera_z``, ``l``; numbers ``a``, ``b``,
        ``P1``, ``Q1``, ``t`` and the vanishing point ``V`` of the lines along û.
        When the camera cannot see the segment the numbers are NaN and ``message``
        says why.
    """
    start = validate.point(P, "P")
    direction = validate.direction(u, "u")
    cam = validate.point(camera, "camera")
    numeric.camera_height(cam, PERSPECTIVE_SCREEN)  # refuses a camera on its screen
    specs = [
        SliderSpec("camera_x", "camera x_c", -3.0, 3.0, 0.05, float(cam[0])),
        SliderSpec("camera_y", "camera y_c", -3.0, 3.0, 0.05, float(cam[1])),
        SliderSpec("camera_z", "camera z_c", 0.5, 6.0, 0.05, float(cam[2])),
        SliderSpec("l", "length l", 0.0, 5.0, 0.05,
                   validate.non_negative(l, "l", " (it is a length)")),
    ]
    _check_starts(specs)
    far_end = start + specs[3].maximum * direction
    reach = np.array([start, far_end, [-3.0, -3.0, 0.5], [3.0, 3.0, specs[2].maximum]])
    bounds = np.ravel(np.column_stack([reach.min(axis=0), reach.max(axis=0)]))
    draw_with = _primitives()
    plotter = _new_plotter((1.0, -1.3, 0.35), (0.0, 0.0, 1.0), bounds)
    screen = draw_with.MovingPlanePatch(plotter, "screen", size=6.0, edge_role="screen_edge")
    screen.move_to(PERSPECTIVE_SCREEN, (0.0, 0.0, 0.0))
    marker_camera = draw_with.MovingPoint(plotter, "camera", 0.15)
    marker_P = draw_with.MovingPoint(plotter, "P", 0.1)
    marker_Q = draw_with.MovingPoint(plotter, "Q", 0.1)
    marker_P1 = draw_with.MovingPoint(plotter, "projected", 0.08)
    marker_Q1 = draw_with.MovingPoint(plotter, "projected", 0.08)
    segment = draw_with.MovingSegment(plotter, "segment", width=6.0)
    image = draw_with.MovingSegment(plotter, "projected", width=6.0)
    ray_P = draw_with.MovingSegment(plotter, "ray", width=2.0)
    ray_Q = draw_with.MovingSegment(plotter, "ray", width=2.0)
    labels = draw_with.MovingLabels(plotter, ["camera", "P1", "Q1"])
    # P and Q are labelled under their markers, the text hanging down from there, so
    # that it never covers the marker (a label's text otherwise rises from its anchor).
    labels_under = draw_with.MovingLabels(plotter, ["P", "Q"], vertical="top")

    def draw(values: dict[str, float]) -> dict:
        eye = np.array([values["camera_x"], values["camera_y"], values["camera_z"]])
        length = values["l"]
        Q = start + length * direction
        marker_camera.move_to(eye)
        marker_P.move_to(start)
        marker_Q.move_to(Q)
        segment.move_to(start, Q)
        lift = np.array([0.0, 0.0, 0.3])
        under = np.array([0.0, 0.0, 0.15])  # just below the marker (radius 0.1)
        try:
            P1, Q1, t = numeric.perspective_project_segment(start, direction, length, eye,
                                                            PERSPECTIVE_SCREEN)
            _, a = numeric.perspective_ray(start, eye, PERSPECTIVE_SCREEN)
            _, b = numeric.perspective_ray(Q, eye, PERSPECTIVE_SCREEN)
        except ValueError as error:
            for actor in (marker_P1, marker_Q1, image, ray_P, ray_Q):
                actor.move_to(None)
            labels.move_to({"camera": eye + lift})
            labels_under.move_to({"P": start - under, "Q": Q - under})
            nan_point = np.full(3, np.nan)
            return {"a": np.nan, "b": np.nan, "P1": nan_point, "Q1": nan_point, "t": np.nan,
                    "V": nan_point, "message": str(error)}
        try:
            V = numeric.vanishing_point(direction, eye, PERSPECTIVE_SCREEN)
        except ValueError:
            V = np.full(3, np.nan)
        marker_P1.move_to(P1)
        marker_Q1.move_to(Q1)
        image.move_to(P1, Q1)
        # Each ray runs from the camera through the screen on to the point it images.
        ray_P.move_to(eye, start)
        ray_Q.move_to(eye, Q)
        labels.move_to({"camera": eye + lift, "P1": P1 + lift, "Q1": Q1 + lift})
        labels_under.move_to({"P": start - under, "Q": Q - under})
        return {"a": a, "b": b, "P1": P1, "Q1": Q1, "t": t, "V": V, "message": ""}

    return Explorer(
        "Perspective: a segment seen from a camera", specs, draw, plotter,
        backend_name=backend,
        number_labels={"a": "a (camera to P₁)", "b": "b (camera to Q₁)", "P1": "P₁",
                       "Q1": "Q₁", "t": "t = |P₁Q₁|", "V": "vanishing point of û"},
        parts={"screen": screen, "camera": marker_camera, "P": marker_P, "Q": marker_Q,
               "P1": marker_P1, "Q1": marker_Q1, "PQ": segment, "P1Q1": image,
               "ray_P": ray_P, "ray_Q": ray_Q},
    )


# --------------------------------------------------------------------------------------
# 3. A ray aimed at a sphere
# --------------------------------------------------------------------------------------


def explore_ray_sphere(E: ArrayLike = (0.0, -6.0, 0.0), centre: ArrayLike = (0.0, 0.0, 0.0),
                       r: float = 1.5, *, aim_right: float = 0.0, aim_up: float = 5.0,
                       backend: str | None = None) -> Explorer:
    """Aim the ray from the eye E at the sphere; watch b² − 4ac decide the case.

    v̂ points from E at the centre (h, k, l), turned ``aim_right`` degrees about
    the vertical and then ``aim_up`` degrees upwards. The explorer solves the
    lecture's quadratic (:func:`course.numeric.intersect_ray_sphere`) and marks
    P1 = E + t1·v̂ and P2 = E + t2·v̂ when they exist.

    Parameters
    ----------
    E : (3,) float
        The eye; its distance from the centre is a slider in [3.5, 9] (the eye
        stays outside the sphere, where the lecture puts it).
    centre : (3,) float
        (h, k, l), fixed.
    r : float
        Where the radius slider starts, in [0.2, 3].
    aim_right, aim_up : float
        Degrees, each in [−40, 40].
    backend : str, optional
        See :func:`backend`.

    Returns
    -------
    Explorer
        Sliders ``aim_right``, ``aim_up``, ``distance``, ``r``; numbers
        ``discriminant`` (b² − 4ac for the unit v̂), ``case`` (``"two"``,
        ``"tangent"`` or ``"none"``), ``t1``, ``t2``, ``P1``, ``P2``.
    """
    centre_point, radius = validate.sphere(centre, r)
    eye_start = validate.point(E, "E", what="the eye")
    towards_eye = eye_start - centre_point
    distance_start = float(np.linalg.norm(towards_eye))
    if distance_start <= radius:
        raise ValueError("the eye E must start outside the sphere: |E − (h, k, l)| > r")
    # The eye moves along the line through the centre on which it starts.
    back = towards_eye / distance_start
    up_hint = np.array([0.0, 0.0, 1.0]) if abs(back[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    right = np.cross(-back, up_hint)
    right /= np.linalg.norm(right)
    up = np.cross(right, -back)
    specs = [
        SliderSpec("aim_right", "aim right (°)", -40.0, 40.0, 0.5,
                   validate.finite(aim_right, "aim_right")),
        SliderSpec("aim_up", "aim up (°)", -40.0, 40.0, 0.5, validate.finite(aim_up, "aim_up")),
        SliderSpec("distance", "|E − centre|", 3.5, 9.0, 0.1, distance_start),
        SliderSpec("r", "radius r", 0.2, 3.0, 0.05, float(radius)),
    ]
    _check_starts(specs)
    import pyvista as pv

    # Seen from the side, a little from above: the ray runs across the picture.
    farthest_eye = centre_point + specs[2].maximum * back
    reach = np.array([farthest_eye, centre_point - 4.0 * back, centre_point - 3.5 * up,
                      centre_point + 3.5 * up])
    bounds = np.ravel(np.column_stack([reach.min(axis=0), reach.max(axis=0)]))
    draw_with = _primitives()
    plotter = _new_plotter(right + 0.35 * up - 0.2 * back, up, bounds)
    unit_sphere = pv.Sphere(radius=1.0, center=(0.0, 0.0, 0.0),
                            theta_resolution=40, phi_resolution=40)
    sphere_mesh = unit_sphere.copy()
    sphere = _Surface(sphere_mesh, plotter.add_mesh(sphere_mesh, color=draw_with.PALETTE.sphere,
                                                    opacity=0.3, smooth_shading=True))
    marker_E = draw_with.MovingPoint(plotter, "camera", 0.15)
    marker_P1 = draw_with.MovingPoint(plotter, "P", 0.1)
    marker_P2 = draw_with.MovingPoint(plotter, "unseen", 0.1)  # the exit, which the eye does not see
    ray = draw_with.MovingSegment(plotter, "ray", width=4.0)
    labels = draw_with.MovingLabels(plotter, ["E", "P1", "P2"])

    drawn_radius = [None]

    def draw(values: dict[str, float]) -> dict:
        radius_now = values["r"]
        # The sphere is the largest mesh: rewrite its points only when r moves.
        if radius_now != drawn_radius[0]:
            draw_with.overwrite_points(sphere_mesh, unit_sphere.points * radius_now + centre_point)
            drawn_radius[0] = radius_now
        eye = centre_point + values["distance"] * back
        across, upward = np.radians(values["aim_right"]), np.radians(values["aim_up"])
        v = (np.cos(upward) * (np.cos(across) * -back + np.sin(across) * right)
             + np.sin(upward) * up)
        hit = numeric.intersect_ray_sphere(eye, v, centre_point, radius_now)
        ray_length = values["distance"] + 2.0 * radius_now + 1.0
        ray.move_to(eye, eye + ray_length * v)
        marker_E.move_to(eye)
        has_hits = hit.case != "none"
        marker_P1.move_to(hit.P1 if has_hits else None)
        marker_P2.move_to(hit.P2 if hit.case == "two" else None)
        lift = 0.3 * up
        labels.move_to({"E": eye + lift, "P1": hit.P1 + lift if has_hits else None,
                        "P2": hit.P2 + lift if hit.case == "two" else None})
        return {"discriminant": hit.discriminant, "case": hit.case, "t1": hit.t1,
                "t2": hit.t2, "P1": hit.P1, "P2": hit.P2, "v": v}

    return Explorer(
        "A ray aimed at a sphere", specs, draw, plotter, backend_name=backend,
        number_labels={"v": "v̂", "discriminant": "b² − 4ac", "case": "case",
                       "t1": "t1", "t2": "t2", "P1": "P1 = E + t1·v̂", "P2": "P2 = E + t2·v̂"},
        parts={"sphere": sphere, "E": marker_E, "P1": marker_P1, "P2": marker_P2, "ray": ray},
    )
