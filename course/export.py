"""Build the course page's files: interactive figures and HTML handouts.

Used in notebook 08 (in the lecture hall) and by ``python -m course.export``.

One command builds everything into a folder::

    .venv/bin/python -m course.export site/

and writes

* ``site/figures/NN_name.html``: the key scene of notebook ``NN_name`` as one
  self-contained HTML file (vtk.js and the scene inlined, no network needed) that
  students open from disk and rotate with the mouse;
* ``site/handouts/NN_name.html``: the notebook with its stored outputs and figures,
  converted by nbconvert, with a copy of MathJax beside it so that the formulas render
  without a network;
* ``site/index.html``: a page linking both for every notebook.

The pages load nothing from the network: no favicon from vtk.js's site, no mermaid or
MathJax from a CDN. The target folder must be new, empty, or one an earlier export
made: a folder with other files in it is refused rather than overwritten.

Which scene is a notebook's key scene: the notebook's metadata can name one of
:data:`SCENES` (``"course": {"key_scene": "ray_sphere"}``); otherwise the first
scene whose words all occur in the notebook's file name is taken
(``03_perspective_projection`` → ``perspective``). A notebook without a key scene
gets a handout only.

The handouts show the outputs stored in the notebooks, which the tests keep equal
to a fresh run; they are not executed again here.
"""

from __future__ import annotations

import argparse
import html
import json
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from course._display import select_offscreen_window  # noqa: E402

select_offscreen_window()

__all__ = ["KeyScene", "SCENES", "SITE_MARKER", "key_scene_for", "figure_legend",
           "export_scene", "export_handout", "build_site", "main"]

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class KeyScene:
    """A scene worth rotating, built with the lecture's example numbers.

    Attributes
    ----------
    words : tuple of str
        A notebook whose file name contains all of them has this key scene.
    title : str
        The page title of the exported figure.
    build : callable
        Returns the pyvista Plotter of the scene.
    """

    words: tuple[str, ...]
    title: str
    build: Callable[[], object]


def _point_onto_plane():
    from course import figures

    return figures.point_onto_plane([1.0, 2.0, 3.0], (1.0, 1.0, 2.0, -2.0))


def _segment_onto_plane():
    from course import figures

    return figures.segment_onto_plane([1.0, 0.5, 2.0], [1.0, 1.0, 1.0], 2.0, (0.0, 0.0, 1.0, 0.0))


def _perspective():
    from course import figures

    return figures.perspective([0.5, 0.0, -2.0], [1.0, 0.5, -1.0], 2.0, [0.0, 0.0, 4.0],
                               (0.0, 0.0, 1.0, 0.0))


def _sphere_basis():
    from course import figures

    return figures.sphere_basis([0.0, 0.0, 0.0], 1.0, 0.9, 0.6)


def _ray_sphere():
    from course import figures

    return figures.ray_sphere([0.0, -5.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], 1.5)


def _primary_rays():
    import numpy as np

    from course import figures
    from course import raytrace as rt

    # As notebook 07 draws it: one ray per pixel of a 5 × 3 screen into the lecture scene.
    scene = rt.lecture_scene()
    frame = rt.screen_frame(scene.camera, 5, 3)
    pixels = rt.pixel_centres(scene.camera, 5, 3).reshape(-1, 3)
    return figures.camera_screen_rays(
        np.array(scene.camera.E), scene.camera.screen, pixels,
        spheres=[(sphere.centre, sphere.r) for sphere in scene.spheres],
        planes=[surface.plane for surface in scene.planes],
        screen_size=(frame.width, frame.height), screen_up=frame.up, miss_length=9.0)


def _explorer_scene():
    from course import interactive
    from course.figures import PALETTE

    plotter = interactive.explore_ray_sphere(backend="static").plotter
    # An explorer's moving parts record no roles: its legend is written out here.
    plotter._course_legend = [(PALETTE.sphere, "sphere"), (PALETTE.camera, "eye E"),
                             (PALETTE.ray, "ray v̂"), (PALETTE.P, "P1, the hit the eye sees"),
                             (PALETTE.unseen, "P2, the exit (not visible)")]
    return plotter


