"""PyVista scenes of the lecture's planes, rays, cameras and spheres.

A notebook shows a figure in one line::

    figures.point_onto_plane(P, plane).show()

Every scene function returns a :class:`CourseFigure`, an off-screen
:class:`pyvista.Plotter`: ``.show()`` displays it in Jupyter (with the backend set by
:func:`use_backend`) and ``.screenshot(path)`` saves a PNG. All figures share one look
(:data:`PALETTE` and :data:`STYLE`): white background, a fixed window size, and a
camera computed from the scene's bounds, so the same inputs give the same picture.

Every computed point (P₁, Q₁, the hits P1 and P2, the point P(θ, φ), ...) comes from
:mod:`course.numeric`, so bad input raises its :class:`ValueError` in the lecture's
words, and the picture shows exactly the numbers the notebook computes.

What a figure shows is recorded in ``figure.items``: a dict from a name (``"P"``,
``"P1"``, ``"plane"``, ``"screen"``, ``"ray P"``, ...) to a :class:`SceneItem` with the
item's role in :data:`PALETTE`, its label and its geometry. Tests and notebooks read
the numbers behind a picture from there, e.g. ``figure.items["P1"].geometry``.

The building blocks (:func:`plane_patch`, :func:`add_plane`, :func:`add_point`,
:func:`add_arrow`, :func:`add_segment`, :func:`add_ray`, :func:`add_camera`) compose
new figures::

    figure = figures.new_figure(scale=4.0)
    figures.add_plane(figure, (0, 0, 1, 0))
    figures.add_point(figure, [1, 2, 3], "P")
    figure.show()

Labels are placed when the figure is framed (:meth:`CourseFigure.frame`), which
``show()`` and ``screenshot()`` do by themselves, because where a label goes on the
screen depends on the camera. A label that would overlap one placed before it is moved
the shortest way on the screen to where it overlaps no other label
(:meth:`CourseFigure.label_boxes` gives where each one ended up).
"""

from __future__ import annotations

import os
import sys

if not os.environ.get("DISPLAY"):
    # Without a display VTK first tries X and prints "bad X server connection" to
    # stderr, which ends up in notebook outputs; EGL renders off-screen silently.
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import importlib.util
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyvista as pv
from numpy.typing import ArrayLike, NDArray

from course import numeric
from course.tolerances import TOL

__all__ = [
    "Palette",
    "PALETTE",
    "Style",
    "STYLE",
    "SceneItem",
    "CourseFigure",
    "use_backend",
    "new_figure",
    "plane_patch",
    "add_plane",
    "add_point",
    "add_arrow",
    "add_segment",
    "add_ray",
    "add_camera",
    "point_onto_plane",
    "segment_onto_plane",
    "perspective",
    "camera_screen_rays",
    "sphere",
    "sphere_basis",
    "ray_sphere",
]


# --------------------------------------------------------------------------------------
# The look shared by every figure
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Palette:
    """The colour of each thing the lecture draws, one entry per role.

    The colours are the Okabe–Ito palette, which stays distinguishable with the
    common colour-vision deficiencies. Every :class:`SceneItem` names its role, the
    attribute of this class it is drawn in.
    """

    background: str = "white"
    text: str = "black"
    plane: str = "#56B4E9"        # sky blue
    screen: str = "#F0E442"       # yellow
    P: str = "#D55E00"            # vermillion: the given point P (and the hit the eye sees)
    Q: str = "#CC79A7"            # reddish purple: Q = P + l·û
    projected: str = "#0072B2"    # blue: the images P₁, Q₁ and the segment P₁Q₁ (t)
    segment: str = "#D55E00"      # the segment PQ (length l)
    camera: str = "#333333"       # the camera and the eye E
    ray: str = "#009E73"          # bluish green: rays v̂, ŵ
    normal: str = "#000000"       # the plane's normal n̂
    direction: str = "#E69F00"    # orange: the direction û of a segment
    sphere: str = "#56B4E9"
    centre: str = "#333333"       # the sphere's centre (h, k, l)
    u_r: str = "#D55E00"
    u_theta: str = "#009E73"
    u_phi: str = "#0072B2"
    tangent_plane: str = "#E69F00"
    angle: str = "#666666"        # the arcs of θ and φ and the axes they are measured from
    unseen: str = "#9A9A9A"       # points the eye does not see (hidden, or behind the eye)

    def __getitem__(self, role: str) -> str:
        try:
            return getattr(self, role)
        except AttributeError:
            raise ValueError(f"{role!r} is not a colour role of the palette") from None


@dataclass(frozen=True)
class Style:
    """Sizes shared by every figure.

    Lengths of glyphs are fractions of the figure's ``scale`` (the size of the scene),
    so a scene in millimetres and one in metres look the same.

    Attributes
    ----------
    window_size : (width, height) in pixels
        Fixed, so that saved images (and the ``<PIL.Image.Image ... size=WxH>`` text a
        notebook stores) do not depend on the machine.
    font_size : int
        Label size in points.
    point_radius : float
        Radius of a point's sphere glyph, as a fraction of the scale.
    line_width : float
        Width of segments and rays, in pixels.
    plane_opacity, sphere_opacity : float
        Planes and spheres are see-through so that what lies behind them stays visible.
    view_direction : (3,) float
        From the scene's centre towards the viewer. Scenes adjust it: a plane is seen
        from 25° above it (at this azimuth), a camera from the side, rays from E
        square-on to the plane they fan out in.
    margin : float
        How much wider than the drawn scene the view is (room for labels at the edges).
    label_gap : float
        Pixels between a point glyph and its label.
    """

    window_size: tuple[int, int] = (800, 600)
    font_size: int = 18
    point_radius: float = 0.02
    line_width: float = 3.0
    plane_opacity: float = 0.35
    sphere_opacity: float = 0.25
    view_direction: tuple[float, float, float] = (1.0, -1.7, 0.9)
    margin: float = 1.12
    label_gap: float = 4.0


PALETTE = Palette()
STYLE = Style()


def _find_label_font() -> str | None:
    """DejaVu Sans, shipped with matplotlib: it has the hats (û, v̂, n̂) and θ, φ, ₁.

    Found without importing matplotlib. VTK's built-in Arial lacks the combining
    hat, so without this font the labels lose their hats.
    """
    spec = importlib.util.find_spec("matplotlib")
    if spec is None or not spec.submodule_search_locations:
        return None
    for location in spec.submodule_search_locations:
        font = Path(location) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if font.is_file():
            return str(font)
    return None


_LABEL_FONT = _find_label_font()


def use_backend(name: str | None = None) -> str:
    """Set PyVista's Jupyter backend for ``figure.show()`` and return its name.

    Parameters
    ----------
    name : str, optional
        A PyVista backend: ``"static"`` (a PNG image), ``"html"``, ``"trame"``, ...
        Default: the environment variable ``COURSE_FIGURES_BACKEND``, else
        ``"static"``.

    Notes
    -----
    Set explicitly because PyVista's automatic choice prints a warning that contains
    a process id, which changes every run and breaks the comparison of stored
    notebook outputs. The static backend's text output is
    ``<PIL.Image.Image image mode=RGB size=800x600>``.
    """
    chosen = name or os.environ.get("COURSE_FIGURES_BACKEND") or "static"
    if chosen != "static":
        skip_vtk_wasm()
    pv.set_jupyter_backend(chosen)
    return chosen


def skip_vtk_wasm() -> None:
    """Keep trame from downloading VTK's WebAssembly build when its server starts.

    trame-pyvista's server start loads trame-vtklocal when it is installed, and that
    fetches VTK's WebAssembly files from the internet; without a network it leaves an
    error in the notebook. The views the workbook uses (server-rendered images, vtk.js
    for ``"client"`` and for exported HTML) do not need WebAssembly, so the module is
    marked as absent, which trame-pyvista treats as "not installed".
    """
    if "trame.widgets.vtklocal" not in sys.modules:
        sys.modules["trame.widgets.vtklocal"] = None


use_backend()


# --------------------------------------------------------------------------------------
# The figure and what it records
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SceneItem:
    """One thing a figure shows.

    Attributes
    ----------
    kind : str
        ``"point"``, ``"arrow"``, ``"segment"``, ``"ray"``, ``"plane"``, ``"screen"``,
        ``"sphere"``, ``"camera"`` or ``"curve"``.
    role : str
        The :class:`Palette` entry it is drawn in, e.g. ``"projected"`` or ``"unseen"``.
    label : str or None
        The text shown next to it.
    geometry : ndarray
        A point: its (3,) position. An arrow, segment or ray: (2, 3), start and end
        (the tip of an arrow). A plane patch or screen: its (4, 3) corners. A sphere:
        (4,), the centre (h, k, l) and r. A curve: its (M, 3) points.
    mesh : pyvista.PolyData
        What was added to the plotter.
    """

    kind: str
    role: str
    label: str | None
    geometry: NDArray[np.float64]
    mesh: pv.PolyData


@dataclass(frozen=True)
class _Label:
    position: NDArray[np.float64]
    text: str
    role: str
    side: str
    gap: float  # world-space clearance from the position (a glyph's radius)
    away_from: NDArray[np.float64] | None  # a world direction the label keeps clear of


# Where a label goes relative to its anchor: (right, up) on the screen, and the
# text's justification that keeps it on that side.
_SIDES = {
    "upper right": ((1, 1), "left", "bottom"),
    "upper left": ((-1, 1), "right", "bottom"),
    "lower right": ((1, -1), "left", "top"),
    "lower left": ((-1, -1), "right", "top"),
    "right": ((1, 0), "left", "center"),
    "left": ((-1, 0), "right", "center"),
    "above": ((0, 1), "center", "bottom"),
    "below": ((0, -1), "center", "top"),
}


