"""Give the lecture notebooks slide metadata, so that they present as slides (RISE).

With jupyterlab-rise, Alt + R (or View → Render as Reveal Slideshow) presents the open notebook.
Which cell starts a slide is cell metadata (``metadata.slideshow.slide_type``); this
script sets it from the notebook's structure, so nobody keeps it by hand:

* a markdown cell starting with ``#`` or ``##`` (the title, a numbered section) starts
  a **slide**;
* one starting with ``###`` (a subsection) starts a **sub-slide** (down, in RISE);
* prose right after a heading is shown with it (``-``, a continuation);
* a code cell is a **fragment**: it appears on the next key press, so the lecturer
  can say what it will show before running it;
* prose after a code cell (what the result means) is a fragment too.

Cells a person marked ``skip``, ``notes`` or ``subslide`` keep that mark: a hand-set
``subslide`` splits a section that is too tall for a 1280×720 screen (tests/
test_browser_slides.py measures every slide there). The notebooks also get
``metadata.rise`` with scrolling on, because a section with a figure is taller than
a screen. Outputs are not touched.

    .venv/bin/python scripts/add_slide_metadata.py                    # every lecture notebook
    .venv/bin/python scripts/add_slide_metadata.py notebooks/03_*.ipynb
    .venv/bin/python scripts/add_slide_metadata.py --check            # exit 1 if out of date
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]

#: Slide types a person may set by hand and this script leaves alone.
KEPT_BY_HAND = ("skip", "notes", "subslide")
#: RISE options stored in the notebook's metadata.
RISE_SETTINGS = {"scroll": True, "transition": "none", "start_slideshow_at": "beginning"}

_HEADING = re.compile(r"^\s*(#{1,6})\s")


def lecture_notebooks(root: Path = ROOT) -> list[Path]:
    """The lecture notebooks, ``notebooks/NN_name.ipynb`` (not the exercise sub-folders)."""
    return sorted(path for path in (root / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def slide_type(cell, previous) -> str:
    """The slide type of ``cell`` given the cell before it (None for the first)."""
    if cell.cell_type == "markdown":
        heading = _HEADING.match(cell.source)
        if heading is not None:
            return "slide" if len(heading.group(1)) <= 2 else "subslide"
        if previous is not None and previous.cell_type == "code":
            return "fragment"
        return "-"
    if cell.cell_type == "code":
        return "fragment"
    return "-"  # raw cells


def slide_types(notebook) -> list[str]:
    """The slide type of every cell, hand-set ``skip``/``notes`` kept."""
    types = []
    previous = None
    for cell in notebook.cells:
        existing = cell.metadata.get("slideshow", {}).get("slide_type")
        types.append(existing if existing in KEPT_BY_HAND else slide_type(cell, previous))
        previous = cell
    return types


def is_up_to_date(notebook) -> bool:
    """Whether every cell already carries the slide type this script would give it."""
    wanted = slide_types(notebook)
    current = [cell.metadata.get("slideshow", {}).get("slide_type") for cell in notebook.cells]
    return current == wanted and notebook.metadata.get("rise") == RISE_SETTINGS


def add_slide_metadata(notebook) -> None:
    """Set ``metadata.slideshow.slide_type`` on every cell and ``metadata.rise``."""
    for cell, kind in zip(notebook.cells, slide_types(notebook)):
        cell.metadata["slideshow"] = {"slide_type": kind}
    notebook.metadata["rise"] = dict(RISE_SETTINGS)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", type=Path,
                        help="notebooks (default: every notebooks/NN_*.ipynb)")
    parser.add_argument("--check", action="store_true",
                        help="change nothing; exit 1 when a notebook's metadata is out of date")
    args = parser.parse_args(argv)
    paths = args.paths or lecture_notebooks()
    stale = []
    for path in paths:
        notebook = nbformat.read(path, as_version=4)
        if is_up_to_date(notebook):
            continue
        stale.append(path)
        if not args.check:
            add_slide_metadata(notebook)
            nbformat.write(notebook, path)
            print(f"slides   {path}")
    if args.check and stale:
        print("slide metadata out of date (run scripts/add_slide_metadata.py):", file=sys.stderr)
        for path in stale:
            print(f"  {path}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