#: The key scenes by name, in the order file names are matched against them.
SCENES: dict[str, KeyScene] = {
    "point_onto_plane": KeyScene(("point", "plane"), "A point projected onto a plane",
                                 _point_onto_plane),
    "segment_onto_plane": KeyScene(("segment",), "A segment projected onto a plane",
                                   _segment_onto_plane),
    "perspective": KeyScene(("perspective",), "Perspective: a segment seen from a camera",
                            _perspective),
    "sphere_basis": KeyScene(("spher",), "The sphere and its basis û_r, û_θ, û_φ",
                             _sphere_basis),
    "ray_sphere": KeyScene(("ray", "sphere"), "A ray meets a sphere", _ray_sphere),
    "ray_tracing": KeyScene(("ray", "tracing"), "One primary ray per pixel", _primary_rays),
    "lecture_hall": KeyScene(("lecture", "hall"), "A ray aimed at a sphere (explorer)",
                             _explorer_scene),
}


def key_scene_for(notebook_path: Path, metadata: dict | None = None) -> str | None:
    """The name in :data:`SCENES` of a notebook's key scene, or None.

    Examples
    --------
    >>> key_scene_for(Path("03_perspective_projection.ipynb"))
    'perspective'
    >>> key_scene_for(Path("05_ray_meets_sphere.ipynb"))
    'ray_sphere'
    >>> key_scene_for(Path("00_welcome.ipynb")) is None
    True
    >>> key_scene_for(Path("00_welcome.ipynb"), {"course": {"key_scene": "sphere_basis"}})
    'sphere_basis'
    """
    notebook_path = Path(notebook_path)  # a str names a notebook as well as a Path
    named = ((metadata or {}).get("course") or {}).get("key_scene")
    if named is not None:
        if named not in SCENES:
            raise ValueError(f"{notebook_path.name}: key_scene {named!r} is not one of "
                             f"{', '.join(SCENES)}")
        return named
    stem = notebook_path.stem.lower()
    # The most specific match wins: "ray" + "sphere" before "spher".
    matches = [name for name, scene in SCENES.items() if all(w in stem for w in scene.words)]
    if not matches:
        return None
    return max(matches, key=lambda name: sum(len(w) for w in SCENES[name].words))


#: The favicon URL template in trame-pyvista's inlined vtk.js viewer.
_VTK_JS_FAVICON = re.compile(r"`https://kitware\.github\.io/vtk-js/icon/favicon-[^`]*`")

#: nbconvert's template loads mermaid (diagrams in markdown) from a CDN in a module
#: script; the notebooks have no diagrams, and the handouts load nothing from the network.
_MERMAID_SCRIPT = re.compile(r"<script type=\"module\">(?:(?!</script>).)*?mermaid(?:(?!</script>).)*?</script>",
                             re.DOTALL)


def figure_legend(plotter) -> list[tuple[str, str]]:
    """(colour, what it is) for each colour a figure draws in, in the order drawn.

    A :class:`course.figures.CourseFigure` records what it shows (``figure.items``):
    one entry per colour of the palette, naming the items drawn in it by their labels
    (P₁, Q₁, t) or, where they have none, their names without a running number (sphere,
    ray P). Another plotter may carry its own list as ``plotter._course_legend`` (PyVista
    allows new attributes on a plotter only when they are private).

    Examples
    --------
    >>> from course import figures
    >>> figure = figures.point_onto_plane([4.0, 5.0, 6.0], (1, 2, 2, -6))
    >>> figure_legend(figure)[-1] == (figures.PALETTE.projected, "P₁")
    True
    >>> figure.close()
    """
    from course.figures import PALETTE

    if getattr(plotter, "_course_legend", None) is not None:
        return list(plotter._course_legend)
    texts: dict[str, list[str]] = {}
    for name, item in getattr(plotter, "items", {}).items():
        text = item.label or re.sub(r"\s+\d+$", "", name)
        # Roles that share a colour (the segment PQ and P) share an entry.
        names = texts.setdefault(PALETTE[item.role], [])
        if text not in names:
            names.append(text)
    return [(colour, ", ".join(names)) for colour, names in texts.items()]


def _legend_script(entries: list[tuple[str, str]]) -> str:
    """A script that adds the colour legend to the page after the viewer has loaded."""
    rows = "".join(
        f"<div><span style='display:inline-block;width:0.9em;height:0.9em;margin-right:0.4em;"
        f"vertical-align:-0.1em;border:1px solid #555;background:{html.escape(colour)}'>"
        f"</span>{html.escape(text)}</div>"
        for colour, text in entries)
    markup = json.dumps(f"<b>Colours</b>{rows}", ensure_ascii=False)
    return (
        "<script>window.addEventListener('load', () => setTimeout(() => {"
        "const legend = document.createElement('div');"
        "legend.className = 'course-legend';"
        "legend.style.cssText = 'position:fixed;bottom:8px;left:12px;z-index:1000;"
        "font:15px/1.4 sans-serif;background:rgba(255,255,255,0.85);padding:6px 10px;"
        "border-radius:4px;pointer-events:none';"
        f"legend.innerHTML = {markup};"
        "document.body.appendChild(legend);"
        "}, 0));</script>"
    )


