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
                        "handouts/05_ray_meets_sphere.html", "handouts/mathjax/tex-svg-full.js",
                        "index.html", "notebooks/00_welcome.ipynb",
                        "notebooks/05_ray_meets_sphere.ipynb"]
    # Only what it wrote, and its record of it; nothing left over from the build.
    on_disk = sorted(path.relative_to(out).as_posix() for path in out.rglob("*") if path.is_file())
    assert on_disk == sorted(relative + [export.SITE_MARKER])
    assert [path.name for path in out.parent.iterdir() if path.name.startswith(f".{out.name}.")] == []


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


def test_index_links_every_page_and_download(site):
    out, written = site
    index = (out / "index.html").read_text(encoding="utf-8")
    for path in written[:-1]:
        link = path.relative_to(out).as_posix()
        if "mathjax" in link:
            continue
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
        entries = {(entry.colour, entry.marker): entry.text
                   for entry in export.legend_entries(figure)}
    finally:
        figure.close()
    # P₁ (a ball) and Q₁ (a cube) share the colour of the images but not an entry.
    assert entries[(PALETTE.projected, "sphere")] == "P₁"
    assert entries[(PALETTE.projected, "cube")] == "Q₁"
    assert entries[(PALETTE.projected, "line")] == "t"
    assert entries[(PALETTE.P, "line")] == "l"  # PQ is drawn in P's colour
    assert entries[(PALETTE.Q, "cube")] == "Q"
    assert [text for (colour, marker), text in entries.items() if marker == "surface"] == ["plane"]
    assert legend[PALETTE.Q] == "Q"  # figure_legend: the same entries as (colour, text)


@pytest.mark.parametrize("name", list(export.SCENES))
def test_every_key_scene_has_a_colour_legend(name):
    plotter = export.SCENES[name].build()
    try:
        legend = export.figure_legend(plotter)
    finally:
        plotter.close()
    assert len(legend) >= 3, legend
    colours = [colour for colour, _ in legend]
    assert all(re.fullmatch(r"#[0-9A-Fa-f]{6}", colour) for colour in colours)
    assert all(text for _, text in legend)
    # No text twice: each thing is named once.
    assert len({text for _, text in legend}) == len(legend), legend


# --------------------------------------------------------------------------------------
# The course page as a student meets it: links, titles, descriptions
# --------------------------------------------------------------------------------------


def _contrast(foreground: str, background: str) -> float:
    """WCAG 2.1 contrast ratio of two #RRGGBB colours (its definition of luminance)."""
    def luminance(colour):
        channels = [int(colour[index:index + 2], 16) / 255 for index in (1, 3, 5)]
        linear = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in channels]
        return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]

    high, low = sorted((luminance(foreground), luminance(background)), reverse=True)
    return (high + 0.05) / (low + 0.05)


@pytest.fixture(scope="module")
def linked_site(tmp_path_factory):
    """Notebooks that link to each other and to exercises, as the workbook's do."""
    notebooks = tmp_path_factory.mktemp("linked")
    start = nbformat.v4.new_notebook()
    start.cells.append(nbformat.v4.new_markdown_cell(
        "# Start here\n\n[the first notebook](01_point_onto_plane.ipynb), "
        "[its exercises](exercises/student/01_point_onto_plane.ipynb), "
        "[your own copy](my_exercises/01_point_onto_plane.ipynb), "
        "[a section](01_point_onto_plane.ipynb#projection), "
        "[a notebook that is not here](99_missing.ipynb) and [the web](https://example.org)."))
    nbformat.write(start, notebooks / "index.ipynb")
    _write_notebook(notebooks / "01_point_onto_plane.ipynb", "01 · A point onto a *plane*",
                    with_picture=True)
    student = notebooks / "exercises" / "student"
    student.mkdir(parents=True)
    exercise = nbformat.v4.new_notebook()
    answer = nbformat.v4.new_code_cell("P1 = ...", execution_count=7)
    answer.outputs = [nbformat.v4.new_output("stream", name="stdout", text="✗ not yet\n")]
    exercise.cells.append(answer)
    nbformat.write(exercise, student / "01_point_onto_plane.ipynb")
    out = tmp_path_factory.mktemp("linked-site") / "site"
    lines: list[str] = []
    export.build_site(out, notebooks, figures=False, log=lines.append)
    return out, lines


