"""Animated GIF, written frame by frame, with the frame times right at any frame rate.

Memory: each frame is quantised to its own 256-colour palette (Pillow's adaptive palette, as its
own GIF writer does) and written out at once, so an export holds one frame however long it is
(Pillow's save_all keeps every frame until the end).

Timing: a GIF gives each frame a delay in whole hundredths of a second (cs). Frame k of an export
at `fps` is shown from round(100 k / fps) cs, so its delay is the difference of two such roundings:
at 60 fps the delays are 2, 1, 2, 2, 1, 2, ... (1.67 cs on average, the right total), at 30 fps
3, 4, 3, ... A frame whose delay rounds to 0 (above 100 fps) would never be on screen; it is left
out, so the frames that remain keep their times. A GIF shorter than a hundredth of a second in all
is its last frame alone.

Many viewers (web browsers among them) show any delay under 2 cs as 10 cs, so a GIF above 50 fps
plays slower there than its timing says; timing_note() says so.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
from PIL import GifImagePlugin, Image

FAST_DELAY_CS = 2  # viewers commonly show delays below this as 10 cs


def start_cs(k: int, fps: float) -> int:
    """When frame k starts, in hundredths of a second."""
    return int(np.floor(100.0 * k / fps + 0.5))


def delay_cs(k: int, frames: int, fps: float) -> int | None:
    """Frame k's delay (of `frames`) in hundredths of a second, None for a frame left out (see the
    module); worked out frame by frame, so a clip of any length costs nothing up front."""
    if start_cs(frames, fps) == start_cs(0, fps):  # all within one hundredth: the last frame alone, at 0
        return 0 if k == frames - 1 else None
    d = start_cs(k + 1, fps) - start_cs(k, fps)
    return d if d > 0 else None


SAMPLED = 10_000  # frames whose delays timing_note looks at for the values they take


def timing_note(frames: int, fps: float) -> str | None:
    """A line for the user where the GIF's delays are not all equal, frames are left out, or the
    delays are short enough for viewers to slow them down; None where there is nothing to say."""
    if frames < 2:
        return None
    # the values the delays take (from the first frames: the pattern repeats), and the frames left
    # out: where frames come faster than 100 a second, start_cs rises by 0 or 1 a frame, so the
    # frames shown are the hundredths the clip spans
    sample = [delay_cs(k, frames, fps) for k in range(min(frames, SAMPLED))]
    distinct = sorted({d for d in sample if d})
    if start_cs(frames, fps) == start_cs(0, fps):
        shown = 1
    else:
        shown = start_cs(frames, fps) - start_cs(0, fps) if fps > 100.0 else frames
    notes = []
    if len(distinct) > 1:
        notes.append(
            f"at {fps:g} fps its frames last {' or '.join(map(str, distinct))} cs "
            f"({100.0 / fps:.2f} on average, the right total)"
        )
    dropped = frames - shown
    if dropped:
        notes.append(f"{dropped} of {frames} frames fall within the same hundredth as the next and are left out")
    if distinct and distinct[0] < FAST_DELAY_CS:
        notes.append(f"many viewers show delays under {FAST_DELAY_CS} cs as 10 cs, slower than this timing")
    if not notes:
        return None
    return "GIF delays are whole hundredths of a second (cs): " + "; ".join(notes)


class GifWriter:
    """Frames (H, W, 3) uint8 RGB written to `path` one at a time, looping forever."""

    def __init__(self, path: Path, fps: float, frames: int):
        self.path = path
        self.frames, self.fps = frames, fps
        self.index = 0
        self.file = open(path, "wb")  # noqa: SIM115 - held across write() calls, closed by close()

    def write(self, rgb: np.ndarray) -> None:
        k, self.index = self.index, self.index + 1
        delay = delay_cs(k, self.frames, self.fps) if k < self.frames else None
        if delay is None:
            return  # never on screen: the next frame starts within the same hundredth
        image = Image.fromarray(np.ascontiguousarray(rgb), "RGB").convert("P", palette=Image.Palette.ADAPTIVE)
        if self.file.tell() == 0:
            self.file.write(_header(*image.size))
        for part in GifImagePlugin.getdata(image, duration=10 * delay, include_color_table=True):
            self.file.write(part)

    def close(self) -> None:
        try:
            if self.file.tell() > 0:
                self.file.write(b";")  # the trailer
        finally:
            self.file.close()


def _header(width: int, height: int) -> bytes:
    """GIF89a, the logical screen (no global colour table: each frame brings its own) and the
    NETSCAPE2.0 extension that loops it forever."""
    screen = struct.pack("<6sHHBBB", b"GIF89a", width, height, 0, 0, 0)
    loop = b"!\xff\x0bNETSCAPE2.0\x03\x01" + struct.pack("<H", 0) + b"\x00"
    return screen + loop
