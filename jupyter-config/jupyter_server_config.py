"""JupyterLab as the workbook starts it (`make lab` puts this folder on JUPYTER_CONFIG_PATH).

* It opens on the start page, notebooks/index.ipynb (the server's root is notebooks/).
* Its default settings come from lab/settings/overrides.json beside this file: no
  "Jupyter news" pop-up and no update check (a lecture hall may have no network, and the
  pop-up covers the notebook), and no "Modified" column in the file browser, so that the
  file names have its whole width. A user's own settings still win over these defaults.
* It loads custom/custom.css beside this file: file names shown whole (long ones on two
  lines) instead of cut off, and output text wrapped between words, not inside them.
  (The RISE slideshow loads notebooks/rise.css instead.)
* It loads the lab extension in labextensions/ beside this file, which lets ipywidgets
  (the explorers of notebook 08) run in the RISE slideshow.
"""

from pathlib import Path

c = get_config()  # noqa: F821 - provided by the Jupyter config loader
HERE = Path(__file__).resolve().parent

c.LabApp.default_url = "/lab/tree/index.ipynb"
c.LabApp.app_settings_dir = str(HERE / "lab" / "settings")
c.LabApp.custom_css = True
# Where /custom/custom.css is served from (the default is the user's own config folder;
# ServerApp.static_custom_path is not configurable, its tornado setting is).
c.ServerApp.tornado_settings = {"static_custom_path": [str(HERE / "custom")]}
# The one lab extension of the workbook (labextensions/course-rise-widgets): it lets the
# explorers' sliders (ipywidgets) run in the RISE slideshow, whose page lacks a package
# ipywidgets' widget manager asks for (see its static/remoteEntry.js). LabServerApp, so
# that JupyterLab serves it and RISE's page loads it too.
c.LabServerApp.extra_labextensions_path = [str(HERE / "labextensions")]
