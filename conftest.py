"""Test-wide set-up: render off-screen without a display, in every process.

The environment variables are set before VTK is imported anywhere, and nbval's
kernels inherit them.
"""

import os

if not os.environ.get("DISPLAY"):
    # Without it VTK first tries X and prints "bad X server connection" to stderr.
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ.setdefault("PYVISTA_OFF_SCREEN", "true")
