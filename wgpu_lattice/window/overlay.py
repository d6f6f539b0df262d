"""The window's overlay: Dear ImGui (imgui-bundle, through wgpu-py's wgpu.utils.imgui) drawn over
the blit, into the same target, in the same command encoder.

Panels, each in the rectangle overlay_layout.plan gives it, so that none overlaps another or leaves
the window: the status (overlay_status.py's lines: fps and frame time, the GPU pass times where
timing.trusted believes them, scene, quality and the render scale traced, time, pause and samples,
a recording; the frame-time graph, frame_graph.py; a time to type or scrub; a failed reload's file,
line and source line, wrapped; a "compiling" notice and an unknown key's hint), in a compact window
one line that a click opens; the keys (H: the one key table, keys.KEYS) in the status panel's
place; the scene's settings (overlay_settings.py: its geometry, camera, effects and quality
knobs, made from the scene schema, each edit rebuilding the renderer as a switch does), scrolling
in a column of their own; and the extra panels (`extras`: the timeline, timeline_panel.py: the
scrub bar, the loop range, the seamless loop) in strips along the bottom.

ImGui sizes a new panel, or one whose text changed, a frame after it lays it out: each draw lays
the panels out again until their rectangles and text stand still (LAYOUT_PASSES at most), so a
window that draws one frame for a key (paused, converged) shows its effect in that frame.

Each panel's text is kept in `lines` as the user reads it, and its rectangle as ImGui placed it in
`rects`, for the tests. Captures never contain the overlay: S and L read the Renderer's output
texture, which the overlay does not touch.
"""

from __future__ import annotations

import time as clock
from collections.abc import Callable
from typing import NamedTuple

from ..scene.limits import TIME_LIMIT, TimeError
from . import overlay_keys
from .edits import shortest
from .frame_graph import FrameGraph
from .keys import LISTED
from .overlay_layout import Rect, compact, plan
from .overlay_settings import edited, settings_panel, settings_rules
from .overlay_status import check_line, compact_parts, status_lines, work_lines
from .timeline_panel import timeline_panel

__all__ = ["Extra", "Overlay", "check_line", "edited", "set_time", "settings_rules"]

HINT_S = 3.0  # how long the "H for help" hint stays after an unknown key
RED, AMBER = (1.0, 0.45, 0.4, 1.0), (1.0, 0.8, 0.3, 1.0)
LAYOUT_PASSES = 4  # ImGui frames a draw may lay out until the panels stand still
GRAPH_W = 320  # the frame-time graph's widest, logical pixels
FIT_W, KEYS_W = 120, 480  # the status and keys panels' least width (where the window has it)
TIMELINE_H = 92  # the timeline's strip: its scrub bar and its two lines, wrapped once each


def timeline(overlay, window, rect: Rect) -> list[str]:
    """The timeline panel (timeline_panel.py: the scrub bar, the loop range, the seamless loop)
    in its strip, as tall as its lines need."""
    lines = timeline_panel(overlay.imgui, window, rect)
    overlay.note_rect("timeline")
    return lines


class Extra(NamedTuple):
    """An extra panel (the timeline's scrub bar): `name`, the `height` of the strip it takes along
    the bottom, and `draw(overlay, window, rect)`, which lays it out in `rect` (overlay.begin_in
    gives it its ImGui window there) and returns its lines as the user reads them."""

    name: str
    height: float
    draw: Callable


def set_time(window, t: float) -> None:
    """The time typed or scrubbed into the T field; one past the scene times the renderer takes
    (limits.TIME_LIMIT) is set at the end of the range, and one that is not a number is refused,
    each with a line saying so. The field is float32: a time that float32 holds exactly is taken
    as its shortest decimal (2.04, not 2.0399999618530273; edits.shortest)."""
    t = shortest(t, window.playback.time)
    try:
        now = window.playback.set_time(t)
    except TimeError as err:
        window.report(f"{err}: T stays at {window.playback.time:g} s", error=True)
        return
    if now != t:
        window.report(f"T = {t:g} s is beyond +-{TIME_LIMIT:g} s: set to {now:g} s", error=True)
    window.changed()


