"""The overlay's frame-time graph: the last GRAPH_S seconds of frame times (the wall clock between
frames drawn while playing) and the GPU time of each pass where timing.trusted believes the
timestamps, against the budget line (the governor's frame budget).

FrameGraph keeps the times; lines() says what the graph shows, as a user reads it (and the tests
check); draw() draws it with ImGui's draw list into the panel that holds it.
"""

from __future__ import annotations

from collections import deque

import numpy as np

GRAPH_S = 5.0  # seconds of frames kept
GRAPH_H = 48.0  # logical pixels
FRAME_COLOUR = (1.0, 1.0, 1.0, 0.9)
BUDGET_COLOUR = (1.0, 0.8, 0.3, 0.9)
PASS_COLOURS = ((0.4, 0.8, 1.0, 0.9), (0.5, 1.0, 0.5, 0.9), (1.0, 0.5, 0.9, 0.9), (0.8, 0.7, 1.0, 0.9))


class FrameGraph:
    """The frames of the last GRAPH_S seconds: (when, frame ms, {pass: GPU ms}), the GPU times
    only where `trusted` was given with them."""

    def __init__(self, keep_s: float = GRAPH_S):
        self.keep_s = keep_s
        self.frames: deque = deque()

    def add(self, now: float, times: dict[str, float], trusted: bool) -> None:
        """A frame's times (title.RollingTimes' kind: "frame", its wall time, and the passes) at
        wall-clock time `now`; a frame with no wall time (paused, the first after a pause) is left
        out, as the graph shows frame times."""
        if "frame" not in times:
            return
        passes = {name: ms for name, ms in times.items() if name != "frame"} if trusted else {}
        self.frames.append((now, times["frame"], passes))
        while self.frames and now - self.frames[0][0] > self.keep_s:
            self.frames.popleft()

    def median_ms(self, last_s: float) -> float | None:
        """The median frame time of the last `last_s` seconds of frames kept (None: none)."""
        if not self.frames:
            return None
        end = self.frames[-1][0]
        return float(np.median([f[1] for f in self.frames if end - f[0] <= last_s]))

    def clear(self) -> None:
        self.frames.clear()

    def passes(self) -> list[str]:
        names: dict[str, None] = {}
        for _, _, passes in self.frames:
            names.update(dict.fromkeys(passes))
        return list(names)

    def lines(self, budget_ms: float | None) -> list[str]:
        """What the graph says: the frames' median and slowest against the budget, then, where it
        has trusted GPU times, each pass's median (in the order of the graph's colours)."""
        if not self.frames:
            return [f"frame times: none in the last {self.keep_s:g} s (paused)"]
        frame = np.array([f[1] for f in self.frames])
        budget = f", budget {budget_ms:.1f} ms" if budget_ms else ", no budget (quality pinned)"
        first = f"frame {np.median(frame):.1f} ms, slowest {frame.max():.1f} ms in {self.keep_s:g} s{budget}"
        medians = {n: np.median([f[2][n] for f in self.frames if n in f[2]]) for n in self.passes()}
        if not medians:  # the status panel's line above says why
            return [first]
        return [first, "GPU " + "  ".join(f"{n} {ms:.2f}" for n, ms in medians.items()) + " ms"]

    def draw(self, imgui, width: float, budget_ms: float | None) -> None:
        """The graph, `width` wide and GRAPH_H high, at the cursor of the panel being laid out:
        time to the right, frame ms in white, each pass's GPU ms in its colour, the budget amber."""
        origin = imgui.get_cursor_screen_pos()
        imgui.dummy((width, GRAPH_H))
        if width <= 0 or not self.frames:
            return
        draw = imgui.get_window_draw_list()
        x0, y0 = origin.x, origin.y
        draw.add_rect_filled((x0, y0), (x0 + width, y0 + GRAPH_H), imgui.get_color_u32((0.0, 0.0, 0.0, 0.5)))
        frame = [f[1] for f in self.frames]
        top = max(max(frame), 2.0 * budget_ms if budget_ms else 0.0, 1.0) * 1.1
        now = self.frames[-1][0]

        def point(when: float, ms: float):
            return (x0 + width * (1.0 - (now - when) / self.keep_s), y0 + GRAPH_H * (1.0 - min(ms, top) / top))

        if budget_ms:
            y = point(now, budget_ms)[1]
            draw.add_line((x0, y), (x0 + width, y), imgui.get_color_u32(BUDGET_COLOUR), 1.0)
        for i, name in enumerate(self.passes()):
            points = [point(f[0], f[2][name]) for f in self.frames if name in f[2]]
            colour = imgui.get_color_u32(PASS_COLOURS[i % len(PASS_COLOURS)])
            draw.add_polyline(points, colour, 1.0, 0)
        draw.add_polyline([point(f[0], f[1]) for f in self.frames], imgui.get_color_u32(FRAME_COLOUR), 1.5, 0)
