"""Where VTK draws without a screen: the one home of the off-screen window choice.

VTK's PyPI wheels pick their OpenGL window when VTK loads. On Linux without a display
they first try X, print "bad X server connection" to stderr (which ends up in notebook
outputs and breaks their comparison), and only then fall back to EGL. Selecting EGL
before VTK loads makes that silent. On macOS and Windows, and on Linux with an X or
Wayland display, VTK's own choice is right and is left alone.

:mod:`course.figures`, :mod:`course.interactive`, :mod:`course.export`, the test
configuration and ``scripts/execute_notebooks.py`` call :func:`select_offscreen_window`
before anything imports VTK. This module imports nothing but the standard library.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping, MutableMapping

__all__ = ["BACKEND_VARIABLE", "WINDOW_VARIABLE", "EGL_WINDOW", "offscreen_window",
           "select_offscreen_window"]

#: The environment variable that chooses the figure backend of every figure and explorer
#: (``"static"``, ``"html"``, ``"trame"``, ...): read by :func:`course.figures.use_backend`
#: and :func:`course.interactive.backend`.
BACKEND_VARIABLE = "COURSE_FIGURES_BACKEND"

#: The environment variable VTK reads for its OpenGL window class.
WINDOW_VARIABLE = "VTK_DEFAULT_OPENGL_WINDOW"
#: VTK's off-screen window through EGL (Mesa's llvmpipe on a machine without a GPU).
EGL_WINDOW = "vtkEGLRenderWindow"


def offscreen_window(platform: str | None = None,
                     environ: Mapping[str, str] | None = None) -> str | None:
    """The OpenGL window VTK should use, or None to leave VTK's own choice.

    EGL only on Linux with neither an X display (``DISPLAY``) nor a Wayland one
    (``WAYLAND_DISPLAY``); None on macOS (Cocoa), Windows (Win32) and desktops.

    >>> offscreen_window("linux", {}), offscreen_window("linux", {"DISPLAY": ":0"})
    ('vtkEGLRenderWindow', None)
    >>> offscreen_window("darwin", {}), offscreen_window("win32", {})
    (None, None)
    """
    platform = sys.platform if platform is None else platform
    environ = os.environ if environ is None else environ
    if not platform.startswith("linux"):
        return None
    if environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"):
        return None
    return EGL_WINDOW


def select_offscreen_window(platform: str | None = None,
                            environ: MutableMapping[str, str] | None = None) -> str | None:
    """Set ``VTK_DEFAULT_OPENGL_WINDOW`` where :func:`offscreen_window` asks for it.

    A value already set (by the user) wins. Returns the window VTK will use when this
    module chose or kept one, else None.
    """
    environ = os.environ if environ is None else environ
    window = offscreen_window(platform, environ)
    if window is not None:
        environ.setdefault(WINDOW_VARIABLE, window)
    return environ.get(WINDOW_VARIABLE)
