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

from course import atomic
from course.cli import OneLineParser
from course._display import select_offscreen_window  # noqa: E402

select_offscreen_window()

__all__ = ["KeyScene", "SCENES", "SITE_MARKER", "key_scene_for", "figure_legend",
           "LegendEntry", "legend_entries", "figure_description", "notebook_title",
           "image_descriptions", "dead_links", "export_scene", "export_handout",
           "build_site", "main", "HANDOUT_STYLE"]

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

    explorer = interactive.explore_ray_sphere(backend="static")
    plotter = explorer.plotter
    # An explorer's moving parts record no roles: its legend and description are
    # written out here. The sphere's swatch is as see-through as the sphere is drawn.
    opacities = [float(actor.prop.opacity) for actor in plotter.actors.values()
                 if hasattr(actor, "prop") and hasattr(actor.prop, "color")
                 and actor.prop.color.hex_rgb.upper() == PALETTE.sphere.upper()]
    sphere_swatch = _as_rendered(PALETTE.sphere, min(opacities, default=1.0), closed=True)
    plotter._course_legend = [(sphere_swatch, "sphere", "surface"),
                              (PALETTE.camera, "eye E", "sphere"),
                              (PALETTE.ray, "ray v̂", "line"),
                              (PALETTE.P, "P1, the hit the eye sees", "sphere"),
                              (PALETTE.unseen, "P2, the exit (not visible)", "ring")]
    plotter._course_description = (
        "3D figure: a ray from the eye E aimed at a sphere, as the lecture-hall explorer "
        "starts; the ray meets the sphere at P1, the hit the eye sees, and leaves it at P2, "
        "which the eye does not see.")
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


def key_scene_for(notebook_path: Path | str, metadata: dict | None = None) -> str | None:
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
    if isinstance(notebook_path, str):
        notebook_path = Path(notebook_path)
    if not isinstance(notebook_path, Path):
        raise TypeError(f"notebook_path must be a path to a notebook (.ipynb), not "
                        f"{type(notebook_path).__name__}")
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


@dataclass(frozen=True)
class LegendEntry:
    """One row of an exported figure's legend.

    Attributes
    ----------
    colour : str
        ``#RRGGBB`` as the thing looks on screen: a see-through sphere or plane is
        drawn pale, and so is its swatch (its colour mixed with the white background
        by its opacity).
    text : str
        What it is: the labels (P₁, t) or, for unlabelled things, their names (sphere).
    marker : str
        The swatch's shape: ``"sphere"`` (a disc), ``"cube"`` (a square), ``"line"``,
        ``"surface"`` (a square patch), ``"arrow"``, ``"camera"``, ``"ring"`` (a point
        drawn hollow: one the eye does not see).
    """

    colour: str
    text: str
    marker: str = "surface"


def _opacity_of(plotter, mesh) -> float:
    """The opacity the plotter draws ``mesh`` with (1 when it is not found).

    PyVista draws a copy of a mesh (with normals for smooth shading), so the actor is
    found by the copy's bounds and size.
    """
    import numpy as np

    for actor in getattr(plotter, "actors", {}).values():
        dataset = getattr(getattr(actor, "mapper", None), "dataset", None)
        if (dataset is not None and dataset.n_cells == mesh.n_cells
                and np.allclose(dataset.bounds, mesh.bounds)):
            return float(actor.prop.opacity)
    return 1.0


def _as_rendered(colour: str, opacity: float, closed: bool) -> str:
    """How a see-through surface of ``colour`` looks over the white background, #RRGGBB.

    A closed surface (a sphere) is seen through twice, front and back, and shaded
    (about 0.85 of its colour where the light falls obliquely); a flat patch is unlit and
    seen once. Measured on the exported 05 figure: the sphere renders about #A9C4D2, this
    gives #AFD2E6 for it, where its palette colour #56B4E9 would be far more saturated.
    """
    from matplotlib.colors import to_rgb

    layers = 2 if closed else 1
    shade = 0.85 if closed else 1.0
    seen = 1.0 - (1.0 - opacity) ** layers
    mixed = [seen * shade * channel + (1.0 - seen) for channel in to_rgb(colour)]
    return "#" + "".join(f"{round(255 * min(max(channel, 0.0), 1.0)):02X}" for channel in mixed)


