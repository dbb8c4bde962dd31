"""The explorers of notebook 08 on a lecture-hall screen: 1280×720, file browser open.

JupyterLab is started exactly as the README says (``make lab``, through the fixtures of
``test_browser.py``), notebook 08 is opened in headless Chromium with a 1280×720
viewport and JupyterLab's file browser open beside it (as it is on the first screen),
and all cells are run (Run → Run All Cells), as a lecturer would.

Then, for each of the three explorers:

* every number is readable: each slider's read-out and each number of the table is
  whole (three decimals, all three coordinates of a point) and lies entirely inside
  the notebook's visible width and inside every box of the explorer that could clip
  it;
* where the figure and the controls do not fit side by side, the controls are under
  the figure, not cut off beside it;
* what ``set()`` did in the cells after it is what the page shows: after Run All the
  sliders' read-outs and the numbers are those the notebook's ``set`` calls chose
  (notebook 08 sets z₀ = 2.5, l = 4 and aim up = 10°), also after the browser has
  drawn the sliders and sent its first messages back.

Each explorer fits that screen whole: scrolled to its top, its figure, every slider and
every number are inside the notebook's visible area at once (the figure sits beside the
controls, at the width they leave).

Then the same notebook is presented as slides (RISE, Alt + R), with the cells' widgets
live:

* in the panel Alt + R opens, the three explorers are widgets (sliders and numbers), not
  the static picture of their state;
* in the slideshow at 1280×720 (what the panel's full-screen button shows), each
  explorer's slide holds the whole explorer on the screen, clear of the navigation
  arrows;
* dragging a slider there moves the numbers and the figure: the table shows new values
  and the figure's pixels change.

The same page checks the workbook's JupyterLab set-up (``jupyter-config/``) on that
screen: every file name in the file browser is shown whole, and output text wraps
between words, not inside them.

A screenshot of each explorer goes to ``test-artifacts/browser/``. The server runs on
a copy of ``notebooks/`` (see ``test_browser.lab_server``), so the committed notebook
stays as it is.
"""

from __future__ import annotations

import re

import pytest

import io
import time

from test_browser import (ARTIFACTS, ROOT, _run_all_cells, _wait_for_all_cells,  # noqa: F401
                          browser, chromium_path, lab_server)

SCREEN = {"width": 1280, "height": 720}
NOTEBOOK = ROOT / "notebooks" / "08_in_the_lecture_hall.ipynb"
SETTLE_MS = 3_000  # the browser's first slider messages reach the kernel and come back
TITLES = ["A point onto a plane", "Perspective: a segment seen from a camera",
          "A ray aimed at a sphere"]
MAX_STEPS = 200  # slides and fragments of notebook 08, with room to spare

# A number of the read-out table: one value or a point, three decimals each, or a word.
NUMBER = re.compile(r"^(—|-?\d+\.\d{3}|\((-?\d+\.\d{3}, ){2}-?\d+\.\d{3}\)|[a-z]+)$")
SLIDER_READOUT = re.compile(r"^-?\d+\.\d{2}$")

# For each element matched by `selector` inside `root`: its text, whether it lies inside
# the visible part of the notebook horizontally, and the first box between it and `root`
# that clips it (overflow other than visible) and does not hold it whole.
_CLIPPING = """([root, selector]) => {
    const notebook = root.closest('.jp-NotebookPanel-notebook') || document.body;
    const visible = notebook.getBoundingClientRect();
    const right = Math.min(visible.right, window.innerWidth);
    return [...root.querySelectorAll(selector)].map(element => {
        const box = element.getBoundingClientRect();
        let clippedBy = null;
        for (let parent = element.parentElement; parent && parent !== root.parentElement;
             parent = parent.parentElement) {
            const style = getComputedStyle(parent);
            const clips = [style.overflowX, style.overflowY].some(value => value !== 'visible');
            if (!clips) continue;
            const outer = parent.getBoundingClientRect();
            if (box.left < outer.left - 1 || box.right > outer.right + 1
                    || box.top < outer.top - 1 || box.bottom > outer.bottom + 1) {
                clippedBy = parent.className || parent.tagName;
                break;
            }
        }
        return {text: element.textContent.trim(), left: box.left, right: box.right,
                width: box.width, insideNotebook: box.left >= visible.left - 1 && box.right <= right + 1,
                clippedBy};
    });
}"""


