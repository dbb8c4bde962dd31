"""The two descriptions of the environment name the same dependencies with the same ranges."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# conda-forge spells a few packages differently from PyPI.
CONDA_NAME = {}


def _requirement(line: str) -> tuple[str, str]:
    match = re.fullmatch(r"\s*([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?\s*(.*?)\s*", line)
    assert match, f"cannot read the requirement {line!r}"
    name = match.group(1).lower().replace("_", "-")
    specifier = ",".join(sorted(part.strip() for part in match.group(2).split(",") if part.strip()))
    return CONDA_NAME.get(name, name), specifier


def _pyproject_requirements() -> dict[str, str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    lines = list(project["dependencies"]) + list(extras["test"]) + list(extras["grading"])
    return dict(_requirement(line) for line in lines)


def _conda_requirements() -> dict[str, str]:
    requirements = {}
    in_dependencies = False
    for raw in (ROOT / "environment.yml").read_text().splitlines():
        line = raw.split("#", 1)[0].rstrip()
        if line.startswith("dependencies:"):
            in_dependencies = True
            continue
        if in_dependencies and line.strip().startswith("- ") and not line.strip().endswith(":"):
            item = line.strip()[2:]
            name, specifier = _requirement(item)
            if name not in {"python", "pip"}:
                requirements[name] = specifier
    return requirements


def test_environment_yml_and_pyproject_name_the_same_dependencies():
    assert _conda_requirements() == _pyproject_requirements()


def test_environment_yml_python_matches_requires_python():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    text = (ROOT / "environment.yml").read_text()
    assert f"python{project['requires-python']}" in text.replace(" ", "")


def test_importing_course_numeric_loads_numpy_but_not_sympy():
    code = "import sys, course.numeric; print('sympy' in sys.modules, 'numpy' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True, cwd=ROOT)
    assert result.stdout.split() == ["False", "True"]


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in readme
    assert re.search(r"^\s*make test\b", ci, flags=re.MULTILINE)