#: Legend texts for unlabelled items, by name (without a running number).
_LEGEND_NAMES = {"hidden": "the ray inside the sphere (hidden)",
                 "behind": "the ray's line behind the eye",
                 "pixel": "pixel centres", "hit": "hits"}


def legend_entries(plotter) -> list[LegendEntry]:
    """The legend of a figure: one entry per colour and shape it draws, in the order drawn.

    A :class:`course.figures.CourseFigure` records what it shows (``figure.items``):
    items of one colour and one shape share an entry, named by their labels (t, P₁) or,
    where they have none, by their names without a running number (sphere, ray P). P₁
    (a blue ball) and Q₁ (a blue cube) get an entry each. Another plotter may carry its
    own list as ``plotter._course_legend`` of (colour, text) or (colour, text, marker).
    """
    from course.figures import PALETTE

    if getattr(plotter, "_course_legend", None) is not None:
        return [LegendEntry(*entry) for entry in plotter._course_legend]
    texts: dict[tuple[str, str], list[str]] = {}
    for name, item in getattr(plotter, "items", {}).items():
        unnumbered = re.sub(r"\s+\d+$", "", name)
        text = item.label or _LEGEND_NAMES.get(unnumbered, unnumbered)
        colour = PALETTE[item.role]
        marker = item.marker
        if item.kind == "point" and item.role == "unseen":
            marker = "ring"  # drawn hollow
        if item.kind in ("sphere", "plane", "screen"):
            colour = _as_rendered(colour, _opacity_of(plotter, item.mesh),
                                  closed=item.kind == "sphere")
        names = texts.setdefault((colour, marker), [])
        if text not in names:
            names.append(text)
    return [LegendEntry(colour, ", ".join(names), marker)
            for (colour, marker), names in texts.items()]


def figure_legend(plotter) -> list[tuple[str, str]]:
    """(colour, what it is) for each entry of :func:`legend_entries`, in the order drawn.

    Examples
    --------
    >>> from course import figures
    >>> figure = figures.point_onto_plane([4.0, 5.0, 6.0], (1, 2, 2, -6))
    >>> figure_legend(figure)[-1] == (figures.PALETTE.projected, "P₁")
    True
    >>> figure.close()
    """
    return [(entry.colour, entry.text) for entry in legend_entries(plotter)]


def figure_description(plotter) -> str:
    """What a figure shows, in words (its alternative text for screen readers).

    A :class:`course.figures.CourseFigure` describes itself from its items
    (:meth:`~course.figures.CourseFigure.describe`); another plotter may carry its own
    text as ``plotter._course_description``.
    """
    own = getattr(plotter, "_course_description", None)
    if own:
        return own
    describe = getattr(plotter, "describe", None)
    if callable(describe):
        return describe()
    return "; ".join(entry.text for entry in legend_entries(plotter))


#: How a legend swatch is drawn for each marker (CSS after the colour).
_SWATCH_SHAPES = {
    "sphere": "border-radius:50%",
    "cube": "border-radius:0",
    "line": "height:0.25em;vertical-align:0.2em",
    "arrow": "height:0.25em;vertical-align:0.2em;clip-path:polygon(0 0,75% 0,100% 50%,75% 100%,0 100%)",
    "camera": "clip-path:polygon(0 50%,100% 0,100% 100%)",
    "surface": "",
    "ring": "box-sizing:border-box;border-radius:50%;background:#FFFFFF !important;"
            "border:2px solid {colour}",
}


def _legend_script(entries: list[LegendEntry], description: str) -> str:
    """A script that adds the colour legend and the description after the viewer loads.

    The description goes on the viewer's canvas (``role="img"`` with an ``aria-label``)
    and, for screen readers, in the legend as text that is not shown.
    """
    rows = "".join(
        f"<div><span aria-hidden='true' style='display:inline-block;width:0.9em;height:0.9em;"
        f"margin-right:0.4em;vertical-align:-0.1em;border:1px solid #555;"
        f"background:{html.escape(entry.colour)};"
        f"{_SWATCH_SHAPES.get(entry.marker, '').format(colour=html.escape(entry.colour))}'>"
        f"</span>{html.escape(entry.text)}</div>"
        for entry in entries)
    hidden = ("position:absolute;width:1px;height:1px;overflow:hidden;clip:rect(0 0 0 0);"
              "white-space:nowrap")
    markup = json.dumps(f"<b>Legend</b>{rows}<p class='course-description' style='{hidden}'>"
                        f"{html.escape(description)}</p>", ensure_ascii=False)
    label = json.dumps(description, ensure_ascii=False)
    return (
        "<script>window.addEventListener('load', () => setTimeout(() => {"
        "const legend = document.createElement('div');"
        "legend.className = 'course-legend';"
        "legend.setAttribute('role', 'note');"
        "legend.style.cssText = 'position:fixed;bottom:8px;left:12px;z-index:1000;"
        "font:15px/1.4 sans-serif;background:rgba(255,255,255,0.85);padding:6px 10px;"
        "border-radius:4px;pointer-events:none';"
        f"legend.innerHTML = {markup};"
        "document.body.appendChild(legend);"
        "for (const canvas of document.querySelectorAll('canvas')) {"
        "canvas.setAttribute('role', 'img');"
        f"canvas.setAttribute('aria-label', {label});"
        "}"
        "}, 0));</script>"
    )


