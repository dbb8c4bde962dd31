"""The workbook in a real browser: JupyterLab as the README starts it, and an exported figure.

1. Start JupyterLab with the README's command, ``make lab`` (on 127.0.0.1, with a
   token), open a lecture notebook with a 3D figure and notebook 08 (the explorers)
   in headless Chromium, run all cells, and check that no cell shows an error and
   that the figures are on screen: images with pixels that are not background.
2. Export the course page with ``course.export`` and open every page from
   ``file://`` with every other request blocked: no console error, no blocked
   request, and the vtk.js canvases draw their scenes.

Screenshots go to ``test-artifacts/browser/``. Chromium is the Debian package
(``apt-get install chromium``), driven by Playwright with ``executable_path``.
Without it the tests skip with the install command, except in CI (``CI=true``),
where a missing browser fails them. Linux only: the test uses ``make``, Debian's
Chromium and ``/proc``.

JupyterLab serves a temporary copy of ``notebooks/`` (``make lab NOTEBOOK_DIR=…``),
so that nothing the browser saves (RISE saves before it shows slides) reaches the
repository, whatever ends the test. The server runs in its own session with its own
port, token, workspace, settings and runtime folders (through ``JUPYTER_CONFIG_DIR``).
A watcher process (``tests/process_tree.py``) notes every process below it, the
kernels in their own sessions included, and stops them all when the test ends, also
when the test process is killed.
"""

from __future__ import annotations

import io
import json
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import process_tree
from browser_support import CHROMIUM_FLAGS, free_port, wait_until_answering, write_isolated_config

# make, Debian's Chromium, process sessions and /proc: Linux only, as the docstring says.
pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="Linux only: make lab, Debian's Chromium and /proc")

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts" / "browser"
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")

NOTEBOOK_RUN_SECONDS = 90
VIEWPORT = {"width": 1280, "height": 900}

# The error outputs JupyterLab renders: stderr streams and tracebacks both carry the
# stderr MIME type; a widget whose model is missing says so in text.
ERROR_OUTPUTS = ('.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"], '
                 '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.error"]')


def _require_browser():
    """Playwright's sync API and the system Chromium, or skip (fail in CI)."""
    problem = None
    try:
        from playwright.sync_api import sync_playwright  # noqa: F401
    except ImportError:
        problem = "Playwright for Python is not installed (pip install playwright)"
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if problem is None and chromium is None:
        problem = ("Chromium is not installed; install it with `sudo apt-get install chromium` "
                   "(make test run as root installs it)")
    if problem is not None:
        if IN_CI:
            pytest.fail(f"CI must run the browser test: {problem}")
        pytest.skip(f"browser test skipped: {problem}")
    return chromium


def _non_background_fraction(png: bytes) -> float:
    """The fraction of pixels that differ clearly from the picture's corner pixel."""
    import numpy as np
    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    background = pixels[0, 0]
    different = np.abs(pixels - background).sum(axis=2) > 30
    return float(different.mean())


@pytest.fixture(scope="module")
def chromium_path():
    return _require_browser()


