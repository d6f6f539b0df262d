"""The overlay fits any window (window/overlay_layout.py, overlay.py): at every size and with every
panel open, no two of ImGui's panels overlap and none leaves the window; a small window shows the
status as one line; the keys panel takes the status panel's place; no settings label is cut; a
long error line wraps inside the window; and a converged window (it draws one frame for a key)
shows a new panel in that frame. In process, on offscreen canvases whose logical size is the
window's and whose pixels are a quarter of it a side (the layout is ImGui's, the rendering cheap)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from wgpu_lattice.window.overlay import TIMELINE_H
from wgpu_lattice.window.overlay_layout import Rect, compact, plan
from wgpu_lattice.window.reload import Failure

RATIO = 0.25  # physical pixels per logical one
TIMELINE = [("timeline", TIMELINE_H)]  # the overlay's extra panel


def small_canvas_window(size, paused=True, **options):
    """A LatticeWindow at logical `size` on an offscreen canvas of a quarter of its pixels a side,
    `paused`, its picture built (the panels' rectangles are ImGui's, in logical pixels)."""
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.window.window import LatticeWindow

    w = LatticeWindow(
        "lattice", size, canvas=RenderCanvas(size=size, pixel_ratio=RATIO), quality="seed",
        report=lambda line, error=False: None, **options,
    )  # fmt: skip
    w.canvas.draw()
    if paused:
        w.toggle_pause()
    return w


@pytest.fixture(scope="module", params=[(320, 180), (640, 360), (960, 540)], ids=lambda s: f"{s[0]}x{s[1]}")
def window(request, tmp_path_factory):
    w = small_canvas_window(request.param)
    yield w
    w.finish()


def test_the_plan_keeps_every_rectangle_apart_and_inside():
    for size in [(200, 120), (320, 180), (479, 269), (640, 360), (960, 540), (1920, 1080)]:
        for settings in (False, True):
            rects = plan(size, settings, [("timeline", 40.0)])
            assert all(r.within(size) and r.w > 0 and r.h > 0 for r in rects.values()), (size, rects)
            assert not any(a.overlaps(b) for a, b in itertools.combinations(rects.values(), 2)), (size, rects)
            assert ("settings" in rects) == (settings and not compact(size))


PANELS = {  # what is open: the keys (H), the settings, the status panel opened in a small window
    "status": {},
    "keys": {"help": True},
    "settings": {"settings": True},
    "keys and settings": {"help": True, "settings": True},
    "status and settings": {"settings": True, "expanded": True},
}


@pytest.mark.parametrize("panels", list(PANELS))
def test_no_two_panels_overlap_and_none_leaves_the_window(window, panels):
    overlay = window.overlay
    for name in ("help", "settings", "expanded"):
        setattr(overlay, name, PANELS[panels].get(name, False))
    window.canvas.draw()
    size = tuple(window.canvas.get_logical_size())
    rects = overlay.rects
    assert rects and overlay.settled, rects
    for name, rect in rects.items():
        assert rect.within(size), f"{name} {rect} leaves the {size[0]}x{size[1]} window"
    for (a, ra), (b, rb) in itertools.combinations(rects.items(), 2):
        assert not ra.overlaps(rb), f"{a} {ra} overlaps {b} {rb}"
    assert overlay.cut == [], "labels cut"
    if overlay.help:  # the keys panel in the status panel's place, not over it
        assert "status" not in rects and rects["keys"][:2] == plan(size, extras=TIMELINE)["main"][:2]
        assert len(overlay.lines["help"]) > 10
    if overlay.settings:
        assert "geometry.outer_thickness: 0.028" in overlay.lines.get("settings", []) or overlay.help
    overlay.help = overlay.settings = overlay.expanded = False


def test_a_small_window_shows_the_status_as_one_line_and_a_click_opens_it(window):
    overlay = window.overlay
    window.canvas.draw()
    size = tuple(window.canvas.get_logical_size())
    status = overlay.lines["status"]
    if not compact(size):
        assert len(status) >= 4 and "graph" in overlay.lines
        return
    assert len(status) == 1 and status[0].startswith("lattice | paused ")
    assert overlay.rects["status"].h < 30 and overlay.rects["status"].within(size)
    overlay.expanded = True
    window.canvas.draw()
    assert len(overlay.lines["status"]) >= 4 and overlay.rects["status"].h >= plan(size, extras=TIMELINE)["main"].h - 1
    overlay.expanded = False


def test_a_long_error_line_wraps_inside_the_window(window):
    source = "let colour = " + " + ".join(f"shade(ray, {i}.0)" for i in range(40)) + ";"
    excerpt = (f"  227 | {source}", "      " + " " * 79 + "^")
    window.scenes.error = Failure("post.wgsl:227:80: expected `;`", "post.wgsl", 227, source, excerpt)
    overlay = window.overlay
    overlay.expanded = True
    try:
        window.canvas.draw()
    finally:
        window.scenes.error = None
    size = tuple(window.canvas.get_logical_size())
    assert f"  227 | {source}" in overlay.lines["status"]
    assert overlay.rects["status"].within(size) and overlay.rects["status"].w <= plan(size, extras=TIMELINE)["main"].w
    overlay.expanded = False


def test_h_in_a_converged_window_shows_the_keys_panel_in_its_one_frame():
    """The window draws one frame for the key: the panel, new to ImGui, is on screen in it."""
    w = small_canvas_window((320, 180))
    try:
        w.states.cap = 2  # converged after two frames
        for _ in range(3):
            before = np.asarray(w.canvas.draw())
        assert w.states.state.value == "converged"
        w.on_key({"event_type": "key_down", "key": "h", "modifiers": ()})
        after = np.asarray(w.canvas.draw())
        keys = w.overlay.rects["keys"]
        assert keys.h >= plan((320, 180), extras=TIMELINE)["main"].h - 1 and w.overlay.lines["help"]  # all its place
        rows, cols = slice(int(keys.y * RATIO) + 1, int(keys.bottom * RATIO) - 1), slice(1, int(keys.right * RATIO) - 1)
        moved = np.abs(after[rows, cols, :3].astype(int) - before[rows, cols, :3].astype(int)).max(axis=-1) > 8
        assert moved.mean() > 0.5, "the keys panel is not on screen after the frame the key asked for"
    finally:
        w.finish()


def test_a_new_panel_in_a_playing_window_is_shown_in_the_frame_after_the_key():
    w = small_canvas_window((640, 360), paused=False)
    try:
        w.canvas.draw()
        w.on_key({"event_type": "key_down", "key": "h", "modifiers": ()})
        w.canvas.draw()
        assert w.overlay.rects["keys"].h > 100 and w.overlay.passes > 1
        w.canvas.draw()
        assert w.overlay.passes == 1  # nothing new: laid out once
    finally:
        w.finish()


def test_rects_are_in_logical_pixels():
    assert Rect(4, 4, 10, 10).within((14, 14)) and not Rect(5, 4, 10, 10).within((14, 14))
    assert Rect(0, 0, 10, 10).overlaps(Rect(9, 9, 2, 2)) and not Rect(0, 0, 10, 10).overlaps(Rect(10, 0, 5, 5))


def test_a_narrow_keys_panel_puts_each_key_above_what_it_does(monkeypatch):
    """At 320x180 the keys and their descriptions side by side leave the descriptions a few words
    a line; there each key stands above its description, and at 960x540 beside it."""
    from wgpu_lattice.window import overlay_keys

    drawn = []

    def spy(name, real):
        def draw(*args):
            drawn.append(name)
            real(*args)

        return draw

    for name in ("stacked", "table"):
        monkeypatch.setattr(overlay_keys, name, spy(name, getattr(overlay_keys, name)))
    for size in ((320, 180), (960, 540)):
        w = small_canvas_window(size)
        try:
            w.on_key({"event_type": "key_down", "key": "h", "modifiers": ()})
            w.canvas.draw()
            assert w.overlay.lines["help"][0].startswith("Space: pause")
        finally:
            w.finish()
        assert drawn and drawn[-1] == ("stacked" if size == (320, 180) else "table"), size
