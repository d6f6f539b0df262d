"""The window's title, kept short (a window manager cuts a long one): the scene, its quality, the
size, a failed reload's error (cut short; the overlay has it whole), the time (or where it is
paused), the flight speed, a recording's frames and seconds and the frame rate. The median pass times of
the last frames are in the overlay, and in summary(), the line `run` prints as it ends.

The pass times are checked against the wall clock once per pipeline, as the profiler checks them
(timing.trusted); where the timestamps fail that check (lavapipe), the title shows each pass's
wall time measured then, and says so.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..plural import counted
from ..render.timing import time_isolated, trusted

# What the title says after pass times that are not this frame's timestamps (timing.trusted).
WALL_NOTES = {
    "isolated-wall-clock": "(wall, at start: timestamps fail the check)",
    "wall-clock": "(wall, at start: no timestamp queries)",
}
TITLE_EVERY = 0.5  # seconds between title updates while playing
ERROR_CHARS = 60  # of a failed reload's message in the title


class RollingTimes:
    """The last few frames' pass times, for the window title."""

    def __init__(self, keep: int = 30):
        self.keep = keep
        self.frames: list[dict[str, float]] = []

    def add(self, times_ms: dict[str, float]) -> None:
        self.frames = (self.frames + [times_ms])[-self.keep :]

    def medians(self) -> dict[str, float]:
        names = self.frames[-1].keys() if self.frames else ()
        return {n: float(np.median([f.get(n, 0.0) for f in self.frames])) for n in names}

    def title(self, passes_ms: dict[str, float] | None = None, note: str = "", fps: bool = True) -> str:
        """e.g. 'march 3.10 ms | post 0.42 ms | frame 16.7 ms (60 fps)'. `passes_ms` replaces
        the timestamp figures (with `note` after them) where those failed the wall-clock check;
        without `fps` the frame time is left out (a paused window draws only now and then)."""
        m = self.medians()
        shown = passes_ms if passes_ms is not None else {n: ms for n, ms in m.items() if n != "frame"}
        parts = [f"{name} {ms:.2f} ms" for name, ms in shown.items()]
        if note:
            parts[-1:] = [f"{parts[-1]} {note}"] if parts else [note]
        if fps and "frame" in m and m["frame"] > 0:
            parts.append(f"frame {m['frame']:.1f} ms ({1000.0 / m['frame']:.0f} fps)")
        return " | ".join(parts)


class Title:
    """The title of `canvas`, showing `playback` (playback.Playback) and `captures`
    (capture.Captures). It is written again about twice a second (TITLE_EVERY), and at the next
    frame after refresh() or a resize."""

    def __init__(self, canvas, playback, captures):
        self.canvas, self.playback, self.captures = canvas, playback, captures
        self.text = ""
        self.state = ""  # the title last written, less its fps (summary() adds the pass times)
        self.due = 0.0  # when the title is next written (0: at the next frame)
        self.size = None  # the size the title shows
        # the window's own notes after the time (the governor, the samples): asked for only as the
        # title is written, not every frame
        self.notes: Callable[[], list[str]] = list
        self.restart()

    def restart(self) -> None:
        """A new pipeline: its pass times start afresh and get the wall-clock check again."""
        self.times = RollingTimes()
        self.timing = None  # (pass times, source) from timing.trusted, once checked
        self.stamped = False  # whether the check trusted the timestamps (decided once, with timing)

    def refresh(self) -> None:
        """Something the title shows has changed: write it at the next frame."""
        self.due = 0.0

    def add(self, times: dict[str, float], renderer, time: float, check_now: bool = False) -> None:
        """A frame's pass times (and "frame", its wall time). The wall-clock check runs on the
        medians of the first 3 frames, or at once with `check_now` (where few frames come)."""
        self.times.add(times)
        if self.timing is None and (len(self.times.frames) >= 3 or check_now):
            stamped = None if renderer.timer is None else self.times.medians()
            self.timing = trusted(stamped, time_isolated(renderer, time))
            self.stamped = self.timing[1] == "timestamp-query"

    def update(self, now: float, size, scene, time: float, error: str | None = None, force: bool = False) -> None:
        """Write the title where it is due (or `force`d) at wall-clock time `now`."""
        if not (force or now >= self.due or size != self.size):
            return
        self.text = self.compose(scene, size, time, error)
        self.size, self.due = size, now + TITLE_EVERY
        self.canvas.set_title(self.text)

    def compose(self, scene, size, time: float, error) -> str:
        """e.g. 'wgpu-lattice: lattice | medium | 960x540 | T = 12.3 s | 60 fps'."""
        play = self.playback
        parts = [f"wgpu-lattice: {scene.name}", scene.quality["preset"], f"{size[0]}x{size[1]}"]
        if error:
            text = str(error)
            parts.append("ERROR " + (text if len(text) <= ERROR_CHARS else text[: ERROR_CHARS - 3] + "..."))
        parts.append(f"paused at T = {time:.3f} s" if play.paused else f"T = {time:.1f} s")
        parts += self.notes()
        if play.speed != 1.0:
            parts.append(f"speed {play.speed:g}x")
        if self.captures.recording is not None:
            recording = self.captures.recording
            parts.append(f"REC {counted(recording.frames, 'frame')}, {recording.frames / recording.fps:.1f} s")
        self.state = " | ".join(parts)
        frame = self.times.medians().get("frame")
        return self.state + (f" | {1000.0 / frame:.0f} fps" if frame and not play.paused else "")

    def summary(self) -> str:
        """The last title with the pass times of the last frames (what `run` prints as it ends):
        e.g. '... | T = 3.0 s | march 3.10 ms | post 0.42 ms | frame 16.7 ms (60 fps)'."""
        body = self.pass_times()
        return " | ".join([self.state] + ([body] if body else []))

    def pass_times(self) -> str:
        fps = not self.playback.paused
        if self.timing is not None and self.timing[1] != "timestamp-query":
            return self.times.title(self.timing[0], WALL_NOTES[self.timing[1]], fps=fps)
        return self.times.title(fps=fps)
