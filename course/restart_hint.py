"""A short, friendly message instead of a NameError traceback, after a kernel restart.

After a restart (or on opening a notebook) nothing has run: an exercise cell whose given
data uses ``np``, or the check of a function whose cell has not run, would show a raw
``NameError`` traceback. Every exercise cell starts with ``from course import checks``,
which imports this package, which calls :func:`install`: from then on, in that kernel, a
``NameError`` raised by a cell's own lines is shown as two lines that say what to do.
A ``NameError`` raised deeper (inside a function the cell calls) keeps its traceback, with
the same hint added below it.

Outside IPython (a script, the grader) :func:`install` does nothing.

Examples
--------
>>> print(hint_for(NameError("name 'np' is not defined")))
NameError: name 'np' is not defined.
Nothing above this cell has run since the kernel started: run the cells above it first (Run → Run All Above Selected Cell). If you wrote this name yourself, check its spelling.
"""

from __future__ import annotations

import sys
from types import TracebackType

__all__ = ["hint_for", "install"]

_HINT = ("Nothing above this cell has run since the kernel started: run the cells above it "
         "first (Run → Run All Above Selected Cell). If you wrote this name yourself, check "
         "its spelling.")


def hint_for(error: NameError) -> str:
    """The message shown for ``error``: what is missing, then what to do."""
    return f"NameError: {str(error).rstrip('.')}.\n{_HINT}"


def _raised_by_the_cell(traceback: TracebackType | None) -> bool:
    """Whether the error comes from the cell's own lines, not from a function it called."""
    last = traceback
    while last is not None and last.tb_next is not None:
        last = last.tb_next
    return last is not None and last.tb_frame.f_code.co_name == "<module>"


def _show(shell, error_type, error, traceback, tb_offset=None) -> list[str]:
    """IPython's handler for NameError: show the hint (IPython ignores what it returns here)."""
    if _raised_by_the_cell(traceback):
        lines = hint_for(error).split("\n")
    else:
        lines = [*shell.InteractiveTB.structured_traceback(error_type, error, traceback,
                                                          tb_offset=tb_offset), _HINT]
    # The kernel's own way to show an error: an error output (ename NameError) with these lines.
    shell._showtraceback(error_type, error, lines)
    return lines


def install() -> bool:
    """Show NameErrors of the running IPython kernel with the hint; False outside IPython."""
    ipython = sys.modules.get("IPython")  # a kernel has imported it; a script need not pay for it
    if ipython is None:
        return False
    shell = ipython.get_ipython()
    if shell is None:
        return False
    if NameError not in getattr(shell, "custom_exceptions", ()):
        shell.set_custom_exc((NameError,), _show)
    return True
