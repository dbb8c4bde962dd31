"""Make a lecture notebook's slides fit a 1280×720 screen: measure them, split where needed.

Starts its own JupyterLab (a free port, a fresh token, settings in a temporary folder),
opens each notebook as a RISE slideshow in headless Chromium at 1280×720, steps through
every slide and measures where each cell ends. With ``--fix`` a slide that reaches below
``--limit`` pixels is split: the first cell that reaches too far (or the prose just above
it, when that prose introduces a code cell) is marked ``subslide`` by hand, a mark that
scripts/add_slide_metadata.py keeps; then the notebook is measured again.
``--split-headings`` first gives every heading its own markdown cell (a heading starts a
slide only as the first line of a cell). tests/test_browser_slides.py checks the result.

    .venv/bin/python scripts/fit_slides.py notebooks/06_*.ipynb                # report only
    .venv/bin/python scripts/fit_slides.py --split-headings --fix notebooks/06_*.ipynb

A single cell taller than the screen cannot be split here: shorten it, or split its code.
"""

from __future__ import annotations

import argparse
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
import browser_support  # noqa: E402  (the server and Chromium set-up, shared with the tests)

SCREEN = {"width": 1280, "height": 720}
_HEADING = re.compile(r"^#{1,6}\s")

# The cells of the slide on show: (index among all cells, top, bottom), hidden fragments
# included, in page pixels.
_MEASURE = """() => {
  const slides = [...document.querySelectorAll('.reveal .slides > section')];
  const h = slides.findIndex(s => s.classList.contains('present'));
  let current = slides[h];
  const vertical = [...current.querySelectorAll(':scope > section')];
  let v = 0;
  if (vertical.length) {
    v = vertical.findIndex(s => s.classList.contains('present'));
    current = vertical[v];
  }
  const all = [...document.querySelectorAll('.reveal .jp-Cell')];
  const cells = [...current.querySelectorAll('.jp-Cell')].map(cell => {
    let top = 1e9, bottom = 0;
    for (const element of [cell, ...cell.querySelectorAll('*')]) {
      const box = element.getBoundingClientRect();
      if (box.width > 0 && box.height > 0) {
        top = Math.min(top, box.top + current.scrollTop);
        bottom = Math.max(bottom, box.bottom + current.scrollTop);
      }
    }
    return [all.indexOf(cell), top, bottom];
  });
  return {h, v, cells, shown: current.querySelectorAll('.fragment.visible').length};
}"""


def split_headings(notebook) -> int:
    """Give every heading inside a markdown cell a cell of its own; the number of splits."""
    cells, splits = [], 0
    for cell in notebook.cells:
        if cell.cell_type != "markdown":
            cells.append(cell)
            continue
        pieces, current, fenced = [], [], False
        for line in cell.source.split("\n"):
            if line.startswith("```"):
                fenced = not fenced
            if not fenced and _HEADING.match(line) and any(text.strip() for text in current):
                pieces.append(current)
                current = []
            current.append(line)
        pieces.append(current)
        cell.source = "\n".join(pieces[0]).strip("\n")
        cells.append(cell)
        for piece in pieces[1:]:
            cells.append(nbformat.v4.new_markdown_cell("\n".join(piece).strip("\n")))
            splits += 1
    notebook.cells = cells
    return splits


def measure(page, base: str, token: str, relative: str) -> dict:
    """Every slide's cells, measured with all its fragments shown."""
    page.goto(f"{base}/rise/{relative}?token={token}", timeout=60_000)
    page.wait_for_selector(".reveal .slides > section.present", timeout=60_000)
    try:
        page.locator(".jp-Dialog .jp-mod-accept").click(timeout=3_000)
    except Exception:  # noqa: BLE001 - no kernel dialog is the usual case
        pass
    page.wait_for_timeout(1_500)
    page.locator(".reveal").click(position={"x": 5, "y": 5})
    seen, previous = {}, None
    for _ in range(600):
        state = page.evaluate(_MEASURE)
        seen[(state["h"], state["v"])] = state
        position = (state["h"], state["v"], state["shown"])
        if position == previous:
            break
        previous = position
        page.keyboard.press("Space")
        page.wait_for_timeout(60)
    return seen


