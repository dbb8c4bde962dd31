"""Every lecture slide fits a 1280×720 screen, as the lecturer presents it with RISE.

JupyterLab is started exactly as the README says (``make lab``, through the fixtures of
``test_browser.py``). Each lecture notebook is opened as a slideshow (``/rise/<notebook>``,
what *View → Render as Reveal Slideshow* shows) in headless Chromium with a 1280×720
viewport, its stored outputs in place. The test steps through every slide and fragment
with the space bar and measures, on every slide, how far down its content reaches, hidden
fragments included (they keep their place in the layout): no slide may reach below the
bottom of the viewport. A screenshot of the tallest slide of each notebook, all its
fragments shown, goes to ``test-artifacts/browser/``.

RISE may save the notebook it presents; the committed file is restored afterwards.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from test_browser import ARTIFACTS, ROOT, browser, chromium_path, lab_server  # noqa: F401

SCREEN = {"width": 1280, "height": 720}
MAX_STEPS = 600  # slides and fragments of the longest notebook, with room to spare

# The bottom of the lowest element of the slide on show, hidden fragments included,
# and which slide it is (its horizontal and vertical index).
_MEASURE = """() => {
    const slides = [...document.querySelectorAll('.reveal .slides > section')];
    const h = slides.findIndex(s => s.classList.contains('present'));
    if (h < 0) return null;
    let current = slides[h];
    const vertical = [...current.querySelectorAll(':scope > section')];
    let v = 0;
    if (vertical.length) {
        v = vertical.findIndex(s => s.classList.contains('present'));
        current = vertical[v];
    }
    const top = current.getBoundingClientRect().top + current.scrollTop;
    let bottom = 0;
    for (const element of current.querySelectorAll('*')) {
        const box = element.getBoundingClientRect();
        if (box.width > 0 && box.height > 0) bottom = Math.max(bottom, box.bottom + current.scrollTop);
    }
    const heading = current.querySelector('h1, h2, h3');
    const fragments = current.querySelectorAll('.fragment').length;
    const shown = current.querySelectorAll('.fragment.visible').length;
    return {h, v, top, bottom, title: heading ? heading.textContent.trim().slice(0, 60) : '',
            fragments, shown};
}"""


def _lecture_notebooks() -> list[Path]:
    return sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _slide_count(notebook: Path) -> int:
    cells = json.loads(notebook.read_text(encoding="utf-8"))["cells"]
    return sum(1 for cell in cells
               if cell["metadata"].get("slideshow", {}).get("slide_type") in ("slide", "subslide"))


def _tallest_slides(page, screenshot: Path) -> dict[tuple[int, int], dict]:
    """Step through the whole slideshow; the lowest bottom seen on each slide.

    The screenshot shows the tallest slide with its last fragment.
    """
    seen: dict[tuple[int, int], dict] = {}
    previous = None
    tallest = 0.0
    for _ in range(MAX_STEPS):
        state = page.evaluate(_MEASURE)
        assert state is not None, "the slideshow shows no slide"
        key = (state["h"], state["v"])
        if key not in seen or state["bottom"] > seen[key]["bottom"]:
            seen[key] = state
        if state["bottom"] >= tallest:
            tallest = state["bottom"]
            page.screenshot(path=str(screenshot))
        position = (state["h"], state["v"], state["shown"])
        if position == previous:
            break  # the space bar no longer moves: the last fragment of the last slide
        previous = position
        page.keyboard.press("Space")
        page.wait_for_timeout(60)
    return seen


@pytest.mark.parametrize("notebook", _lecture_notebooks(), ids=lambda path: path.stem)
def test_every_slide_fits_1280_by_720(lab_server, browser, notebook):  # noqa: F811
    base, token, _served = lab_server
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    committed = notebook.read_bytes()
    context = browser.new_context(viewport=SCREEN)
    page = context.new_page()
    try:
        relative = notebook.relative_to(ROOT / "notebooks").as_posix()
        page.goto(f"{base}/rise/{relative}?token={token}", timeout=60_000)
        page.wait_for_selector(".reveal .slides > section.present", timeout=60_000)
        try:  # a first open may ask for a kernel; the default is Python 3
            page.locator(".jp-Dialog .jp-mod-accept").click(timeout=3_000)
        except Exception:  # noqa: BLE001 - no dialog is the usual case
            pass
        page.wait_for_timeout(1_500)  # MathJax typesets the formulas
        page.locator(".reveal").click(position={"x": 5, "y": 5})
        slides = _tallest_slides(page, ARTIFACTS / f"{notebook.stem}-tallest-slide-1280x720.png")
        assert len(slides) == _slide_count(notebook), (
            f"stepped through {len(slides)} slides, the notebook has {_slide_count(notebook)}")
        too_tall = {key: state for key, state in slides.items()
                    if state["bottom"] > SCREEN["height"]}
        assert not too_tall, (
            f"{notebook.name}: slides reaching below {SCREEN['height']} px: "
            + "; ".join(f"{key} '{state['title']}' to {state['bottom']:.0f} px"
                        for key, state in sorted(too_tall.items())))
    finally:
        context.close()
        if notebook.read_bytes() != committed:
            notebook.write_bytes(committed)
