"""The workbook in a real browser: JupyterLab as the README starts it, and an exported figure.

1. Start JupyterLab with the README's command, ``make lab`` (on 127.0.0.1, with a
   token), open a lecture notebook with a 3D figure and notebook 08 (the explorers)
   in headless Chromium, run all cells, and check that no cell shows an error and
   that the figures are on screen: images with pixels that are not background.
2. Open a figure exported by ``course.export`` from ``file://`` with the network
   blocked and check that its vtk.js canvas draws the scene.

Screenshots go to ``test-artifacts/browser/``. Chromium is the Debian package
(``apt-get install chromium``), driven by Playwright with ``executable_path``; in
CI (``CI=true``) a missing browser fails the test instead of skipping it.

The server runs in its own process group, with its own port, token, workspace,
settings and runtime folders (through ``JUPYTER_CONFIG_DIR``, so that the command
stays exactly ``make lab``), and is killed at the end whatever happens.
"""

from __future__ import annotations

import io
import json
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts" / "browser"
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")

# Chromium as root, without a network or a GPU (see the project's field notes).
CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync"]

SERVER_START_SECONDS = 120  # includes `make lab`'s set-up check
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
        problem = "Chromium is not installed (apt-get install chromium chromium-driver)"
    if problem is not None:
        if IN_CI:
            pytest.fail(f"CI must run the browser test: {problem}")
        pytest.skip(problem)
    return chromium


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _non_background_fraction(png: bytes) -> float:
    """The fraction of pixels that differ clearly from the picture's corner pixel."""
    import numpy as np
    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    background = pixels[0, 0]
    different = np.abs(pixels - background).sum(axis=2) > 30
    return float(different.mean())


def _write_isolated_config(home: Path, port: int, token: str) -> dict[str, str]:
    """Config and settings folders for one server, as environment variables."""
    config = home / "config"
    settings = home / "settings"
    config.mkdir()
    server = {
        "ServerApp": {"port": port, "port_retries": 0, "open_browser": False},
        "IdentityProvider": {"token": token},
        "LabApp": {"workspaces_dir": str(home / "workspaces"),
                   "user_settings_dir": str(settings)},
        # Checkpoints outside the repository (an absolute folder for every notebook).
        "FileCheckpoints": {"checkpoint_dir": str(home / "checkpoints")},
    }
    for name in ("jupyter_server_config.json", "jupyter_lab_config.json"):
        (config / name).write_text(json.dumps(server))
    user_settings = {
        # Keep every cell in the page, so that all outputs can be inspected.
        "@jupyterlab/notebook-extension/tracker.jupyterlab-settings": {"windowingMode": "none"},
        # Running the cells must never write the notebooks back into the repository.
        "@jupyterlab/docmanager-extension/plugin.jupyterlab-settings": {"autosave": False},
        # No news or update check: there is no network, and no pop-up over the notebook.
        "@jupyterlab/apputils-extension/notification.jupyterlab-settings":
            {"fetchNews": "false", "checkForUpdates": False},
    }
    for relative, values in user_settings.items():
        target = settings / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(values))
    return {"JUPYTER_CONFIG_DIR": str(config), "JUPYTER_RUNTIME_DIR": str(home / "runtime"),
            "JUPYTER_TOKEN": token}


def _wait_until_answering(process: subprocess.Popen, url: str, log: Path) -> None:
    deadline = time.monotonic() + SERVER_START_SECONDS
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise AssertionError(f"`make lab` exited with {process.returncode}:\n"
                                 f"{log.read_text(errors='replace')[-3000:]}")
        try:
            with urllib.request.urlopen(url, timeout=2) as response:
                if response.status == 200:
                    return
        except OSError:
            pass
        time.sleep(0.5)
    raise AssertionError(f"JupyterLab did not answer within {SERVER_START_SECONDS} s:\n"
                         f"{log.read_text(errors='replace')[-3000:]}")


@pytest.fixture(scope="module")
def chromium_path():
    return _require_browser()


@pytest.fixture(scope="module")
def lab_server(chromium_path, tmp_path_factory):
    """``make lab`` on a free port with a fresh token; yields (base URL, token)."""
    home = tmp_path_factory.mktemp("lab")
    port = _free_port()
    token = secrets.token_hex(16)
    environment = {**os.environ, **_write_isolated_config(home, port, token)}
    environment.pop("COURSE_FIGURES_BACKEND", None)  # the README's default: static
    log = home / "make-lab.log"
    with log.open("wb") as output:
        process = subprocess.Popen(["make", "lab"], cwd=ROOT, env=environment, stdout=output,
                                   stderr=subprocess.STDOUT, start_new_session=True)
    try:
        base = f"http://127.0.0.1:{port}"
        _wait_until_answering(process, f"{base}/api/status?token={token}", log)
        yield base, token
    finally:
        # make and the server it started share the new session's process group.
        try:
            os.killpg(process.pid, signal.SIGTERM)
            process.wait(timeout=15)
        except ProcessLookupError:
            pass
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=5)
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
    base, token = lab_server
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    # RISE saves the notebook before it renders the slides (autosave being off does not
    # stop it): keep the committed file as it was, whatever the browser writes.
    committed = notebook.read_bytes()
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    try:
        relative = notebook.relative_to(ROOT / "notebooks").as_posix()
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
        if notebook.read_bytes() != committed:
            notebook.write_bytes(committed)


def test_exported_figure_renders_from_disk(browser):
    from course import export

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    scene = export.SCENES["ray_sphere"]
    plotter = scene.build()
    target = export.export_scene(plotter, ARTIFACTS / "exported-ray-sphere.html", scene.title)
    plotter.close()

    context = browser.new_context(viewport={"width": 800, "height": 600})
    # Offline: any request that leaves the file system fails.
    context.route(re.compile(r"^(https?|wss?)://"), lambda route: route.abort())
    page = context.new_page()
    try:
        page.goto(target.as_uri(), timeout=30_000)
        canvas = page.locator("canvas").first
        canvas.wait_for(timeout=30_000)
        page.wait_for_timeout(1_500)  # vtk.js draws on the next animation frames
        picture = canvas.screenshot(timeout=10_000)
        (ARTIFACTS / "exported-ray-sphere.png").write_bytes(picture)
        assert _non_background_fraction(picture) > 0.02
        assert page.title() == scene.title
    finally:
        context.close()