def export_scene(plotter, path: Path, title: str) -> Path:
    """Write the plotter's scene as one self-contained vtk.js HTML file.

    The labels of a figure are drawn by VTK on the picture, not in the scene, and vtk.js
    drops them, so the exported file carries the title as its page title and a line of
    text, and a colour legend (:func:`figure_legend`): which colour is P, P₁, the
    camera, the plane, ….
    """
    from course.interactive import skip_vtk_wasm

    skip_vtk_wasm()
    plotter.render()
    page = plotter.trame.export_html(filename=None).read()
    # vtk.js adds favicon links to its project's site when it loads: requests that fail
    # offline and show as console errors. An empty data: icon loads nothing.
    page, icons = _VTK_JS_FAVICON.subn('"data:,"', page)
    if icons == 0 and "favicon" in page:
        raise RuntimeError("the vtk.js viewer's favicon code changed: update _VTK_JS_FAVICON "
                           "so that the exported figure loads nothing from the network")
    page = re.sub(r"<title>.*?</title>", f"<title>{html.escape(title)}</title>", page, count=1)
    # The viewer empties the page's body when it loads, so the caption is added after.
    text = json.dumps(f"{title}: drag to rotate, scroll to zoom")
    caption = (
        "<script>window.addEventListener('load', () => setTimeout(() => {"
        "const caption = document.createElement('div');"
        "caption.className = 'course-caption';"
        "caption.style.cssText = 'position:fixed;top:8px;left:12px;z-index:1000;"
        "font:16px sans-serif;pointer-events:none';"
        f"caption.textContent = {text};"
        "document.body.appendChild(caption);"
        "}, 0));</script>"
    )
    legend = _legend_script(figure_legend(plotter))
    page = page.replace("</body>", caption + legend + "</body>", 1)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(page, encoding="utf-8")
    return path


#: MathJax 3 (TeX to SVG, every extension and the fonts in one file), shipped with the
#: workbook so that the handouts' formulas render without a network.
MATHJAX = ROOT / "course" / "vendor" / "mathjax" / "tex-svg-full.js"

# MathJax 3 reads its configuration from window.MathJax before it loads. Notebooks write
# $…$ and $$…$$ and number equations with \tag.
_MATHJAX_CONFIG = r"""<script>
window.MathJax = {
  tex: {inlineMath: [["$", "$"], ["\\(", "\\)"]], displayMath: [["$$", "$$"], ["\\[", "\\]"]],
        processEscapes: true, processEnvironments: true, tags: "ams"},
  svg: {fontCache: "global"}
};
</script>
"""


def export_handout(notebook_path: Path, path: Path) -> Path:
    """Convert a notebook with its stored outputs to a standalone HTML page.

    The page loads nothing from the internet: MathJax is copied next to it
    (``mathjax/tex-svg-full.js``), and require.js, which only widgets with stored
    state would need, is left out.
    """
    import shutil

    import nbformat
    from nbconvert import HTMLExporter

    notebook = nbformat.read(notebook_path, as_version=4)
    mathjax_url = "mathjax/" + MATHJAX.name
    exporter = HTMLExporter(template_name="lab", mathjax_url=mathjax_url)
    body, _ = exporter.from_notebook_node(notebook)
    body = body.replace(f'<script src="{exporter.require_js_url}"></script>', "")
    body, _ = _MERMAID_SCRIPT.subn("", body)
    # The template's own configuration block is written for MathJax 2 and does nothing
    # under MathJax 3; the configuration that MathJax 3 reads goes before the script.
    body = body.replace(f'<script src="{mathjax_url}">', _MATHJAX_CONFIG + f'<script src="{mathjax_url}">', 1)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(body, encoding="utf-8")
    (path.parent / "mathjax").mkdir(exist_ok=True)
    shutil.copyfile(MATHJAX, path.parent / "mathjax" / MATHJAX.name)
    return path


