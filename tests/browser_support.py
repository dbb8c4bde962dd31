"""A JupyterLab server of its own and headless Chromium: what the browser tests and
``scripts/fit_slides.py`` both set up.

Each server gets a free port on 127.0.0.1, a token, and its own config, settings,
workspace, checkpoint and runtime folders (``write_isolated_config``), so that it
neither reads nor writes the user's JupyterLab state. Chromium runs headless with
``CHROMIUM_FLAGS``: as root, without a network or a GPU (see the project's field notes).
"""

from __future__ import annotations

import json
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

__all__ = ["CHROMIUM_FLAGS", "SERVER_START_SECONDS", "free_port", "write_isolated_config",
           "wait_until_answering"]

# Chromium as root, without a network or a GPU (see the project's field notes).
CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update",
                  "--disable-sync"]

SERVER_START_SECONDS = 120  # includes `make lab`'s set-up check


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def write_isolated_config(home: Path, port: int, token: str) -> dict[str, str]:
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


def wait_until_answering(process: subprocess.Popen, url: str, log: Path) -> None:
    """Wait until the server at ``url`` answers; AssertionError with its log when it exits or is slow."""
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
