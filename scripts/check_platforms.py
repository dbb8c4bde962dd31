"""Which Pythons and platforms the workbook's pins resolve to binary wheels on.

For every Python (3.11–3.14) and platform (Linux x86-64, Windows x86-64, macOS arm64
and x86-64), asks pip to resolve the dependencies of ``pyproject.toml`` (runtime and
test extra) with binary wheels only, without installing anything::

    pip install --dry-run --only-binary=:all: --python-version 3.13 --platform win_amd64 ...

and prints a Markdown table of what resolves, with the versions of the key packages,
for the README's "Supported platforms" table. It needs the package index (network),
so ``make check-platforms`` runs it and ``make test`` does not.

    python scripts/check_platforms.py [--python 3.12 3.13] [--platform windows] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PYTHONS = ["3.11", "3.12", "3.13", "3.14"]

#: Each platform as pip's --platform tags (pip matches them exactly: list the older
#: manylinux and macOS tags that wheels are built for as well).
PLATFORMS: dict[str, list[str]] = {
    "Linux x86-64": ["manylinux_2_28_x86_64", "manylinux_2_27_x86_64", "manylinux_2_24_x86_64",
                     "manylinux_2_17_x86_64", "manylinux2014_x86_64", "manylinux_2_12_x86_64",
                     "manylinux2010_x86_64", "manylinux_2_5_x86_64", "manylinux1_x86_64",
                     "linux_x86_64"],
    "Windows x86-64": ["win_amd64"],
    "macOS arm64": [f"macosx_{major}_0_arm64" for major in range(15, 10, -1)]
                   + ["macosx_11_0_universal2"],
    "macOS x86-64": [f"macosx_{major}_0_x86_64" for major in range(15, 10, -1)]
                    + [f"macosx_10_{minor}_x86_64" for minor in range(15, 8, -1)]
                    + ["macosx_10_9_universal2"],
}

#: The packages whose versions the table shows.
KEY_PACKAGES = ["numpy", "vtk", "pyvista", "matplotlib", "jupyterlab"]


@dataclass(frozen=True)
class Resolution:
    python: str
    platform: str
    versions: dict[str, str]
    problem: str | None

    @property
    def resolves(self) -> bool:
        return self.problem is None


def requirements() -> list[str]:
    """The runtime dependencies and the test extra of pyproject.toml."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    return list(project["dependencies"]) + list(project["optional-dependencies"]["test"])


def resolve(python: str, platform: str, pins: list[str]) -> Resolution:
    """Ask pip whether ``pins`` resolve to binary wheels for ``python`` on ``platform``."""
    with tempfile.TemporaryDirectory() as scratch:
        report = Path(scratch) / "report.json"
        command = [sys.executable, "-m", "pip", "install", "--dry-run", "--quiet",
                   "--ignore-installed", "--only-binary=:all:", "--python-version", python,
                   "--implementation", "cp", "--target", str(Path(scratch) / "target"),
                   "--report", str(report)]
        for tag in PLATFORMS[platform]:
            command += ["--platform", tag]
        result = subprocess.run(command + pins, capture_output=True, text=True)
        if result.returncode != 0:
            lines = [line.strip() for line in result.stderr.splitlines()
                     if line.startswith("ERROR") and "Location" not in line]
            problem = lines[-1] if lines else result.stderr.strip()[-300:]
            found = re.search(r"No matching distribution found for (\S+)", problem)
            if found:
                problem = f"no wheel for {found.group(1)}"
            return Resolution(python, platform, {}, problem)
        installed = json.loads(report.read_text(encoding="utf-8"))["install"]
        versions = {item["metadata"]["name"].lower(): item["metadata"]["version"]
                    for item in installed}
        return Resolution(python, platform, versions, None)


def table(results: list[Resolution]) -> str:
    """A Markdown table: one row per platform, one column per Python."""
    pythons = sorted({result.python for result in results}, key=lambda v: tuple(map(int, v.split("."))))
    platforms = [name for name in PLATFORMS if any(r.platform == name for r in results)]
    cell = {(r.platform, r.python): r for r in results}
    lines = ["| platform | " + " | ".join(f"Python {p}" for p in pythons) + " |",
             "|---|" + "---|" * len(pythons)]
    for platform in platforms:
        row = []
        for python in pythons:
            result = cell.get((platform, python))
            if result is None:
                row.append("")
            elif result.resolves:
                row.append("✓ " + ", ".join(f"{name} {result.versions.get(name, '?')}"
                                            for name in KEY_PACKAGES))
            else:
                row.append(f"✗ {result.problem}")
        lines.append(f"| {platform} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", nargs="+", default=PYTHONS, help="Python versions, e.g. 3.13")
    parser.add_argument("--platform", nargs="+", default=list(PLATFORMS),
                        help="platforms, or words of their names (e.g. windows, macos)")
    parser.add_argument("--jobs", type=int, default=2, help="resolutions at a time")
    args = parser.parse_args(argv)
    platforms = [name for name in PLATFORMS
                 if any(word.lower() in name.lower() for word in args.platform)]
    if not platforms:
        parser.error(f"no platform matches {args.platform}; choose from {', '.join(PLATFORMS)}")
    pins = requirements()
    jobs = [(python, platform) for platform in platforms for python in args.python]
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda job: resolve(*job, pins), jobs))
    print(table(results))
    return 0 if all(result.resolves for result in results) else 1


if __name__ == "__main__":
    sys.exit(main())
