"""The overlay in a small real window under Xvfb (tests/xwindow.py): at 320x180 the status is one
line, the timeline a strip along the bottom, and the picture stays in view; H in a paused window
that has converged (it draws nothing more of its own) shows the keys panel within a second, the
pointer untouched, in the status line's place and inside the window. The panels' rectangles as
ImGui places them are checked in process (test_overlay_fit.py); here, the pixels the overlay
changes."""

import time

import numpy as np
import pytest

from tests.xwindow import Window
from wgpu_lattice.window.overlay import TIMELINE_H
from wgpu_lattice.window.overlay_layout import plan

SIZE = (320, 180)
TIMELINE = [("timeline", TIMELINE_H)]


@pytest.fixture(scope="module")
def window(display, tmp_path_factory):
    w = Window(display, "--size", f"{SIZE[0]}x{SIZE[1]}", cwd=tmp_path_factory.mktemp("fit"), overlay=True)
    yield w
    w.close()


def changed(a, b) -> np.ndarray:
    return np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > 8


def inside(mask: np.ndarray, rect) -> np.ndarray:
    """`mask` less what lies within `rect` (one pixel of slack for ImGui's border)."""
    out = mask.copy()
    out[max(int(rect.y) - 1, 0) : int(rect.bottom) + 1, max(int(rect.x) - 1, 0) : int(rect.right) + 1] = False
    return out


def test_a_small_window_shows_one_line_and_the_picture(window):
    window.toggle("space", r"paused at T = ")
    window.wait_title(r"\| 64 samples")  # converged: the window draws no more of its own
    shown = window.still()
    window.key("o")
    window.wait(lambda: not np.array_equal(window.shot(), shown), 10, "the overlay to go")
    hidden = window.still()
    overlay = changed(shown, hidden)
    places = plan(SIZE, extras=TIMELINE)
    line, timeline = places["main"]._replace(h=30), places["timeline"]
    assert overlay[: int(line.bottom)].any() and overlay[int(timeline.y) :].any(), "no status line or timeline"
    assert not inside(inside(overlay, line), timeline).any(), "the overlay reached past its line and its strip"
    assert overlay.mean() < 0.4, "the overlay covers the picture"
    window.key("o")
    window.wait(lambda: np.array_equal(window.shot(), shown), 10, "the overlay back")
    window.hidden = hidden


def test_h_in_a_converged_window_shows_the_keys_within_a_second(window):
    """No pointer moves: the one frame the key asks for lays the new panel out until it stands."""
    before = window.shot()
    window.key("h")
    pressed = time.monotonic()
    window.wait(lambda: changed(window.shot(), before).mean() > 0.3, 5, "the keys panel")
    assert time.monotonic() - pressed < 1.0, "the keys panel took a second or more"
    keys = window.still()
    places = plan(SIZE, extras=TIMELINE)
    assert not inside(inside(changed(keys, window.hidden), places["main"]), places["timeline"]).any()
    window.key("h")
    window.wait(lambda: changed(window.shot(), before).mean() < 0.02, 5, "the status line back")