def test_links_between_notebooks_point_at_the_site(linked_site):
    from bs4 import BeautifulSoup

    out, lines = linked_site
    page = BeautifulSoup((out / "handouts" / "index.html").read_text(encoding="utf-8"),
                         "html.parser")
    links = {anchor.get_text(): anchor.get("href") for anchor in page.find_all("a")}
    assert links["the first notebook"] == "01_point_onto_plane.html"
    assert links["a section"] == "01_point_onto_plane.html#projection"
    # A student's exercise notebook, from the tracked folder or their own copy, is the
    # download the site carries.
    assert links["its exercises"] == "../exercises/01_point_onto_plane.ipynb"
    assert links["your own copy"] == "../exercises/01_point_onto_plane.ipynb"
    # What the site does not carry is no link; its words stay.
    assert "a notebook that is not here" not in links
    assert "a notebook that is not here" in page.get_text()
    assert any("99_missing.ipynb" in line for line in lines)


def test_exercise_download_is_clean(linked_site):
    out, _ = linked_site
    shipped = nbformat.read(out / "exercises" / "01_point_onto_plane.ipynb", as_version=4)
    assert shipped.cells[0].source == "P1 = ..."
    assert shipped.cells[0].outputs == [] and shipped.cells[0].execution_count is None


def test_the_site_has_no_dead_links(linked_site):
    out, _ = linked_site
    # The link to https://example.org leaves a site opened from disk: the checker sees it.
    assert export.dead_links(out) == [("handouts/index.html", "https://example.org")]


def test_dead_links_finds_a_missing_file(tmp_path):
    (tmp_path / "a.html").write_text("<a href='b.html'>b</a> <a href='#top'>top</a> "
                                     "<img src='data:image/png;base64,AAAA' alt='x'> "
                                     "<a href='c.html#x'>c</a>")
    (tmp_path / "c.html").write_text("<p>c</p>")
    assert export.dead_links(tmp_path) == [("a.html", "b.html")]


def test_handout_title_is_the_notebooks_title(linked_site):
    out, _ = linked_site
    page = (out / "handouts" / "01_point_onto_plane.html").read_text(encoding="utf-8")
    # The heading "# 01 · A point onto a *plane*" without its Markdown marks.
    assert re.findall(r"<title>(.*?)</title>", page) == ["01 · A point onto a plane"]
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "01 · A point onto a plane" in index and "<html lang='en'>" in index


def test_pictures_have_their_description_never_the_placeholder(tmp_path):
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome", with_picture=True)
    notebook = nbformat.read(notebooks / "00_welcome.ipynb", as_version=4)
    described = nbformat.v4.new_code_cell("figures.point_onto_plane(P, plane).show()")
    described.outputs = [nbformat.v4.new_output(
        "display_data", {"image/png": _tiny_png()[:-8] + "AAAAAA==", "text/plain": "<picture>"},
        metadata={"image/png": {"alt": "the point P above the plane z = 2 and its foot P₁"}})]
    notebook.cells.append(nbformat.v4.new_markdown_cell("## The foot of the perpendicular"))
    notebook.cells.append(described)
    nbformat.write(notebook, notebooks / "00_welcome.ipynb")
    out = tmp_path / "site"
    export.build_site(out, notebooks, figures=False, log=lambda line: None)
    page = (out / "handouts" / "00_welcome.html").read_text(encoding="utf-8")
    alts = re.findall(r'<img alt="([^"]*)"', page)
    assert len(alts) == 2
    assert "No description has been provided" not in page
    assert alts[1] == "the point P above the plane z = 2 and its foot P₁"
    # Stored without a description: said where it is and what made it.
    assert alts[0] == "Figure in the section “Welcome”, made by the cell “1 + 1”"