def _index_page(rows: list[tuple[str, str | None, str]]) -> str:
    items = []
    for stem, figure, handout in rows:
        links = [f"<a href='{html.escape(handout)}'>handout</a>"]
        if figure:
            links.append(f"<a href='{html.escape(figure)}'>interactive figure</a>")
        items.append(f"<li><b>{html.escape(stem)}</b>: {' · '.join(links)}</li>")
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'>"
            "<title>Primitives and projections in 3D</title></head><body>"
            "<h1>Primitives and projections in 3D</h1>"
            "<p>Handouts of the notebooks and their key scenes; the figures open from "
            "disk without a network: drag to rotate, scroll to zoom.</p>"
            f"<ul>{''.join(items)}</ul></body></html>")


def _default_notebooks_dir() -> Path:
    """The checkout's notebooks; for an installed package, ./notebooks (it ships none)."""
    checkout = ROOT / "notebooks"
    return checkout if checkout.is_dir() else Path.cwd() / "notebooks"


#: The file by which ``build_site`` knows a folder as its own, to write into again.
SITE_MARKER = ".course-export"


def _claim_folder(out_dir: Path) -> None:
    """Refuse a non-empty folder that the export did not create; mark a new one as ours."""
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"{out_dir} is a file, not a folder for the course page")
    if out_dir.is_dir() and any(out_dir.iterdir()) and not (out_dir / SITE_MARKER).is_file():
        raise ValueError(
            f"{out_dir} is not empty and was not made by python -m course.export: writing the "
            "course page there would replace files such as index.html. Choose a new or empty "
            "folder.")
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / SITE_MARKER).write_text(
        "Made by python -m course.export, which may write into this folder again.\n",
        encoding="utf-8")


def build_site(out_dir: Path, notebooks_dir: Path | None = None, *,
               figures: bool = True, handouts: bool = True, log=print) -> list[Path]:
    """Export every notebook of ``notebooks_dir`` (not its sub-folders) into ``out_dir``.

    ``out_dir`` must be new, empty, or made by an earlier export (it holds the file
    :data:`SITE_MARKER`): a folder with other files is refused, so that nobody's
    ``index.html`` is replaced. ``notebooks_dir`` defaults to the checkout's
    ``notebooks/`` (``./notebooks`` for an installed package, which ships none).

    Returns
    -------
    list of Path
        Every file written, the index last.

    Raises
    ------
    ValueError
        No notebooks in ``notebooks_dir``, or ``out_dir`` is not the export's to write.
    """
    import nbformat

    out_dir = Path(out_dir)
    notebooks_dir = Path(notebooks_dir) if notebooks_dir is not None else _default_notebooks_dir()
    notebooks = sorted(p for p in notebooks_dir.glob("*.ipynb"))
    if not notebooks:
        raise ValueError(f"no notebooks (*.ipynb) in {notebooks_dir}: run this in the workbook's "
                         "folder, or name the folder of the notebooks with --notebooks")
    _claim_folder(out_dir)
    written: list[Path] = []
    rows = []
    for notebook_path in notebooks:
        stem = notebook_path.stem
        figure_link = None
        if figures:
            metadata = nbformat.read(notebook_path, as_version=4).metadata
            name = key_scene_for(notebook_path, metadata)
            if name is not None:
                scene = SCENES[name]
                plotter = scene.build()
                target = out_dir / "figures" / f"{stem}.html"
                written.append(export_scene(plotter, target, scene.title))
                plotter.close()
                figure_link = f"figures/{stem}.html"
                log(f"figure   {target}  ({name})")
        if handouts:
            target = out_dir / "handouts" / f"{stem}.html"
            written.append(export_handout(notebook_path, target))
            log(f"handout  {target}")
        rows.append((stem, figure_link, f"handouts/{stem}.html"))
    index = out_dir / "index.html"
    index.write_text(_index_page(rows), encoding="utf-8")
    written.append(index)
    log(f"index    {index}")
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m course.export",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path, help="folder to write into, e.g. site/")
    parser.add_argument("--notebooks", type=Path, default=None,
                        help="folder of the notebooks (default: the workbook's notebooks/)")
    parser.add_argument("--no-figures", action="store_true", help="handouts only")
    parser.add_argument("--no-handouts", action="store_true", help="figures only")
    args = parser.parse_args(argv)
    try:
        build_site(args.out_dir, args.notebooks, figures=not args.no_figures,
                   handouts=not args.no_handouts)
    except ValueError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