class CourseFigure(pv.Plotter):
    """An off-screen :class:`pyvista.Plotter` with the workbook's look and a record.

    Parameters
    ----------
    scale : float
        The size of the scene (about the largest distance in it); glyph sizes are
        fractions of it (see :class:`Style`).
    view_direction : (3,) float, optional
        From the scene's centre towards the viewer. Default :attr:`Style.view_direction`.

    Attributes
    ----------
    items : dict[str, SceneItem]
        What the figure shows, by name.
    scene_scale : float
        The ``scale`` it was made with.
    """

    def __init__(self, scale: float, view_direction: ArrayLike | None = None):
        super().__init__(off_screen=True, window_size=list(STYLE.window_size))
        self.set_background(PALETTE.background)
        # MSAA smooths lines and edges without the warning that FXAA/SSAA print on EGL.
        self.enable_anti_aliasing("msaa")
        self.scene_scale = float(scale)
        self.items: dict[str, SceneItem] = {}
        self._labels: list[_Label] = []
        self._view_direction = _unit(view_direction if view_direction is not None
                                     else STYLE.view_direction)
        self._up: NDArray[np.float64] | None = None
        self._framed_state: tuple[int, int] | None = None

    def set_view(self, direction: ArrayLike, up: ArrayLike | None = None) -> None:
        """Look at the scene from ``direction`` (from the scene towards the viewer).

        ``up`` is the world direction that points up in the picture (default +z, or
        +y when looking along z). Takes effect at the next :meth:`frame`.
        """
        self._view_direction = _unit(direction)
        self._up = None if up is None else _unit(up)
        self._framed_state = None

    def __repr__(self) -> str:
        # Stable text (no memory address), because notebooks store it as an output.
        width, height = STYLE.window_size
        return (f"<CourseFigure {width}x{height} with {len(self.items)} items; "
                "call .show() to display it>")

    @property
    def point_radius(self) -> float:
        """The radius of a point glyph in this figure."""
        return STYLE.point_radius * self.scene_scale

    def record(self, name: str, item: SceneItem) -> SceneItem:
        """Add ``item`` to :attr:`items`; a name can be used only once per figure."""
        if name in self.items:
            raise ValueError(f"the figure already has an item named {name!r}; give another name")
        self.items[name] = item
        return item

    def add_label(self, position: ArrayLike, text: str, role: str = "text",
                  side: str = "upper right", gap: float = 0.0,
                  away_from: ArrayLike | None = None) -> None:
        """Queue a label at ``position``; it is drawn when the figure is framed.

        ``side`` is one of ``"upper right"``, ``"upper left"``, ``"lower right"``,
        ``"lower left"``, ``"right"``, ``"left"``, ``"above"``, ``"below"`` (on the
        screen); ``gap`` is the world-space clearance to keep from ``position``.
        ``away_from``, a world direction (e.g. the ray leaving a point), overrides
        ``side``: the label goes to the side opposite to where that direction points
        on the screen, so it does not sit on the ray.
        """
        if side not in _SIDES:
            raise ValueError(f"side must be one of {', '.join(_SIDES)}, not {side!r}")
        PALETTE[role]  # checks the role
        away = None if away_from is None else np.asarray(away_from, dtype=float)
        self._labels.append(_Label(np.asarray(position, dtype=float), text, role, side, gap,
                                   away))

    def frame(self) -> CourseFigure:
        """Point the camera at the scene and draw the labels; return the figure.

        The camera looks along the figure's view direction (:meth:`set_view`, default
        :attr:`Style.view_direction`) at the middle of the scene and stands as close as it
        can while every drawn point stays in view, with :attr:`Style.margin` to spare;
        then it steps back if a label would be cut off. Up is the ``up`` of
        :meth:`set_view`, else +z (+y when looking along z). Framing again after
        nothing changed does nothing, so a camera set by hand afterwards is kept.
        """
        state = (len(self.items), len(self._labels))
        if state == self._framed_state:
            return self
        self._set_camera()
        self._keep_labels_inside()
        self._draw_labels()
        self._framed_state = state
        return self

    def show(self, *args, **kwargs):  # noqa: D102 - as pyvista.Plotter.show
        self.frame()
        return super().show(*args, **kwargs)

    def screenshot(self, *args, **kwargs):  # noqa: D102 - as pyvista.Plotter.screenshot
        self.frame()
        return super().screenshot(*args, **kwargs)

    def _set_camera(self) -> None:
        """Fit a perspective camera looking along the view direction to every drawn point.

        The focal point is centred on the scene as seen from the view direction, and
        the distance is the smallest at which every point of every item (and every
        label anchor) lies inside the view cone, with a margin for the labels.
        """
        direction = self._view_direction
        up_hint = self._up if self._up is not None else np.array([0.0, 0.0, 1.0])
        if abs(direction @ up_hint) > 0.95:
            up_hint = np.array([0.0, 1.0, 0.0])
        right = _unit(np.cross(up_hint, direction))
        up = np.cross(direction, right)
        points = self._drawn_points()
        across = points @ right
        along_up = points @ up
        depth = points @ direction
        centre = (0.5 * (across.max() + across.min()) * right
                  + 0.5 * (along_up.max() + along_up.min()) * up
                  + 0.5 * (depth.max() + depth.min()) * direction)
        offsets = points - centre
        across = np.abs(offsets @ right)
        along_up = np.abs(offsets @ up)
        towards_viewer = offsets @ direction
        half_height = np.tan(np.radians(30.0) / 2.0)
        width, height = STYLE.window_size
        half_width = half_height * width / height
        needed = max(float(np.max(towards_viewer + STYLE.margin * along_up / half_height)),
                     float(np.max(towards_viewer + STYLE.margin * across / half_width)),
                     1e-12)
        self.camera.view_angle = 30.0
        self.camera.focal_point = centre
        self.camera.position = centre + needed * direction
        self.camera.up = up
        self.reset_camera_clipping_range()

    def _drawn_points(self) -> NDArray[np.float64]:
        chunks = [np.asarray(item.mesh.points, dtype=float) for item in self.items.values()
                  if item.mesh.n_points]
        chunks += [label.position[None, :] for label in self._labels]
        if not chunks:
            return np.zeros((1, 3))
        return np.concatenate(chunks)

    def _camera_axes(self):
        position = np.array(self.camera.position)
        forward = _unit(np.array(self.camera.focal_point) - position)
        right = _unit(np.cross(forward, self.camera.up))
        up = np.cross(right, forward)
        return position, forward, right, up

    def _layout_labels(self):
        """Where each label goes for the current camera: (anchor, justification, box).

        The box is the label's extent in normalised screen coordinates (−1..1), from an
        estimate of the text's size (DejaVu Sans: about 0.6 em per character).
        """
        position, forward, right, up = self._camera_axes()
        width, height = STYLE.window_size
        tangent = np.tan(np.radians(self.camera.view_angle) / 2.0)
        glyphs = self._glyph_boxes(position, forward, right, up, tangent)
        layout = []
        for index, label in enumerate(self._labels):
            side = label.side
            if label.away_from is not None:
                side = _side_opposite(float(label.away_from @ right), float(label.away_from @ up),
                                      side)
            (dx, dy), horizontal, vertical = _SIDES[side]
            depth = max(float((label.position - position) @ forward), 1e-12)
            pixel = 2.0 * tangent * depth / height  # world length of one pixel there
            step = label.gap + STYLE.label_gap * pixel
            offset = (dx * right + dy * up) * step
            if dx and dy:
                offset = offset / np.sqrt(2.0)
            anchor = label.position + offset
            relative = anchor - position
            depth = max(float(relative @ forward), 1e-12)
            x = float(relative @ right) / (depth * tangent) * height / width
            y = float(relative @ up) / (depth * tangent)
            text_width = 0.6 * STYLE.font_size * _visible_length(label.text) * 2.0 / width
            text_height = 1.2 * STYLE.font_size * 2.0 / height
            x0 = {"left": x, "center": x - 0.5 * text_width, "right": x - text_width}[horizontal]
            y0 = {"bottom": y, "center": y - 0.5 * text_height, "top": y - text_height}[vertical]
            box = (x0, x0 + text_width, y0, y0 + text_height)
            shift = _clear_spot(box, [placed[-1] for placed in layout],
                                glyphs[:index] + glyphs[index + 1:], (dx, dy))
            if shift != (0.0, 0.0):
                # Moving the anchor across the screen at its own depth moves the label's
                # box by the same screen distance.
                anchor = anchor + depth * tangent * (shift[0] * width / height * right
                                                     + shift[1] * up)
                box = (x0 + shift[0], x0 + text_width + shift[0], y0 + shift[1],
                       y0 + text_height + shift[1])
            layout.append((anchor, horizontal, vertical, box))
        return layout

    def _glyph_boxes(self, position, forward, right, up, tangent):
        """Small screen boxes around the labelled points (glyphs a moved label avoids)."""
        width, height = STYLE.window_size
        half_width = 2.0 * STYLE.label_gap / width
        half_height = 2.0 * STYLE.label_gap / height
        boxes = []
        for label in self._labels:
            relative = label.position - position
            depth = max(float(relative @ forward), 1e-12)
            x = float(relative @ right) / (depth * tangent) * height / width
            y = float(relative @ up) / (depth * tangent)
            # A glyph's own radius, on the screen, plus the label gap.
            radius_x = label.gap / (depth * tangent) * height / width
            radius_y = label.gap / (depth * tangent)
            if label.gap > 0:
                boxes.append((x - radius_x - half_width, x + radius_x + half_width,
                              y - radius_y - half_height, y + radius_y + half_height))
            else:
                boxes.append(None)
        return boxes

    def label_boxes(self) -> list[tuple[str, tuple[float, float, float, float]]]:
        """Each label's text and estimated extent (x0, x1, y0, y1) on the screen.

        Screen coordinates run from −1 to 1 across the picture, so a label is cut off
        when its box leaves that square. Frames the figure first.
        """
        self.frame()
        return [(label.text, box) for label, (*_, box) in zip(self._labels, self._layout_labels())]

    def _keep_labels_inside(self) -> None:
        """Step the camera back until every label's box is inside the picture."""
        for _ in range(4):
            boxes = [box for *_, box in self._layout_labels()]
            if not boxes:
                return
            reach = max(max(abs(x0), abs(x1), abs(y0), abs(y1)) for x0, x1, y0, y1 in boxes)
            if reach <= 0.98:
                return
            focal = np.array(self.camera.focal_point)
            position = np.array(self.camera.position)
            self.camera.position = focal + (position - focal) * (reach / 0.95)
        self.reset_camera_clipping_range()

    def _draw_labels(self) -> None:
        for index, (label, (anchor, horizontal, vertical, _)) in enumerate(
                zip(self._labels, self._layout_labels())):
            colour = PALETTE.unseen if label.role == "unseen" else PALETTE.text
            self.add_point_labels(
                np.array([anchor]), [label.text],
                name=f"label {index}", font_size=STYLE.font_size, text_color=colour,
                font_file=_LABEL_FONT, bold=False, italic=label.role == "unseen",
                shape=None, show_points=False, always_visible=True,
                justification_horizontal=horizontal, justification_vertical=vertical,
                reset_camera=False,
            )
        self.reset_camera_clipping_range()