def _open_and_run_all(page, base: str, token: str) -> None:
    relative = NOTEBOOK.relative_to(ROOT / "notebooks").as_posix()
    page.goto(f"{base}/lab/workspaces/explorers/tree/{relative}?reset&token={token}",
              timeout=60_000)
    page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=60_000)
    try:  # a first open may ask for a kernel; the default is Python 3
        page.locator(".jp-Dialog .jp-mod-accept").click(timeout=5_000)
    except Exception:  # noqa: BLE001 - no dialog is the usual case
        pass
    page.wait_for_selector('.jp-Notebook-ExecutionIndicator[data-status="idle"]',
                           timeout=60_000)
    _run_all_cells(page)
    _wait_for_all_cells(page, NOTEBOOK)
    page.wait_for_timeout(SETTLE_MS)
    page.wait_for_selector('.jp-Notebook-ExecutionIndicator[data-status="idle"]',
                           timeout=60_000)


@pytest.fixture(scope="module")
def explorers_page(lab_server, browser):  # noqa: F811
    """Notebook 08 after Run All at 1280×720 with the file browser open."""
    base, token, _ = lab_server  # the server runs on a copy of notebooks/
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    context = browser.new_context(viewport=SCREEN)
    page = context.new_page()
    try:
        _open_and_run_all(page, base, token)
        yield page
    except BaseException:
        page.screenshot(path=str(ARTIFACTS / "explorers-1280x720-failure.png"))
        raise
    finally:
        context.close()


def _explorers(page):
    outputs = page.locator(".jp-OutputArea-output", has=page.locator(".widget-image"))
    assert outputs.count() == 3, f"expected the three explorers, found {outputs.count()}"
    return [outputs.nth(index) for index in range(3)]


def test_the_file_browser_is_open_beside_the_notebook(explorers_page):
    browser_panel = explorers_page.locator(".jp-FileBrowser")
    assert browser_panel.is_visible()
    assert browser_panel.bounding_box()["width"] > 150


def test_every_file_name_in_the_file_browser_is_shown_whole(explorers_page):
    page = explorers_page
    page.locator(".jp-FileBrowser .jp-DirListing-item").first.wait_for(timeout=30_000)
    names = page.evaluate("""() => [...document.querySelectorAll(
            '.jp-FileBrowser .jp-DirListing-item .jp-DirListing-itemText')].map(item => {
        const box = item.getBoundingClientRect();
        const listing = item.closest('.jp-DirListing-content').getBoundingClientRect();
        return {text: item.textContent.trim(), overflow: item.scrollWidth - item.clientWidth,
                right: box.right, listingRight: listing.right};
    })""")
    page.screenshot(path=str(ARTIFACTS / "file-browser-1280x720.png"))
    shown = {name["text"] for name in names}
    for notebook in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        assert notebook.name in shown, f"{notebook.name} is not shown whole ({sorted(shown)})"
    for name in names:
        assert name["overflow"] <= 0, f"{name['text']!r} is cut off by {name['overflow']} px"
        assert name["right"] <= name["listingRight"] + 1, f"{name['text']!r} runs past the list"


def test_output_text_wraps_between_words(explorers_page):
    """JupyterLab's own rule breaks output lines at any letter ("the c" / "amera")."""
    style = explorers_page.evaluate("""() => {
        const pre = document.querySelector('.jp-OutputArea-output pre');
        const computed = getComputedStyle(pre);
        return {wordBreak: computed.wordBreak, overflowWrap: computed.overflowWrap};
    }""")
    assert style["wordBreak"] != "break-all"
    assert style["overflowWrap"] in ("anywhere", "break-word")  # long words still fit


