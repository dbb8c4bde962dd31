"""Every lecture slide fits a 1280×720 screen, as the lecturer presents it with RISE.

JupyterLab is started exactly as the README says (``make lab``, through the fixtures of
``test_browser.py``). Each lecture notebook is opened as a slideshow (``/rise/<notebook>``,
what *View → Render as Reveal Slideshow* shows) in headless Chromium with a 1280×720
viewport, its stored outputs in place. The test steps through every slide and fragment
with the space bar and measures, on every slide, how far down its content reaches, hidden
fragments included (they keep their place in the layout): no slide may reach below the
bottom of the viewport. A screenshot of the tallest slide of each notebook, all its
fragments shown, goes to ``test-artifacts/browser/``.

On the same walk through the slides, every slide must be readable from the back of the
hall (the rules are in ``notebooks/rise.css``, which RISE loads; JupyterLab's custom.css
is not loaded there):

* no "Click to add a cell." bar (JupyterLab's notebook footer) on the screen;
* no line of output text broken between two letters of a word ("cannot se" / "e it");
* no text and no picture under the navigation arrows in the bottom right corner;
* the labels of every 3D figure are at least as large on the screen as the slide's body
  text (the label size of ``course.figures.STYLE``, scaled as the picture is);
* every 3D figure (a picture of ``course.figures.STYLE.window_size``) is as large as its
  slide allows: its shape kept (width / height as the picture's, to 1 px), centred in its
  output (to 2 px), wholly on the screen and clear of the navigation arrows, and either at
  least 70 % of the screen's width or reaching to within 32 px of what stops it growing:
  the top of the next thing below it on the slide, or the bottom of the slide.

The explorers of notebook 08, live in the slideshow, are tested in
``test_browser_explorers.py`` (they need the notebook's cells run first).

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


# The 3D figures (pictures of course.figures' window size) on the slide on show: how
# tall their labels are on the screen (the label size scaled as the picture is), against
# the slide's body text.
_FIGURE_LABELS = """([width, height, fontSize]) => {
    const slides = [...document.querySelectorAll('.reveal .slides > section')];
    let current = slides.find(s => s.classList.contains('present'));
    const vertical = current ? [...current.querySelectorAll(':scope > section')] : [];
    if (vertical.length) current = vertical.find(s => s.classList.contains('present'));
    if (!current) return [];
    // The body text of this slide, or of the slideshow where this slide has none.
    const body = current.querySelector('.jp-RenderedMarkdown p, .jp-RenderedMarkdown li')
        || document.querySelector('.reveal .jp-RenderedMarkdown p');
    const bodySize = parseFloat(getComputedStyle(body || document.body).fontSize);
    return [...current.querySelectorAll('.jp-OutputArea-output img')]
        .filter(img => img.naturalWidth === width && img.naturalHeight === height)
        .map(img => ({labels: fontSize * img.getBoundingClientRect().width / width, body: bodySize}))
        .filter(sizes => sizes.labels > 0 && sizes.labels < sizes.body);
}"""

# The 3D figures on the slide on show that are not as large as the slide allows (the rule
# is in the module's docstring), with their size and what went wrong.
_FIGURE_SIZE = """([width, height, screenWidth, screenHeight]) => {
    const slides = [...document.querySelectorAll('.reveal .slides > section')];
    let current = slides.find(s => s.classList.contains('present'));
    const vertical = current ? [...current.querySelectorAll(':scope > section')] : [];
    if (vertical.length) current = vertical.find(s => s.classList.contains('present'));
    if (!current) return [];
    const visible = box => box.width > 0 && box.height > 0;
    const arrows = [...document.querySelectorAll('.reveal .controls button, .reveal .controls .navigate-right, .reveal .controls .navigate-left, .reveal .controls .navigate-down, .reveal .controls .navigate-up')]
        .map(button => button.getBoundingClientRect()).filter(visible);
    const slideBottom = Math.min(current.getBoundingClientRect().bottom, screenHeight);
    const problems = [];
    for (const img of current.querySelectorAll('.jp-OutputArea-output img')) {
        if (img.naturalWidth !== width || img.naturalHeight !== height) continue;
        const box = img.getBoundingClientRect();
        const output = img.parentElement.getBoundingClientRect();
        let below = slideBottom;
        for (const element of current.querySelectorAll('*')) {
            const other = element.getBoundingClientRect();
            if (visible(other) && other.top >= box.bottom - 0.5) below = Math.min(below, other.top);
        }
        const found = [];
        if (Math.abs(box.width * height / width - box.height) > 1) found.push('shape changed');
        if (Math.abs((box.left - output.left) - (output.right - box.right)) > 2) found.push('not centred');
        if (box.left < 0 || box.top < 0 || box.right > screenWidth || box.bottom > screenHeight) found.push('cut off');
        if (arrows.some(a => box.right > a.left && box.left < a.right && box.bottom > a.top && box.top < a.bottom)) found.push('under the arrows');
        if (box.width < 0.7 * screenWidth && below - box.bottom > 32) found.push(`${Math.round(below - box.bottom)} px free below`);
        if (found.length) problems.push(`${Math.round(box.width)} × ${Math.round(box.height)} px: ${found.join(', ')}`);
    }
    return problems;
}"""

# On the slide on show: the notebook footers on the screen, the output lines broken
# inside a word (a few characters either side of the break, "|"), and the text or
# pictures under the navigation arrows.
_READABILITY = r"""() => {
    const slides = [...document.querySelectorAll('.reveal .slides > section')];
    const h = slides.findIndex(s => s.classList.contains('present'));
    if (h < 0) return null;
    let current = slides[h];
    const vertical = [...current.querySelectorAll(':scope > section')];
    let v = 0;
    if (vertical.length) { v = vertical.findIndex(s => s.classList.contains('present')); current = vertical[v]; }
    const visible = box => box.width > 0 && box.height > 0;
    // JupyterLab's notebook footer ("Click to add a cell.") anywhere on the screen.
    const footers = [...document.querySelectorAll('.jp-Notebook-footer')]
        .filter(element => visible(element.getBoundingClientRect())).length;
    // Lines of output text broken between two letters of a word.
    const midWord = [];
    for (const pre of current.querySelectorAll('.jp-OutputArea-output pre')) {
        const walker = document.createTreeWalker(pre, NodeFilter.SHOW_TEXT);
        let previous = null;  // [character, top] of the character before
        for (let node = walker.nextNode(); node; node = walker.nextNode()) {
            const text = node.textContent.slice(0, 4000);
            for (let i = 0; i < text.length; i++) {
                const range = document.createRange();
                range.setStart(node, i); range.setEnd(node, i + 1);
                const rects = range.getClientRects();
                if (!rects.length) continue;
                const top = rects[0].top;
                const character = text[i];
                if (previous && top > previous[1] + 2 && /[\p{L}\p{N}]/u.test(character)
                        && /[\p{L}\p{N}]/u.test(previous[0])) {
                    midWord.push(text.slice(Math.max(0, i - 12), i) + '|' + text.slice(i, i + 12));
                }
                if (character === '\n') previous = null; else previous = [character, top];
            }
        }
    }
    // Text lines and pictures under the navigation arrows (bottom right).
    const arrows = document.querySelector('.reveal .controls');
    const under = [];
    if (arrows) {
        const a = arrows.getBoundingClientRect();
        const overlaps = r => visible(r) && r.right > a.left && r.left < a.right && r.bottom > a.top && r.top < a.bottom;
        const walker = document.createTreeWalker(current, NodeFilter.SHOW_TEXT);
        for (let node = walker.nextNode(); node; node = walker.nextNode()) {
            if (!node.textContent.trim()) continue;
            const range = document.createRange();
            range.selectNodeContents(node);
            for (const r of range.getClientRects()) if (overlaps(r)) { under.push(node.textContent.trim().slice(0, 40)); break; }
        }
        for (const picture of current.querySelectorAll('img, canvas')) {
            if (overlaps(picture.getBoundingClientRect())) under.push('a picture');
        }
    }
    const heading = current.querySelector('h1, h2, h3');
    return {h, v, title: heading ? heading.textContent.trim().slice(0, 60) : '', footers, midWord, under,
            shown: current.querySelectorAll('.fragment.visible').length};
}"""


def _lecture_notebooks() -> list[Path]:
    return sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _slide_count(notebook: Path) -> int:
    cells = json.loads(notebook.read_text(encoding="utf-8"))["cells"]
    return sum(1 for cell in cells
               if cell["metadata"].get("slideshow", {}).get("slide_type") in ("slide", "subslide"))


def _tallest_slides(page, screenshot: Path,
                    unreadable: dict | None = None) -> dict[tuple[int, int], dict]:
    """Step through the whole slideshow; the lowest bottom seen on each slide.

    The screenshot shows the tallest slide with its last fragment. What makes a slide
    hard to read (see ``_READABILITY``) goes into ``unreadable``, by slide.
    """
    from course.figures import STYLE  # here, not at the top: it loads VTK

    seen: dict[tuple[int, int], dict] = {}
    previous = None
    tallest = 0.0
    for _ in range(MAX_STEPS):
        state = page.evaluate(_MEASURE)
        assert state is not None, "the slideshow shows no slide"
        key = (state["h"], state["v"])
        if unreadable is not None:
            readability = page.evaluate(_READABILITY)
            found = {name: readability[name] for name in ("footers", "midWord", "under")
                     if readability[name]}
            small = page.evaluate(_FIGURE_LABELS, [*STYLE.window_size, STYLE.font_size])
            small_figures = page.evaluate(
                _FIGURE_SIZE, [*STYLE.window_size, SCREEN["width"], SCREEN["height"]])
            if small_figures:
                found["smallFigures"] = small_figures
            if small:
                found["smallLabels"] = [
                    f"{size['labels']:.1f} px labels, {size['body']:.0f} px text" for size in small]
            if found:
                unreadable[(key, state["title"])] = found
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
        unreadable: dict = {}
        slides = _tallest_slides(page, ARTIFACTS / f"{notebook.stem}-tallest-slide-1280x720.png",
                                 unreadable)
        assert len(slides) == _slide_count(notebook), (
            f"stepped through {len(slides)} slides, the notebook has {_slide_count(notebook)}")
        too_tall = {key: state for key, state in slides.items()
                    if state["bottom"] > SCREEN["height"]}
        assert not too_tall, (
            f"{notebook.name}: slides reaching below {SCREEN['height']} px: "
            + "; ".join(f"{key} '{state['title']}' to {state['bottom']:.0f} px"
                        for key, state in sorted(too_tall.items())))
        # footers: JupyterLab's "Click to add a cell." bar; midWord: output lines broken
        # inside a word; under: text or pictures under the navigation arrows; smallLabels:
        # a 3D figure's labels smaller than the body text; smallFigures: a 3D figure not as
        # large as its slide allows.
        assert not unreadable, (
            f"{notebook.name}: slides hard to read: "
            + "; ".join(f"{key} '{title}': {found}"
                        for (key, title), found in sorted(unreadable.items())))
    finally:
        context.close()
        if notebook.read_bytes() != committed:
            notebook.write_bytes(committed)
