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

from test_browser import (ARTIFACTS, ROOT, _run_all_cells, _wait_for_all_cells,  # noqa: F401
                          browser, chromium_path, lab_server)

SCREEN = {"width": 1280, "height": 720}
NOTEBOOK = ROOT / "notebooks" / "08_in_the_lecture_hall.ipynb"
SETTLE_MS = 3_000  # the browser's first slider messages reach the kernel and come back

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