@pytest.mark.parametrize("index", range(3), ids=["point-onto-plane", "perspective", "ray-sphere"])
def test_every_number_of_an_explorer_is_readable(explorers_page, index):
    page = explorers_page
    explorer = _explorers(page)[index]
    explorer.scroll_into_view_if_needed(timeout=10_000)
    root = explorer.element_handle()
    numbers = page.evaluate(_CLIPPING, [root, ".widget-html-content td:last-child code"])
    readouts = page.evaluate(_CLIPPING, [root, ".widget-readout"])
    explorer.screenshot(path=str(ARTIFACTS / f"explorer{index}-1280x720.png"), timeout=10_000)
    assert len(numbers) >= 6 and len(readouts) == 4 + 2 * (index == 0)
    for item in numbers:
        assert NUMBER.match(item["text"]), f"number shown as {item['text']!r}"
    for item in readouts:
        assert SLIDER_READOUT.match(item["text"]), f"slider read-out shown as {item['text']!r}"
    for item in numbers + readouts:
        assert item["width"] > 0, f"{item['text']!r} is not displayed"
        assert item["insideNotebook"], (
            f"{item['text']!r} reaches past the notebook's visible width "
            f"({item['left']:.0f}..{item['right']:.0f} px)")
        assert item["clippedBy"] is None, f"{item['text']!r} is cut off by {item['clippedBy']}"


@pytest.mark.parametrize("index", range(3), ids=["point-onto-plane", "perspective", "ray-sphere"])
def test_controls_sit_beside_the_figure_or_under_it(explorers_page, index):
    explorer = _explorers(explorers_page)[index]
    figure = explorer.locator(".widget-image").bounding_box()
    sliders = explorer.locator(".widget-slider")
    for number in range(sliders.count()):
        box = sliders.nth(number).bounding_box()
        beside = box["x"] >= figure["x"] + figure["width"] - 1
        under = box["y"] >= figure["y"] + figure["height"] - 1
        assert beside or under, f"slider {number} overlaps the figure"
        assert box["x"] + box["width"] <= SCREEN["width"], f"slider {number} is off the screen"


def _slider_readouts(explorer) -> list[str]:
    readouts = explorer.locator(".widget-readout")
    return [readouts.nth(index).inner_text().strip() for index in range(readouts.count())]


def _table(explorer) -> dict[str, str]:
    rows = explorer.locator(".widget-html-content tr")
    table = {}
    for index in range(rows.count()):
        cells = rows.nth(index).locator("td")
        table[cells.nth(0).inner_text().strip()] = cells.nth(1).inner_text().strip()
    return table


def test_set_moves_the_sliders_and_numbers_after_run_all(explorers_page):
    plane, camera, sphere = _explorers(explorers_page)
    # Cell: plane_explorer.set(tilt=0.0, offset=0.0, z=2.5): P = (1, 0.5, 2.5) above the
    # plane z = 0, so a = 2.5 and P₁ = (1, 0.5, 0).
    assert _slider_readouts(plane) == ["1.00", "0.50", "2.50", "0.00", "30.00", "0.00"]
    numbers = _table(plane)
    assert numbers["a (distance P to plane)"] == "2.500"
    assert numbers["P₁ = P + a·v̂"] == "(1.000, 0.500, 0.000)"
    # Cell: camera_explorer.set(l=...) for l = 1, 2, 4; the last one stays.
    assert _slider_readouts(camera)[3] == "4.00"
    # Cell: sphere_explorer.set(aim_right=0, aim_up=10, distance=6, r=1.5).
    assert _slider_readouts(sphere) == ["0.00", "10.00", "6.00", "1.50"]
    assert _table(sphere)["case"] == "two"


def test_a_slider_moved_after_set_moves_the_numbers(explorers_page):
    """A real move after set() still counts: the stale-echo guard lets it through."""
    page = explorers_page
    plane = _explorers(page)[0]
    plane.scroll_into_view_if_needed(timeout=10_000)
    handle = plane.locator(".widget-slider .noUi-handle").nth(2)  # z₀, set to 2.5
    handle.focus(timeout=10_000)
    page.keyboard.press("ArrowDown")  # one step of 0.05
    page.wait_for_function(
        """(element) => [...element.querySelectorAll('.widget-html-content td')]
               .some(cell => cell.textContent.trim() === '2.450')""",
        arg=plane.element_handle(), timeout=30_000, polling=200)
    assert _slider_readouts(plane)[2] == "2.45"


