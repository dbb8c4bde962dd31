"""Imported once by the grading server of :mod:`course.grading.batch`, before it forks a process per submission.

Every submission's processes start as copies of the server, so what it has imported
and derived is there from their first instruction: NumPy, SymPy, the course, IPython,
and the derivations the checks compare symbolic answers with (cached by
:mod:`course.symbolic`; about 2–6 s each when derived afresh). Nothing of any
submission is ever in the server: it forks before a submission's code runs, and
each copy dies with its submission.
"""

from __future__ import annotations

import IPython.core.interactiveshell  # noqa: F401 - the shell each submission runs in
import numpy  # noqa: F401
import sympy  # noqa: F401

from course import checks, numeric  # noqa: F401
from course.grading import batch, wire  # noqa: F401
from course import symbolic as sym


def _derive_once() -> None:
    for derivation in (sym.point_onto_plane, sym.spherical_basis, sym.sphere_parametric):
        try:
            derivation()
        except Exception:  # noqa: BLE001 - only a head start; grading derives it again if needed
            pass
    try:
        sym.spherical_basis(sym.phi, sym.theta)
    except Exception:  # noqa: BLE001
        pass


_derive_once()