class Overlay:
    """The ImGui overlay of one canvas. `visible` hides it all (O); `help` and `settings` are its
    panels, `expanded` the status panel opened in a compact window; hint() shows the unknown key's
    hint; `compiling` names what is being built; `graph` the frame-time graph's times; `extras`
    the extra panels (Extra)."""

    def __init__(self, device, canvas, format: str):
        from imgui_bundle import imgui
        from wgpu.utils.imgui import ImguiRenderer

        self.imgui = imgui
        self.gui = ImguiRenderer(device, canvas, format)
        imgui.get_io().set_ini_filename(None)  # no imgui.ini left in the user's working folder
        self.canvas = canvas
        self.visible, self.help, self.settings, self.expanded = True, False, False, False
        self.hint_until = 0.0
        self.compiling: str | None = None
        self.save_path = ""
        self.saved = ""  # what the save button last did
        self.graph = FrameGraph()
        self.extras: list[Extra] = [Extra("timeline", TIMELINE_H, timeline)]
        self.lines: dict[str, list[str]] = {}  # each panel's text as shown, for the tests
        self.rects: dict[str, Rect] = {}  # each panel's rectangle as ImGui placed it
        self.cut: list[str] = []  # labels that did not fit their place (none should)
        self.passes = 0  # the ImGui frames the last draw laid out
        self.settled = True  # whether they stood still (else the window draws again for them)
        self._shown = None  # the last draw's panels, rectangles and lines

    def hint(self) -> None:
        self.hint_until = clock.monotonic() + HINT_S

    def typing(self) -> bool:
        """Whether ImGui has the keyboard (a text field is active): the window's keys wait."""
        return self.visible and self.gui.backend.io.want_text_input

    def encode(self, encoder, target, window) -> None:
        """Lay the panels out for this frame, again until they stand still, and add a render pass
        drawing them over `target`."""
        imgui = self.imgui
        imgui.set_current_context(self.gui.imgui_context)
        io = self.gui.backend.io
        context = self.canvas.get_wgpu_context()
        ratio = context.pixel_ratio
        io.display_size = context.logical_size
        io.display_framebuffer_scale = (ratio, ratio)
        # a playing window's next frame comes anyway: there once is enough, unless a panel is new
        playing = not window.playback.paused and self.compiling is None
        for self.passes in range(1, LAYOUT_PASSES + 1):
            imgui.new_frame()
            try:
                self.layout(window)
            finally:
                imgui.render()
            # (a field that became active this pass takes the keys from the next new_frame on)
            active = imgui.is_any_item_active()
            shown = (tuple(self.rects.items()), tuple((k, tuple(v)) for k, v in self.lines.items()), active)
            same = shown == self._shown
            new = self._shown is None or set(self.rects) != {name for name, _ in self._shown[0]}
            self._shown = shown
            if same or (playing and self.passes == 1 and not new):
                break
        self.settled = same or playing
        rpass = encoder.begin_render_pass(
            color_attachments=[{"view": target.create_view(), "load_op": "load", "store_op": "store"}]
        )
        self.gui.backend.render(imgui.get_draw_data(), rpass)
        rpass.end()

    def layout(self, window) -> None:
        self.lines, self.rects, self.cut = {}, {}, []
        if self.compiling is not None and window.renderer is None:
            self.compiling_panel()
        if not self.visible or window.renderer is None:
            return
        size = tuple(self.canvas.get_logical_size())
        places = plan(size, self.settings, [(extra.name, extra.height) for extra in self.extras])
        main, small = places["main"], compact(size)
        if self.help:
            self.help_panel(window, main)
        elif self.settings and small:
            settings_panel(self, window, main)
        elif small and not self.expanded:
            self.compact_panel(window, main)
        else:
            self.status_panel(window, main)
        if "settings" in places:
            settings_panel(self, window, places["settings"])
        for extra in self.extras:
            if extra.name in places:
                self.lines[extra.name] = extra.draw(self, window, places[extra.name])

    def begin_in(self, name: str, rect: Rect, fit: float = 0.0, flags: int = 0, closable: bool = False):
        """Begin the ImGui window `name` in `rect` (its `rects` entry: what follows "##" in the
        name): all of it, or with `fit` (its least width) only the room its content needs, up to all
        of it (scrolling past that). Returns begin()'s (shown, open); end() it after."""
        imgui = self.imgui
        imgui.set_next_window_pos((rect.x, rect.y), imgui.Cond_.always)
        if fit:
            imgui.set_next_window_size_constraints((min(rect.w, fit), 0.0), (rect.w, rect.h))
            flags |= imgui.WindowFlags_.always_auto_resize
        else:
            imgui.set_next_window_size((rect.w, rect.h), imgui.Cond_.always)
        flags |= imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize | imgui.WindowFlags_.no_collapse
        result = imgui.begin(name, True if closable else None, flags)
        pos, got = imgui.get_window_pos(), imgui.get_window_size()
        self.rects[name.rsplit("##", 1)[-1]] = Rect(pos.x, pos.y, got.x, got.y)
        return result

    def note_rect(self, name: str) -> None:
        """Note the rectangle of the ImGui window `name` laid out this frame by a panel of its own
        (the timeline's), in `rects`."""
        found = self.imgui.internal.find_window_by_name(name)
        if found is not None:
            self.rects[name] = Rect(found.pos.x, found.pos.y, found.size.x, found.size.y)

    def wrap_width(self, rect: Rect) -> float:
        """Where text wraps in a panel of `rect`, in its own coordinates (room for a scrollbar)."""
        style = self.imgui.get_style()
        return max(rect.w - style.window_padding.x - style.scrollbar_size, 1.0)

    # --- the panels -----------------------------------------------------------------------

    def compiling_panel(self) -> None:
        """The notice alone, before the first picture (after it, the status panel says it)."""
        imgui = self.imgui
        w, h = self.canvas.get_logical_size()
        imgui.set_next_window_pos((w / 2, h / 2), imgui.Cond_.always, (0.5, 0.5))
        flags = imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
        imgui.begin("compiling", None, flags)
        text = f"compiling {self.compiling}..."
        imgui.text_colored(AMBER, text)
        imgui.end()
        self.lines["compiling"] = [text]

    def notices(self, window, lines: list[str]) -> None:
        """The lines every panel in the main place shows first or last, wrapped: what compiles, a
        failed reload (file, line and source line), work under way and questions, the unknown
        key's hint."""
        imgui = self.imgui
        if self.compiling is not None:
            text = f"compiling {self.compiling}..."
            imgui.text_colored(AMBER, text)
            self.lines["compiling"] = [text]
        if window.error is not None:
            for line in window.error.lines():
                imgui.text_colored(RED, line)
            lines += window.error.lines()
        for line in work_lines(window):  # a shot saving, a question to answer
            imgui.text_colored(AMBER, line)
            lines.append(line)
        if clock.monotonic() < self.hint_until:
            imgui.text_colored(AMBER, "unknown key: H for help")
            lines.append("unknown key: H for help")

    def status_panel(self, window, rect: Rect) -> None:
        imgui = self.imgui
        imgui.set_next_window_bg_alpha(0.6)
        self.begin_in("wgpu-lattice##status", rect, fit=FIT_W)
        imgui.push_text_wrap_pos(self.wrap_width(rect))
        play = window.playback  # the time first, where it stays put as the lines below change
        changed, t = imgui.drag_float("T (s)", play.time, 0.02, format="%.3f")
        if changed:  # drag to scrub, double-click (or Ctrl+click) to type a time
            set_time(window, t)
        lines = status_lines(window)
        for line in lines:
            if line.startswith("REC "):
                imgui.text_colored(RED, line)
            else:
                imgui.text(line)
        self.notices(window, lines)
        self.graph_lines(window, rect)
        imgui.pop_text_wrap_pos()
        if imgui.button("keys (H)"):
            self.help = not self.help
        imgui.same_line()
        if imgui.button("settings"):
            self.settings = not self.settings
        imgui.same_line()
        if compact(self.canvas.get_logical_size()) and imgui.button("fold"):
            self.expanded = False  # back to one line
        imgui.same_line()
        imgui.text_disabled("O hides")
        imgui.end()
        self.lines["status"] = lines

    def graph_lines(self, window, rect: Rect) -> None:
        """The frame-time graph and its lines, in the status panel."""
        imgui = self.imgui
        governor = window.governor
        budget = governor.budget_ms if governor is not None else None
        lines = self.graph.lines(budget)
        for line in lines:
            imgui.text_disabled(line)
        self.graph.draw(imgui, min(self.wrap_width(rect) - imgui.get_style().window_padding.x, GRAPH_W), budget)
        self.lines["graph"] = lines

    def compact_panel(self, window, rect: Rect) -> None:
        """The status in one line (a compact window), as many of its parts as fit; a click opens
        the status panel. A failed reload's lines and the hint still show, wrapped, under it."""
        imgui = self.imgui
        imgui.set_next_window_bg_alpha(0.6)
        self.begin_in("line##status", rect, fit=FIT_W, flags=imgui.WindowFlags_.no_title_bar)
        room = rect.w - 2 * imgui.get_style().window_padding.x
        parts = compact_parts(window)
        line = parts[0]
        for part in parts[1:]:
            if imgui.calc_text_size(f"{line} | {part}").x <= room:
                line = f"{line} | {part}"
        if imgui.selectable(f"{line}##open", False, 0, (min(imgui.calc_text_size(line).x, room), 0))[0]:
            self.expanded = True
        lines = [line]
        imgui.push_text_wrap_pos(self.wrap_width(rect))
        self.notices(window, lines)
        imgui.pop_text_wrap_pos()
        imgui.end()
        self.lines["status"] = lines

    def help_panel(self, window, rect: Rect) -> None:
        imgui = self.imgui
        imgui.set_next_window_bg_alpha(0.85)
        _, self.help = self.begin_in("keys##keys", rect, fit=KEYS_W, closable=True)
        rows = [(key.label, key.what.format(record_fps=f"{window.captures.fps:g}")) for key in LISTED]
        widest = max(imgui.calc_text_size(label).x for label, _ in rows)
        # where the descriptions beside the keys would have under 20 characters a line, each key
        # stands above its description instead
        if rect.w - widest < imgui.calc_text_size("x" * 20).x:
            overlay_keys.stacked(imgui, rows, self.label)
        else:
            overlay_keys.table(imgui, rows, self.label)
        imgui.end()
        self.lines["help"] = [f"{label}: {what}" for label, what in rows]

    def label(self, text: str) -> None:
        """A label in a table's cell, noted in `cut` where it does not fit the cell or the panel."""
        imgui = self.imgui
        room = imgui.get_content_region_avail().x
        imgui.text(text)
        right = imgui.get_window_pos().x + imgui.get_window_size().x - imgui.get_style().window_padding.x
        if imgui.calc_text_size(text).x > room + 0.5 or imgui.get_item_rect_max().x > right + 0.5:
            self.cut.append(text)
