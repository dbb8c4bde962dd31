"""Slide metadata: every lecture notebook presents as slides (RISE).

The rules live in scripts/add_slide_metadata.py; the first tests pin them on a small
notebook written here, the last checks the real notebooks carry them.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]


def _load_script():
    spec = importlib.util.spec_from_file_location(
        "add_slide_metadata", ROOT / "scripts" / "add_slide_metadata.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


slides = _load_script()


def _small_notebook():
    md, code = nbformat.v4.new_markdown_cell, nbformat.v4.new_code_cell
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        md("# 01 · Title\n\nWhat you will learn"),
        code("import numpy as np"),
        md("## 1 · A section"),
        md("Prose under the heading."),
        code("np.ones(3)"),
        md("What the result means."),
        md("### A subsection"),
        md("  ## An indented heading still starts a slide"),
        md("#hashtag is not a heading"),
    ]
    notebook.cells[3].metadata["slideshow"] = {"slide_type": "notes"}  # set by hand
    return notebook


def test_rules_on_a_small_notebook():
    notebook = _small_notebook()
    assert slides.slide_types(notebook) == [
        "slide", "fragment", "slide", "notes", "fragment", "fragment", "subslide", "slide", "-"]


def test_adding_is_idempotent_and_keeps_outputs():
    notebook = _small_notebook()
    notebook.cells[4].outputs = [nbformat.v4.new_output("stream", text="kept\n")]
    assert not slides.is_up_to_date(notebook)
    slides.add_slide_metadata(notebook)
    assert slides.is_up_to_date(notebook)
    first = nbformat.writes(notebook)
    slides.add_slide_metadata(notebook)
    assert nbformat.writes(notebook) == first
    assert notebook.cells[4].outputs[0]["text"] == "kept\n"
    assert notebook.metadata["rise"]["scroll"] is True


def test_check_mode_reports_and_changes_nothing(tmp_path, capsys):
    path = tmp_path / "01_x.ipynb"
    nbformat.write(_small_notebook(), path)
    before = path.read_bytes()
    assert slides.main(["--check", str(path)]) == 1
    assert path.read_bytes() == before
    assert slides.main([str(path)]) == 0
    assert slides.main(["--check", str(path)]) == 0


@pytest.mark.parametrize("path", slides.lecture_notebooks(ROOT), ids=lambda path: path.stem)
def test_lecture_notebook_carries_slide_metadata(path):
    notebook = nbformat.read(path, as_version=4)
    assert slides.is_up_to_date(notebook), (
        f"{path.name} has no (or outdated) slide metadata: "
        "run .venv/bin/python scripts/add_slide_metadata.py")


def test_rise_css_finds_the_3d_figures_by_their_size():
    """notebooks/rise.css finds the 3D figures by the start of their PNG data URL, which
    encodes the picture's width and height: that start must be the one of a PNG of
    course.figures' window size, and every 3D figure in the notebooks must begin with it."""
    import base64
    import re
    import struct

    from course.figures import STYLE

    css = (ROOT / "notebooks" / "rise.css").read_text(encoding="utf-8")
    starts = set(re.findall(r'img\[src\^="data:image/png;base64,([A-Za-z0-9+/]+)"\]', css))
    assert len(starts) == 1, f"rise.css should name one picture size, names {sorted(starts)}"
    header = base64.b64decode(starts.pop())
    # A PNG begins with its 8-byte signature, then the IHDR chunk: length 13, type, width, height.
    assert header[:16] == b"\x89PNG\r\n\x1a\n" + struct.pack(">I", 13) + b"IHDR"
    assert struct.unpack(">II", header[16:24]) == STYLE.window_size
    width, height = STYLE.window_size
    # The picture is as wide as its box's height times its own width / height.
    ratio = re.search(r"100cqh \* (\d+) / (\d+)", css)
    assert ratio is not None, "rise.css sizes no picture by its box's height"
    assert int(ratio[1]) * height == int(ratio[2]) * width
    start = base64.b64encode(header).decode()
    figures = 0
    for path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            for output in cell.get("outputs", []):
                alt = output.get("metadata", {}).get("image/png", {}).get("alt", "")
                if alt.startswith("3D figure"):
                    figures += 1
                    assert output["data"]["image/png"].startswith(start), (
                        f"{path.name}: a 3D figure whose picture is not {width} × {height}")
    assert figures > 0, "no 3D figure found in the lecture notebooks"