def test_handout_styles_meet_wcag_aa_contrast():
    """The colours the handouts' style sets: 4.5:1 against white and the code cells' grey."""
    colours = re.findall(r"color: (#[0-9a-fA-F]{6})", export.HANDOUT_STYLE)
    assert len(colours) >= 4
    for colour in colours:
        assert _contrast(colour, "#ffffff") >= 4.5, colour
        assert _contrast(colour, "#f5f5f5") >= 4.5, colour
    assert "text-decoration: underline" in export.HANDOUT_STYLE
    assert _contrast("#b0b0b0", "#ffffff") < 4.5  # nbconvert's prompt colour, replaced


def test_exported_figure_describes_its_scene(tmp_path):
    from course import figures

    figure = figures.point_onto_plane([1.0, 2.0, 3.0], (0.0, 0.0, 1.0, -2.0))
    try:
        text = export.export_scene(figure, tmp_path / "figure.html", "A point").read_text(
            encoding="utf-8")
    finally:
        figure.close()
    description = re.search(r'<meta name="description" content="([^"]*)"', text).group(1)
    # P = (1, 2, 3) is 1 above z = 2; its foot is (1, 2, 2).
    assert "the plane z = 2" in description
    assert "P at (1, 2, 3), 1 above the plane" in description
    assert "P₁ at (1, 2, 2), on the plane" in description
    assert "aria-label" in text and "'role', 'img'" in text


def test_sphere_swatch_is_as_pale_as_the_sphere_renders():
    plotter = export.SCENES["ray_sphere"].build()
    try:
        sphere = next(entry for entry in export.legend_entries(plotter) if entry.text == "sphere")
        picture = plotter.screenshot(return_img=True)
        centre_x, centre_y = _screen_position(plotter, plotter.items["sphere"].geometry[:3])
        rendered = picture[centre_y - 20:centre_y + 20, centre_x - 20:centre_x + 20].reshape(-1, 3)
    finally:
        plotter.close()
    import numpy as np

    from course.figures import PALETTE

    swatch = np.array([int(sphere.colour[index:index + 2], 16) for index in (1, 3, 5)])
    saturated = np.array([int(PALETTE.sphere[index:index + 2], 16) for index in (1, 3, 5)])
    seen = rendered.mean(axis=0)
    # The swatch is nearer the sphere as drawn than the palette's colour is.
    assert np.abs(swatch - seen).max() < 30, (swatch, seen)
    assert np.abs(saturated - seen).max() > 50


