"""scripts/setup.sh repairs what it finds broken (Linux only: the script is bash with apt).

The set-ups run in a small checkout in a temporary folder (the real setup.sh, a
package ``course`` with no dependencies), so that each one takes seconds, with pip's
cache, instead of the minutes of the workbook's own dependencies. The OS-package
messages are checked with stand-ins for ``dpkg-query`` and ``id`` on the PATH.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [
    pytest.mark.skipif(not sys.platform.startswith("linux") or shutil.which("bash") is None,
                       reason="Linux only: scripts/setup.sh is the Debian/Ubuntu set-up"),
]

SMALL_PYPROJECT = """\
[build-system]
requires = ["setuptools>=64"]
build-backend = "setuptools.build_meta"

[project]
name = "small-workbook"
version = "0"
requires-python = ">=3.11"

[project.optional-dependencies]
test = []

[tool.setuptools]
packages = ["course"]
"""


def _small_checkout(folder: Path) -> Path:
    (folder / "scripts").mkdir(parents=True)
    shutil.copyfile(ROOT / "scripts" / "setup.sh", folder / "scripts" / "setup.sh")
    (folder / "course").mkdir()
    (folder / "course" / "__init__.py").write_text('"""A stand-in for the workbook."""\n')
    (folder / "pyproject.toml").write_text(SMALL_PYPROJECT)
    return folder


def _setup(checkout: Path, **environment) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHON": sys.executable, **environment}
    env.pop("VIRTUAL_ENV", None)
    return subprocess.run(["bash", "scripts/setup.sh"], cwd=checkout, env=env,
                          capture_output=True, text=True, timeout=600)


def _works(checkout: Path) -> None:
    """The venv runs pip, and imports the workbook from this checkout, also via a script."""
    python = checkout / ".venv" / "bin" / "python"
    found = subprocess.run([python, "-c", "import course; print(course.__file__)"],
                           capture_output=True, text=True, cwd="/")
    assert found.returncode == 0, found.stderr
    assert Path(found.stdout.strip()).resolve() == (checkout / "course" / "__init__.py").resolve()
    pip = subprocess.run([checkout / ".venv" / "bin" / "pip", "--version"],
                         capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr
    assert str((checkout / ".venv").resolve()) in pip.stdout


@pytest.fixture(scope="module")
def set_up(tmp_path_factory):
    """A small checkout after one set-up, to copy from."""
    checkout = _small_checkout(tmp_path_factory.mktemp("original") / "workbook")
    result = _setup(checkout)
    assert result.returncode == 0, result.stdout + result.stderr
    _works(checkout)
    return checkout


@pytest.mark.slow
def test_a_second_set_up_does_nothing(set_up):
    result = _setup(set_up)
    assert result.returncode == 0
    assert result.stdout == "" and "Rebuilding" not in result.stderr


@pytest.mark.slow
def test_a_venv_without_pip_is_rebuilt(tmp_path):
    """What Ctrl-C during `python -m venv` leaves behind."""
    checkout = _small_checkout(tmp_path / "workbook")
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", checkout / ".venv"], check=True)
    result = _setup(checkout)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "it has no pip" in result.stdout and "Rebuilding it" in result.stdout
    _works(checkout)


@pytest.mark.slow
def test_a_venv_whose_python_does_not_start_is_rebuilt(tmp_path):
    checkout = _small_checkout(tmp_path / "workbook")
    python = checkout / ".venv" / "bin" / "python"
    python.parent.mkdir(parents=True)
    python.write_text("#!/bin/sh\nexit 1\n")
    python.chmod(0o755)
    result = _setup(checkout)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "does not start" in result.stdout
    _works(checkout)


@pytest.mark.slow
def test_a_moved_checkout_works_after_set_up(set_up, tmp_path):
    moved = tmp_path / "moved"
    shutil.copytree(set_up, tmp_path / "before-move", symlinks=True)
    (tmp_path / "before-move").rename(moved)  # as `mv`: the folder it was made in is gone
    result = _setup(moved)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "moved or copied" in result.stdout and "Rebuilding it" in result.stdout
    _works(moved)


@pytest.mark.slow
def test_a_copied_checkout_works_after_set_up(set_up, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(set_up, copy, symlinks=True)  # the original stays where it was
    result = _setup(copy)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "moved or copied" in result.stdout
    _works(copy)
    _works(set_up)  # and the original still works


def _stand_ins(folder: Path, missing: set[str], uid: int) -> dict[str, str]:
    """dpkg-query that reports ``missing`` as not installed; id that says ``uid``."""
    folder.mkdir()
    cases = " ".join(sorted(missing)) or "none"
    (folder / "dpkg-query").write_text(
        "#!/bin/bash\npackage=${!#}\n"
        f"for absent in {cases}; do [ \"$package\" = \"$absent\" ] && exit 1; done\n"
        "echo -n 'install ok installed'\n")
    (folder / "id").write_text(f"#!/bin/sh\necho {uid}\n")
    for name in ("dpkg-query", "id"):
        (folder / name).chmod(0o755)
    return {"PATH": f"{folder}{os.pathsep}{os.environ['PATH']}"}


def test_non_root_without_chromium_goes_on_and_says_what_it_is_for(set_up, tmp_path):
    path = _stand_ins(tmp_path / "bin", {"chromium"}, uid=1000)
    result = _setup(set_up, OPTIONAL_OS_PACKAGES="chromium", **path)
    assert result.returncode == 0, result.stderr
    assert "chromium: the browser test only" in result.stderr
    assert "sudo apt-get install chromium" in result.stderr


def test_non_root_without_egl_stops_and_says_what_each_package_is_for(set_up, tmp_path):
    path = _stand_ins(tmp_path / "bin", {"libegl1", "libgbm1"}, uid=1000)
    result = _setup(set_up, **path)
    assert result.returncode == 1
    assert "libegl1: libEGL" in result.stderr and "libgbm1: the buffers" in result.stderr
    assert "sudo apt-get install libegl1 libgbm1" in result.stderr
    assert "libgl1-mesa-dri" not in result.stderr  # only what is missing
