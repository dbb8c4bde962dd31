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