def start_watched(command: list[str], **popen) -> subprocess.Popen:
    """Start ``command`` in a session of its own, with a watcher that stops its whole
    tree when this process ends, however it ends (see ``tests/process_tree.py``)."""
    process = subprocess.Popen(command, start_new_session=True, **popen)
    process.watcher = subprocess.Popen(
        [sys.executable, str(Path(process_tree.__file__)), str(os.getpid()), str(process.pid)],
        start_new_session=True, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    return process


# A stand-in for ``make lab``: a server that starts a "kernel" in a session of its own,
# as jupyter_client does, then waits.
_FAKE_SERVER = """
import subprocess, sys, time
kernel = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"],
                          start_new_session=True)
print(kernel.pid, flush=True)
time.sleep(600)
"""

# A stand-in for the test process: starts the fake server as the fixture does, says
# the server's and the kernel's pids, and waits to be killed.
_FAKE_TEST_PROCESS = """
import subprocess, sys
sys.path.insert(0, sys.argv[1])
import test_browser
server = test_browser.start_watched([sys.executable, "-c", sys.argv[2]], stdout=subprocess.PIPE)
kernel = server.stdout.readline().strip().decode()
print(server.pid, kernel, flush=True)
import time; time.sleep(600)
"""


@pytest.mark.parametrize("signal_name", ["SIGTERM", "SIGKILL"])
def test_killing_the_test_process_stops_the_server_and_its_kernels(signal_name):
    """A CI timeout or a kill during the browser test leaves no server and no kernel."""
    sig = getattr(signal, signal_name)
    test_process = subprocess.Popen(
        [sys.executable, "-c", _FAKE_TEST_PROCESS, str(Path(__file__).parent), _FAKE_SERVER],
        stdout=subprocess.PIPE, cwd=ROOT)
    try:
        server, kernel = (int(pid) for pid in test_process.stdout.readline().split())
        assert process_tree.alive(server) and process_tree.alive(kernel)
        assert os.getsid(kernel) != os.getsid(server)  # out of the server's session
        time.sleep(3 * process_tree.POLL_SECONDS)  # the watcher notes the tree
        test_process.send_signal(sig)
        test_process.wait(timeout=10)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and (process_tree.alive(server)
                                               or process_tree.alive(kernel)):
            time.sleep(0.1)
        assert not process_tree.alive(server), "the server outlived the test process"
        assert not process_tree.alive(kernel), "the kernel outlived the test process"
    finally:
        test_process.kill()
        test_process.wait()
        test_process.stdout.close()


def stop_watched(process: subprocess.Popen) -> None:
    """Stop the process, everything below it, and the kernels in their own sessions."""
    process_tree.stop_tree(process.pid)
    for stopped in (process, process.watcher):  # the watcher ends when the server has
        try:
            stopped.wait(timeout=15)
        except subprocess.TimeoutExpired:
            stopped.kill()
            stopped.wait()


@pytest.fixture(scope="module")
def lab_server(chromium_path, tmp_path_factory):
    """``make lab`` on a free port with a fresh token, serving a copy of the notebooks;
    yields (base URL, token, the served folder)."""
    home = tmp_path_factory.mktemp("lab")
    served = home / "notebooks"
    shutil.copytree(ROOT / "notebooks", served,
                    ignore=shutil.ignore_patterns("my_exercises", "backups", ".ipynb_checkpoints"))
    port = free_port()
    token = secrets.token_hex(16)
    environment = {**os.environ, **write_isolated_config(home, port, token)}
    environment.pop("COURSE_FIGURES_BACKEND", None)  # the README's default: static
    log = home / "make-lab.log"
    with log.open("wb") as output:
        process = start_watched(["make", "lab", f"NOTEBOOK_DIR={served}"], cwd=ROOT,
                                env=environment, stdout=output, stderr=subprocess.STDOUT)
    try:
        base = f"http://127.0.0.1:{port}"
        wait_until_answering(process, f"{base}/api/status?token={token}", log)
        yield base, token, served
    finally:
        stop_watched(process)
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(log, ARTIFACTS / "make-lab.log")


@pytest.fixture(scope="module")
def browser(chromium_path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=chromium_path, headless=True,
                                              args=CHROMIUM_FLAGS)
        try:
            yield launched
        finally:
            launched.close()


def _shows_3d_figure(cell: dict) -> bool:
    """A code cell that calls course.figures and stores the picture of a PyVista scene."""
    source = "".join(cell.get("source", ""))
    if cell["cell_type"] != "code" or "figures." not in source:
        return False
    return any("image/png" in output.get("data", {}) for output in cell.get("outputs", []))


def _lecture_notebook_with_figure() -> Path | None:
    """The first lecture notebook (before 08) that shows a 3D figure, if one exists."""
    for path in sorted((ROOT / "notebooks").glob("0[0-7]_*.ipynb")):
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        if any(_shows_3d_figure(cell) for cell in cells):
            return path
    return None


def _notebooks_to_open() -> list[Path]:
    chosen = [ROOT / "notebooks" / "08_in_the_lecture_hall.ipynb"]
    lecture = _lecture_notebook_with_figure()
    if lecture is not None:
        chosen.insert(0, lecture)
    return chosen


def _menu(page, menu: str, item: str) -> None:
    page.locator(".lm-MenuBar-itemLabel", has_text=re.compile(f"^{menu}$")).click()
    page.locator(".lm-Menu-itemLabel", has_text=re.compile(f"^{re.escape(item)}$")).click()


def _run_all_cells(page) -> None:
    # The stored outputs carry execution counts too: clear them first, so that a
    # numbered prompt means "ran in this kernel".
    _menu(page, "Edit", "Clear Outputs of All Cells")
    page.wait_for_function(
        """() => [...document.querySelectorAll('.jp-CodeCell .jp-InputArea-prompt')]
                  .every(p => !/\\d/.test(p.textContent))""", timeout=10_000)
    _menu(page, "Run", "Run All Cells")


def _wait_for_all_cells(page, notebook: Path) -> None:
    """Until every code cell has an execution count and the kernel is idle."""
    code_cells = sum(1 for cell in json.loads(notebook.read_text(encoding="utf-8"))["cells"]
                     if cell["cell_type"] == "code")
    page.wait_for_function(
        """(expected) => {
            const panel = [...document.querySelectorAll('.jp-NotebookPanel')]
                .find(candidate => candidate.offsetParent !== null);
            if (!panel) return false;
            const prompts = [...panel.querySelectorAll('.jp-CodeCell .jp-InputArea-prompt')];
            const done = prompts.filter(p => /\\[\\d+\\]/.test(p.textContent));
            const indicator = panel.querySelector('.jp-Notebook-ExecutionIndicator');
            const idle = !indicator || indicator.dataset.status === 'idle';
            return prompts.length === expected && done.length === expected && idle;
        }""",
        arg=code_cells, timeout=NOTEBOOK_RUN_SECONDS * 1000, polling=500)


def _check_explorers(page) -> None:
    """Three explorers with their numbers; a slider moved by keyboard changes the picture."""
    views = page.locator(".jp-OutputArea-output .widget-image")
    assert views.count() == 3
    text = page.locator(".jp-Notebook").inner_text()
    for number in ("a (distance P to plane)", "t = |P₁Q₁|", "b² − 4ac", "case"):
        assert number in text
    explorer = page.locator(".jp-OutputArea-output", has=page.locator(".widget-image")).last
    explorer.scroll_into_view_if_needed(timeout=10_000)
    view = explorer.locator(".widget-image")
    before = view.get_attribute("src")
    handle = explorer.locator(".widget-slider .noUi-handle").first
    handle.focus(timeout=10_000)
    for _ in range(10):
        page.keyboard.press("ArrowUp")
    page.wait_for_function("([element, old]) => element.getAttribute('src') !== old",
                           arg=[view.element_handle(), before], timeout=30_000, polling=200)
    explorer.screenshot(path=str(ARTIFACTS / "08_in_the_lecture_hall-explorer.png"),
                        timeout=10_000)


def _check_slides(page, notebook: Path) -> None:
    """Alt + R presents the notebook with RISE: one slide per slide-type cell."""
    cells = json.loads(notebook.read_text(encoding="utf-8"))["cells"]
    slides = sum(1 for cell in cells
                 if cell["metadata"].get("slideshow", {}).get("slide_type") == "slide")
    assert slides > 0, f"{notebook.name} has no slide metadata"
    page.locator(".jp-NotebookPanel .jp-Cell").first.click()
    page.keyboard.press("Escape")  # command mode, where Alt + R is bound
    page.keyboard.press("Alt+r")
    deadline = time.monotonic() + 30
    frame = None
    while frame is None and time.monotonic() < deadline:
        frame = next((f for f in page.frames if "/rise/" in f.url), None)
        page.wait_for_timeout(250)
    assert frame is not None, "Alt + R did not open the RISE slides"
    frame.wait_for_selector(".reveal .slides > section", timeout=30_000)
    assert frame.locator(".reveal .slides > section").count() == slides
    page.wait_for_timeout(1_000)
    page.screenshot(path=str(ARTIFACTS / f"{notebook.stem}-slides.png"))


@pytest.mark.parametrize("notebook", _notebooks_to_open(), ids=lambda path: path.stem)
def test_notebook_runs_in_jupyterlab(lab_server, browser, notebook):
    base, token, served = lab_server
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    # RISE saves the notebook before it renders the slides (autosave being off does not
    # stop it): the server has a copy, and the repository's file stays as committed.
    committed = notebook.read_bytes()
    relative = notebook.relative_to(ROOT / "notebooks").as_posix()
    notebook = served / relative
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    try:
        # A fresh workspace per notebook: only this notebook is open.
        page.goto(f"{base}/lab/workspaces/{notebook.stem}/tree/{relative}?reset&token={token}",
                  timeout=60_000)
        page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=60_000)
        # The first open of a notebook may ask for a kernel; the default is Python 3.
        try:
            page.locator(".jp-Dialog .jp-mod-accept").click(timeout=5_000)
        except Exception:  # noqa: BLE001 - no dialog is the usual case
            pass
        page.wait_for_selector('.jp-Notebook-ExecutionIndicator[data-status="idle"]',
                               timeout=60_000)
        _run_all_cells(page)
        _wait_for_all_cells(page, notebook)
        page.wait_for_timeout(1_000)  # the last widget views attach their images

        errors = page.locator(ERROR_OUTPUTS)
        texts = [errors.nth(i).inner_text()[:500] for i in range(errors.count())]
        assert texts == [], f"cells of {notebook.name} show errors:\n" + "\n---\n".join(texts)
        page_text = page.locator(".jp-Notebook").inner_text()
        assert "Error displaying widget" not in page_text

        figures = page.locator(".jp-OutputArea-output img, .jp-OutputArea-output canvas")
        assert figures.count() > 0, f"{notebook.name} shows no image or canvas"
        drawn = []
        largest, largest_area = 0, 0.0
        for index in range(figures.count()):
            figure = figures.nth(index)
            figure.scroll_into_view_if_needed(timeout=10_000)
            box = figure.bounding_box()
            if box is None or box["width"] < 100 or box["height"] < 100:
                continue  # icons, not figures
            if box["width"] * box["height"] > largest_area:
                largest, largest_area = index, box["width"] * box["height"]
            picture = figure.screenshot(timeout=10_000)
            drawn.append(_non_background_fraction(picture))
            if index < 6:
                (ARTIFACTS / f"{notebook.stem}-figure{index}.png").write_bytes(picture)
        assert drawn and max(drawn) > 0.02, (
            f"{notebook.name}: no figure with visible content (non-background fractions {drawn})")
        # The artefact: JupyterLab with the largest figure (a 3D scene) in view.
        figures.nth(largest).scroll_into_view_if_needed(timeout=10_000)
        page.screenshot(path=str(ARTIFACTS / f"{notebook.stem}.png"))
        if notebook.stem.startswith("08"):
            _check_explorers(page)
            _check_slides(page, notebook)
    except BaseException:
        # What the browser showed when the test failed: the first thing to look at.
        page.screenshot(path=str(ARTIFACTS / f"{notebook.stem}-failure.png"))
        raise
    finally:
        context.close()
    assert (ROOT / "notebooks" / relative).read_bytes() == committed