def _screen_position(plotter, point):
    """The pixel (x, y from the top) where the plotter draws a world point."""
    renderer = plotter.renderer
    renderer.SetWorldPoint(*point, 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    height = plotter.window_size[1]
    return int(round(x)), int(round(height - y))


# --------------------------------------------------------------------------------------
# Exporting into a folder an earlier export made; failures leave it as it was
# --------------------------------------------------------------------------------------


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {path.relative_to(folder).as_posix(): path.read_bytes()
            for path in sorted(folder.rglob("*")) if path.is_file()}


@pytest.fixture
def earlier_site(tmp_path):
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
    _write_notebook(notebooks / "01_point_onto_plane.ipynb", "A point")
    out = tmp_path / "site"
    export.build_site(out, notebooks, figures=False, log=lambda line: None)
    return notebooks, out


def test_files_that_are_not_the_exports_own_are_kept(earlier_site):
    notebooks, out = earlier_site
    (out / "index.html").write_text("my edited index", encoding="utf-8")
    (out / "figures").mkdir()
    (out / "figures" / "01_point_onto_plane.html").write_text("my own figure", encoding="utf-8")
    (out / "notes.txt").write_text("my notes", encoding="utf-8")
    unchanged_handout = (out / "handouts" / "00_welcome.html").read_bytes()
    lines: list[str] = []
    export.build_site(out, notebooks, log=lines.append)
    # The export's own files are written again; someone's edits are kept beside them.
    assert (out / "index.html").read_text(encoding="utf-8") != "my edited index"
    assert (out / "index.yours.html").read_text(encoding="utf-8") == "my edited index"
    assert (out / "figures" / "01_point_onto_plane.yours.html").read_text(
        encoding="utf-8") == "my own figure"
    assert "OfflineLocalView" in (out / "figures" / "01_point_onto_plane.html").read_text(
        encoding="utf-8")
    assert (out / "notes.txt").read_text(encoding="utf-8") == "my notes"
    assert (out / "handouts" / "00_welcome.html").read_bytes() == unchanged_handout
    assert not (out / "handouts" / "00_welcome.yours.html").exists()
    kept = [line for line in lines if line.startswith("kept")]
    assert len(kept) == 3, lines
    # A third export keeps the kept files once, and does not copy them again.
    export.build_site(out, notebooks, figures=False, log=lambda line: None)
    assert sorted(path.name for path in out.rglob("*.yours*")) == [
        "01_point_onto_plane.yours.html", "index.yours.html"]
    assert sorted(path.name for path in out.parent.iterdir()) == ["notebooks", "site"]


def test_an_older_marker_without_hashes_keeps_every_file(earlier_site):
    notebooks, out = earlier_site
    (out / export.SITE_MARKER).write_text("Made by python -m course.export, which may write "
                                          "into this folder again.\n", encoding="utf-8")
    export.build_site(out, notebooks, figures=False, log=lambda line: None)
    assert (out / "index.yours.html").is_file()
    assert (out / "handouts" / "00_welcome.yours.html").is_file()


def test_an_export_that_fails_half_way_leaves_the_old_site(earlier_site, monkeypatch):
    notebooks, out = earlier_site
    (out / "index.html").write_text("my edited index", encoding="utf-8")
    before = _snapshot(out)
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome, changed")
    from nbconvert import HTMLExporter

    real = HTMLExporter.from_notebook_node
    calls = []

    def fails_on_the_second(self, *args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise RuntimeError("nbconvert broke")
        return real(self, *args, **kwargs)

    monkeypatch.setattr(HTMLExporter, "from_notebook_node", fails_on_the_second)
    with pytest.raises(RuntimeError, match="nbconvert broke"):
        export.build_site(out, notebooks, figures=False, log=lambda line: None)
    assert _snapshot(out) == before
    assert sorted(path.name for path in out.parent.iterdir()) == ["notebooks", "site"]


def _disk_full_after(limit: int):
    """An os.fdopen for course.atomic whose files take ``limit`` bytes in all, then ENOSPC."""
    import errno
    import os

    written = [0]
    real_fdopen = os.fdopen

    class FillingStream:
        def __init__(self, stream):
            self.stream = stream

        def write(self, data):
            if written[0] + len(data) > limit:
                self.stream.write(data[:max(limit - written[0], 0)])
                written[0] = limit
                raise OSError(errno.ENOSPC, "No space left on device")
            written[0] += len(data)
            return self.stream.write(data)

        def __getattr__(self, name):
            return getattr(self.stream, name)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.stream.close()

    def fdopen(descriptor, *args, **kwargs):
        return FillingStream(real_fdopen(descriptor, *args, **kwargs))

    return fdopen


def test_a_full_disk_leaves_no_half_file_and_the_old_site(earlier_site, monkeypatch, capsys):
    from course import atomic

    notebooks, out = earlier_site
    before = _snapshot(out)
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome, changed")
    monkeypatch.setattr(atomic.os, "fdopen", _disk_full_after(200_000))
    assert export.main([str(out), "--notebooks", str(notebooks), "--no-figures"]) == 2
    message = capsys.readouterr().err
    assert message.count("\n") == 1 and "disk full" in message, message
    assert _snapshot(out) == before
    assert sorted(path.name for path in out.parent.iterdir()) == ["notebooks", "site"]


@pytest.mark.skipif(not hasattr(__import__("os"), "geteuid") or __import__("os").geteuid() != 0,
                    reason="mounting a small tmpfs needs root")
def test_a_full_tmpfs_leaves_no_truncated_file(tmp_path, capsys):
    import subprocess

    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(disk)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        notebooks = tmp_path / "notebooks"
        notebooks.mkdir()
        _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
        out = disk / "site"
        # MathJax alone (2.2 MB) does not fit in 2 MiB: the export fails at a full disk.
        assert export.main([str(out), "--notebooks", str(notebooks), "--no-figures"]) == 2
        message = capsys.readouterr().err
        assert message.count("\n") == 1 and "disk full" in message, message
        assert list(disk.iterdir()) == []  # no site, no half file, no temporary folder
    finally:
        subprocess.run(["umount", str(disk)], check=False)


# --------------------------------------------------------------------------------------
# The command line: one line and exit 2 for bad input
# --------------------------------------------------------------------------------------


def _one_line_exit_2(capsys, argv) -> str:
    with pytest.raises(SystemExit) as stopped:
        code = export.main(argv)
        raise SystemExit(code)
    assert stopped.value.code == 2
    message = capsys.readouterr().err
    assert message.count("\n") == 1 and "Traceback" not in message, message
    return message


def test_a_corrupt_notebook_is_named(tmp_path, capsys):
    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
    (notebooks / "01_broken.ipynb").write_text('{"cells": [', encoding="utf-8")
    message = _one_line_exit_2(capsys, [str(tmp_path / "site"), "--notebooks", str(notebooks)])
    assert "01_broken.ipynb" in message
    assert not (tmp_path / "site").exists()


def test_no_figures_and_no_handouts_is_refused(tmp_path, capsys):
    message = _one_line_exit_2(capsys, [str(tmp_path / "site"), "--no-figures", "--no-handouts"])
    assert "nothing to export" in message
    assert not (tmp_path / "site").exists()
    with pytest.raises(ValueError, match="nothing to export"):
        export.build_site(tmp_path / "site", tmp_path, figures=False, handouts=False)


def test_a_missing_notebooks_folder_is_named(tmp_path, capsys):
    message = _one_line_exit_2(capsys, [str(tmp_path / "site"), "--notebooks",
                                        str(tmp_path / "missing")])
    assert "missing" in message and "does not exist" in message


@pytest.mark.parametrize("where", ["a file", "under a file", "read-only"])
def test_an_unwritable_target_is_one_line(tmp_path, capsys, monkeypatch, where):
    import errno
    import tempfile

    notebooks = tmp_path / "notebooks"
    notebooks.mkdir()
    _write_notebook(notebooks / "00_welcome.ipynb", "Welcome")
    blocker = tmp_path / "blocker"
    blocker.write_text("a file")
    if where == "a file":
        target = blocker
    elif where == "under a file":
        target = blocker / "site"
    else:
        target = tmp_path / "locked" / "site"
        target.parent.mkdir()

        def refused(*args, **kwargs):
            raise PermissionError(errno.EACCES, "Permission denied", str(target.parent))

        # As root a chmod does not stop a write: the refusal is the operating system's.
        monkeypatch.setattr(tempfile, "mkdtemp", refused)
    message = _one_line_exit_2(capsys, [str(target), "--notebooks", str(notebooks),
                                        "--no-figures"])
    assert str(target.name) in message or "blocker" in message
    assert blocker.read_text() == "a file"


def test_ctrl_c_says_so_in_one_line_and_keeps_the_old_site(earlier_site, monkeypatch, capsys):
    from nbconvert import HTMLExporter

    notebooks, out = earlier_site
    before = _snapshot(out)

    def interrupted(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(HTMLExporter, "from_notebook_node", interrupted)
    assert export.main([str(out), "--notebooks", str(notebooks), "--no-figures"]) == 130
    message = capsys.readouterr().err
    assert message.count("\n") == 1 and message.startswith("interrupted"), message
    assert "unchanged" in message
    assert _snapshot(out) == before
    assert sorted(path.name for path in out.parent.iterdir()) == ["notebooks", "site"]