def _visible_length(text: str) -> int:
    """The number of characters a text shows: a combining hat (v̂) adds none."""
    return sum(1 for character in text if not unicodedata.combining(character))


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float],
             pad: float = 0.0) -> bool:
    """Whether two screen boxes (x0, x1, y0, y1) overlap, counting ``pad`` around them."""
    return (a[0] < b[1] + pad and b[0] < a[1] + pad
            and a[2] < b[3] + pad and b[2] < a[3] + pad)


# Directions (right, up) on the screen in which a label is moved off another one.
_NUDGES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)]


def _clear_spot(box: tuple[float, float, float, float],
                placed: list[tuple[float, float, float, float]],
                glyphs: list[tuple[float, float, float, float] | None],
                side: tuple[int, int]) -> tuple[float, float]:
    """The smallest screen shift that takes ``box`` off every label box already placed.

    Greedy: labels keep the order they were added in, and each later one moves (in
    steps of a fifth of a line, up to three lines) to the nearest spot, among eight
    directions, where it overlaps no earlier label nor any labelled point's glyph and
    stays in the picture. The first direction tried is the label's own side. Returns
    (0, 0) when the box overlaps nothing, or when no clear spot is found.
    """
    width, height = STYLE.window_size
    pad = 2.0 * 2.0 / height  # two pixels between labels
    if not any(_overlap(box, other, pad) for other in placed):
        return (0.0, 0.0)
    obstacles = placed + [glyph for glyph in glyphs if glyph is not None]
    line = 1.2 * STYLE.font_size * 2.0 / height
    own = tuple(np.sign(side)) if any(side) else (1, 0)
    directions = [own] + [nudge for nudge in _NUDGES if nudge != own]
    for step in range(1, 16):
        distance = 0.2 * line * step
        for dx, dy in directions:
            norm = np.hypot(dx, dy)
            # Across the screen, the same distance in pixels in x and in y.
            shift = (distance * dx / norm * height / width, distance * dy / norm)
            moved = (box[0] + shift[0], box[1] + shift[0], box[2] + shift[1], box[3] + shift[1])
            inside = min(moved[0], moved[2]) >= -0.98 and max(moved[1], moved[3]) <= 0.98
            if inside and not any(_overlap(moved, other, pad) for other in obstacles):
                return shift
    return (0.0, 0.0)


def _side_opposite(right: float, up: float, default: str) -> str:
    """The one of the eight sides pointing away from the screen direction (right, up)."""
    length = np.hypot(right, up)
    if length < 1e-9:
        return default
    angle = np.degrees(np.arctan2(-up, -right)) % 360.0
    names = ["right", "upper right", "above", "upper left", "left", "lower left", "below",
             "lower right"]
    return names[int(np.round(angle / 45.0)) % 8]


def new_figure(scale: float, view_direction: ArrayLike | None = None) -> CourseFigure:
    """An empty :class:`CourseFigure` for a scene of size ``scale``."""
    scale_value = float(scale)
    if not np.isfinite(scale_value) or scale_value <= 0:
        raise ValueError(f"the scale of a figure must be a positive number, got {scale!r}")
    return CourseFigure(scale_value, view_direction)


# --------------------------------------------------------------------------------------
# Small geometric helpers for drawing (the lecture's geometry lives in course.numeric)
# --------------------------------------------------------------------------------------


def _unit(vector: ArrayLike) -> NDArray[np.float64]:
    array = np.asarray(vector, dtype=float)
    return array / np.linalg.norm(array)


def _point(X: ArrayLike, name: str) -> NDArray[np.float64]:
    points, single = numeric._as_points(X, name)
    if not single:
        raise ValueError(f"{name} must be one point (x, y, z) of shape (3,)")
    return points[0]


def _points(X: ArrayLike, name: str) -> NDArray[np.float64]:
    points, _ = numeric._as_points(X, name)
    return points


def _direction(v: ArrayLike, name: str) -> NDArray[np.float64]:
    directions, single = numeric._as_directions(v, name)
    if not single:
        raise ValueError(f"{name} must be one direction of shape (3,)")
    return directions[0]