def splits_for(seen: dict, notebook, limit: float) -> tuple[list[int], list[str]]:
    """The cells to mark ``subslide``, and the slides no split can fix."""
    splits, unfixable = [], []
    for key, state in sorted(seen.items()):
        cells = state["cells"]
        if not cells or max(bottom for _, _, bottom in cells) <= limit:
            continue
        first_too_far = next(j for j, (_, _, bottom) in enumerate(cells) if bottom > limit)
        if first_too_far == 0:
            unfixable.append(f"slide {key}: cell {cells[0][0]} alone reaches {cells[0][2]:.0f} px")
            continue
        split = first_too_far
        index = cells[split][0]
        if (notebook.cells[index].cell_type == "code" and split > 1
                and notebook.cells[cells[split - 1][0]].cell_type == "markdown"):
            split -= 1  # keep the prose that introduces a code cell with it
        splits.append(cells[split][0])
    return splits, unfixable


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+", type=Path, help="lecture notebooks")
    parser.add_argument("--fix", action="store_true", help="mark sub-slides where slides overflow")
    parser.add_argument("--split-headings", action="store_true",
                        help="first give every heading its own markdown cell")
    parser.add_argument("--limit", type=float, default=700.0,
                        help="lowest allowed bottom of a slide, in pixels (default 700 of 720)")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    home = Path(tempfile.mkdtemp(prefix="fit-slides-"))
    port, token = browser_support.free_port(), secrets.token_hex(16)
    environment = {**os.environ, **browser_support.write_isolated_config(home, port, token)}
    command = [str(ROOT / ".venv" / "bin" / "jupyter"), "lab", "--ip=127.0.0.1", "--no-browser",
               f"--notebook-dir={ROOT / 'notebooks'}"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        command.append("--allow-root")
    log = home / "lab.log"
    with log.open("wb") as output:
        server = subprocess.Popen(command, env=environment, stdout=output,
                                  stderr=subprocess.STDOUT, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    status = 0
    try:
        browser_support.wait_until_answering(server, f"{base}/api/status?token={token}", log)
        with sync_playwright() as playwright:
            chromium = playwright.chromium.launch(
                executable_path=shutil.which("chromium") or shutil.which("chromium-browser"),
                headless=True, args=browser_support.CHROMIUM_FLAGS)
            for path in args.paths:
                path = path.resolve()
                if args.split_headings:
                    notebook = nbformat.read(path, as_version=4)
                    print(f"{path.name}: {split_headings(notebook)} headings split")
                    nbformat.write(notebook, path)
                relative = path.relative_to(ROOT / "notebooks").as_posix()
                for _ in range(8):
                    committed = path.read_bytes()
                    context = chromium.new_context(viewport=SCREEN)
                    seen = measure(context.new_page(), base, token, relative)
                    context.close()
                    if path.read_bytes() != committed:  # RISE may save the notebook
                        path.write_bytes(committed)
                    notebook = nbformat.read(path, as_version=4)
                    splits, unfixable = splits_for(seen, notebook, args.limit)
                    tallest = max(max((b for _, _, b in s["cells"]), default=0) for s in seen.values())
                    print(f"{path.name}: {len(seen)} slides, tallest {tallest:.0f} px, "
                          f"to split at cells {splits}")
                    for problem in unfixable:
                        print(f"  cannot split: {problem}")
                        status = 1
                    if not args.fix or not splits:
                        status = status or (1 if splits else 0)
                        break
                    for index in splits:
                        notebook.cells[index].metadata["slideshow"] = {"slide_type": "subslide"}
                    nbformat.write(notebook, path)
            chromium.close()
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=15)
    if args.fix or args.split_headings:
        print("now run: .venv/bin/python scripts/add_slide_metadata.py")
    return status


if __name__ == "__main__":
    sys.exit(main())