@pytest.fixture(scope="module")
def exported_site(tmp_path_factory):
    from course import export

    out = tmp_path_factory.mktemp("site") / "site"
    written = export.build_site(out, log=lambda line: None)
    return out, written


def test_every_exported_page_loads_offline_without_errors(browser, exported_site):
    """Every page of the course page from file://, every other request blocked."""
    out, written = exported_site
    pages = [path for path in written if path.suffix == ".html"]
    assert any(path.parent.name == "figures" for path in pages)
    assert any(path.parent.name == "handouts" for path in pages)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    problems: list[str] = []
    context = browser.new_context(viewport={"width": 800, "height": 600})

    def block(route):
        problems.append(f"request to the network: {route.request.url}")
        route.abort()

    context.route(re.compile(r"^(?!file:|data:|blob:|about:)"), block)
    try:
        for path in pages:
            page = context.new_page()
            shown = path.relative_to(out).as_posix()
            page.on("console", lambda message, shown=shown: problems.append(
                f"{shown}: console {message.type}: {message.text}")
                if message.type == "error" else None)
            page.on("pageerror", lambda error, shown=shown: problems.append(
                f"{shown}: page error: {error}"))
            page.on("requestfailed", lambda request, shown=shown: problems.append(
                f"{shown}: failed request {request.url}"))
            page.goto(path.as_uri(), timeout=30_000, wait_until="load")
            if path.parent.name == "figures":
                canvas = page.locator("canvas").first
                canvas.wait_for(timeout=30_000)
                page.wait_for_timeout(1_500)  # vtk.js draws on the next animation frames
                picture = canvas.screenshot(timeout=10_000)
                (ARTIFACTS / f"exported-{path.stem}.png").write_bytes(picture)
                assert _non_background_fraction(picture) > 0.02, shown
                assert page.title() != "", shown
            else:
                # Once MathJax has typeset: no formula reaches out of its cell, and no cell
                # runs into the next (a tall output once covered the next paragraph).
                page.evaluate("() => window.MathJax && MathJax.startup"
                              " ? MathJax.startup.promise.then(() => true) : true")
                problems.extend(f"{shown}: {overlap}" for overlap in page.evaluate(_OVERLAPS))
            page.close()
    finally:
        context.close()
    assert problems == []


_OVERLAPS = """() => {
  const found = [];
  const cells = [...document.querySelectorAll('.jp-Cell')];
  cells.forEach((cell, i) => {
    const box = cell.getBoundingClientRect();
    for (const formula of cell.querySelectorAll('mjx-container')) {
      const r = formula.getBoundingClientRect();
      if (r.height > 0 && r.bottom > box.bottom + 2) found.push(`a formula reaches out of cell ${i}`);
    }
    if (i + 1 < cells.length && box.bottom > cells[i + 1].getBoundingClientRect().top + 2)
      found.push(`cell ${i} runs into cell ${i + 1}`);
  });
  return found;
}"""
