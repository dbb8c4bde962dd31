"""Test-wide set-up: render off-screen without a display, in every process.

The environment variables are set before VTK is imported anywhere, and nbval's
kernels inherit them.
"""

import os

from course._display import select_offscreen_window

select_offscreen_window()
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")

# CI runs the property tests on a fixed sequence of examples, so that a run on the same
# commit gives the same verdict; locally every run explores new examples.
try:
    from hypothesis import settings as _hypothesis_settings

    _hypothesis_settings.register_profile("ci", derandomize=True, print_blob=True)
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        _hypothesis_settings.load_profile("ci")
except ImportError:  # the test extra is not installed: no property tests to run
    pass