def export_scene(plotter, path: Path, title: str) -> Path:
    """Write the plotter's scene as one self-contained vtk.js HTML file.

    The labels of a figure are drawn by VTK on the picture, not in the scene, and vtk.js
    drops them, so the exported file carries the title as its page title and a line of
    text, and a colour legend (:func:`legend_entries`): which colour and shape is P, P₁,
    the camera, the plane, …. What the figure shows in words
    (:func:`figure_description`) is the page's description and the canvas's accessible
    name. The file is written atomically (:mod:`course.atomic`).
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
    description = figure_description(plotter)
    legend = _legend_script(legend_entries(plotter), description)
    page = page.replace("</body>", caption + legend + "</body>", 1)
    page = page.replace("</title>", "</title>\n    <meta name=\"description\" content=\""
                        f"{html.escape(description)}\" />", 1)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic.write_text(path, page)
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


#: Styles added to every handout, for WCAG 2.1 AA contrast (4.5:1 for text): nbconvert's
#: prompts are #b0b0b0 (2.2:1), and its Pygments colours for numbers (#008800), comments
#: (#408080) and word operators (#aa22ff) are below 4.5:1 on the code cells' #f5f5f5.
#: Links are underlined, so that they differ from the text by more than colour.
HANDOUT_STYLE = """<style>
.jp-InputPrompt, .jp-OutputPrompt { color: #5c5c5c !important; opacity: 1 !important; }
.highlight .m, .highlight .mb, .highlight .mf, .highlight .mh, .highlight .mi,
.highlight .mo, .highlight .il { color: #006600 !important; }
.highlight .c, .highlight .ch, .highlight .cm, .highlight .c1, .highlight .cs,
.highlight .cp, .highlight .cpf { color: #2d6161 !important; }
.highlight .ow, .highlight .nd { color: #7a1fc9 !important; }
a, a:visited { text-decoration: underline !important; }
</style>
"""

_PLACEHOLDER_ALT = "No description has been provided for this image"


def notebook_title(notebook, fallback: str) -> str:
    """A notebook's title: its metadata ``title``, else its first ``#`` heading, as text.

    Examples
    --------
    >>> import nbformat
    >>> notebook = nbformat.v4.new_notebook()
    >>> notebook.cells.append(nbformat.v4.new_markdown_cell("# 01 · A point onto a plane\\n\\nText"))
    >>> notebook_title(notebook, "01_point_onto_plane")
    '01 · A point onto a plane'
    """
    title = notebook.metadata.get("title")
    if isinstance(title, str) and title.strip():
        return title.strip()
    for cell in notebook.cells:
        if cell.cell_type != "markdown":
            continue
        match = re.search(r"^#\s+(.+?)\s*#*\s*$", cell.source, re.MULTILINE)
        if match:
            # Markdown and TeX marks make no sense in a window title.
            return re.sub(r"[*_`$\\]", "", match.group(1)).strip() or fallback
    return fallback


def _section_of_each_cell(notebook) -> list[str]:
    section, sections = "", []
    for cell in notebook.cells:
        if cell.cell_type == "markdown":
            headings = re.findall(r"^#{1,6}\s+(.+?)\s*$", cell.source, re.MULTILINE)
            if headings:
                section = re.sub(r"[*_`$\\]", "", headings[-1])
        sections.append(section)
    return sections


def image_descriptions(notebook) -> dict[str, str]:
    """The alternative text of each stored picture, by its base64 data.

    A picture stored with a description (``output.metadata["image/png"]["alt"]``, which
    :class:`course.figures.CourseFigure` and every matplotlib plot shown after
    ``import course.figures`` store, see :mod:`course.plot_style`) gets that
    description. A picture stored without one is described by where it is: "Figure in
    the section «…», made by the cell `…`", never by nbconvert's placeholder.
    """
    descriptions: dict[str, str] = {}
    for cell, section in zip(notebook.cells, _section_of_each_cell(notebook)):
        if cell.cell_type != "code":
            continue
        first_line = next((line.strip() for line in cell.source.splitlines()
                           if line.strip() and not line.strip().startswith("#")), "")
        for output in cell.get("outputs", []):
            for mime in ("image/png", "image/jpeg", "image/gif"):
                data = output.get("data", {}).get(mime)
                if not data:
                    continue
                stored = (output.get("metadata", {}).get(mime) or {}).get("alt")
                if isinstance(stored, str) and stored.strip():
                    text = stored.strip()
                else:
                    where = f" in the section “{section}”" if section else ""
                    code = first_line if len(first_line) <= 80 else first_line[:79] + "…"
                    text = f"Figure{where}, made by the cell “{code}”"
                descriptions["".join(data.split())] = text
    return descriptions


def _apply_descriptions(soup, descriptions: dict[str, str]) -> None:
    for image in soup.find_all("img"):
        source = image.get("src", "")
        if source.startswith("data:") and "," in source:
            data = "".join(source.split(",", 1)[1].split())
            text = descriptions.get(data)
            if text:
                image["alt"] = text
                continue
        if not image.get("alt") or image.get("alt") == _PLACEHOLDER_ALT:
            image["alt"] = "Figure"


#: Links of the notebooks to other notebooks. On the course page a lecture notebook
#: ``NN_name.ipynb`` is its handout ``NN_name.html``; a student exercise notebook (a link
#: into ``exercises/student/`` or ``my_exercises/``) is the download ``exercises/NAME``.
LinkMap = Callable[[str], "str | None"]


def _rewrite_links(soup, link_for: LinkMap | None, log=None, page: str = "") -> None:
    from urllib.parse import urlsplit

    for anchor in soup.find_all("a"):
        href = anchor.get("href")
        if not href or href.startswith("#"):
            continue
        parts = urlsplit(href)
        if parts.scheme or parts.netloc or href.startswith("/"):
            continue
        if not parts.path.endswith(".ipynb"):
            continue
        target = link_for(parts.path) if link_for is not None else None
        if target is None:
            # A link to a notebook the course page does not carry: keep the words only.
            if log is not None:
                log(f"link     {page}: {href} is not on the course page; kept as text")
            anchor.unwrap()
            continue
        anchor["href"] = target + (f"#{parts.fragment}" if parts.fragment else "")


def _handout_html(notebook, title: str, link_for: LinkMap | None = None, log=None,
                  page: str = "") -> str:
    from bs4 import BeautifulSoup
    from nbconvert import HTMLExporter

    mathjax_url = "mathjax/" + MATHJAX.name
    exporter = HTMLExporter(template_name="lab", mathjax_url=mathjax_url)
    exporter.log.setLevel("ERROR")  # the alt-text warning: the descriptions follow
    body, _ = exporter.from_notebook_node(notebook, resources={"metadata": {"name": title}})
    body = body.replace(f'<script src="{exporter.require_js_url}"></script>', "")
    body, _ = _MERMAID_SCRIPT.subn("", body)
    # The template's own configuration block is written for MathJax 2 and does nothing
    # under MathJax 3; the configuration that MathJax 3 reads goes before the script.
    body = body.replace(f'<script src="{mathjax_url}">',
                        _MATHJAX_CONFIG + f'<script src="{mathjax_url}">', 1)
    body = body.replace("</head>", HANDOUT_STYLE + "</head>", 1)
    soup = BeautifulSoup(body, features="html.parser")
    _apply_descriptions(soup, image_descriptions(notebook))
    _rewrite_links(soup, link_for, log, page)
    if soup.html is not None and not soup.html.get("lang"):
        soup.html["lang"] = "en"
    return str(soup)


def _read_notebook(path: Path):
    """The notebook at ``path``; a file that is not a notebook is named in a ValueError."""
    import nbformat

    try:
        return nbformat.read(path, as_version=4)
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"cannot read the notebook {path}: "
                         f"{atomic.describe_os_error(error) if isinstance(error, OSError) else 'not UTF-8 text'}") from None
    except Exception as error:  # nbformat's NotJSONError, ValidationError, ...
        reason = str(error).splitlines()[0] if str(error) else type(error).__name__
        raise ValueError(f"{path} is not a readable notebook ({reason[:120]})") from None


def export_handout(notebook_path: Path, path: Path) -> Path:
    """Convert a notebook with its stored outputs to a standalone HTML page.

    The page loads nothing from the internet: MathJax is copied next to it
    (``mathjax/tex-svg-full.js``), and require.js, which only widgets with stored
    state would need, is left out. Its title is the notebook's title
    (:func:`notebook_title`); every picture has its description as alternative text
    (:func:`image_descriptions`); links to other notebooks (``.ipynb``) become text
    (:func:`build_site` points them at the course page's own files instead). Both files
    are written atomically.
    """
    notebook = _read_notebook(Path(notebook_path))
    page = _handout_html(notebook, notebook_title(notebook, Path(notebook_path).stem))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic.write_text(path, page)
    (path.parent / "mathjax").mkdir(exist_ok=True)
    atomic.write_bytes(path.parent / "mathjax" / MATHJAX.name, MATHJAX.read_bytes())
    return path


_INDEX_STYLE = """<style>
body { font: 17px/1.5 sans-serif; color: #212121; max-width: 52em; margin: 2em auto;
       padding: 0 1em; }
a, a:visited { color: #0d47a1; text-decoration: underline; }
li { margin: 0.4em 0; }
</style>"""


@dataclass(frozen=True)
class _IndexRow:
    stem: str
    title: str
    handout: str | None
    figure: str | None
    notebook: str | None
    exercise: str | None


def _index_page(rows: list[_IndexRow]) -> str:
    items = []
    for row in rows:
        links = []
        if row.handout:
            links.append(f"<a href='{html.escape(row.handout)}'>handout</a>")
        if row.figure:
            links.append(f"<a href='{html.escape(row.figure)}'>interactive figure</a>")
        if row.notebook:
            links.append(f"<a href='{html.escape(row.notebook)}' download>notebook (.ipynb)</a>")
        if row.exercise:
            links.append(f"<a href='{html.escape(row.exercise)}' download>exercises (.ipynb)</a>")
        items.append(f"<li><b>{html.escape(row.title)}</b>: {' · '.join(links)}</li>")
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>Primitives and projections in 3D</title>{_INDEX_STYLE}</head><body>"
            "<main><h1>Primitives and projections in 3D</h1>"
            "<p>Handouts of the notebooks and their key scenes; the figures open from "
            "disk without a network: drag to rotate, scroll to zoom. The notebooks and "
            "exercises (.ipynb) run in the workbook's environment (see its README).</p>"
            f"<ul>{''.join(items)}</ul></main></body></html>")


def _default_notebooks_dir() -> Path:
    """The checkout's notebooks; for an installed package, ./notebooks (it ships none)."""
    checkout = ROOT / "notebooks"
    return checkout if checkout.is_dir() else Path.cwd() / "notebooks"


#: The file by which ``build_site`` knows a folder as its own: a JSON manifest of every
#: file the export wrote there, with its SHA-256, so that a later export can tell its own
#: files from files someone changed or added.
SITE_MARKER = ".course-export"

_MARKER_NOTE = "Made by python -m course.export, which may write into this folder again."

#: Where the export keeps a file of someone else's that stood where it writes its own.
_KEPT_SUFFIX = ".yours"


def _sha256(data: bytes) -> str:
    import hashlib

    return hashlib.sha256(data).hexdigest()


def _previous_manifest(out_dir: Path) -> dict[str, str] | None:
    """The files (and hashes) an earlier export wrote into ``out_dir``; None for a new folder.

    A folder with files but no marker is refused: the export did not make it. A marker
    of an older export (text, no hashes) gives an empty record, so every file in the
    folder counts as someone's own and is kept.
    """
    if out_dir.exists() and not out_dir.is_dir():
        raise ValueError(f"{out_dir} is a file, not a folder for the course page")
    if not out_dir.is_dir():
        return None
    try:
        entries = list(out_dir.iterdir())
    except OSError as error:
        raise ValueError(f"cannot read the folder {out_dir}: "
                         f"{atomic.describe_os_error(error)}") from None
    if not entries:
        return None
    marker = out_dir / SITE_MARKER
    if not marker.is_file():
        raise ValueError(
            f"{out_dir} is not empty and was not made by python -m course.export: writing the "
            "course page there would replace files such as index.html. Choose a new or empty "
            "folder.")
    try:
        record = json.loads(marker.read_text(encoding="utf-8"))
        files = record.get("files", {}) if isinstance(record, dict) else {}
    except (OSError, ValueError, UnicodeDecodeError):
        files = {}
    return {str(name): str(digest) for name, digest in files.items()}


def _kept_name(relative: str, taken: set[str]) -> str:
    """``index.html`` → ``index.yours.html`` (then ``index.yours-2.html``, …), a free name."""
    path = Path(relative)
    for number in range(1, 1000):
        tag = _KEPT_SUFFIX if number == 1 else f"{_KEPT_SUFFIX}-{number}"
        candidate = path.with_name(f"{path.stem}{tag}{path.suffix}").as_posix()
        if candidate not in taken:
            return candidate
    raise ValueError(f"too many kept copies of {relative}")


def _carry_over(old_dir: Path, new_dir: Path, previous: dict[str, str], ours: dict[str, str],
                log) -> list[str]:
    """Copy every file of the old site that is not the export's own into the new one.

    A file is the export's own when the old manifest lists it with the hash it still
    has. Any other file (edited since, or added by someone) is kept: at its place when
    the new site writes nothing there, else beside it as ``NAME.yours.EXT``.
    """
    import shutil

    kept = []
    taken = set(ours)
    for path in sorted(old_dir.rglob("*")):
        if not path.is_file() or path.name == SITE_MARKER or atomic.is_temporary(path):
            continue
        relative = path.relative_to(old_dir).as_posix()
        data = path.read_bytes()
        if previous.get(relative) == _sha256(data):
            continue  # the export's own file, replaced (or left out) by the new site
        target = relative if relative not in ours else _kept_name(relative, taken)
        taken.add(target)
        destination = new_dir / target
        destination.parent.mkdir(parents=True, exist_ok=True)
        atomic.write_bytes(destination, data)
        shutil.copystat(path, destination)
        if target == relative:
            log(f"kept     {relative}  (not made by the export)")
        else:
            log(f"kept     {relative}  (changed since the last export) as {target}")
        kept.append(target)
    return kept


def _swap_in(staging: Path, out_dir: Path) -> None:
    """Put the finished site in ``staging`` where ``out_dir`` is, in two renames.

    The old folder is renamed aside first and removed only when the new one is in
    place; if the second rename fails the old folder is put back.
    """
    import shutil
    import tempfile

    if not out_dir.exists():
        staging.rename(out_dir)
        return
    aside = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-", dir=out_dir.parent))
    aside.rmdir()
    out_dir.rename(aside)
    try:
        staging.rename(out_dir)
    except BaseException:
        aside.rename(out_dir)
        raise
    shutil.rmtree(aside, ignore_errors=True)


def _student_exercises_dir(notebooks_dir: Path) -> Path:
    """Where the student exercise notebooks are, as the workbook lays them out."""
    from course.exercises import folders

    return notebooks_dir / folders.STUDENT_DIR.relative_to(folders.ROOT / "notebooks")


def _clean_copy(notebook) -> str:
    """A student notebook as a download: no outputs, no run numbers."""
    import copy

    import nbformat

    clean = copy.deepcopy(notebook)
    for cell in clean.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
    return nbformat.writes(clean) + "\n"


def dead_links(site: Path) -> list[tuple[str, str]]:
    """Every link, script, style sheet or picture of the site's pages that goes nowhere.

    Returns (page, link) pairs, relative to ``site``: a relative link whose file is
    missing, or any link that leaves the site (http:, https:, //…), which a course page
    opened from disk without a network cannot follow. In-page anchors and ``data:``
    addresses are not links to check.
    """
    from urllib.parse import unquote, urlsplit

    from bs4 import BeautifulSoup

    site = Path(site)
    found = []
    for page in sorted(site.rglob("*.html")):
        if any(part.startswith(".") for part in page.relative_to(site).parts):
            continue
        soup = BeautifulSoup(page.read_text(encoding="utf-8"), features="html.parser")
        for tag in soup.find_all(["a", "link", "img", "script", "iframe", "source"]):
            address = tag.get("href") or tag.get("src")
            if not address or address.startswith("#"):
                continue
            parts = urlsplit(address)
            if parts.scheme in ("data", "blob", "about", "javascript"):
                continue
            where = page.relative_to(site).as_posix()
            if parts.scheme or parts.netloc:
                found.append((where, address))
                continue
            if not (page.parent / unquote(parts.path)).exists():
                found.append((where, address))
    return found


def build_site(out_dir: Path, notebooks_dir: Path | None = None, *,
               figures: bool = True, handouts: bool = True, log=print) -> list[Path]:
    """Export every notebook of ``notebooks_dir`` (not its sub-folders) into ``out_dir``.

    The site is built in a new folder beside ``out_dir`` and swapped in when it is
    complete, so that an export that fails half-way (a full disk, a broken notebook,
    Ctrl-C) leaves an earlier site as it was. Every file is written atomically.

    ``out_dir`` must be new, empty, or made by an earlier export (it holds the file
    :data:`SITE_MARKER`, the list of the files it wrote with their hashes): a folder
    with other files is refused, so that nobody's ``index.html`` is replaced. In a
    folder an earlier export made, a file that is not the export's own (someone edited
    it, or added it) is kept: where it was, or, when the new site has a file of that
    name, beside it as ``NAME.yours.EXT``. ``notebooks_dir`` defaults to the checkout's
    ``notebooks/`` (``./notebooks`` for an installed package, which ships none).

    The site holds ``index.html``; ``handouts/NN_name.html`` with MathJax beside them;
    ``figures/NN_name.html``; the lecture notebooks as downloads, ``notebooks/*.ipynb``;
    and the student exercise notebooks, without outputs, ``exercises/*.ipynb``. Links
    between notebooks are pointed at these files (:func:`dead_links` finds none).

    Returns
    -------
    list of Path
        Every file written, under ``out_dir``, the index last.

    Raises
    ------
    ValueError
        Nothing to export (``figures`` and ``handouts`` both False, no notebooks, or a
        notebook that cannot be read, named), or ``out_dir`` is not the export's to write.
    course.atomic.AtomicWriteError
        A file could not be written (disk full, a read-only folder): the earlier site,
        if any, is unchanged.
    """
    import shutil
    import tempfile

    if not figures and not handouts:
        raise ValueError("figures=False and handouts=False (--no-figures --no-handouts) leave "
                         "nothing to export: keep one of them")
    out_dir = Path(out_dir)
    notebooks_dir = Path(notebooks_dir) if notebooks_dir is not None else _default_notebooks_dir()
    if not notebooks_dir.is_dir():
        raise ValueError(f"the notebooks folder {notebooks_dir} does not exist: run this in the "
                         "workbook's folder, or name the folder with --notebooks"
                         if not notebooks_dir.exists() else
                         f"{notebooks_dir} is a file, not a folder of notebooks")
    # The start page (index.ipynb) first on the course page's index, then in name order.
    notebook_paths = sorted(notebooks_dir.glob("*.ipynb"),
                            key=lambda path: (path.stem != "index", path.name))
    if not notebook_paths:
        raise ValueError(f"no notebooks (*.ipynb) in {notebooks_dir}: run this in the workbook's "
                         "folder, or name the folder of the notebooks with --notebooks")
    # Every notebook is read before anything is written: a broken one is named up front.
    notebooks = {path: _read_notebook(path) for path in notebook_paths}
    scenes = {path: key_scene_for(path, notebook.metadata) if figures else None
              for path, notebook in notebooks.items()}
    exercises_dir = _student_exercises_dir(notebooks_dir)
    exercise_paths = sorted(exercises_dir.glob("*.ipynb")) if exercises_dir.is_dir() else []
    exercises = {path.name: _read_notebook(path) for path in exercise_paths}
    previous = _previous_manifest(out_dir)

    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.new-", dir=out_dir.parent))
    except OSError as error:
        raise atomic.AtomicWriteError(
            error.errno, f"cannot write the course page into {out_dir}: "
            f"{atomic.describe_os_error(error)}") from None
    ours: dict[str, str] = {}
    order: list[str] = []

    def write(relative: str, data: bytes) -> None:
        target = staging / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        atomic.write_bytes(target, data)
        ours[relative] = _sha256(data)
        order.append(relative)

    lecture_names = {path.name: path.stem for path in notebook_paths}

    def link_for(address: str) -> str | None:
        folder, _, name = address.rpartition("/")
        # exercises/student/NAME, my_exercises/NAME: a student's exercise notebook,
        # which may have the name of its lecture notebook.
        if "exercises" in folder and name in exercises:
            return f"../exercises/{name}"
        if not folder and name in lecture_names and handouts:
            return f"{lecture_names[name]}.html"
        if name in exercises:
            return f"../exercises/{name}"
        return None

    try:
        rows = []
        for path, notebook in notebooks.items():
            stem = path.stem
            title = notebook_title(notebook, stem)
            figure_link = handout_link = None
            name = scenes[path]
            if name is not None:
                scene = SCENES[name]
                plotter = scene.build()
                try:
                    export_scene(plotter, staging / "figures" / f"{stem}.html", scene.title)
                finally:
                    plotter.close()
                relative = f"figures/{stem}.html"
                ours[relative] = _sha256((staging / relative).read_bytes())
                order.append(relative)
                figure_link = relative
                log(f"figure   {out_dir / relative}  ({name})")
            if handouts:
                relative = f"handouts/{stem}.html"
                page = _handout_html(notebook, title, link_for, log, relative)
                write(relative, page.encode("utf-8"))
                handout_link = relative
                log(f"handout  {out_dir / relative}")
            download = f"notebooks/{path.name}"
            write(download, path.read_bytes())
            exercise_link = None
            if path.name in exercises:
                exercise_link = f"exercises/{path.name}"
            rows.append(_IndexRow(stem, title, handout_link, figure_link, download,
                                  exercise_link))
        if handouts:
            write(f"handouts/mathjax/{MATHJAX.name}", MATHJAX.read_bytes())
        for name, notebook in exercises.items():
            write(f"exercises/{name}", _clean_copy(notebook).encode("utf-8"))
        # Exercise sets whose name differs from their lecture notebook's (03_perspective).
        listed = {row.exercise for row in rows}
        for row_index, row in enumerate(rows):
            if row.exercise is None:
                number = row.stem.split("_", 1)[0]
                match = [f"exercises/{name}" for name in exercises
                         if name.split("_", 1)[0] == number and f"exercises/{name}" not in listed]
                if len(match) == 1:
                    rows[row_index] = _IndexRow(row.stem, row.title, row.handout, row.figure,
                                                row.notebook, match[0])
                    listed.add(match[0])
        write("index.html", _index_page(rows).encode("utf-8"))
        log(f"index    {out_dir / 'index.html'}")
        if previous is not None:
            _carry_over(out_dir, staging, previous, ours, log)
        atomic.write_json(staging / SITE_MARKER, {"note": _MARKER_NOTE, "files": ours})
        for page, address in dead_links(staging):
            log(f"warning  {page} links to {address}, which is not on the course page")
        _swap_in(staging, out_dir)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    # The index last, as before.
    order.remove("index.html")
    return [out_dir / relative for relative in order] + [out_dir / "index.html"]


def _folder(text: str) -> Path:
    if not text or not text.strip():
        raise argparse.ArgumentTypeError("the folder name is empty")
    return Path(text)


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m course.export",
                            description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=_folder, help="folder to write into, e.g. site/")
    parser.add_argument("--notebooks", type=_folder, default=None,
                        help="folder of the notebooks (default: the workbook's notebooks/)")
    parser.add_argument("--no-figures", action="store_true", help="handouts only")
    parser.add_argument("--no-handouts", action="store_true", help="figures only")
    args = parser.parse_args(argv)
    if args.no_figures and args.no_handouts:
        parser.error("--no-figures and --no-handouts together leave nothing to export: "
                     "give one of them at most")
    try:
        build_site(args.out_dir, args.notebooks, figures=not args.no_figures,
                   handouts=not args.no_handouts)
    except ValueError as problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    except OSError as problem:
        # AtomicWriteError says "cannot write FILE: disk full" in one line already.
        reason = (str(problem) if isinstance(problem, atomic.AtomicWriteError)
                  else f"{getattr(problem, 'filename', '') or args.out_dir}: "
                       f"{atomic.describe_os_error(problem)}")
        print(f"error: {reason}; the course page in {args.out_dir} is unchanged",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"interrupted: nothing written; the course page in {args.out_dir} is unchanged",
              file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
