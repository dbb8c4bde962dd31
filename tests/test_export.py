"""Tests of course.export: standalone interactive figures and HTML handouts.

The browser test (tests/test_browser.py) opens an exported figure in Chromium; these
tests check the files themselves: what is in them, what they link to, what they omit.
"""

from __future__ import annotations

import base64
import io
import re
from pathlib import Path

import nbformat
import pytest

from course import export

pytest.importorskip("trame_pyvista")
pytest.importorskip("nbconvert")


def _tiny_png() -> str:
    from PIL import Image

    buffer = io.BytesIO()
    Image.new("RGB", (4, 3), (200, 30, 30)).save(buffer, format="png")
    return base64.b64encode(buffer.getvalue()).decode("ascii")


def _write_notebook(path: Path, heading: str, with_picture: bool = False, metadata=None) -> None:
    notebook = nbformat.v4.new_notebook()
    notebook.cells.append(nbformat.v4.new_markdown_cell(f"# {heading}\n\nSome prose."))
    code = nbformat.v4.new_code_cell("1 + 1", execution_count=1)
    code.outputs = [nbformat.v4.new_output("execute_result", {"text/plain": "2"},
                                           execution_count=1)]
    if with_picture:
        code.outputs.append(nbformat.v4.new_output("display_data", {"image/png": _tiny_png(),
                                                                     "text/plain": "<picture>"}))
    notebook.cells.append(code)
    notebook.metadata.update(metadata or {})
    nbformat.write(notebook, path)


@pytest.mark.parametrize("stem, expected", [
    ("01_point_onto_plane", "point_onto_plane"),
    ("02_segment_onto_plane", "segment_onto_plane"),
    ("03_perspective_projection", "perspective"),
    ("04_spheres_and_spherical_coordinates", "sphere_basis"),
    ("05_ray_meets_sphere", "ray_sphere"),
    ("07_ray_tracing_the_lecture_scene", "ray_tracing"),
    ("08_in_the_lecture_hall", "lecture_hall"),
    ("00_welcome", None),
])
def test_key_scene_from_file_name(stem, expected):
    assert export.key_scene_for(Path(f"{stem}.ipynb")) == expected


def test_key_scene_from_metadata_wins():
    metadata = {"course": {"key_scene": "perspective"}}
    assert export.key_scene_for(Path("05_ray_meets_sphere.ipynb"), metadata) == "perspective"


def test_unknown_key_scene_in_metadata_is_named():
    with pytest.raises(ValueError, match="'teapot' is not one of"):
        export.key_scene_for(Path("00_x.ipynb"), {"course": {"key_scene": "teapot"}})


def test_empty_folder_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no notebooks"):
        export.build_site(tmp_path / "site", tmp_path, log=lambda line: None)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    notebooks = tmp_path_factory.mktemp("notebooks")
    _write_notebook(notebooks / "05_ray_meets_sphere.ipynb", "Rays meet spheres",
                    with_picture=True)
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
    # A sub-folder (e.g. exercises) is not part of the site.
    (notebooks / "exercises").mkdir()
    _write_notebook(notebooks / "exercises" / "01_exercise.ipynb", "Exercise")
    out = tmp_path_factory.mktemp("site")
    written = export.build_site(out, notebooks, log=lambda line: None)
    return out, written


def test_site_has_a_figure_per_key_scene_and_a_handout_per_notebook(site):
    out, written = site
    relative = sorted(path.relative_to(out).as_posix() for path in written)
    assert relative == ["figures/05_ray_meets_sphere.html", "handouts/00_welcome.html",
                        "handouts/05_ray_meets_sphere.html", "index.html"]


def test_figure_is_self_contained(site):
    out, _ = site
    page = (out / "figures" / "05_ray_meets_sphere.html").read_text(encoding="utf-8")
    # Opens from disk without a network: no script, style or image is fetched.
    assert not re.search(r"""<(script|link|img)[^>]+(src|href)=["']?(https?:)?//""", page)
    assert "OfflineLocalView" in page  # the vtk.js viewer is inlined
    assert "<title>A ray meets a sphere</title>" in page
    assert 100_000 < len(page) < 5_000_000


def test_handout_carries_text_and_stored_pictures(site):
    out, _ = site
    page = (out / "handouts" / "05_ray_meets_sphere.html").read_text(encoding="utf-8")
    assert "Rays meet spheres" in page
    assert "data:image/png;base64," + _tiny_png()[:40] in page


