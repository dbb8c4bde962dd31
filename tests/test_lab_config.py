"""The workbook's JupyterLab set-up (jupyter-config/): the start page and no news pop-up.

``make lab`` puts jupyter-config/ on JUPYTER_CONFIG_PATH. These tests read the files as
Jupyter does (the config file is run with a ``get_config`` that returns a traitlets
Config) and check what they promise; the browser tests start the server itself.
"""

from __future__ import annotations

import json
import re
import runpy
from pathlib import Path

import nbformat
import pytest
from traitlets.config import Config

ROOT = Path(__file__).resolve().parents[1]
CONFIG_DIR = ROOT / "jupyter-config"


def _lab_config() -> Config:
    config = Config()
    runpy.run_path(str(CONFIG_DIR / "jupyter_server_config.py"),
                   init_globals={"get_config": lambda: config})
    return config


def test_lab_opens_on_the_start_page_which_exists():
    url = _lab_config().LabApp.default_url
    assert url.startswith("/lab/tree/")
    # The server's root is notebooks/ (make lab passes --notebook-dir=notebooks).
    start_page = ROOT / "notebooks" / url.removeprefix("/lab/tree/")
    assert start_page.is_file()
    notebook = nbformat.read(start_page, as_version=4)
    text = "\n".join(cell.source for cell in notebook.cells)
    for audience in ("For students", "For lecturers"):
        assert audience in text


def test_start_page_links_every_lecture_notebook_and_each_link_exists():
    notebook = nbformat.read(ROOT / "notebooks" / "index.ipynb", as_version=4)
    text = "\n".join(cell.source for cell in notebook.cells)
    for lecture in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        assert f"]({lecture.name})" in text, f"the start page does not link {lecture.name}"
    for target in re.findall(r"\]\(([^)#]+\.ipynb)\)", text):
        if target.startswith("my_exercises/"):
            # The student's own copy, made by the page's first cell from the student notebook.
            target = "exercises/student/" + target.removeprefix("my_exercises/")
        assert (ROOT / "notebooks" / target).is_file(), f"broken link to {target}"


def test_settings_overrides_turn_the_news_off():
    settings_dir = Path(_lab_config().LabApp.app_settings_dir)
    assert settings_dir.resolve() == (CONFIG_DIR / "lab" / "settings").resolve()
    overrides = json.loads((settings_dir / "overrides.json").read_text(encoding="utf-8"))
    notification = overrides["@jupyterlab/apputils-extension:notification"]
    # JupyterLab's schema: "true" (fetch), "false" (never, and never ask), "none" (ask).
    assert notification["fetchNews"] == "false"
    assert notification["checkForUpdates"] is False


def test_file_browser_gives_the_names_its_width_and_shows_them_whole():
    config = _lab_config()
    overrides = json.loads((Path(config.LabApp.app_settings_dir) / "overrides.json")
                           .read_text(encoding="utf-8"))
    assert overrides["@jupyterlab/filebrowser-extension:browser"]["showLastModifiedColumn"] is False
    # The stylesheet JupyterLab loads with custom_css, from the folder the server serves.
    assert config.LabApp.custom_css is True
    (folder,) = config.ServerApp.tornado_settings["static_custom_path"]
    css = (Path(folder) / "custom.css").read_text(encoding="utf-8")
    assert Path(folder).resolve() == (CONFIG_DIR / "custom").resolve()
    for rule in ("body .jp-DirListing-itemText", "body .jp-OutputArea-output pre",
                 "word-break: normal", "white-space: normal"):
        assert rule in css


def _rise_widgets_extension() -> tuple[dict, Path]:
    config = _lab_config()
    (folder,) = config.LabServerApp.extra_labextensions_path
    extension = Path(folder) / "course-rise-widgets"
    package = json.loads((extension / "package.json").read_text(encoding="utf-8"))
    return package, extension / package["jupyterlab"]["_build"]["load"]


def test_the_lab_extension_for_widgets_in_the_slideshow_is_served():
    """JupyterLab and RISE's page both read LabServerApp.extra_labextensions_path."""
    package, entry = _rise_widgets_extension()
    assert Path(entry).resolve().is_relative_to((CONFIG_DIR / "labextensions").resolve())
    assert entry.is_file()
    assert package["name"] == "course-rise-widgets"
    # Only a container to initialise: no plugin, no style for JupyterLab to load.
    assert set(package["jupyterlab"]["_build"]) == {"load"}


_RUN_CONTAINER = """
global.window = {};
require(process.argv[2]);
const container = window._JUPYTERLAB[process.argv[3]];
class Token { constructor(name) { this.name = name; } }
// A page without @jupyterlab/console (RISE's slideshow) and one with it (JupyterLab).
const slideshow = {'@lumino/coreutils': {'2.3.0': {get: () => Promise.resolve(() => ({Token}))}}};
const lab = {'@jupyterlab/console': {'4.6.2': {from: 'lab'}}};
container.init(slideshow);
container.init(lab);
const versions = Object.keys(slideshow['@jupyterlab/console']);
slideshow['@jupyterlab/console'][versions[0]].get().then(factory => {
  const exports = factory();
  console.log(JSON.stringify({versions, isToken: exports.IConsoleTracker instanceof Token,
                              name: exports.IConsoleTracker.name,
                              lab: Object.keys(lab['@jupyterlab/console']),
                              labFrom: lab['@jupyterlab/console']['4.6.2'].from}));
});
"""


def test_the_extension_adds_the_console_token_only_where_it_is_missing(tmp_path):
    """Run the container in Node with two shared scopes, as the two pages hand them over."""
    import shutil
    import subprocess

    node = shutil.which("node") or shutil.which("nodejs")
    if node is None:
        pytest.skip("Node.js is not installed (the browser tests load the extension too)")
    package, entry = _rise_widgets_extension()
    script = tmp_path / "run_container.js"
    script.write_text(_RUN_CONTAINER, encoding="utf-8")
    result = subprocess.run([node, str(script), str(entry), package["name"]],
                            capture_output=True, text=True, timeout=60, check=True)
    found = json.loads(result.stdout)
    assert len(found["versions"]) == 1
    assert found["isToken"] and found["name"] == "@jupyterlab/console:IConsoleTracker"
    assert found["lab"] == ["4.6.2"] and found["labFrom"] == "lab"  # JupyterLab's own, untouched
