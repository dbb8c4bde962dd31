"""Where the exercises live: the workbook's folders, below both the builder and the grading tools.

``ROOT`` is the checkout this package is in (for an installed package, the current
folder when it holds ``exercises/``). The builder and the command line read these
names at call time, so that a test can point them elsewhere.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["ROOT", "SOURCE_DIR", "SOLUTIONS_DIR", "STUDENT_DIR", "MY_EXERCISES_DIR"]


def _default_root() -> Path:
    """The checkout this module is in; for an installed package, the current folder."""
    checkout = Path(__file__).resolve().parents[2]
    if (checkout / "exercises" / "source").is_dir() or not (Path.cwd() / "exercises").is_dir():
        return checkout
    return Path.cwd()


ROOT = _default_root()
SOURCE_DIR = ROOT / "exercises" / "source"
SOLUTIONS_DIR = ROOT / "notebooks" / "exercises" / "solutions"
STUDENT_DIR = ROOT / "notebooks" / "exercises" / "student"
#: The student's own copies (``make lab`` makes them): never overwritten, not in git.
MY_EXERCISES_DIR = ROOT / "notebooks" / "my_exercises"