# The boxes of an explorer's parts: its figure, every slider and every row of numbers.
_PARTS = """(root) => {
    const box = element => {
        const r = element.getBoundingClientRect();
        return {left: r.left, top: r.top, right: r.right, bottom: r.bottom};
    };
    return [['figure', root.querySelector('.widget-image')],
            ...[...root.querySelectorAll('.widget-slider')].map((e, i) => [`slider ${i}`, e]),
            ...[...root.querySelectorAll('.widget-html-content tr')].map(
                e => [`row "${e.textContent.trim().slice(0, 24)}"`, e])]
        .map(([name, element]) => ({name, ...box(element)}));
}"""


def _outside(parts: list[dict], area: dict) -> list[str]:
    return [f"{part['name']} at ({part['left']:.0f}, {part['top']:.0f})"
            f"..({part['right']:.0f}, {part['bottom']:.0f})" for part in parts
            if part["left"] < area["left"] - 1 or part["right"] > area["right"] + 1
            or part["top"] < area["top"] - 1 or part["bottom"] > area["bottom"] + 1]


@pytest.mark.parametrize("index", range(3), ids=["point-onto-plane", "perspective", "ray-sphere"])
def test_a_whole_explorer_is_on_the_screen_at_once(explorers_page, index):
    """Scrolled to its top, figure, sliders and numbers are all in the notebook's view."""
    page = explorers_page
    explorer = _explorers(page)[index]
    explorer.evaluate("element => element.scrollIntoView({block: 'start'})")
    page.wait_for_timeout(300)
    area = explorer.evaluate("""element => {
        const r = element.closest('.jp-NotebookPanel-notebook').getBoundingClientRect();
        return {left: r.left, top: r.top, right: Math.min(r.right, window.innerWidth),
                bottom: Math.min(r.bottom, window.innerHeight)};
    }""")
    parts = explorer.evaluate(_PARTS)
    page.screenshot(path=str(ARTIFACTS / f"explorer{index}-whole-1280x720.png"))
    assert len(parts) >= 1 + 4 + 6
    assert _outside(parts, area) == [], f"{TITLES[index]}: parts outside the notebook's view"


# --------------------------------------------------------------------------------------
# The explorers in the slideshow (RISE). These tests come last: Alt + R splits the page.
# --------------------------------------------------------------------------------------


def _present_slide(page):
    return page.locator(".reveal .slides section.present").last


def _go_to_explorer_slide(page, title: str):
    """Step with the space bar to the slide of the explorer ``title``, every fragment
    shown; the slide's element."""
    for _ in range(MAX_STEPS):
        slide = _present_slide(page)
        headings = slide.locator(".widget-html-content b", has_text=title)
        if headings.count():
            while slide.locator(".fragment:not(.visible)").count():
                page.keyboard.press("Space")
                page.wait_for_timeout(100)
            page.wait_for_timeout(500)
            return slide.element_handle()
        page.keyboard.press("Space")
        page.wait_for_timeout(80)
    raise AssertionError(f"no slide shows the explorer {title!r}")


def _changed_fraction(before: bytes, after: bytes) -> float:
    """The fraction of pixels that differ clearly between two screenshots."""
    import numpy as np
    from PIL import Image

    first, second = (np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
                     for png in (before, after))
    assert first.shape == second.shape
    return float((np.abs(first - second).sum(axis=2) > 30).mean())