def _in_plane_axes(unit_normal: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Two unit vectors e₁, e₂ spanning the plane, with e₁ × e₂ = n̂.

    e₁ is the world axis least aligned with n̂, made perpendicular to it, so that the
    patch of z = 0 has its edges along x and y.
    """
    axis = np.eye(3)[int(np.argmin(np.abs(unit_normal)))]
    e1 = _unit(axis - (axis @ unit_normal) * unit_normal)
    e2 = np.cross(unit_normal, e1)
    return e1, e2


def _extent(points: NDArray[np.float64]) -> float:
    """The diagonal of the bounding box of ``points``."""
    return float(np.linalg.norm(np.ptp(points, axis=0)))


def _scene_scale(points: NDArray[np.float64]) -> float:
    """A size for the scene: its bounding box diagonal, or the distance from the origin."""
    extent = _extent(points)
    if extent > 0:
        return extent
    return max(float(np.max(np.abs(points))), 1.0)


def _oblique_view(plane_normal: NDArray[np.float64],
                  elevation_degrees: float = 25.0) -> NDArray[np.float64]:
    """A view direction that sees the plane from ``elevation_degrees`` above it.

    Seen from 25° a plane is clearly a plane (not a line, not a flat backdrop), and a
    perpendicular ray stands up from it almost at full length. The azimuth is that of
    :attr:`Style.view_direction`, on the side of the plane it looks from.
    """
    preferred = _unit(STYLE.view_direction)
    cosine = float(preferred @ plane_normal)
    side = 1.0 if cosine >= 0 else -1.0
    along_plane = preferred - cosine * plane_normal
    if np.linalg.norm(along_plane) < 1e-6:
        along_plane, _ = _in_plane_axes(plane_normal)
    along_plane = _unit(along_plane)
    elevation = np.radians(elevation_degrees)
    return np.cos(elevation) * along_plane + side * np.sin(elevation) * plane_normal


def _side_view(looking: NDArray[np.float64],
               offsets: NDArray[np.float64] | None = None) -> tuple[NDArray[np.float64],
                                                                     NDArray[np.float64]]:
    """View direction and up for a camera looking along ``looking``: from the side.

    The camera's axis runs from left to right in the picture, and the view is
    turned a little towards the camera and raised a little, so that the screen (which
    is perpendicular to the axis) shows as a rectangle rather than a line. With
    ``offsets`` (the points seen, relative to the camera) "up" is the direction across
    the axis in which they spread most, so the rays to them fan out in the picture
    instead of running towards the viewer.
    """
    up_hint = np.array([0.0, 0.0, 1.0])
    if abs(looking @ up_hint) > 0.9:
        up_hint = np.array([0.0, 1.0, 0.0])
    if offsets is not None:
        across = offsets - np.outer(offsets @ looking, looking)
        if np.max(np.linalg.norm(across, axis=1)) > 1e-9 * np.max(np.linalg.norm(offsets, axis=1)):
            _, _, rows = np.linalg.svd(np.vstack([across, -across]))
            spread = rows[0] if rows[0] @ across.sum(axis=0) >= 0 else -rows[0]
            up_hint = spread
    up = _unit(up_hint - (up_hint @ looking) * looking)
    side = np.cross(looking, up)
    return _unit(side - 0.9 * looking + 0.3 * up), up


def _dashed(A: NDArray[np.float64], B: NDArray[np.float64], dash: float) -> pv.PolyData:
    """The segment AB as dashes of about ``dash`` long with equal gaps, starting at A.

    OpenGL 2 dropped line stipples, so a dashed line is drawn as many short lines.
    """
    length = float(np.linalg.norm(B - A))
    count = max(int(np.floor(length / (2.0 * dash))), 1)
    starts = np.arange(count) / count
    ends = starts + 0.5 / count
    points = np.concatenate([A + starts[:, None] * (B - A), A + ends[:, None] * (B - A)])
    lines = np.column_stack([np.full(count, 2), np.arange(count), np.arange(count) + count])
    return pv.PolyData(points, lines=lines.ravel())


def _polyline(points: NDArray[np.float64]) -> pv.PolyData:
    count = len(points)
    return pv.PolyData(points, lines=np.concatenate([[count], np.arange(count)]))


# --------------------------------------------------------------------------------------
# Building blocks
# --------------------------------------------------------------------------------------


def plane_patch(plane: numeric.PlaneLike, center: ArrayLike | None = None,
                size: float = 2.0) -> pv.PolyData:
    """A square patch of the plane A·x + B·y + C·z + D = 0.

    Parameters
    ----------
    plane : (A, B, C, D)
    center : (3,) float, optional
        The patch is centred at the projection of ``center`` onto the plane
        (:func:`course.numeric.project_point_onto_plane`); default the point of the
        plane nearest the origin.
    size : float
        The length of the square's sides.

    Returns
    -------
    pyvista.PolyData
        One quad; its four points are the corners, in order, and satisfy the plane's
        equation.

    Examples
    --------
    >>> patch = plane_patch((0, 0, 1, -2), size=4.0)
    >>> patch.points[:, 2].tolist()
    [2.0, 2.0, 2.0, 2.0]
    """
    plane = numeric.as_plane(plane)
    size_value = float(size)
    if not np.isfinite(size_value) or size_value <= 0:
        raise ValueError(f"the size of a plane patch must be a positive number, got {size!r}")
    anchor = np.zeros(3) if center is None else _point(center, "center")
    middle = numeric.project_point_onto_plane(anchor, plane)
    e1, e2 = _in_plane_axes(plane.unit_normal)
    half = 0.5 * size_value
    corners = np.array([middle + half * (sx * e1 + sy * e2)
                        for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    return pv.PolyData(corners, faces=[4, 0, 1, 2, 3])


def add_plane(figure: CourseFigure, plane: numeric.PlaneLike, center: ArrayLike | None = None,
              size: float | None = None, *, label: str | None = None, role: str = "plane",
              name: str = "plane", opacity: float | None = None) -> SceneItem:
    """Draw a see-through square patch of the plane (see :func:`plane_patch`).

    ``size`` defaults to twice the figure's scale. The label, if any, goes at a corner.
    """
    patch = plane_patch(plane, center, 2.0 * figure.scene_scale if size is None else size)
    # Unlit: a flat patch would otherwise change its shade with the view angle.
    figure.add_mesh(patch, color=PALETTE[role],
                    opacity=STYLE.plane_opacity if opacity is None else opacity,
                    show_edges=True, edge_color=PALETTE[role], line_width=1.5, lighting=False)
    item = figure.record(name, SceneItem("plane", role, label, patch.points.copy(), patch))
    if label:
        figure.add_label(patch.points[2], label, side="upper right")
    return item


def add_point(figure: CourseFigure, X: ArrayLike, label: str | None = None,
              color: str | None = None, *, role: str = "P", name: str | None = None,
              side: str = "upper right", radius: float | None = None,
              away_from: ArrayLike | None = None) -> SceneItem:
    """Draw the point X as a sphere glyph with a label.

    Parameters
    ----------
    X : (3,) float
    label : str, optional
    color : str, optional
        Overrides the colour of ``role``.
    role : str
        A :class:`Palette` entry. ``"unseen"`` draws a hollow (wire-frame) grey glyph
        and an italic grey label: a point that is computed but not visible.
    name : str, optional
        The key in ``figure.items``; default the label.
    side : str
        Where the label goes (see :meth:`CourseFigure.add_label`).
    radius : float, optional
        The glyph's radius; default :attr:`CourseFigure.point_radius`.
    away_from : (3,) float, optional
        A direction the label keeps clear of, e.g. the ray that leaves X
        (overrides ``side``).
    """
    position = _point(X, name or label or "X")
    glyph_radius = figure.point_radius if radius is None else radius
    glyph = pv.Sphere(radius=glyph_radius, center=position, theta_resolution=24,
                      phi_resolution=16)
    colour = color or PALETTE[role]
    if role == "unseen":
        figure.add_mesh(glyph, color=colour, style="wireframe", line_width=1.0)
    else:
        figure.add_mesh(glyph, color=colour, smooth_shading=True, specular=0.3)
    key = name or label
    if key is None:
        raise ValueError("a point needs a label or a name")
    item = figure.record(key, SceneItem("point", role, label, position, glyph))
    if label:
        figure.add_label(position, label, role=role if role == "unseen" else "text",
                         side=side, gap=glyph_radius, away_from=away_from)
    return item


def add_arrow(figure: CourseFigure, start: ArrayLike, direction: ArrayLike,
              label: str | None = None, color: str | None = None, *,
              length: float | None = None, role: str = "direction", name: str | None = None,
              side: str | None = None, away_from: ArrayLike | None = None,
              radius: float | None = None) -> SceneItem:
    """Draw an arrow from ``start`` along ``direction``, labelled at its tip.

    The arrow is ``length`` long (default |direction|); its thickness is the same in
    every figure of the same scale, whatever its length. The label goes beyond the tip
    unless ``side`` or ``away_from`` say otherwise (see :meth:`CourseFigure.add_label`).
    ``radius`` makes the arrow thinner than the default (the head's base has radius
    0.9·radius, the shaft 0.3·radius; the default is :attr:`CourseFigure.point_radius`,
    or 0.12 of the length for a short arrow), e.g. to keep two arrows that leave one
    point at a small angle apart.
    """
    origin = _point(start, "start")
    along = np.asarray(direction, dtype=float)
    unit = _direction(along, "direction")
    arrow_length = float(np.linalg.norm(along)) if length is None else float(length)
    if not np.isfinite(arrow_length) or arrow_length <= 0:
        raise ValueError(f"an arrow needs a positive length, got {arrow_length!r}")
    # Short arrows get thinner too, so that their heads stay in proportion.
    thickness = min(figure.point_radius, 0.12 * arrow_length)
    if radius is not None:
        wanted = float(radius)
        if not np.isfinite(wanted) or wanted <= 0:
            raise ValueError(f"an arrow needs a positive radius, got {radius!r}")
        thickness = min(thickness, wanted)
    tip_length = min(3.0 * thickness / arrow_length, 0.45)
    mesh = pv.Arrow(start=origin, direction=unit, scale=arrow_length,
                    tip_length=tip_length, tip_radius=0.9 * thickness / arrow_length,
                    shaft_radius=0.3 * thickness / arrow_length, tip_resolution=24,
                    shaft_resolution=16)
    figure.add_mesh(mesh, color=color or PALETTE[role], smooth_shading=True)
    tip = origin + arrow_length * unit
    key = name or label
    if key is None:
        raise ValueError("an arrow needs a label or a name")
    item = figure.record(key, SceneItem("arrow", role, label, np.array([origin, tip]), mesh))
    if label:
        if side is None and away_from is None:
            away_from = -unit
        figure.add_label(tip, label, side=side or "upper right", gap=thickness,
                         away_from=away_from)
    return item


def add_segment(figure: CourseFigure, A: ArrayLike, B: ArrayLike, label: str | None = None,
                color: str | None = None, *, role: str = "segment", name: str | None = None,
                dashed: bool = False, side: str = "upper right",
                line_width: float | None = None, away_from: ArrayLike | None = None,
                label_at: float = 0.5, label_gap: float = 0.0) -> SceneItem:
    """Draw the segment AB, labelled at its midpoint; ``dashed`` for hidden parts.

    ``label_at`` moves the label to the point A + label_at·(B − A) (e.g. clear of an
    arrow drawn along the segment) and ``label_gap`` keeps it that far (in world
    units) off the segment.
    """
    if not 0.0 <= float(label_at) <= 1.0:
        raise ValueError(f"label_at is a fraction of the segment AB, from 0 to 1, "
                         f"not {label_at!r}")
    start = _point(A, "A")
    end = _point(B, "B")
    if dashed:
        mesh = _dashed(start, end, 0.02 * figure.scene_scale)
    else:
        mesh = pv.Line(start, end)
    figure.add_mesh(mesh, color=color or PALETTE[role],
                    line_width=STYLE.line_width if line_width is None else line_width)
    key = name or label
    if key is None:
        raise ValueError("a segment needs a label or a name")
    item = figure.record(key, SceneItem("segment", role, label, np.array([start, end]), mesh))
    if label:
        figure.add_label(start + float(label_at) * (end - start), label, side=side,
                         gap=float(label_gap), away_from=away_from)
    return item


def add_ray(figure: CourseFigure, origin: ArrayLike, direction: ArrayLike, length: float,
            label: str | None = None, color: str | None = None, *, role: str = "ray",
            name: str | None = None, side: str | None = None,
            head: bool = True, line_width: float | None = None) -> SceneItem:
    """Draw the ray origin + s·v̂ for 0 ≤ s ≤ ``length``, with an arrowhead at its end.

    ``direction`` is normalised (any non-zero length). The label goes beyond the end,
    or to ``side``.
    """
    start = _point(origin, "origin")
    unit = _direction(direction, "direction")
    ray_length = float(length)
    if not np.isfinite(ray_length) or ray_length <= 0:
        raise ValueError(f"a ray needs a positive length, got {length!r}")
    end = start + ray_length * unit
    colour = color or PALETTE[role]
    line = pv.Line(start, end)
    figure.add_mesh(line, color=colour,
                    line_width=STYLE.line_width if line_width is None else line_width)
    if head:
        head_length = min(2.5 * figure.point_radius, 0.3 * ray_length)
        cone = pv.Cone(center=end - 0.5 * head_length * unit, direction=unit,
                       height=head_length, radius=0.7 * figure.point_radius, resolution=24)
        figure.add_mesh(cone, color=colour)
    key = name or label
    if key is None:
        raise ValueError("a ray needs a label or a name")
    item = figure.record(key, SceneItem("ray", role, label, np.array([start, end]), line))
    if label:
        figure.add_label(end, label, side=side or "upper right", gap=figure.point_radius,
                         away_from=-unit if side is None else None)
    return item


def _screen_rectangle(camera: NDArray[np.float64], screen: numeric.Plane,
                      targets: NDArray[np.float64] | None, scale: float) -> NDArray[np.float64]:
    """Corners of a 4:3 screen rectangle centred at the camera's foot, holding ``targets``."""
    centre = numeric.project_point_onto_plane(camera, screen)
    e1, e2 = _in_plane_axes(screen.unit_normal)
    half_width = 0.2 * scale
    half_height = 0.15 * scale
    if targets is not None and len(targets):
        offsets = targets - centre
        half_width = max(half_width, 1.15 * float(np.max(np.abs(offsets @ e1))))
        half_height = max(half_height, 1.15 * float(np.max(np.abs(offsets @ e2))))
    half_width = max(half_width, half_height * 4.0 / 3.0)
    half_height = max(half_height, half_width * 3.0 / 4.0)
    return np.array([centre + sx * half_width * e1 + sy * half_height * e2
                     for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def _screen_of_size(camera: NDArray[np.float64], screen: numeric.Plane,
                    size: tuple[float, float], up_hint: ArrayLike | None) -> NDArray[np.float64]:
    """Corners of the width × height screen centred at the camera's foot, "up" along up_hint."""
    try:
        width, height = (float(value) for value in size)
    except (TypeError, ValueError):
        raise ValueError(f"screen_size must be a pair (width, height), not {size!r}") from None
    if not (np.isfinite(width) and np.isfinite(height) and width > 0 and height > 0):
        raise ValueError(f"the screen's width and height must be positive, got {size!r}")
    normal = screen.unit_normal
    if up_hint is None:
        up_hint = [0.0, 1.0, 0.0] if abs(normal[2]) > 0.9 else [0.0, 0.0, 1.0]
    wanted = _direction(up_hint, "screen_up")
    in_screen = wanted - (wanted @ normal) * normal
    if np.linalg.norm(in_screen) <= TOL.degenerate:
        raise ValueError("screen_up is perpendicular to the screen: it gives no direction on "
                         "the screen for 'up'; choose an up that lies (partly) in the screen")
    up = _unit(in_screen)
    centre = numeric.project_point_onto_plane(camera, screen)
    right = np.cross(up, normal)
    return np.array([centre + 0.5 * (sx * width * right + sy * height * up)
                     for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])


def add_camera(figure: CourseFigure, camera: ArrayLike, screen_plane: numeric.PlaneLike,
               targets: ArrayLike | None = None, *, label: str = "camera",
               screen_label: str = "screen", name: str = "camera",
               frustum: bool = True, glyph_size: float | None = None,
               screen_size: tuple[float, float] | None = None,
               screen_up: ArrayLike | None = None) -> tuple[SceneItem, SceneItem]:
    """Draw a camera (a small pyramid looking at its screen) and the screen rectangle.

    Parameters
    ----------
    camera : (3,) float
        (x_c, y_c, z_c).
    screen_plane : (A, B, C, D)
        The screen's plane.
    targets : (N, 3) float, optional
        Points of the screen that the rectangle must contain (e.g. the images P₁, Q₁).
        The rectangle is centred at the foot of the perpendicular from the camera.
    frustum : bool
        Draw thin lines from the camera to the screen's corners.
    glyph_size : float, optional
        The length of the camera's pyramid, from the camera towards the screen. Default
        3.5 point radii, at most 0.3 of the camera-to-screen distance.
    screen_size : (width, height) float, optional
        Draw exactly this screen, centred at the foot of the perpendicular from the
        camera (as :func:`course.raytrace.screen_frame`), instead of a 4:3 rectangle
        that holds ``targets``.
    screen_up : (3,) float, optional
        With ``screen_size``: the world direction that is "up" on the screen (its part
        in the screen is the direction of the height). Default +z, or +y when the
        screen is perpendicular to z.

    Returns
    -------
    camera_item, screen_item : SceneItem
        The screen's geometry is its (4, 3) corners, which lie on the screen plane.

    Raises
    ------
    ValueError
        When the camera lies on its screen (as :func:`course.numeric.perspective_ray`).
    """
    screen = numeric.as_plane(screen_plane, "screen")
    position = _point(camera, "camera")
    numeric._check_camera(position[None, :], screen, True)
    target_points = None if targets is None else _points(targets, "targets")
    if screen_size is None:
        corners = _screen_rectangle(position, screen, target_points, figure.scene_scale)
    else:
        corners = _screen_of_size(position, screen, screen_size, screen_up)
    rectangle = pv.PolyData(corners, faces=[4, 0, 1, 2, 3])
    figure.add_mesh(rectangle, color=PALETTE.screen, opacity=0.45, show_edges=True,
                    edge_color="#B8A800", line_width=2.0, lighting=False)

    foot = numeric.project_point_onto_plane(position, screen)
    looking = _unit(foot - position)
    size = min(3.5 * figure.point_radius, 0.3 * float(np.linalg.norm(foot - position)))
    if glyph_size is not None:
        size = float(glyph_size)
        if not np.isfinite(size) or size <= 0:
            raise ValueError(f"the camera's glyph_size must be a positive length, "
                             f"got {glyph_size!r}")
    pyramid = pv.Cone(center=position + 0.5 * size * looking, direction=-looking, height=size,
                      radius=0.6 * size, resolution=4)
    figure.add_mesh(pyramid, color=PALETTE.camera, smooth_shading=False)
    if frustum:
        for index, corner in enumerate(corners):
            figure.add_mesh(pv.Line(position, corner), color=PALETTE.camera, line_width=1.0,
                            opacity=0.5)
    camera_item = figure.record(name, SceneItem("camera", "camera", label, position, pyramid))
    screen_item = figure.record(f"{name} screen" if name != "camera" else "screen",
                                SceneItem("screen", "screen", screen_label, corners, rectangle))
    if label:
        figure.add_label(position, label, side="upper left", gap=0.6 * size, away_from=looking)
    if screen_label:
        # At the corner highest in the picture, outwards, where the rays do not go.
        up = figure._up if figure._up is not None else np.array([0.0, 0.0, 1.0])
        corner = corners[int(np.argmax(corners @ up))]
        figure.add_label(corner, screen_label, gap=0.0, away_from=corners.mean(axis=0) - corner)
    return camera_item, screen_item


# --------------------------------------------------------------------------------------
# Scenes for the projections
# --------------------------------------------------------------------------------------


def _default_labels(count: int, base: str = "P") -> list[str]:
    primes = ["", "′", "″", "‴"]
    if count <= len(primes):
        return [base + prime for prime in primes[:count]]
    return [f"{base}{_subscript(index + 1)}" for index in range(count)]


_SUBSCRIPTS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def _subscript(number: int) -> str:
    return str(number).translate(_SUBSCRIPTS)


def _ascii(label: str) -> str:
    """The item name of a label: primes as ', subscript digits as digits."""
    return (label.replace("′", "'").replace("″", "''").replace("‴", "'''")
            .translate(str.maketrans("₀₁₂₃₄₅₆₇₈₉", "0123456789")))


def point_onto_plane(P: ArrayLike, plane: numeric.PlaneLike,
                     labels: Sequence[str] | None = None) -> CourseFigure:
    """P, the plane, the perpendicular ray v̂ from P and its foot P₁.

    Parameters
    ----------
    P : (3,) or (N, 3) float
        One point, or several (e.g. one on each side of the plane, to see the sign
        rule: v̂ = ±n̂ always points from P towards the plane).
    plane : (A, B, C, D)
    labels : sequence of str, optional
        One per point; default ``P``, ``P′``, ``P″``, ``P‴``. The feet get ``₁``.

    Returns
    -------
    CourseFigure
        Items ``"plane"``, ``"n"`` (the normal n̂), and per point with label L (names
        use ``'`` for ``′``): ``L`` (the point), ``L1`` (its foot P₁, from
        :func:`course.numeric.project_point_onto_plane`), ``"v " + L`` (the arrow v̂
        from :func:`course.numeric.perpendicular_ray`) and ``"ray " + L`` (P to P₁).
    """
    checked = numeric.as_plane(plane)
    points = _points(P, "P")
    feet = np.atleast_2d(numeric.project_point_onto_plane(points, checked))
    v, a = numeric.perpendicular_ray(points, checked)
    v = np.atleast_2d(v)
    a = np.atleast_1d(a)
    texts = list(labels) if labels is not None else _default_labels(len(points))
    if len(texts) != len(points):
        raise ValueError(f"there are {len(points)} points P but {len(texts)} labels")

    scale = _scene_scale(np.concatenate([points, feet]))
    unit_normal = checked.unit_normal
    figure = new_figure(scale, _oblique_view(unit_normal))
    in_plane_spread = _extent(feet)
    patch_size = max(1.6 * in_plane_spread, 1.2 * scale)
    centre = feet.mean(axis=0)
    plane_item = add_plane(figure, checked, centre, patch_size)

    # The normal n̂ stands on the plane where it is farthest from every foot P₁.
    corners = plane_item.geometry
    candidates = centre + 0.6 * (corners - centre)
    clearance = [float(np.min(np.linalg.norm(feet - candidate, axis=1))) for candidate in candidates]
    normal_foot = candidates[int(np.argmax(clearance))]
    add_arrow(figure, normal_foot, unit_normal, "n̂", role="normal", name="n",
              length=0.3 * scale)

    for point, foot, direction, distance, text in zip(points, feet, v, a, texts):
        key = _ascii(text)
        foot_text = text + "₁"
        add_point(figure, point, text, role="P", name=key, away_from=direction)
        if distance > TOL.degenerate * scale:
            add_segment(figure, point, foot, role="ray", name=f"ray {key}", line_width=2.0)
            # The label v̂ goes beside the ray, on the side away from the normal n̂.
            towards_normal = normal_foot - foot
            beside = towards_normal - (towards_normal @ direction) * direction
            add_arrow(figure, point, direction, "v̂", role="ray", name=f"v {key}",
                      length=min(0.45 * distance, 0.3 * scale),
                      away_from=beside if np.linalg.norm(beside) > 0 else None,
                      side=None if np.linalg.norm(beside) > 0 else "right")
        add_point(figure, foot, foot_text, role="projected", name=key + "1",
                  away_from=-direction, side="lower right")
    return figure.frame()


def _segment_end(P: NDArray[np.float64], u: ArrayLike, l: float) -> NDArray[np.float64]:
    """Q = P + l·û (û = u/|u|), the other end of the lecture's segment."""
    return P + float(l) * _direction(u, "u")


def segment_onto_plane(P: ArrayLike, u: ArrayLike, l: float,
                       plane: numeric.PlaneLike) -> CourseFigure:
    """The segment PQ (Q = P + l·û), its orthogonal projection P₁Q₁ and the length t.

    Returns
    -------
    CourseFigure
        Items ``"plane"``, ``"P"``, ``"Q"``, ``"PQ"`` (label l), ``"u"`` (the arrow û at
        P), ``"ray P"``, ``"ray Q"`` (the perpendicular rays v̂), ``"P1"``, ``"Q1"`` (from
        :func:`course.numeric.project_segment_onto_plane`) and ``"P1Q1"`` (label t).
    """
    checked = numeric.as_plane(plane)
    start = _point(P, "P")
    P1, Q1, t = numeric.project_segment_onto_plane(start, u, l, checked)
    Q = _segment_end(start, u, l)
    scale = _scene_scale(np.array([start, Q, P1, Q1]))
    unit_normal = checked.unit_normal
    figure = new_figure(scale, _oblique_view(unit_normal))
    add_plane(figure, checked, 0.5 * (P1 + Q1), max(1.5 * float(t), 1.2 * scale))

    # Labels go outwards from the middle of the quadrilateral P Q Q₁ P₁.
    middle = (start + Q + P1 + Q1) / 4.0
    # A short segment far from the plane gets small glyphs, so that P and Q stay apart.
    glyph = figure.point_radius if float(l) == 0 else min(figure.point_radius, 0.12 * float(l))
    arrow_length = min(0.4 * float(l), 0.3 * scale)
    if float(l) > 0:
        # l is labelled halfway between the tip of û and the glyph of Q, and off the
        # segment by more than û's head is wide, so that the arrowhead does not cover it.
        label_at = 0.5 * (arrow_length + float(l) - glyph) / float(l)
        label_gap = 2.0 * min(figure.point_radius, 0.12 * arrow_length)
    else:
        label_at, label_gap = 0.5, 0.0
    add_segment(figure, start, Q, "l", role="segment", name="PQ",
                away_from=middle - 0.5 * (start + Q), label_at=label_at, label_gap=label_gap)
    for point, foot, key in ((start, P1, "P"), (Q, Q1, "Q")):
        add_segment(figure, point, foot, "v̂", role="ray", name=f"ray {key}", line_width=2.0,
                    away_from=middle - 0.5 * (point + foot))
    if float(l) > 0:
        add_arrow(figure, start, Q - start, "û", role="direction", name="u",
                  length=arrow_length, away_from=0.5 * (start + Q) - middle)
    add_segment(figure, P1, Q1, "t", role="projected", name="P1Q1",
                away_from=middle - 0.5 * (P1 + Q1))
    image_glyph = glyph if float(t) == 0 else min(glyph, 0.12 * float(t))
    add_point(figure, start, "P", role="P", away_from=middle - start, radius=glyph)
    add_point(figure, Q, "Q", role="Q", away_from=middle - Q, radius=glyph)
    add_point(figure, P1, "P₁", role="projected", name="P1", away_from=middle - P1,
              radius=image_glyph)
    add_point(figure, Q1, "Q₁", role="projected", name="Q1", away_from=middle - Q1,
              radius=image_glyph)
    return figure.frame()


def perspective(P: ArrayLike, u: ArrayLike | None, l: float | None, camera: ArrayLike,
                plane: numeric.PlaneLike) -> CourseFigure:
    """Perspective projection: rays from the camera through P (v̂) and Q (ŵ) to the screen.

    Parameters
    ----------
    P : (3,) float
    u, l : the direction û and length l of PQ; ``None`` for either draws P alone.
    camera : (3,) float
    plane : (A, B, C, D)
        The screen.

    Returns
    -------
    CourseFigure
        Items ``"camera"``, ``"screen"`` (its corners lie on the screen plane), ``"P"``,
        ``"P1"`` (from :func:`course.numeric.perspective_project_point`), ``"ray P"``
        (from the camera through P and P₁) and ``"v"``; with a segment also ``"Q"``,
        ``"Q1"``, ``"ray Q"``, ``"w"``, ``"PQ"`` (label l) and ``"P1Q1"`` (label t), from
        :func:`course.numeric.perspective_project_segment`.
    """
    screen = numeric.as_plane(plane, "screen")
    start = _point(P, "P")
    eye = _point(camera, "camera")
    with_segment = u is not None and l is not None
    if with_segment:
        P1, Q1, t = numeric.perspective_project_segment(start, u, l, eye, screen)
        Q = _segment_end(start, u, l)
        rays = [("P", start, P1, "v̂", "v"), ("Q", Q, Q1, "ŵ", "w")]
    else:
        P1 = numeric.perspective_project_point(start, eye, screen)
        rays = [("P", start, P1, "v̂", "v")]
    images = np.array([ray[2] for ray in rays])
    scale = _scene_scale(np.concatenate([np.array([start, eye]), images]
                                        + ([np.array([Q])] if with_segment else [])))
    figure = new_figure(scale)
    seen = np.array([ray[1] for ray in rays])
    foot = numeric.project_point_onto_plane(eye, screen)
    figure.set_view(*_side_view(_unit(foot - eye), seen - eye))
    directions = [numeric.perspective_ray(ray[1], eye, screen) for ray in rays]
    # v̂ and ŵ stay between the camera and its screen, so that a screen close to the
    # camera does not get arrows longer than the rays they stand for.
    screen_distance = float(np.linalg.norm(foot - eye))
    arrow_length = min(0.12 * scale, 0.5 * screen_distance)
    # Heads thin enough that v̂ and ŵ stay apart at their tips (where they are
    # |v̂ − ŵ|·length apart), but not so thin that they vanish.
    thickness = min(figure.point_radius, 0.08 * arrow_length)
    if len(rays) == 2:
        tips_apart = float(np.linalg.norm(directions[0][0] - directions[1][0])) * arrow_length
        thickness = max(min(thickness, 0.5 * tips_apart), 0.05 * arrow_length)
    # The camera's pyramid is short next to the arrows, so that an arrow pointing
    # (almost) along the view still shows beyond it.
    add_camera(figure, eye, screen, images,
               glyph_size=min(3.5 * figure.point_radius, 0.3 * arrow_length))

    for index, ((key, point, image, hat, arrow_name), (direction, a)) in enumerate(
            zip(rays, directions)):
        reach = max(float(a), float(np.linalg.norm(point - eye)))
        add_segment(figure, eye, eye + reach * direction, role="ray", name=f"ray {key}",
                    line_width=2.0)
        # v̂ and ŵ start together at the camera: their labels go beyond the tips and
        # away from the other arrow.
        keep_clear = -direction
        if len(rays) == 2:
            towards_other = directions[1 - index][0] - direction
            if np.linalg.norm(towards_other) > 1e-9:
                keep_clear = _unit(towards_other) - direction
        add_arrow(figure, eye, direction, hat, role="ray", name=arrow_name,
                  length=arrow_length, radius=thickness, away_from=keep_clear)
    # The images on the screen are small when the screen is near the camera: so are
    # their glyphs, to keep P₁ and Q₁ apart.
    image_radius = min(figure.point_radius, 0.04 * float(directions[0][1]))
    if with_segment:
        if float(t) > 0:
            image_radius = min(image_radius, 0.15 * float(t))
        add_segment(figure, start, Q, "l", role="segment", name="PQ",
                    away_from=eye - 0.5 * (start + Q))
        add_segment(figure, P1, Q1, "t", role="projected", name="P1Q1",
                    away_from=eye - 0.5 * (P1 + Q1))
        add_point(figure, Q, "Q", role="Q", away_from=eye - Q)
        add_point(figure, Q1, "Q₁", role="projected", name="Q1", away_from=P1 - Q1,
                  radius=image_radius)
    add_point(figure, start, "P", role="P", away_from=eye - start)
    add_point(figure, P1, "P₁", role="projected", name="P1",
              away_from=(Q1 - P1) if with_segment else None, side="lower right",
              radius=image_radius)
    return figure.frame()


def _as_spheres(spheres) -> list[tuple[NDArray[np.float64], float]]:
    checked = []
    for index, entry in enumerate(spheres):
        try:
            centre, r = entry
        except (TypeError, ValueError):
            raise ValueError(f"spheres[{index}] must be a pair (centre, r), not {entry!r}") from None
        checked.append(numeric._as_sphere(centre, r))
    return checked


def camera_screen_rays(camera: ArrayLike, plane: numeric.PlaneLike, targets: ArrayLike,
                       spheres: Sequence[tuple[ArrayLike, float]] = (),
                       planes: Sequence[numeric.PlaneLike] = (), *,
                       screen_size: tuple[float, float] | None = None,
                       screen_up: ArrayLike | None = None,
                       miss_length: float | None = None) -> CourseFigure:
    """A camera, its screen and one ray from the camera through each target point.

    With ``targets`` the centres of a few pixels of the screen this is the ray
    tracer's "one primary ray per pixel". Each ray stops at the nearest thing it hits
    (a sphere, by :func:`course.numeric.intersect_ray_sphere`, or an extra plane), else
    runs on to a fixed length.

    Parameters
    ----------
    camera : (3,) float
    plane : (A, B, C, D)
        The screen.
    targets : (N, 3) float
        Points the rays go through (pixel centres on the screen, or scene points).
    spheres : sequence of (centre, r)
    planes : sequence of (A, B, C, D)
        Extra planes, e.g. a floor.
    screen_size : (width, height) float, optional
        Draw the screen of exactly this size, centred at the foot of the perpendicular
        from the camera, e.g. ``(frame.width, frame.height)`` of
        :func:`course.raytrace.screen_frame`. Default: a 4:3 rectangle around the
        points where the rays cross the screen.
    screen_up : (3,) float, optional
        With ``screen_size``: which way the screen's height runs (as ``Camera.up`` of
        :mod:`course.raytrace`); see :func:`add_camera`.
    miss_length : float, optional
        How far from the camera a ray that hits nothing is drawn. Default 1.15 times
        the distance to the farthest thing in the scene (target, sphere or hit).

    Returns
    -------
    CourseFigure
        Items ``"camera"``, ``"screen"``, ``"sphere i"``, ``"plane i"``, and per ray i
        ``"ray i"``, ``"pixel i"`` (where it crosses the screen, from
        :func:`course.numeric.perspective_project_point`) and ``"hit i"`` if it hits.
    """
    screen = numeric.as_plane(plane, "screen")
    eye = _point(camera, "camera")
    target_points = _points(targets, "targets")
    crossings = np.atleast_2d(numeric.perspective_project_point(target_points, eye, screen))
    directions, _ = numeric.perspective_ray(target_points, eye, screen)
    directions = np.atleast_2d(directions)
    solids = _as_spheres(spheres)
    extra_planes = [numeric.as_plane(entry, f"planes[{index}]") for index, entry in enumerate(planes)]

    nearest = np.full(len(target_points), np.inf)
    for centre, r in solids:
        hit = numeric.intersect_ray_sphere(eye, directions, centre, r)
        visible = np.nan_to_num(np.atleast_1d(hit.t_visible), nan=np.inf)
        nearest = np.minimum(nearest, np.where(visible > 0, visible, np.inf))
    for extra in extra_planes:
        cosine = directions @ extra.unit_normal
        meets = np.abs(cosine) >= TOL.parallel
        safe = np.where(meets[:, None], directions, extra.unit_normal)
        a = numeric.ray_plane_parameter(np.broadcast_to(eye, directions.shape), safe,
                                        extra.normal, extra.D)
        nearest = np.minimum(nearest, np.where(meets & (a > 0), a, np.inf))

    reach_points = [eye[None, :], target_points, crossings]
    reach_points += [np.array([centre + r, centre - r]) for centre, r in solids]
    scale = _scene_scale(np.concatenate(reach_points))
    figure = new_figure(scale)
    figure.set_view(*_side_view(_unit(numeric.project_point_onto_plane(eye, screen) - eye)))
    add_camera(figure, eye, screen, crossings, screen_size=screen_size, screen_up=screen_up)
    for index, (centre, r) in enumerate(solids):
        mesh = pv.Sphere(radius=r, center=centre, theta_resolution=48, phi_resolution=32)
        figure.add_mesh(mesh, color=PALETTE.sphere, opacity=0.6, smooth_shading=True)
        figure.record(f"sphere {index}", SceneItem("sphere", "sphere", None,
                                                   np.append(centre, r), mesh))
    scene_middle = np.concatenate(reach_points).mean(axis=0)
    for index, extra in enumerate(extra_planes):
        add_plane(figure, extra, scene_middle, scale, name=f"plane {index}", opacity=0.25)

    # A ray that hits nothing runs on past everything else in the scene.
    everything = np.concatenate(reach_points
                                + [eye + nearest[np.isfinite(nearest), None]
                                   * directions[np.isfinite(nearest)]])
    if miss_length is None:
        missed = 1.15 * float(np.max(np.linalg.norm(everything - eye, axis=1)))
    else:
        missed = float(miss_length)
        if not np.isfinite(missed) or missed <= 0:
            raise ValueError(f"miss_length is the length of a ray that hits nothing: it must be "
                             f"a positive number, got {miss_length!r}")
    # Pixel dots a third of the way to their nearest neighbour at most, so that the
    # pixels of a small screen stay apart.
    pixel_radius = 0.5 * figure.point_radius
    if len(crossings) > 1:
        apart = np.linalg.norm(crossings[:, None, :] - crossings[None, :, :], axis=2)
        np.fill_diagonal(apart, np.inf)
        closest = float(np.min(apart))
        if closest > 0:
            pixel_radius = min(pixel_radius, closest / 6.0)
    for index, (direction, crossing, distance) in enumerate(zip(directions, crossings, nearest)):
        length = float(distance) if np.isfinite(distance) else missed
        add_ray(figure, eye, direction, length, role="ray", name=f"ray {index}",
                head=not np.isfinite(distance), line_width=2.0)
        add_point(figure, crossing, None, role="projected", name=f"pixel {index}",
                  radius=pixel_radius)
        if np.isfinite(distance):
            add_point(figure, eye + length * direction, None, role="P", name=f"hit {index}",
                      radius=0.6 * figure.point_radius)
    return figure.frame()


# --------------------------------------------------------------------------------------
# Scenes for the spheres
# --------------------------------------------------------------------------------------


def _add_sphere(figure: CourseFigure, centre: NDArray[np.float64], r: float,
                opacity: float | None = None, name: str = "sphere") -> SceneItem:
    mesh = pv.Sphere(radius=r, center=centre, theta_resolution=60, phi_resolution=40)
    figure.add_mesh(mesh, color=PALETTE.sphere,
                    opacity=STYLE.sphere_opacity if opacity is None else opacity,
                    smooth_shading=True, specular=0.2)
    return figure.record(name, SceneItem("sphere", "sphere", None, np.append(centre, r), mesh))


def sphere(centre: ArrayLike, r: float) -> CourseFigure:
    """The sphere (x − h)² + (y − k)² + (z − l)² = r² with its centre and a radius r.

    Returns
    -------
    CourseFigure
        Items ``"sphere"`` (geometry (h, k, l, r)), ``"centre"``, ``"equator"`` (a curve)
        and ``"radius"`` (from the centre to a point of the equator, from
        :func:`course.numeric.spherical_point`, chosen to point to the right in the
        picture so that r shows at full length).
    """
    centre_point, radius = numeric._as_sphere(centre, r)
    figure = new_figure(2.0 * radius)
    _add_sphere(figure, centre_point, radius)
    phis = np.linspace(0.0, 2.0 * np.pi, 97)
    equator = numeric.spherical_point(centre_point, radius, np.full_like(phis, np.pi / 2), phis)
    mesh = _polyline(equator)
    figure.add_mesh(mesh, color=PALETTE.angle, line_width=1.5)
    figure.record("equator", SceneItem("curve", "angle", None, equator, mesh))
    to_the_right = np.cross([0.0, 0.0, 1.0], _unit(STYLE.view_direction))
    phi_right = float(np.arctan2(to_the_right[1], to_the_right[0]))
    surface_point = numeric.spherical_point(centre_point, radius, np.pi / 2, phi_right)
    add_segment(figure, centre_point, surface_point, "r", role="camera", name="radius",
                side="above")
    add_point(figure, centre_point, "(h, k, l)", role="centre", name="centre", side="upper left")
    return figure.frame()


def sphere_basis(centre: ArrayLike, r: float, theta: float, phi: float,
                 show_angles: bool = True) -> CourseFigure:
    """The frame (û_r, û_θ, û_φ) and the tangent plane at the point P(θ, φ) of a sphere.

    Parameters
    ----------
    centre : (3,) float
        (h, k, l).
    r : float
    theta, phi : float
        θ from +z and φ from +x, in radians.
    show_angles : bool
        Draw the z-axis and x-axis through the centre and the arcs of θ and φ.

    Returns
    -------
    CourseFigure
        Items ``"sphere"``, ``"P"`` (from :func:`course.numeric.spherical_point`),
        ``"u_r"``, ``"u_theta"``, ``"u_phi"`` (arrows of length r/2 along
        :func:`course.numeric.spherical_basis`), ``"tangent plane"`` (a patch of
        :func:`course.numeric.tangent_plane`), and with the angles ``"theta"`` and
        ``"phi"`` (arcs, as curves).
    """
    centre_point, radius = numeric._as_sphere(centre, r)
    theta_value = _angle(theta, "θ")
    phi_value = _angle(phi, "φ")
    point = numeric.spherical_point(centre_point, radius, theta_value, phi_value)
    u_r, u_theta, u_phi = numeric.spherical_basis(theta_value, phi_value)
    tangent = numeric.tangent_plane(centre_point, radius, theta_value, phi_value)

    view = _unit(_unit(STYLE.view_direction) + 0.8 * u_r)
    figure = new_figure(2.0 * radius, view)
    _add_sphere(figure, centre_point, radius)
    add_plane(figure, tangent, point, 1.1 * radius, role="tangent_plane",
              name="tangent plane", opacity=0.3)
    arrow_length = 0.5 * radius
    add_arrow(figure, point, u_r, "û_r", role="u_r", name="u_r", length=arrow_length)
    add_arrow(figure, point, u_theta, "û_θ", role="u_theta", name="u_theta",
              length=arrow_length)
    add_arrow(figure, point, u_phi, "û_φ", role="u_phi", name="u_phi", length=arrow_length)
    add_point(figure, point, "P(θ, φ)", role="P", name="P", away_from=u_r + u_theta + u_phi)

    if show_angles:
        _add_angles(figure, centre_point, radius, theta_value, phi_value, point)
    return figure.frame()


def _angle(value: float, name: str) -> float:
    array = np.asarray(value, dtype=float)
    if array.ndim != 0 or not np.isfinite(array):
        raise ValueError(f"{name} must be one finite angle in radians, not {value!r}")
    return float(array)


def _add_angles(figure: CourseFigure, centre: NDArray[np.float64], radius: float,
                theta: float, phi: float, point: NDArray[np.float64]) -> None:
    """The z and x axes through the centre, the radius to P, and the arcs of θ and φ."""
    axis_length = 1.35 * radius
    for axis, text in ((np.array([0.0, 0.0, 1.0]), "z"), (np.array([1.0, 0.0, 0.0]), "x")):
        end = centre + axis_length * axis
        add_segment(figure, centre, end, None, role="angle", name=f"{text} axis",
                    line_width=1.5)
        figure.add_label(end, text, away_from=-axis)
    add_segment(figure, centre, point, None, role="angle", name="radius", line_width=1.5,
                dashed=True)
    equator = numeric.Plane(0.0, 0.0, 1.0, -float(centre[2]))
    foot = numeric.project_point_onto_plane(point, equator)
    add_segment(figure, point, foot, None, role="angle", name="drop", line_width=1.0,
                dashed=True)
    add_segment(figure, centre, foot, None, role="angle", name="azimuth line", line_width=1.0,
                dashed=True)

    arc_radius = 0.35 * radius
    thetas = np.linspace(0.0, theta, 32)
    theta_arc = numeric.spherical_point(centre, arc_radius, thetas, np.full_like(thetas, phi))
    phis = np.linspace(0.0, phi, 32)
    phi_arc = numeric.spherical_point(centre, arc_radius, np.full_like(phis, np.pi / 2), phis)
    for name, arc, text, side in (("theta", theta_arc, "θ", "upper right"),
                                  ("phi", phi_arc, "φ", "below")):
        if np.linalg.norm(arc[-1] - arc[0]) < 1e-9 * radius:
            continue  # an angle of 0 has no arc to draw
        mesh = _polyline(arc)
        figure.add_mesh(mesh, color=PALETTE.angle, line_width=2.5)
        figure.record(name, SceneItem("curve", "angle", text, arc, mesh))
        figure.add_label(arc[len(arc) // 2], text, side=side)


def ray_sphere(E: ArrayLike, v: ArrayLike, centre: ArrayLike, r: float) -> CourseFigure:
    """The eye E, the sphere and one or several rays E + t·v̂ with their hits P1, P2.

    Each ray is intersected by :func:`course.numeric.intersect_ray_sphere`. The point
    the eye sees (``t_visible``) is drawn solid; a hit it does not see (P2 behind the
    visible P1, or any hit with t < 0, behind the eye) is drawn hollow and grey with
    its reason in the label, and the hidden part of the line dashed. A tangent ray
    shows its single point ``P1 = P2``; a missing ray runs on to a fixed length.

    Parameters
    ----------
    E : (3,) float
        The eye.
    v : (3,) or (N, 3) float
        The ray direction(s), any non-zero length.
    centre : (3,) float
    r : float

    Returns
    -------
    CourseFigure
        Items ``"E"``, ``"sphere"``, and per ray (suffix ``a``, ``b``, ... when there are
        several) ``"ray"``, ``"P1"`` and ``"P2"`` (a tangent ray: ``"P1"`` only). A hit
        the eye does not see has role ``"unseen"``.
    """
    eye = _point(E, "E")
    centre_point, radius = numeric._as_sphere(centre, r)
    directions_in, single = numeric._as_directions(v, "v")
    hit = numeric.intersect_ray_sphere(eye, directions_in, centre_point, radius)
    count = len(directions_in)
    suffixes = [""] if single else [chr(ord("a") + index) for index in range(count)]
    if count > 26:
        raise ValueError(f"ray_sphere draws at most 26 rays, got {count}")

    far = float(np.linalg.norm(eye - centre_point)) + 1.5 * radius
    finite_hits = [row for row in np.atleast_2d(hit.P2) if np.all(np.isfinite(row))]
    scale = _scene_scale(np.concatenate([np.array([eye, centre_point + radius,
                                                   centre_point - radius])]
                                        + ([np.array(finite_hits)] if finite_hits else [])))
    figure = new_figure(scale)
    figure.set_view(*_fan_view(eye, centre_point, directions_in))
    _add_sphere(figure, centre_point, radius)
    add_point(figure, eye, "E", role="camera", away_from=centre_point - eye)

    cases = np.atleast_1d(hit.case)
    t1s = np.atleast_1d(hit.t1)
    t2s = np.atleast_1d(hit.t2)
    visibles = np.atleast_1d(hit.t_visible)
    P1s = np.atleast_2d(hit.P1)
    P2s = np.atleast_2d(hit.P2)
    for index, suffix in enumerate(suffixes):
        direction = directions_in[index]
        case = str(cases[index])
        visible = float(visibles[index])
        ray_name = f"ray {suffix}".strip()
        ray_label = f"v̂{suffix}" if suffix else "v̂"
        if case == "none" or not np.isfinite(visible):
            end_t = far
            add_ray(figure, eye, direction, end_t, None, role="ray", name=ray_name)
        else:
            exit_t = max(float(t2s[index]), visible)
            end_t = max(far, exit_t + 0.5 * radius) if case == "tangent" else visible
            add_ray(figure, eye, direction, end_t, None, role="ray", name=ray_name,
                    head=case == "tangent")
            if case == "two" and float(t2s[index]) > visible:
                add_segment(figure, P1s[index] if visible == float(t1s[index]) else P2s[index],
                            P2s[index], None, role="unseen", name=f"hidden {suffix}".strip(),
                            dashed=True, line_width=2.0)
        behind = [t for t in (float(t1s[index]), float(t2s[index])) if np.isfinite(t) and t < 0]
        if behind:
            add_segment(figure, eye, eye + min(behind) * direction, None, role="unseen",
                        name=f"behind {suffix}".strip(), dashed=True, line_width=1.5)
        # The ray's name goes near the eye, on the side away from the sphere's centre.
        eye_to_centre = float(np.linalg.norm(centre_point - eye))
        label_at = eye + (0.35 * min(end_t, eye_to_centre) if eye_to_centre > radius
                          else 0.5 * end_t) * direction
        outward = centre_point - label_at
        outward = outward - (outward @ direction) * direction
        figure.add_label(label_at, ray_label, side="above",
                         away_from=outward if np.linalg.norm(outward) > 0.1 * radius else None)
        _add_hits(figure, case, float(t1s[index]), float(t2s[index]), visible,
                  P1s[index], P2s[index], suffix, centre_point)
    return figure.frame()


def _fan_view(eye: NDArray[np.float64], centre: NDArray[np.float64],
              directions: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """View direction and up that show the rays from E side by side.

    The view is perpendicular to the plane that best holds the rays and the line from
    E to the centre (raised 20° so the sphere looks round and solid), with that line
    running from left to right.
    """
    offset = centre - eye
    axis = _unit(offset) if np.linalg.norm(offset) > 0 else _unit(directions[0])
    spans = np.vstack([axis, directions])
    _, singular_values, rows = np.linalg.svd(spans)
    normal = rows[-1]
    if len(singular_values) < 2 or singular_values[1] < 1e-6:
        # All rays along the axis: any plane through it will do.
        normal = _in_plane_axes(axis)[0]
    normal = _unit(normal - (normal @ axis) * axis)
    if normal @ _unit(STYLE.view_direction) < 0:
        normal = -normal
    up = np.cross(normal, axis)
    elevation = np.radians(20.0)
    return np.cos(elevation) * normal + np.sin(elevation) * up, up


def _add_hits(figure: CourseFigure, case: str, t1: float, t2: float, visible: float,
              P1: NDArray[np.float64], P2: NDArray[np.float64], suffix: str,
              centre: NDArray[np.float64]) -> None:
    """Draw the hits P1, P2 of one ray; the ones the eye does not see as "unseen"."""
    if case == "none":
        return
    if case == "tangent":
        role = "P" if t1 >= 0 else "unseen"
        text = f"P1{suffix} = P2{suffix}" + ("" if t1 >= 0 else " (behind the eye)")
        add_point(figure, P1, text, role=role, name=f"P1{suffix}", away_from=centre - P1)
        return
    for key, t, point, role_seen, side in (("P1", t1, P1, "P", "upper left"),
                                           ("P2", t2, P2, "P", "lower right")):
        # The label goes outwards from the sphere, but off the line of the ray: for a
        # ray through the centre, P1 is labelled above on its far side from P2, and
        # P2 below on its far side from P1.
        inward = centre - point
        along = (P2 - P1) / max(float(np.linalg.norm(P2 - P1)), 1e-300)
        inward = inward - (inward @ along) * along
        if np.linalg.norm(inward) < 0.3 * float(np.linalg.norm(centre - point)):
            up = figure._up if figure._up is not None else np.array([0.0, 0.0, 1.0])
            inward = along - up if key == "P1" else -along + up
        text = f"{key}{suffix}"
        if t < 0:
            role, text = "unseen", text + " (behind the eye)"
        elif t != visible:
            role, text = "unseen", text + " (not visible)"
        else:
            role = role_seen
        add_point(figure, point, text, role=role, name=f"{key}{suffix}", side=side,
                  away_from=inward)
