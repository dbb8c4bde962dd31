"""PyVista scenes of the lecture's planes, rays, cameras and spheres.

Used in notebooks 01–05, 07 and 08. A notebook shows a figure in one line::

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

The package has four rooms, each using only those before it:

* :mod:`course.figures.style`: the palette, the style and the Jupyter backend;
* :mod:`course.figures.labels`: the label layout and default label texts;
* :mod:`course.figures.primitives`: the figure, the ``add_*`` building blocks and the
  moving primitives that :mod:`course.interactive` builds its explorers from;
* :mod:`course.figures.scenes`: one function per figure of the lecture.

Importing it selects the off-screen window where there is no display (see
:mod:`course._display`), sets PyVista's Jupyter backend (:func:`use_backend`) and makes
the workbook's line looks and plot descriptions matplotlib's default
(:func:`use_plot_style`, from :mod:`course.plot_style`); it has no other side effects.

Every figure describes what it shows (:meth:`CourseFigure.describe`, e.g. "3D figure:
the plane z = 2; the points P at (1, 2, 3), 1 above the plane; P₁ at (1, 2, 2), on the
plane; …"): ``show()`` stores the description with the picture, and the course page
(:mod:`course.export`) gives it to screen readers as the image's alternative text.
"""

from __future__ import annotations

from course.figures import labels, primitives, scenes, style
from course.figures.primitives import (CourseFigure, SceneItem, add_arrow, add_camera,
                                       add_plane, add_point, add_ray, add_segment, new_figure,
                                       plane_patch)
from course.figures.scenes import (camera_screen_rays, dot_product_shadow, perspective,
                                   point_onto_plane, ray_sphere, ray_sphere_distance,
                                   segment_onto_plane, sphere, sphere_basis)
from course.figures.style import (BACKEND_VARIABLE, LINE_LOOKS, PALETTE, STYLE, Palette,
                                  Style, describe_plot, line_look, skip_vtk_wasm, use_backend,
                                  use_plot_style)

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
    "ray_sphere_distance",
    "dot_product_shadow",
    "LINE_LOOKS",
    "line_look",
    "describe_plot",
    "use_plot_style",
]

# Every figure.show() uses the backend of COURSE_FIGURES_BACKEND (default "static")
# unless use_backend() chooses another: set explicitly, so that PyVista prints no
# warning with a process id into stored notebook outputs.
use_backend()
# Flat plots too: the colour-blind-safe line looks for lines without a style of their own,
# and each plot's description stored with its picture (course.plot_style).
use_plot_style()
