"""Run every benchmark of the workbook, one after the other: `make benchmark`.

Each script also runs alone (see its docstring); `--quick` passes a smaller
workload to the scripts that have one.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
# In the order a reader meets them: start-up, the lecture's kernel, the explorers, the tracer, grading.
SCRIPTS = ["startup", "ray_sphere", "interactive", "raytrace", "many_spheres", "raytrace_profile",
           "grading"]
QUICK = {"ray_sphere", "raytrace", "many_spheres", "raytrace_profile", "grading"}


def _load(name: str):
    specification = importlib.util.spec_from_file_location(f"benchmark_{name}", HERE / f"{name}.py")
    module = importlib.util.module_from_spec(specification)
    specification.loader.exec_module(module)
    return module


def main(argv: list[str] | None = None) -> int:
    arguments = sys.argv[1:] if argv is None else argv
    quick = "--quick" in arguments
    for name in SCRIPTS:
        print(f"\n=== benchmarks/{name}.py ===", flush=True)
        script_arguments = ["--quick"] if quick and name in QUICK else []
        status = _load(name).main(script_arguments)
        if status:
            return status
    return 0


if __name__ == "__main__":
    from course._display import select_offscreen_window

    select_offscreen_window()
    sys.exit(main())