def test_handout_loads_nothing_from_the_network(site):
    out, _ = site
    page = (out / "handouts" / "05_ray_meets_sphere.html").read_text(encoding="utf-8")
    assert not re.search(r"""<(script|link|img)[^>]+(src|href)=["']?(https?:)?//""", page)
    # MathJax 3, configured for $…$ before it loads, from the copy beside the handout.
    config, script = page.index("window.MathJax"), page.index('src="mathjax/tex-svg-full.js"')
    assert config < script
    copied = out / "handouts" / "mathjax" / "tex-svg-full.js"
    assert copied.read_bytes() == export.MATHJAX.read_bytes()


def test_index_links_every_file(site):
    out, written = site
    index = (out / "index.html").read_text(encoding="utf-8")
    for path in written[:-1]:
        link = path.relative_to(out).as_posix()
        assert f"href='{link}'" in index
        assert (out / link).is_file()
    assert "figures/00_welcome.html" not in index


def test_figure_adds_no_favicon_from_the_network(site):
    out, _ = site
    page = (out / "figures" / "05_ray_meets_sphere.html").read_text(encoding="utf-8")
    # vtk.js would add <link rel="icon"> elements pointing at its project's site.
    assert "kitware.github.io/vtk-js/icon" not in page
    assert not re.search(r"""setAttribute\(\s*["']href["']\s*,\s*`https?://""", page)


def test_handout_imports_nothing_from_a_cdn(site):
    out, _ = site
    page = (out / "handouts" / "05_ray_meets_sphere.html").read_text(encoding="utf-8")
    assert "cdnjs" not in page and "mermaid.esm" not in page
    assert not re.search(r"""import\(\s*["']https?://""", page)


def test_a_folder_with_other_files_is_refused(tmp_path):
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
    theirs = tmp_path / "homepage"
    theirs.mkdir()
    (theirs / "index.html").write_text("my own page")
    with pytest.raises(ValueError, match="not empty and was not made by python -m course.export"):
        export.build_site(theirs, notebooks, figures=False, log=lambda line: None)
    assert (theirs / "index.html").read_text() == "my own page"
    assert export.main([str(theirs), "--notebooks", str(notebooks), "--no-figures"]) == 2


def test_its_own_folder_is_written_again(tmp_path):
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
    out = tmp_path / "site"
    export.build_site(out, notebooks, figures=False, log=lambda line: None)
    assert (out / export.SITE_MARKER).is_file()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome back")
    export.build_site(out, notebooks, figures=False, log=lambda line: None)
    assert "Welcome back" in (out / "handouts" / "00_welcome.html").read_text(encoding="utf-8")


def test_every_exported_figure_has_a_colour_legend(site, tmp_path):
    """vtk.js drops VTK's text labels: the page names what each colour is."""
    from course.figures import PALETTE

    out, _ = site
    pages = list((out / "figures").glob("*.html"))
    assert pages, "no exported figure"
    for page in pages:
        assert "course-legend" in page.read_text(encoding="utf-8"), f"{page.name} has no legend"
    scene = export.SCENES["perspective"]
    plotter = scene.build()
    try:
        text = export.export_scene(plotter, tmp_path / "perspective.html", scene.title).read_text(
            encoding="utf-8")
    finally:
        plotter.close()
    # P in vermillion, its images P₁, Q₁ and t in blue, the camera in dark grey.
    for colour in (PALETTE.P, PALETTE.projected, PALETTE.camera):
        assert f"background:{colour}" in text
    assert "P₁" in text and "camera" in text


def test_figure_legend_names_each_colour_once_from_what_the_figure_shows():
    from course import figures
    from course.figures import PALETTE

    figure = figures.segment_onto_plane([1.0, 0.5, 2.0], [1.0, 1.0, 1.0], 2.0, (0.0, 0.0, 1.0, 0.0))
    try:
        legend = dict(export.figure_legend(figure))
    finally:
        figure.close()
    assert legend[PALETTE.projected] == "t, P₁, Q₁"
    assert set(legend[PALETTE.P].split(", ")) == {"l", "P"}  # PQ is drawn in P's colour
    assert legend[PALETTE.plane] == "plane"


@pytest.mark.parametrize("name", list(export.SCENES))
def test_every_key_scene_has_a_colour_legend(name):
    plotter = export.SCENES[name].build()
    try:
        legend = export.figure_legend(plotter)
    finally:
        plotter.close()
    assert len(legend) >= 3, legend
    colours = [colour for colour, _ in legend]
    assert len(set(colours)) == len(colours)  # one entry per colour
    assert all(re.fullmatch(r"#[0-9A-Fa-f]{6}", colour) for colour in colours)
    assert all(text for _, text in legend)
