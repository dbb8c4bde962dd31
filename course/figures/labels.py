"""Label layout: where each label of a figure goes on the screen, and default label texts.

A label is queued at a 3D anchor with a preferred side (:data:`SIDES`) or a direction
to keep clear of; when the figure is framed, :func:`clear_spot` moves a label that
would overlap one placed before it the shortest way to where it overlaps nothing.
:func:`default_labels` names any number of points uniquely (P, P′, P″, P‴, then
P₁ … P₁₁ …).

Used by :class:`course.figures.primitives.CourseFigure`; needs only :mod:`.style`.
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from course.figures.style import STYLE

__all__ = ["Label", "SIDES", "NUDGES", "visible_length", "overlap", "clear_spot",
           "side_opposite", "default_labels", "subscript", "with_subscripts", "item_name"]


@dataclass(frozen=True)
class Label:
    """A queued label: its anchor, text, palette role, preferred side and clearances."""

    position: NDArray[np.float64]
    text: str
    role: str
    side: str
    gap: float  # world-space clearance from the position (a glyph's radius)
    away_from: NDArray[np.float64] | None  # a world direction the label keeps clear of


# Where a label goes relative to its anchor: (right, up) on the screen, and the
# text's justification that keeps it on that side.
SIDES = {
    "upper right": ((1, 1), "left", "bottom"),
    "upper left": ((-1, 1), "right", "bottom"),
    "lower right": ((1, -1), "left", "top"),
    "lower left": ((-1, -1), "right", "top"),
    "right": ((1, 0), "left", "center"),
    "left": ((-1, 0), "right", "center"),
    "above": ((0, 1), "center", "bottom"),
    "below": ((0, -1), "center", "top"),
}


def visible_length(text: str) -> int:
    """The number of characters a text shows: a combining hat (v̂) adds none."""
    return sum(1 for character in text if not unicodedata.combining(character))


def overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float],
             pad: float = 0.0) -> bool:
    """Whether two screen boxes (x0, x1, y0, y1) overlap, counting ``pad`` around them."""
    return (a[0] < b[1] + pad and b[0] < a[1] + pad
            and a[2] < b[3] + pad and b[2] < a[3] + pad)


# Directions (right, up) on the screen in which a label is moved off another one.
NUDGES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, 1), (1, -1), (-1, -1)]


def clear_spot(box: tuple[float, float, float, float],
                placed: list[tuple[float, float, float, float]],
                glyphs: list[tuple[float, float, float, float] | None],
                side: tuple[int, int]) -> tuple[float, float]:
    """The smallest screen shift that takes ``box`` off every label box already placed.

    Greedy: labels keep the order they were added in, and each later one moves (in
    steps of a fifth of a line, up to three lines) to the nearest spot, among eight
    directions, where it overlaps no earlier label nor any labelled point's glyph and
    stays in the picture. The first direction tried is the label's own side. Returns
    (0, 0) when the box overlaps nothing, or when no clear spot is found.
    """
    width, height = STYLE.window_size
    pad = 2.0 * 2.0 / height  # two pixels between labels
    if not any(overlap(box, other, pad) for other in placed):
        return (0.0, 0.0)
    obstacles = placed + [glyph for glyph in glyphs if glyph is not None]
    line = 1.2 * STYLE.font_size * 2.0 / height
    own = tuple(np.sign(side)) if any(side) else (1, 0)
    directions = [own] + [nudge for nudge in NUDGES if nudge != own]
    for step in range(1, 16):
        distance = 0.2 * line * step
        for dx, dy in directions:
            norm = np.hypot(dx, dy)
            # Across the screen, the same distance in pixels in x and in y.
            shift = (distance * dx / norm * height / width, distance * dy / norm)
            moved = (box[0] + shift[0], box[1] + shift[0], box[2] + shift[1], box[3] + shift[1])
            inside = min(moved[0], moved[2]) >= -0.98 and max(moved[1], moved[3]) <= 0.98
            if inside and not any(overlap(moved, other, pad) for other in obstacles):
                return shift
    return (0.0, 0.0)


def side_opposite(right: float, up: float, default: str) -> str:
    """The one of the eight sides pointing away from the screen direction (right, up)."""
    length = np.hypot(right, up)
    if length < 1e-9:
        return default
    angle = np.degrees(np.arctan2(-up, -right)) % 360.0
    names = ["right", "upper right", "above", "upper left", "left", "lower left", "below",
             "lower right"]
    return names[int(np.round(angle / 45.0)) % 8]


def default_labels(count: int, base: str = "P") -> list[str]:
    """Labels for ``count`` points, unique for any count, also with their feet's ``₁``.

    Up to four: P, P′, P″, P‴ (the lecture's primes); more: P(1), P(2), …, P(count).
    Subscripts would collide: the foot of P₁ is P₁₁, the label of the eleventh point.

    >>> default_labels(2), default_labels(5)[-1]
    (['P', 'P′'], 'P(5)')
    """
    primes = ["", "′", "″", "‴"]
    if count <= len(primes):
        return [base + prime for prime in primes[:count]]
    return [f"{base}({index + 1})" for index in range(count)]


SUBSCRIPTS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def subscript(number: int) -> str:
    """The number in subscript digits: 12 → ₁₂."""
    return str(number).translate(SUBSCRIPTS)


def with_subscripts(text: str) -> str:
    """Every digit of ``text`` as a subscript: P1 → P₁."""
    return text.translate(SUBSCRIPTS)


def item_name(label: str) -> str:
    """The item name of a label: primes as ', subscript digits as digits."""
    return (label.replace("′", "'").replace("″", "''").replace("‴", "'''")
            .translate(str.maketrans("₀₁₂₃₄₅₆₇₈₉", "0123456789")))

