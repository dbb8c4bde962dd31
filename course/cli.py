"""What the workbook's commands share: argparse whose refusal of a bad argument is one line.

``python -m course.exercises``, ``python -m course.grade`` and ``python -m course.export``
answer a bad argument with one line on stderr, "PROG: error: argument --seed: … (see
--help)", and exit status 2, never argparse's usage block or a traceback.
"""

from __future__ import annotations

import argparse
from typing import NoReturn

__all__ = ["OneLineParser"]


class OneLineParser(argparse.ArgumentParser):
    """argparse whose refusals are one line on stderr (whitespace joined) and exit 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")
