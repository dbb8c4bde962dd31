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


def pytest_collection_modifyitems(config, items):
    """Skip nbval on a generated exercise notebook somebody typed in (outside CI).

    A student's answers make its outputs differ from the stored ones; the notebook is
    kept as it is and reported (``python -m course.exercises check``). In CI an edited
    generated notebook is a mistake, so it runs and fails as any other.
    """
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        return
    import pytest

    from course import exercises

    edited: dict[str, bool] = {}
    for item in items:
        path = str(item.path)
        if not path.endswith(".ipynb") or "exercises" not in item.path.parts:
            continue
        if path not in edited:
            edited[path] = exercises.edited_since_build(item.path)
        if edited[path]:
            item.add_marker(pytest.mark.skip(
                reason=f"{item.path.name} was edited since it was built (your answers are kept); "
                       "see python -m course.exercises check"))
