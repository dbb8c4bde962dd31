"""The look shared by every figure, and where figures are shown.

:data:`PALETTE` (the Okabe–Ito colours, one per role the lecture draws), the flat plots'
line looks (:data:`LINE_LOOKS`, :func:`line_look`, from :mod:`course.plot_style`), :data:`STYLE`
(window size, glyph sizes, fonts, the default view), the label font, and the Jupyter
backend (:func:`use_backend`, chosen by the environment variable
``COURSE_FIGURES_BACKEND`` whose one home is :data:`course._display.BACKEND_VARIABLE`).

The lowest room of :mod:`course.figures`: it needs no other room.
"""

from __future__ import annotations

import os
import sys

from course._display import BACKEND_VARIABLE, select_offscreen_window

# Before VTK loads (pyvista imports it): see course._display.
select_offscreen_window()

import importlib.util  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from pathlib import Path  # noqa: E402

import pyvista as pv  # noqa: E402

# The flat plots' look lives below the figures (course.precision uses it without PyVista).
from course.plot_style import (LINE_LOOKS, OKABE_ITO, LineLook, describe_plot,  # noqa: E402
                               line_look, use_plot_style)

__all__ = ["Palette", "PALETTE", "Style", "STYLE", "LABEL_FONT", "BACKEND_VARIABLE",
           "use_backend", "skip_vtk_wasm", "find_label_font", "OKABE_ITO", "LineLook",
           "LINE_LOOKS", "line_look", "describe_plot", "use_plot_style"]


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
    screen_edge: str = "#B8A800"  # dark yellow: the rim of the screen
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
    unseen_text: str = "#4D4D4D"  # their labels: contrast 8.5:1 on white, 4.8:1 on the sphere (was 1.6:1)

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
        Label size in points. 22: on a slide a figure is shown at about two thirds of its
        size (half the height of a 1280×720 screen), and its labels must still be as large
        as the slide's body text (14 px).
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
    font_size: int = 22
    point_radius: float = 0.02
    line_width: float = 3.0
    plane_opacity: float = 0.35
    sphere_opacity: float = 0.25
    view_direction: tuple[float, float, float] = (1.0, -1.7, 0.9)
    margin: float = 1.12
    label_gap: float = 4.0


PALETTE = Palette()
STYLE = Style()


def find_label_font() -> str | None:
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


LABEL_FONT = find_label_font()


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
    if name is not None and not isinstance(name, str):
        raise TypeError(f"the figure backend is a name such as 'static' or 'trame', not {name!r}")
    chosen = name or os.environ.get(BACKEND_VARIABLE) or "static"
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


