"""The repository is repo2docker-ready: JupyterHub and BinderHub build a working image.

``jupyter-repo2docker --no-build --debug`` writes the Dockerfile it would build without
building it (no Docker needed); the tests check its key lines: the Mesa EGL libraries
from ``binder/apt.txt``, the workbook installed from this repository, Python 3.12, and
``binder/start`` as the entry point. repo2docker is in the ``hub`` extra
(``pip install -e ".[hub]"``), which ``.ci/run`` installs; without it these tests skip
outside CI and fail in CI.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def _listed(path: Path) -> list[str]:
    return [line.strip() for line in path.read_text(encoding="utf-8").splitlines()
            if line.strip() and not line.lstrip().startswith("#")]


def test_apt_txt_has_the_libraries_setup_installs():
    setup = (ROOT / "scripts" / "setup.sh").read_text(encoding="utf-8")
    required = re.search(r"^required_packages=\(([^)]*)\)", setup, re.MULTILINE).group(1).split()
    assert sorted(_listed(BINDER / "apt.txt")) == sorted(required)
    assert {"libegl1", "libegl-mesa0", "libgl1-mesa-dri", "libgbm1"} <= set(required)


def test_the_image_installs_this_repository():
    listed = _listed(BINDER / "requirements.txt")
    assert "-e ." in listed  # the workbook, with the dependencies of pyproject.toml
    assert any(line.startswith("nbgitpuller") for line in listed)


@pytest.mark.skipif(not sys.platform.startswith("linux") or shutil.which("bash") is None,
                    reason="Linux only: binder/start is a bash script run in the hub's container")
def test_start_points_trame_at_the_users_server_proxy(tmp_path):
    # REPO_DIR: a folder of its own, so that the start script's exercise copy (which fails
    # there, without notebooks, and says so) never writes into the checkout.
    environment = {**os.environ, "JUPYTERHUB_SERVICE_PREFIX": "/user/ana/",
                   "REPO_DIR": str(tmp_path)}
    environment.pop("PYVISTA_TRAME_SERVER_PROXY_PREFIX", None)
    shown = subprocess.run([str(BINDER / "start"), "env"], env=environment,
                           capture_output=True, text=True, check=True).stdout
    assert "PYVISTA_TRAME_SERVER_PROXY_PREFIX=/user/ana/proxy/" in shown.splitlines()


@pytest.fixture(scope="module")
def dockerfile():
    if importlib.util.find_spec("repo2docker") is None:
        problem = ("jupyter-repo2docker is not installed: pip install -e \".[hub]\" "
                   "(.ci/run installs it)")
        if IN_CI:
            pytest.fail(f"CI must check the hub image: {problem}")
        pytest.skip(problem)
    result = subprocess.run([sys.executable, "-m", "repo2docker", "--no-build", "--debug",
                             str(ROOT)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout + result.stderr


def test_dockerfile_uses_the_pinned_python(dockerfile):
    assert "python=3.12" in dockerfile
    assert "Python version unspecified" not in dockerfile


def test_dockerfile_installs_the_egl_libraries(dockerfile):
    installs = [line for line in dockerfile.splitlines()
                if "apt-get install --yes --no-install-recommends" in line]
    packages = set(_listed(BINDER / "apt.txt"))
    assert any(packages <= set(line.split()) for line in installs), installs


def test_dockerfile_installs_the_workbook_after_copying_it(dockerfile):
    copy = dockerfile.index("src/ ${REPO_DIR}/")  # the repository's files, all of them …
    install = dockerfile.index('pip install --no-cache-dir -r "binder/requirements.txt"')
    assert copy < install  # … then `pip install -e .` finds pyproject.toml and course/


def test_dockerfile_starts_through_binder_start(dockerfile):
    assert 'R2D_ENTRYPOINT="${REPO_DIR}/binder/start"' in dockerfile
