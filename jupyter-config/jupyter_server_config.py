"""JupyterLab as the workbook starts it (`make lab` puts this folder on JUPYTER_CONFIG_PATH).

* It opens on the start page, notebooks/index.ipynb (the server's root is notebooks/).
* Its default settings come from lab/settings/overrides.json beside this file: no
  "Jupyter news" pop-up and no update check (a lecture hall may have no network, and the
  pop-up covers the notebook). A user's own settings still win over these defaults.
"""

from pathlib import Path

c = get_config()  # noqa: F821 - provided by the Jupyter config loader
HERE = Path(__file__).resolve().parent

c.LabApp.default_url = "/lab/tree/index.ipynb"
c.LabApp.app_settings_dir = str(HERE / "lab" / "settings")
