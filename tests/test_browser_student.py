"""A student follows the start page into their own copy of the exercises (1280×720).

JupyterLab is started as the README says (``make lab``, through the fixtures of
``test_browser.py``, on a copy of ``notebooks/``). To stand for a hub, where nobody runs
``make lab``, the copies it made are removed first. Then, in headless Chromium at
1280×720 with the file browser open, as a student would:

1. open the start page and run its first cell: it makes the copies in ``my_exercises/``
   and says so;
2. click the start page's link to the first exercise set: the notebook that opens is
   the student's copy, ``my_exercises/01_point_onto_plane.ipynb``, not the lecturer's
   ``exercises/student/…``;
3. run all its cells, type an answer into the first exercise cell, run it (its check says ✓) and save:
   the answer is in the copy, and the lecturer's student notebook is unchanged.

Screenshots go to ``test-artifacts/browser/``.
"""

from __future__ import annotations

import shutil

import nbformat
import pytest

from test_browser import ARTIFACTS, _menu, browser, chromium_path, lab_server  # noqa: F401

SCREEN = {"width": 1280, "height": 720}
FIRST_SET = "01_point_onto_plane.ipynb"
ANSWER = "a_warm_up = 3"


def _accept_kernel_dialog(page) -> None:
    try:  # a first open may ask for a kernel; the default is Python 3
        page.locator(".jp-Dialog .jp-mod-accept").click(timeout=5_000)
    except Exception:  # noqa: BLE001 - no dialog is the usual case
        pass


def _idle(panel) -> None:
    panel.locator('.jp-Notebook-ExecutionIndicator[data-status="idle"]').wait_for(
        state="attached", timeout=60_000)


@pytest.fixture
def student_page(lab_server, browser):  # noqa: F811
    base, token, served = lab_server
    shutil.rmtree(served / "my_exercises", ignore_errors=True)  # a hub: no `make lab` ran
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    context = browser.new_context(viewport=SCREEN)
    page = context.new_page()
    try:
        page.goto(f"{base}/lab/workspaces/student/tree/index.ipynb?reset&token={token}",
                  timeout=60_000)
        page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=60_000)
        _accept_kernel_dialog(page)
        _idle(page.locator(".jp-NotebookPanel").first)
        yield page, served
    finally:
        context.close()


def test_a_student_follows_the_start_page_into_their_own_copy(student_page):
    page, served = student_page
    try:
        _follow_the_start_page(page, served)
    except BaseException:
        page.screenshot(path=str(ARTIFACTS / "student-copy-1280x720-failure.png"))
        raise


def _follow_the_start_page(page, served) -> None:
    lecturers = (served / "exercises" / "student" / FIRST_SET).read_bytes()
    assert page.locator(".jp-FileBrowser").is_visible()

    # 1. The start page's first code cell makes the copies.
    first_cell = page.locator(".jp-CodeCell").first
    assert "course.exercises copy" in first_cell.inner_text()
    first_cell.locator(".jp-InputArea-editor").click()
    page.keyboard.press("Shift+Enter")
    first_cell.locator(".jp-OutputArea-output", has_text=f"{FIRST_SET}: new").wait_for(
        timeout=60_000)
    assert (served / "my_exercises" / FIRST_SET).is_file()
    page.screenshot(path=str(ARTIFACTS / "student-start-page-1280x720.png"))

    # 2. Its link to the first set opens the student's copy.
    link = page.locator(".jp-RenderedMarkdown a", has_text=f"my_exercises/{FIRST_SET}")
    assert link.count() == 1, page.evaluate(
        "() => [...document.querySelectorAll('.jp-RenderedMarkdown a')].map(a => a.getAttribute('href'))")
    link.scroll_into_view_if_needed()
    link.click()
    tab = page.locator(".lm-TabBar-tab.jp-mod-current .lm-TabBar-tabLabel", has_text=FIRST_SET)
    tab.first.wait_for(timeout=60_000)
    _accept_kernel_dialog(page)
    # The copy opens clean: no outputs, no run numbers (before anything runs in it).
    copy_panel = page.locator(".jp-NotebookPanel", has_text="Exercises 1: a point onto a plane")
    copy_panel.locator(".jp-CodeCell").first.wait_for(timeout=30_000)
    assert copy_panel.count() == 1
    assert copy_panel.locator(".jp-OutputArea-output").count() == 0
    page.wait_for_function(
        """(name) => {
            const title = document.querySelector('.lm-TabBar-tab.jp-mod-current');
            return title && title.getAttribute('title') &&
                   title.getAttribute('title').includes('my_exercises/' + name);
        }""", arg=FIRST_SET, timeout=30_000)
    current_path = page.locator(".lm-TabBar-tab.jp-mod-current").first.get_attribute("title")
    assert f"my_exercises/{FIRST_SET}" in current_path
    assert "exercises/student" not in current_path
    _idle(copy_panel)
    # The README's way to work: Run All first, then answer.
    _menu(page, "Run", "Run All Cells")
    copy_panel.locator(".jp-OutputArea-output", has_text="not answered yet").first.wait_for(
        timeout=60_000)
    page.wait_for_timeout(1_000)
    _idle(copy_panel)

    # 3. An answer typed into the first exercise cell is checked there and saved in the copy.
    cells = copy_panel.locator(".jp-CodeCell")
    position = next(index for index in range(cells.count())
                    if "a_warm_up = ..." in cells.nth(index).inner_text())
    exercise = cells.nth(position)  # by position: its text changes as the student types
    exercise.scroll_into_view_if_needed()
    editor = exercise.locator(".jp-InputArea-editor .cm-content")
    editor.click()
    page.keyboard.press("Control+a")
    source = next(cell.source for cell in nbformat.read(served / "my_exercises" / FIRST_SET,
                                                         as_version=4).cells
                  if "a_warm_up = ..." in cell.source)
    page.keyboard.insert_text(source.replace("a_warm_up = ...  # your answer here", ANSWER))
    page.keyboard.press("Shift+Enter")
    exercise.locator(".jp-OutputArea-output", has_text="✓").wait_for(timeout=60_000)
    exercise.scroll_into_view_if_needed()
    page.screenshot(path=str(ARTIFACTS / "student-own-copy-1280x720.png"))
    page.keyboard.press("Control+s")
    page.wait_for_function(
        """() => !document.querySelector('.lm-TabBar-tab.jp-mod-current.jp-mod-dirty')""",
        timeout=30_000)
    saved = nbformat.read(served / "my_exercises" / FIRST_SET, as_version=4)
    assert any(ANSWER in cell.source.split("\n") for cell in saved.cells)
    assert (served / "exercises" / "student" / FIRST_SET).read_bytes() == lecturers