@pytest.fixture(scope="module")
def slideshow(explorers_page):
    """Notebook 08 as slides at 1280×720, after Run All, in the same kernel.

    Alt + R (which saves the notebook first, so the slideshow finds the explorers'
    widgets in the kernel) opens the panel beside the notebook; the same slideshow at
    full size is what the panel's full-screen button shows, opened here in a page of
    its own (a headless browser has no full screen).
    """
    page = explorers_page
    page.locator(".jp-NotebookPanel .jp-Cell").first.click()
    page.keyboard.press("Escape")  # command mode, where Alt + R is bound
    page.keyboard.press("Alt+r")
    deadline = time.monotonic() + 30
    panel = None
    while panel is None and time.monotonic() < deadline:
        panel = next((frame for frame in page.frames if "/rise/" in frame.url), None)
        page.wait_for_timeout(250)
    assert panel is not None, "Alt + R did not open the RISE slides"
    panel.wait_for_selector(".reveal .slides > section", timeout=30_000)
    base = page.url.split("/lab/")[0]
    full = page.context.new_page()
    try:
        full.goto(f"{base}/rise/{NOTEBOOK.name}", timeout=60_000)
        full.wait_for_selector(".reveal .slides > section.present", timeout=60_000)
        full.wait_for_selector(".reveal .widget-image", state="attached", timeout=60_000)
        full.wait_for_timeout(1_500)
        full.locator(".reveal").click(position={"x": 5, "y": 5})
        yield panel, full
    except BaseException:
        full.screenshot(path=str(ARTIFACTS / "explorers-slides-1280x720-failure.png"))
        raise
    finally:
        full.close()


def test_the_explorers_are_widgets_in_the_slideshow_panel(slideshow, explorers_page):
    """Not the static picture of their state: sliders, numbers and the widget's figure."""
    panel, _ = slideshow
    panel.wait_for_selector(".reveal .widget-image", state="attached", timeout=60_000)
    explorers = panel.locator(".jp-OutputArea-output", has=panel.locator(".widget-image"))
    assert explorers.count() == 3
    for index in range(3):
        assert explorers.nth(index).locator(".widget-slider").count() >= 4
        assert explorers.nth(index).locator(".widget-html-content td").count() >= 12
    text = panel.locator(".reveal").inner_text()
    assert "Error displaying widget" not in text
    explorers_page.screenshot(path=str(ARTIFACTS / "explorers-slideshow-panel-1280x720.png"))


@pytest.mark.parametrize("index", range(3), ids=["point-onto-plane", "perspective", "ray-sphere"])
def test_an_explorer_slide_shows_the_whole_explorer(slideshow, index):
    _, page = slideshow
    slide = _go_to_explorer_slide(page, TITLES[index])
    output = slide.query_selector(".jp-OutputArea-output:has(.widget-image)")
    parts = output.evaluate(_PARTS)
    page.screenshot(path=str(ARTIFACTS / f"explorer{index}-slide-1280x720.png"))
    screen = {"left": 0, "top": 0, "right": SCREEN["width"], "bottom": SCREEN["height"]}
    assert _outside(parts, screen) == [], f"{TITLES[index]}: parts off the slide"
    arrows = page.locator(".reveal .controls").bounding_box()
    under = [part["name"] for part in parts
             if part["right"] > arrows["x"] and part["bottom"] > arrows["y"]]
    assert under == [], f"{TITLES[index]}: under the navigation arrows"


def test_dragging_a_slider_in_the_slideshow_moves_the_numbers_and_the_figure(slideshow):
    _, page = slideshow
    slide = _go_to_explorer_slide(page, TITLES[2])
    output = slide.query_selector(".jp-OutputArea-output:has(.widget-image)")
    figure = output.query_selector(".widget-image")
    table = output.query_selector_all(".widget-html-content")[-1]
    numbers_before, picture_before = table.inner_text(), figure.screenshot()
    handle = output.query_selector_all(".widget-slider .noUi-handle")[1]  # aim up
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 30, y, steps=6)
    page.mouse.up()
    page.wait_for_function("([element, old]) => element.innerText !== old",
                           arg=[table, numbers_before], timeout=30_000, polling=200)
    page.wait_for_timeout(1_000)  # the new picture arrives after the numbers
    picture_after = figure.screenshot()
    page.screenshot(path=str(ARTIFACTS / "explorer2-slide-after-drag-1280x720.png"))
    readouts = [element.inner_text() for element in output.query_selector_all(".widget-readout")]
    assert float(readouts[1]) > 10.0, f"aim up still shows {readouts[1]}"
    assert table.inner_text() != numbers_before
    assert _changed_fraction(picture_before, picture_after) > 0.002, "the figure did not change"
