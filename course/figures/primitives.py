"""Drawing primitives: the figure, its record, and points, arrows, segments, planes, cameras.

:class:`CourseFigure` is an off-screen :class:`pyvista.Plotter` with the workbook's look
(:mod:`.style`) that records what it shows (:class:`SceneItem`) and places its labels
(:mod:`.labels`) when it is framed. The ``add_*`` functions draw one thing each into a
figure; :mod:`.scenes` composes them into the lecture's figures.

The moving primitives (:class:`MovingPoint`, :class:`MovingSegment`,
:class:`MovingPlanePatch`, :class:`MovingLabels`) draw into any plotter and move in
place, by overwriting the points of their meshes: :mod:`course.interactive` builds its
explorers from them, so that explorers and figures share one palette, one way to draw
a dash (:func:`dash_points`) and one frame for a plane's normal (:func:`in_plane_axes`).

Every input is checked by :mod:`course.validate`; the geometry comes from
:mod:`course.numeric`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pyvista as pv
from numpy.typing import ArrayLike, NDArray

from course import numeric, validate
from course.figures.labels import (SIDES, Label, clear_spot, side_opposite, visible_length,
                                   with_subscripts)
from course.figures.style import LABEL_FONT, PALETTE, STYLE
from course.tolerances import TOL

__all__ = [
    "SceneItem",
    "CourseFigure",
    "new_figure",
    "plane_patch",
    "add_plane",
    "add_point",
    "add_arrow",
    "add_segment",
    "add_ray",
    "add_camera",
    "MovingPoint",
    "MovingSegment",
    "MovingPlanePatch",
    "MovingLabels",
    "overwrite_points",
    "MAX_DASHES",
    "dash_count",
    "dash_points",
    "dashed_line",
    "in_plane_axes",
    "POINT_MARKERS",
    "describe_items",
    "plane_equation_text",
]

#: The glyphs a point can be drawn with (:func:`add_point`).
POINT_MARKERS = ("sphere", "cube")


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
    marker : str
        The glyph of a point: ``"sphere"`` (P, P₁, …) or ``"cube"`` (Q, Q₁), so that the
        two ends of a segment and their images differ in shape as well as in colour.
        ``"line"`` for segments, rays and curves, ``"surface"`` for planes, screens and
        spheres, ``"arrow"`` for arrows, ``"camera"`` for a camera.
    """

    kind: str
    role: str
    label: str | None
    geometry: NDArray[np.float64]
    mesh: pv.PolyData
    marker: str = "sphere"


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

    def __new__(cls, scale: float, view_direction: ArrayLike | None = None):
        # Checked before the plotter exists, so that bad input leaves no half-made plotter
        # behind (its finaliser would complain about the missing window).
        validate.positive(scale, "scale", " (the size of the figure's scene)")
        if view_direction is not None:
            validate.direction(view_direction, "view_direction")
        return super().__new__(cls)

    def __init__(self, scale: float, view_direction: ArrayLike | None = None):
        super().__init__(off_screen=True, window_size=list(STYLE.window_size))
        self.set_background(PALETTE.background)
        # MSAA smooths lines and edges without the warning that FXAA/SSAA print on EGL.
        self.enable_anti_aliasing("msaa")
        self.scene_scale = validate.positive(scale, "scale", " (the size of the figure's scene)")
        self.items: dict[str, SceneItem] = {}
        self._labels: list[Label] = []
        self._view_direction = validate.direction(view_direction if view_direction is not None
                                                  else STYLE.view_direction, "view_direction")
        self._up: NDArray[np.float64] | None = None
        self._framed_state: tuple[int, int] | None = None

    def set_view(self, direction: ArrayLike, up: ArrayLike | None = None) -> None:
        """Look at the scene from ``direction`` (from the scene towards the viewer).

        ``up`` is the world direction that points up in the picture (default +z, or
        +y when looking along z). Takes effect at the next :meth:`frame`.
        """
        self._view_direction = validate.direction(direction, "direction")
        self._up = None if up is None else validate.direction(up, "up")
        self._framed_state = None

    def __repr__(self) -> str:
        # Stable text (no memory address), because notebooks store it as an output.
        width, height = STYLE.window_size
        return (f"<CourseFigure {width}x{height} with {len(self.items)} items; "
                "call .show() to display it>")

    @property
    def view_up(self) -> NDArray[np.float64] | None:
        """The world direction that is up in the picture, as set by :meth:`set_view` (or None)."""
        return self._up

    @property
    def point_radius(self) -> float:
        """The radius of a point glyph in this figure."""
        return STYLE.point_radius * self.scene_scale

    def describe(self) -> str:
        """What the figure shows, in words: the alternative text of its picture.

        Made from :attr:`items` (see :func:`describe_items`); a notebook stores it with the
        picture (``show()``), and the course page gives it to screen readers.
        """
        return describe_items(self.items)

    def show(self, *args, **kwargs):  # noqa: D102 - as pyvista.Plotter.show
        self.frame()
        if self._shows_static_picture(args, kwargs):
            # The static backend's picture, displayed here (as PyVista would) but with
            # the figure's description as the image's alternative text.
            from IPython.display import display

            picture = super().show(*args, return_viewer=True, **kwargs)
            display(picture, metadata={"image/png": {"alt": self.describe()}})
            return None
        return super().show(*args, **kwargs)

    def _shows_static_picture(self, args, kwargs) -> bool:
        """True when show() would display the static backend's PNG in a Jupyter kernel."""
        if args or set(kwargs) - {"jupyter_backend"}:
            return False
        backend = kwargs.get("jupyter_backend") or pv.global_theme.jupyter_backend
        return bool(getattr(self, "notebook", False)) and backend == "static"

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
        if side not in SIDES:
            raise ValueError(f"side must be one of {', '.join(SIDES)}, not {side!r}")
        PALETTE[role]  # checks the role
        away = None if away_from is None else np.asarray(away_from, dtype=float)
        self._labels.append(Label(np.asarray(position, dtype=float), text, role, side, gap,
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
        right = unit_vector(np.cross(up_hint, direction))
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
        forward = unit_vector(np.array(self.camera.focal_point) - position)
        right = unit_vector(np.cross(forward, self.camera.up))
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
                side = side_opposite(float(label.away_from @ right), float(label.away_from @ up),
                                      side)
            (dx, dy), horizontal, vertical = SIDES[side]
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
            text_width = 0.6 * STYLE.font_size * visible_length(label.text) * 2.0 / width
            text_height = 1.2 * STYLE.font_size * 2.0 / height
            x0 = {"left": x, "center": x - 0.5 * text_width, "right": x - text_width}[horizontal]
            y0 = {"bottom": y, "center": y - 0.5 * text_height, "top": y - text_height}[vertical]
            box = (x0, x0 + text_width, y0, y0 + text_height)
            shift = clear_spot(box, [placed[-1] for placed in layout],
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
            unseen = label.role == "unseen"
            # A label of a point the eye does not see is italic and dark grey, not the
            # light grey of its marker: it often lies over the sphere, where light grey
            # text could hardly be read. (A box behind the text is no help: VTK draws
            # it off the text when the label is justified.)
            colour = PALETTE.unseen_text if unseen else PALETTE.text
            self.add_point_labels(
                np.array([anchor]), [label.text],
                name=f"label {index}", font_size=STYLE.font_size, text_color=colour,
                font_file=LABEL_FONT, bold=False, italic=unseen,
                shape=None, show_points=False, always_visible=True,
                justification_horizontal=horizontal, justification_vertical=vertical,
                reset_camera=False,
            )
        self.reset_camera_clipping_range()


def _number(value: float) -> str:
    """A coordinate as the lecture writes it: 2, −0.5, 1.33 (at most 3 significant digits)."""
    text = f"{float(value):.3g}"
    if text in ("-0", "-0.0"):
        text = "0"
    return text.replace("-", "−")


def _coordinates(point: NDArray[np.float64]) -> str:
    return "(" + ", ".join(_number(value) for value in point) + ")"


def plane_equation_text(corners: NDArray[np.float64]) -> str:
    """The equation of the plane through a patch's corners, in the lecture's form.

    The coefficients are scaled so that the smallest non-zero one of A, B, C is 1
    (x + y + 2z − 2 = 0); a plane perpendicular to an axis is written z = 2.

    Examples
    --------
    >>> plane_equation_text(plane_patch((0, 0, 1, -2)).points)
    'z = 2'
    >>> plane_equation_text(plane_patch((1, 1, 2, -2)).points)
    'x + y + 2z − 2 = 0'
    """
    normal = np.cross(corners[1] - corners[0], corners[3] - corners[0])
    normal = normal / np.linalg.norm(normal)
    normal[np.abs(normal) < 1e-9] = 0.0
    smallest = np.min(np.abs(normal[normal != 0]))
    coefficients = normal / smallest
    if coefficients[np.flatnonzero(coefficients)[0]] < 0:
        coefficients = -coefficients
    D = -float(coefficients @ corners[0])
    axes = [(float(value), name) for value, name in zip(coefficients, "xyz") if value != 0]
    if len(axes) == 1:
        value, name = axes[0]
        return f"{name} = {_number(-D / value)}"
    terms = []
    for value, name in axes:
        magnitude = "" if abs(abs(value) - 1) < 1e-9 else _number(abs(value))
        sign = "−" if value < 0 else "+"
        terms.append((sign, f"{magnitude}{name}"))
    if abs(D) > 1e-9:
        terms.append(("−" if D < 0 else "+", _number(abs(D))))
    text = ("−" if terms[0][0] == "−" else "") + terms[0][1]
    text += "".join(f" {sign} {term}" for sign, term in terms[1:])
    return text + " = 0"


#: Kinds of item named by their labels in a description, and their plurals.
_PLURALS = {"arrow": "arrows", "segment": "segments", "ray": "rays", "curve": "arcs"}

#: Unlabelled items in a description, by the first word of their name.
_UNLABELLED_WORDS = {
    "hidden": "the part of the ray inside the sphere (dashed)",
    "behind": "the ray's line behind the eye (dashed)",
    "pixel": "{count} pixel centres on the screen",
    "hit": "{count} points where a ray hits",
    "radius": "the radius to the point (dashed)",
    "drop": "its drop to the equator plane (dashed)",
    "azimuth": "the line of its azimuth (dashed)",
    "equator": "the equator",
}


def _line_through(item: SceneItem, named_points: list[tuple[str, NDArray[np.float64]]]) -> str:
    """An unlabelled line named by the labelled points on it: "the line from E to P1"."""
    start, end = item.geometry
    length = float(np.linalg.norm(end - start))
    if length == 0:
        return f"a {item.kind}"
    along = (end - start) / length
    on_it = []
    for label, point in named_points:
        s = float((point - start) @ along)
        off = float(np.linalg.norm(point - start - s * along))
        if off <= 1e-6 * length and -1e-6 * length <= s <= length * (1 + 1e-6):
            on_it.append((s, label))
    names = [label for _, label in sorted(on_it)]
    if len(names) >= 2:
        middle = "".join(f" through {name}" for name in names[1:-1])
        return f"the line from {names[0]}{middle} to {names[-1]}"
    if len(names) == 1:
        return f"a {'ray' if item.kind == 'ray' else 'line'} from {names[0]}"
    return f"a {item.kind}"


def _where_from_plane(point: NDArray[np.float64], corners: NDArray[np.float64]) -> str:
    """"on the plane", "1 above the plane" (a plane z = c), or "2.86 from the plane"."""
    normal = np.cross(corners[1] - corners[0], corners[3] - corners[0])
    normal = normal / np.linalg.norm(normal)
    signed = float(normal @ (point - corners[0]))
    if abs(signed) <= 1e-6 * max(extent(corners), 1e-300):
        return "on the plane"
    if abs(abs(normal[2]) - 1.0) < 1e-9:
        height = float(point[2] - corners[0][2])
        return f"{_number(abs(height))} {'above' if height > 0 else 'below'} the plane"
    return f"{_number(abs(signed))} from the plane"


def describe_items(items: Mapping[str, SceneItem]) -> str:
    """What a figure shows, in words, from its record of items.

    Planes with their equations, spheres with centre and radius, each labelled point with
    its coordinates (and whether it lies on the plane, or how far from it), labelled
    arrows, segments and rays, then a count of the unlabelled ones. This is the
    description a screen reader reads for the picture.

    Parameters
    ----------
    items : dict[str, SceneItem]
        A :class:`CourseFigure`'s :attr:`~CourseFigure.items`.

    Returns
    -------
    str
        e.g. "3D figure: the plane z = 2; the point P at (1, 2, 3), 1 from the plane;
        P₁ at (1, 2, 2), on the plane; the arrows v̂ and n̂."
    """
    from collections import Counter

    parts: list[str] = []
    planes = [item for item in items.values() if item.kind == "plane"]
    for item in planes:
        what = "the tangent plane" if item.role == "tangent_plane" else "the plane"
        parts.append(f"{what} {plane_equation_text(item.geometry)}")
    for item in items.values():
        if item.kind == "sphere":
            centre, r = item.geometry[:3], float(item.geometry[3])
            parts.append(f"a sphere of radius {_number(r)} centred at {_coordinates(centre)}")
        elif item.kind in ("camera", "screen") and item.label:
            if item.kind == "camera":
                parts.append(f"the {item.label} at {_coordinates(item.geometry)}")
            else:
                parts.append(f"its {item.label}")
    points = []
    for item in items.values():
        if item.kind != "point" or not item.label:
            continue
        text = f"{item.label} at {_coordinates(item.geometry)}"
        if item.marker == "cube":
            text += " (a cube)"
        if len(planes) == 1 and planes[0].role == "plane":
            text += ", " + _where_from_plane(item.geometry, planes[0].geometry)
        points.append(text)
    if points:
        parts.append(("the point " if len(points) == 1 else "the points ") + "; ".join(points))
    labelled: dict[str, list[str]] = {}
    for item in items.values():
        if item.kind in _PLURALS and item.label:
            names = labelled.setdefault(item.kind, [])
            if item.label not in names:
                names.append(item.label)
    for kind, labels in labelled.items():
        if len(labels) == 1:
            parts.append(f"the {kind} {labels[0]}")
        else:
            parts.append(f"the {_PLURALS[kind]} {', '.join(labels[:-1])} and {labels[-1]}")
    named_points = [(f"the {item.label}" if item.kind == "camera" else item.label, item.geometry)
                    for item in items.values() if item.kind in ("point", "camera") and item.label]
    unlabelled: Counter[str] = Counter()
    for name, item in items.items():
        if item.label or item.kind in ("plane", "sphere"):
            continue
        first_word = name.split(" ")[0]
        if first_word in _UNLABELLED_WORDS:
            unlabelled[_UNLABELLED_WORDS[first_word]] += 1
        elif item.kind in ("segment", "ray"):
            unlabelled[_line_through(item, named_points)] += 1
        else:
            unlabelled[re.sub(r"\s+\d+$", "", name)] += 1
    for words, count in unlabelled.items():
        if "{count}" in words:
            parts.append(words.format(count=count))
        elif count == 1:
            parts.append(words)
        elif words.startswith(("a ray ", "a line ")):
            kind, _, rest = words[2:].partition(" ")
            parts.append(f"{count} {kind}s {rest}")
        else:
            parts.append(f"{count} × {words}")
    return "3D figure: " + "; ".join(parts) + "."


def new_figure(scale: float, view_direction: ArrayLike | None = None) -> CourseFigure:
    """An empty :class:`CourseFigure` for a scene of size ``scale``."""
    scale_value = validate.positive(scale, "scale", " (the size of the figure's scene)")
    return CourseFigure(scale_value, view_direction)


# --------------------------------------------------------------------------------------
# Small geometric helpers for drawing (the lecture's geometry lives in course.numeric)
# --------------------------------------------------------------------------------------


def unit_vector(vector: ArrayLike) -> NDArray[np.float64]:
    """vector/|vector| for a vector already known to be non-zero (drawing helpers)."""
    array = np.asarray(vector, dtype=float)
    return array / np.linalg.norm(array)


def one_point(X: ArrayLike, name: str) -> NDArray[np.float64]:
    """X checked as one point (x, y, z) (see :func:`course.validate.point`)."""
    return validate.point(X, name)


def many_points(X: ArrayLike, name: str) -> NDArray[np.float64]:
    """X checked as one point or (N, 3) points, N ≥ 1, always as (N, 3) rows."""
    return validate.points(X, name).values


def one_direction(v: ArrayLike, name: str) -> NDArray[np.float64]:
    """v checked as one non-zero direction, returned as the unit v̂."""
    return validate.direction(v, name)


def in_plane_axes(unit_normal: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Two unit vectors e₁, e₂ spanning the plane, with e₁ × e₂ = n̂: the frame for a normal.

    The one frame-for-normal of the workbook: plane patches, screens and the moving
    plane of :mod:`course.interactive` all use it.

    e₁ is the world axis least aligned with n̂, made perpendicular to it, so that the
    patch of z = 0 has its edges along x and y.
    """
    axis = np.eye(3)[int(np.argmin(np.abs(unit_normal)))]
    e1 = unit_vector(axis - (axis @ unit_normal) * unit_normal)
    e2 = np.cross(unit_normal, e1)
    return e1, e2


def extent(points: NDArray[np.float64]) -> float:
    """The diagonal of the bounding box of ``points``."""
    return float(np.linalg.norm(np.ptp(points, axis=0)))


def scene_size(points: NDArray[np.float64]) -> float:
    """A size for the scene: its bounding box diagonal, or the distance from the origin."""
    diagonal = extent(points)
    if diagonal > 0:
        return diagonal
    return max(float(np.max(np.abs(points))), 1.0)


def oblique_view(plane_normal: NDArray[np.float64],
                  elevation_degrees: float = 25.0) -> NDArray[np.float64]:
    """A view direction that sees the plane from ``elevation_degrees`` above it.

    Seen from 25° a plane is clearly a plane (not a line, not a flat backdrop), and a
    perpendicular ray stands up from it almost at full length. The azimuth is that of
    :attr:`Style.view_direction`, on the side of the plane it looks from.
    """
    preferred = unit_vector(STYLE.view_direction)
    cosine = float(preferred @ plane_normal)
    side = 1.0 if cosine >= 0 else -1.0
    along_plane = preferred - cosine * plane_normal
    if np.linalg.norm(along_plane) < 1e-6:
        along_plane, _ = in_plane_axes(plane_normal)
    along_plane = unit_vector(along_plane)
    elevation = np.radians(elevation_degrees)
    return np.cos(elevation) * along_plane + side * np.sin(elevation) * plane_normal


def side_view(looking: NDArray[np.float64],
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
    up = unit_vector(up_hint - (up_hint @ looking) * looking)
    side = np.cross(looking, up)
    return unit_vector(side - 0.9 * looking + 0.3 * up), up


#: The most dashes one dashed segment is drawn with: beyond it dashes are longer.
#: (Without a bound a long segment in a tiny figure asked for ~10¹³ dashes.)
MAX_DASHES = 200


def dash_count(length: float, dash: float) -> int:
    """How many dashes of about ``dash`` long (with equal gaps) fit a segment: 1 … MAX_DASHES."""
    if not (np.isfinite(length) and np.isfinite(dash)) or dash <= 0:
        return 1
    return int(min(max(np.floor(length / (2.0 * dash)), 1), MAX_DASHES))


def dash_points(A: NDArray[np.float64], B: NDArray[np.float64], count: int) -> NDArray[np.float64]:
    """The 2·count end points of ``count`` equal dashes from A towards B (starts, then ends).

    The one way the workbook draws a dash: OpenGL 2 dropped line stipples, so a dashed
    line is many short lines. Moving a dashed segment overwrites these points in place.
    """
    starts = np.arange(count) / count
    ends = starts + 0.5 / count
    return np.concatenate([A + starts[:, None] * (B - A), A + ends[:, None] * (B - A)])


def dashed_line(A: NDArray[np.float64], B: NDArray[np.float64], dash: float,
                count: int | None = None) -> pv.PolyData:
    """The segment AB as dashes of about ``dash`` long with equal gaps, starting at A.

    At most :data:`MAX_DASHES` dashes; ``count`` fixes their number instead.
    """
    if count is None:
        count = dash_count(float(np.linalg.norm(B - A)), dash)
    points = dash_points(A, B, count)
    lines = np.column_stack([np.full(count, 2), np.arange(count), np.arange(count) + count])
    return pv.PolyData(points, lines=lines.ravel())


def polyline(points: NDArray[np.float64]) -> pv.PolyData:
    """The points joined in order as one line."""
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
    size_value = validate.positive(size, "size", " (the side of the plane patch)")
    anchor = np.zeros(3) if center is None else one_point(center, "center")
    middle = numeric.project_point_onto_plane(anchor, plane)
    e1, e2 = in_plane_axes(plane.unit_normal)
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
    item = figure.record(name, SceneItem("plane", role, label, patch.points.copy(), patch, "surface"))
    if label:
        figure.add_label(patch.points[2], label, side="upper right")
    return item


def add_point(figure: CourseFigure, X: ArrayLike, label: str | None = None,
              color: str | None = None, *, role: str = "P", name: str | None = None,
              side: str = "upper right", radius: float | None = None,
              away_from: ArrayLike | None = None, marker: str = "sphere") -> SceneItem:
    """Draw the point X as a sphere (or cube) glyph with a label.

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
    marker : str
        ``"sphere"`` (the default) or ``"cube"``: the other end of a segment (Q, Q₁) is
        a cube, so that Q₁ and P₁, drawn in one colour, still differ (also in the
        colour legend of an exported figure).
    """
    position = one_point(X, name or label or "X")
    glyph_radius = (figure.point_radius if radius is None
                    else validate.positive(radius, "radius", " (of the point's glyph)"))
    if marker not in POINT_MARKERS:
        raise ValueError(f"marker must be one of {', '.join(POINT_MARKERS)}, not {marker!r}")
    if marker == "cube":
        # A cube whose volume is about the sphere's, so that neither looks bigger.
        edge = 1.6 * glyph_radius
        glyph = pv.Cube(center=position, x_length=edge, y_length=edge, z_length=edge)
    else:
        glyph = pv.Sphere(radius=glyph_radius, center=position, theta_resolution=24,
                          phi_resolution=16)
    colour = color or PALETTE[role]
    if role == "unseen":
        # A coarse cage: a wire frame as fine as the solid glyph's mesh packs its front
        # and back lines closer than a pixel, and a browser's vtk.js (no multisampling)
        # draws that as grey speckles instead of a hollow ball.
        cage = (pv.Sphere(radius=glyph_radius, center=position, theta_resolution=8,
                          phi_resolution=6) if marker == "sphere" else glyph)
        figure.add_mesh(cage, color=colour, style="wireframe", line_width=1.5)
    else:
        figure.add_mesh(glyph, color=colour, smooth_shading=marker == "sphere", specular=0.3)
    key = name or label
    if key is None:
        raise ValueError("a point needs a label or a name")
    item = figure.record(key, SceneItem("point", role, label, position, glyph, marker))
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
    origin = one_point(start, "start")
    along = validate.point(direction, "direction", what="a direction")
    unit = one_direction(along, "direction")
    arrow_length = (validate.positive(float(np.linalg.norm(along)), "|direction|") if length is None
                    else validate.positive(length, "length", " (of the arrow)"))
    # Short arrows get thinner too, so that their heads stay in proportion.
    thickness = min(figure.point_radius, 0.12 * arrow_length)
    if radius is not None:
        thickness = min(thickness, validate.positive(radius, "radius", " (of the arrow)"))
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
    item = figure.record(key, SceneItem("arrow", role, label, np.array([origin, tip]), mesh, "arrow"))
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
    label_at = validate.fraction(label_at, "label_at")  # a fraction of the segment AB
    label_gap = validate.non_negative(label_gap, "label_gap", " (a distance)")
    validate.instance(dashed, (bool, np.bool_), "dashed", "True or False")
    if line_width is not None:
        line_width = validate.positive(line_width, "line_width", " (in pixels)")
    start = one_point(A, "A")
    end = one_point(B, "B")
    if dashed:
        mesh = dashed_line(start, end, 0.02 * figure.scene_scale)
    else:
        mesh = pv.Line(start, end)
    figure.add_mesh(mesh, color=color or PALETTE[role],
                    line_width=STYLE.line_width if line_width is None else line_width)
    key = name or label
    if key is None:
        raise ValueError("a segment needs a label or a name")
    item = figure.record(key, SceneItem("segment", role, label, np.array([start, end]), mesh, "line"))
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
    start = one_point(origin, "origin")
    unit = one_direction(direction, "direction")
    ray_length = validate.positive(length, "length", " (of the ray)")
    validate.instance(head, (bool, np.bool_), "head", "True or False")
    if line_width is not None:
        line_width = validate.positive(line_width, "line_width", " (in pixels)")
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
    item = figure.record(key, SceneItem("ray", role, label, np.array([start, end]), line, "line"))
    if label:
        figure.add_label(end, label, side=side or "upper right", gap=figure.point_radius,
                         away_from=-unit if side is None else None)
    return item


def screen_rectangle(camera: NDArray[np.float64], screen: numeric.Plane,
                      targets: NDArray[np.float64] | None, scale: float) -> NDArray[np.float64]:
    """Corners of a 4:3 screen rectangle centred at the camera's foot, holding ``targets``."""
    centre = numeric.project_point_onto_plane(camera, screen)
    e1, e2 = in_plane_axes(screen.unit_normal)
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


def screen_of_size(camera: NDArray[np.float64], screen: numeric.Plane,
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
    wanted = one_direction(up_hint, "screen_up")
    in_screen = wanted - (wanted @ normal) * normal
    if np.linalg.norm(in_screen) <= TOL.degenerate:
        raise ValueError("screen_up is perpendicular to the screen: it gives no direction on "
                         "the screen for 'up'; choose an up that lies (partly) in the screen")
    up = unit_vector(in_screen)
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
    position = one_point(camera, "camera")
    numeric.camera_height(position, screen)
    validate.instance(frustum, (bool, np.bool_), "frustum", "True or False")
    target_points = None if targets is None else many_points(targets, "targets")
    if screen_size is None:
        corners = screen_rectangle(position, screen, target_points, figure.scene_scale)
    else:
        corners = screen_of_size(position, screen, screen_size, screen_up)
    rectangle = pv.PolyData(corners, faces=[4, 0, 1, 2, 3])
    figure.add_mesh(rectangle, color=PALETTE.screen, opacity=0.45, show_edges=True,
                    edge_color=PALETTE.screen_edge, line_width=2.0, lighting=False)

    foot = numeric.project_point_onto_plane(position, screen)
    looking = unit_vector(foot - position)
    size = min(3.5 * figure.point_radius, 0.3 * float(np.linalg.norm(foot - position)))
    if glyph_size is not None:
        size = validate.positive(glyph_size, "glyph_size", " (the length of the camera's glyph)")
    pyramid = pv.Cone(center=position + 0.5 * size * looking, direction=-looking, height=size,
                      radius=0.6 * size, resolution=4)
    figure.add_mesh(pyramid, color=PALETTE.camera, smooth_shading=False)
    if frustum:
        for index, corner in enumerate(corners):
            figure.add_mesh(pv.Line(position, corner), color=PALETTE.camera, line_width=1.0,
                            opacity=0.5)
    camera_item = figure.record(name, SceneItem("camera", "camera", label, position, pyramid, "camera"))
    screen_item = figure.record(f"{name} screen" if name != "camera" else "screen",
                                SceneItem("screen", "screen", screen_label, corners, rectangle, "surface"))
    if label:
        figure.add_label(position, label, side="upper left", gap=0.6 * size, away_from=looking)
    if screen_label:
        # At the corner highest in the picture, outwards, where the rays do not go.
        up = figure.view_up if figure.view_up is not None else np.array([0.0, 0.0, 1.0])
        corner = corners[int(np.argmax(corners @ up))]
        figure.add_label(corner, screen_label, gap=0.0, away_from=corners.mean(axis=0) - corner)
    return camera_item, screen_item



# --------------------------------------------------------------------------------------
# Moving primitives: drawn once, moved in place (course.interactive)
# --------------------------------------------------------------------------------------


def overwrite_points(mesh: pv.PolyData, points: NDArray[np.float64]) -> None:
    """Write new coordinates into the mesh's existing point array (same size, in place).

    The array and its buffer on the graphics card stay the same objects; only their
    contents change, which is the cheapest update and the one every view handles.
    """
    mesh.points[:] = points
    mesh.GetPoints().Modified()


class MovingPoint:
    """A small sphere that marks a point; :meth:`move_to` moves it (None hides it).

    Parameters
    ----------
    plotter : pyvista.Plotter
    role : str
        A :class:`~course.figures.style.Palette` entry.
    radius : float
    """

    def __init__(self, plotter: pv.Plotter, role: str, radius: float):
        self.template = pv.Sphere(radius=validate.positive(radius, "radius"),
                                  theta_resolution=16, phi_resolution=16)
        self.mesh = self.template.copy()
        self.actor = plotter.add_mesh(self.mesh, color=PALETTE[role], smooth_shading=True)

    def move_to(self, point: ArrayLike | None) -> None:
        """Put the point at ``point`` (x, y, z); None hides it."""
        if point is None:
            self.actor.SetVisibility(False)
            return
        overwrite_points(self.mesh, self.template.points + np.asarray(point, dtype=float))
        self.actor.SetVisibility(True)


class MovingSegment:
    """A line between two points, solid or dashed (:func:`dash_points`), moved in place.

    ``dashes`` is the fixed number of dashes of a dashed segment (its mesh keeps its size
    while it moves).
    """

    def __init__(self, plotter: pv.Plotter, role: str, width: float = 4.0,
                 dashed: bool = False, dashes: int = 24):
        self.dashes = validate.count(dashes, "dashes", minimum=1, maximum=MAX_DASHES) if dashed else 0
        start, end = np.zeros(3), np.array([1.0, 0.0, 0.0])
        self.mesh = dashed_line(start, end, 0.0, self.dashes) if dashed else pv.Line(start, end)
        self.actor = plotter.add_mesh(self.mesh, color=PALETTE[role], line_width=width)

    def move_to(self, start: ArrayLike | None, end: ArrayLike | None = None) -> None:
        """Run the segment from ``start`` to ``end``; None for either hides it."""
        if start is None or end is None:
            self.actor.SetVisibility(False)
            return
        A, B = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        overwrite_points(self.mesh, dash_points(A, B, self.dashes) if self.dashes
                         else np.array([A, B]))
        self.actor.SetVisibility(True)


class MovingPlanePatch:
    """A square piece of a plane A·x + B·y + C·z + D = 0, turned and centred in place.

    Drawn like :func:`add_plane` (its role's colour, edges in the same colour), on a
    grid, so that the patch stays a plane seen from any side.
    """

    def __init__(self, plotter: pv.Plotter, role: str, size: float, opacity: float = 0.45,
                 edge_role: str | None = None):
        side = validate.positive(size, "size", " (the side of the square)")
        self.template = pv.Plane(center=(0.0, 0.0, 0.0), direction=(0.0, 0.0, 1.0),
                                 i_size=side, j_size=side, i_resolution=8, j_resolution=8)
        self.mesh = self.template.copy()
        self.actor = plotter.add_mesh(self.mesh, color=PALETTE[role], opacity=opacity,
                                      show_edges=True, edge_color=PALETTE[edge_role or role],
                                      lighting=False)

    def move_to(self, plane: numeric.PlaneLike, centre: ArrayLike) -> None:
        """Lay the patch in ``plane``, centred at the projection of ``centre`` onto it."""
        checked = numeric.as_plane(plane)
        e1, e2 = in_plane_axes(checked.unit_normal)
        rotation = np.column_stack([e1, e2, checked.unit_normal])
        middle = numeric.project_point_onto_plane(validate.point(centre, "centre"), checked)
        overwrite_points(self.mesh, self.template.points @ rotation.T + middle)


class MovingLabels:
    """Text labels that follow points; all positions live in one point cloud.

    Labels are given by name; the text shown writes digits as subscripts (P1 → P₁),
    in the figures' label font. ``vertical`` says where the text sits against its
    position: ``"bottom"`` (the default) puts the text above it, ``"top"`` below it, so
    a label placed under a point hangs down, clear of the point's marker.
    """

    def __init__(self, plotter: pv.Plotter, names: list[str], *, vertical: str = "bottom"):
        from vtkmodules.vtkCommonCore import vtkStringArray

        if vertical not in ("bottom", "center", "top"):
            raise ValueError(f"vertical must be 'bottom', 'center' or 'top', not {vertical!r}")

        self.names = list(names)
        self.cloud = pv.PolyData(np.zeros((len(self.names), 3)))
        texts = [with_subscripts(name) if LABEL_FONT else name for name in self.names]
        # Through VTK itself: PyVista accepts only ASCII strings, VTK takes UTF-8.
        label_array = vtkStringArray()
        label_array.SetName("labels")
        for text in texts:
            label_array.InsertNextValue(text)
        self.cloud.GetPointData().AddArray(label_array)
        plotter.add_point_labels(self.cloud, "labels", always_visible=True, show_points=False,
                                 shape=None, font_size=STYLE.font_size, text_color=PALETTE.text, bold=False,
                                 font_file=LABEL_FONT, justification_vertical=vertical)

    def move_to(self, positions: Mapping[str, ArrayLike | None]) -> None:
        """Move each named label to its position; a missing or None one is parked out of view."""
        parked = np.array([1e6, 1e6, 1e6])
        rows = [np.asarray(positions.get(name), dtype=float) if positions.get(name) is not None
                else parked for name in self.names]
        overwrite_points(self.cloud, np.array(rows))
