"""The overlay's timeline panel: a scrub bar with the loop range's in and out points marked, the
range's line and the seamless loop's (timeline.py), drawn by Dear ImGui into a rectangle the
overlay gives it (overlay.py lays the panels out).

The bar spans the loop range and a tenth of it each side where one is set, else the minute of
scene time the time now is in; dragging it sets the time, as the status panel's T does.
"""

from __future__ import annotations

import math

from ..scene.clip import range_frames
from .timeline import seamless

MARK = (1.0, 0.8, 0.3, 1.0)  # the in and out points' colour
FLAGS = (
    "no_decoration",
    "no_move",
    "no_saved_settings",
    "no_focus_on_appearing",
    "no_nav",
    "always_auto_resize",
    "no_bring_to_front_on_focus",
)


def span(play) -> tuple[float, float]:
    """The times the scrub bar runs over (play: playback.Playback)."""
    loop = play.loop
    if loop is not None:
        pad = 0.1 * (loop[1] - loop[0])
        return loop[0] - pad, loop[1] + pad
    start = 60.0 * math.floor(play.time / 60.0)
    return start, start + 60.0


def range_line(play, fps: float) -> str:
    """What the loop range is, in a line (fps: the frame rate L records at)."""
    loop = play.loop
    if loop is not None:
        frames = range_frames(*loop, fps)
        return f"loop T = {loop[0]:.3f} .. {loop[1]:.3f} s: {frames} frames at {fps:g} fps"
    if play.loop_in is not None:
        return f"loop in at T = {play.loop_in:.3f} s: K sets out"
    return "no loop: I sets in, K out, J the seamless loop"


BAR: dict = {}  # where the scrub bar was last drawn: "rect", (left, top, right, bottom), logical pixels
_SEAMLESS: list = [None, None, None]  # the last scene and flight speed asked about, and the answer


def seamless_line(scene, speed: float) -> str:
    """The seamless loop's line (timeline.seamless) for `scene` flown at `speed`, worked out again
    only when either changes."""
    if _SEAMLESS[0] is not scene or _SEAMLESS[1] != speed:
        _SEAMLESS[:] = [scene, speed, seamless(scene, speed).line]
    return _SEAMLESS[2]


def timeline_panel(imgui, window, rect) -> list[str]:
    """Draw the timeline of `window` (a LatticeWindow) into rect = (x, y, width, height), logical
    pixels, at its bottom, as tall as its lines need (its text wrapped to the width) and no
    taller than it; returns its lines as shown."""
    x, y, width, height = rect
    imgui.set_next_window_pos((x, y + height), imgui.Cond_.always, (0.0, 1.0))
    imgui.set_next_window_size_constraints((width, 0.0), (width, height))
    imgui.set_next_window_bg_alpha(0.6)
    flags = 0
    for name in FLAGS:
        flags |= getattr(imgui.WindowFlags_, name)
    imgui.begin("timeline", None, flags)
    play = window.playback
    scrub_bar(imgui, window, span(play))
    lines = [range_line(play, window.captures.fps), seamless_line(window.renderer.scene, play.speed)]
    for line in lines:
        imgui.text_wrapped(line)
    imgui.end()
    return lines


def scrub_bar(imgui, window, times: tuple[float, float]) -> None:
    """The bar over `times`: dragging it sets the time; the in and out points marked on it."""
    play = window.playback
    low, high = times
    imgui.set_next_item_width(-1.0)
    changed, t = imgui.slider_float("##scrub", min(max(play.time, low), high), low, high, "T = %.3f s")
    if changed:
        play.set_time(t)
        window.changed()
    left, top = imgui.get_item_rect_min()
    right, bottom = imgui.get_item_rect_max()
    BAR["rect"] = (left, top, right, bottom)
    draw = imgui.get_window_draw_list()
    colour = imgui.color_convert_float4_to_u32(MARK)
    for point in (play.loop_in, play.loop_out):
        if point is not None and low <= point <= high:
            px = left + (point - low) / (high - low) * (right - left)
            draw.add_line((px, top), (px, bottom), colour, 2.0)
