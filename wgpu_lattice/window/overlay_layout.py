"""Where the overlay's panels go: a rectangle for each, none overlapping another, none leaving the
window (its logical size), whatever that size.

    main      the top left: the status panel, or the keys panel (H) in its place; in a compact
              window (narrower than COMPACT_W or lower than COMPACT_H) the status is one line
              there unless opened, and the settings panel takes the main place too
    settings  a column on the right (in a compact window: the main place, above)
    extras    strips along the bottom from the left (three fifths of the width, at least
              EXTRAS_LEAST_W), one for each extra panel (the timeline's scrub bar), as high as
              each asks, the last one lowest, all of them in the lower half of the window
              (the lowest quarter of a compact one: the picture stays in view); a panel in a
              lower strip than it asks for scrolls or clips

A panel may use less than its rectangle (the status panel fits its text) but never more: what does
not fit wraps or scrolls inside it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

COMPACT_W, COMPACT_H = 480, 270  # logical pixels: below either the status panel is one line
MARGIN, COMPACT_MARGIN = 8, 4  # between the panels and from the window's edges
MAIN_W = 420  # the main column's widest
SETTINGS_W = 360  # the settings column's widest
EXTRAS, EXTRAS_COMPACT = 0.5, 0.25  # the share of the window's height the extra panels may take
EXTRAS_W, EXTRAS_LEAST_W = 0.6, 240  # and of its width, from the left (at least this, where it has it)


class Rect(NamedTuple):
    """A panel's place in the window, in logical pixels from its top left."""

    x: float
    y: float
    w: float
    h: float

    @property
    def right(self) -> float:
        return self.x + self.w

    @property
    def bottom(self) -> float:
        return self.y + self.h

    def overlaps(self, other: Rect) -> bool:
        return self.x < other.right and other.x < self.right and self.y < other.bottom and other.y < self.bottom

    def within(self, size: tuple[float, float]) -> bool:
        return self.x >= 0 and self.y >= 0 and self.right <= size[0] and self.bottom <= size[1]


def compact(size: tuple[float, float]) -> bool:
    """Whether a window of `size` is too small for the status panel: it shows one line."""
    return size[0] < COMPACT_W or size[1] < COMPACT_H


def plan(size: tuple[float, float], settings: bool = False, extras: Sequence[tuple[str, float]] = ()) -> dict:
    """The rectangles of the panels in a window of logical `size`: "main", "settings" where
    `settings` is open and the window has room for a column of it, and one for each of `extras`
    ((name, height) of an extra panel) that the lower half (quarter) has room for. A panel left out has no
    room this size (a compact window shows the settings in the main place)."""
    w, h = float(size[0]), float(size[1])
    small = compact(size)
    m = COMPACT_MARGIN if small else MARGIN
    rects, bottom = {}, h - m
    top = h * (1.0 - EXTRAS_COMPACT if small else 1.0 - EXTRAS)  # above it, the main place's
    for name, height in reversed(extras):
        height = min(height, bottom - top)
        if height < 1:
            continue
        rects[name] = Rect(m, bottom - height, min(max(w - 2 * m, 0.0), max(EXTRAS_LEAST_W, EXTRAS_W * w)), height)
        bottom -= height + m
    rects = dict(reversed(list(rects.items())))  # top to bottom
    high = max(bottom - m, 0.0)
    width = max(w - 2 * m, 0.0)
    if settings and not small:
        column = min(SETTINGS_W, (width - m) / 2)
        rects["settings"] = Rect(w - m - column, m, column, high)
        width -= column + m
    return {"main": Rect(m, m, min(width, MAIN_W), high), **rects}
