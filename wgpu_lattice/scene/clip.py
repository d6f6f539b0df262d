"""A clip: frames `first` .. `first + frames - 1` of an animation at `fps` frames a second, frame k
shown at scene time `time + k / fps`.

Frame numbers count from the animation's start, not the clip's: the clip of frames 8..11 and the
first eight frames of the same animation are the frames of one clip of twelve, which is how ranges
rendered apart (chunks, --first) join. A Clip checks its numbers when made and raises a ValueError
naming the one out of range; every frame's time is a scene time the renderer accepts (limits.py).

A range of scene times start .. end (the window's loop range, `render --loop`) is the clip of the
frames before end (Clip.over): end is not one of them, since where the range loops seamlessly the
frame at end is the one at start again.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass

from .limits import FPS_RANGE, TIME_RULE, check_time, time_ok

FRAME_SLACK = 1e-6  # of a frame: a range (end - start) * fps this near a whole number is that number


def range_frames(start: float, end: float, fps: float) -> int:
    """How many frames at `fps` the range start .. end holds: those at start + k / fps before
    end (at least one)."""
    span = (end - start) * fps
    whole = round(span)
    return max(1, whole if abs(span - whole) < FRAME_SLACK else math.ceil(span))


@dataclass(frozen=True)
class Clip:
    time: float = 0.0  # scene time of frame 0, seconds
    fps: float = 30.0
    first: int = 0  # the clip's first frame number
    frames: int = 1  # how many frames

    def __post_init__(self):
        set_ = object.__setattr__  # frozen: the checked values replace the given ones
        set_(self, "time", check_time(self.time))
        try:
            set_(self, "fps", float(self.fps))
        except (TypeError, ValueError):
            raise ValueError(f"fps must be a number, got {self.fps!r}") from None
        if not (math.isfinite(self.fps) and FPS_RANGE[0] <= self.fps <= FPS_RANGE[1]):
            raise ValueError(f"fps must be between {FPS_RANGE[0]:g} and {FPS_RANGE[1]:g}, got {self.fps}")
        for name, low in (("first", 0), ("frames", 1)):
            try:
                value = operator.index(getattr(self, name))
            except TypeError:
                raise ValueError(f"{name} must be an integer, got {getattr(self, name)!r}") from None
            if value < low:
                raise ValueError(f"{name} must be at least {low}, got {value}")
            set_(self, name, value)
        if not time_ok(self.time_of(self.last)):
            # repr, not :g, whose six digits would show 1e12 + 1/30 as 1e+12, inside the limit
            raise ValueError(f"frame {self.last} would be at time {self.time_of(self.last)!r}: must be {TIME_RULE}")

    @classmethod
    def over(cls, start: float, end: float, fps: float = 30.0) -> Clip:
        """The clip of the range start .. end: its frames at `fps` before end (range_frames); a
        range that does not end after it starts is a ValueError."""
        if not end > start:
            raise ValueError(f"a range ends after it starts, got {start!r} .. {end!r}")
        return cls(start, fps, 0, range_frames(start, end, float(fps)))

    @property
    def last(self) -> int:
        """The last frame's number."""
        return self.first + self.frames - 1

    @property
    def end(self) -> int:
        """The number after the last frame's: where the next clip of the animation starts."""
        return self.first + self.frames

    def time_of(self, k: int) -> float:
        """Scene time of frame k."""
        return self.time + k / self.fps

    def times(self) -> Times:
        """Scene times of the clip's frames, in order: a sequence that computes each when asked,
        so a clip of a billion frames costs no memory before its first frame."""
        return Times(self)

    def span(self) -> str:
        """'frames 8..11', for the user."""
        return f"frames {self.first}..{self.last}"

    def part(self, first: int, frames: int) -> Clip:
        """Frames first .. first + frames - 1 of the same animation."""
        return Clip(self.time, self.fps, first, frames)

    def parts(self, size: int) -> int:
        """How many parts split(size) cuts the clip into."""
        if size < 1:
            raise ValueError(f"parts must be at least 1 frame, got {size}")
        return -(-self.frames // size)

    def split(self, size: int) -> list[Clip]:
        """The clip cut into consecutive parts of `size` frames (the last may be shorter)."""
        self.parts(size)
        return [self.part(k, min(size, self.end - k)) for k in range(self.first, self.end, size)]

    def as_dict(self) -> dict:
        """time, fps, first and frames, as an MP4's chunk metadata records them."""
        return {"time": self.time, "fps": self.fps, "first": self.first, "frames": self.frames}

    @classmethod
    def from_dict(cls, values: dict) -> Clip:
        """The clip that as_dict() gave `values`."""
        return cls(values["time"], values["fps"], values["first"], values["frames"])


class Times(Sequence):
    """The scene times of a clip's frames, each computed when asked for (Clip.times)."""

    def __init__(self, clip: Clip):
        self.clip = clip
        self.numbers = range(clip.first, clip.end)

    def __len__(self) -> int:
        return len(self.numbers)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self.clip.time_of(k) for k in self.numbers[index]]
        return self.clip.time_of(self.numbers[index])

    def __iter__(self):
        return map(self.clip.time_of, self.numbers)

    def __repr__(self) -> str:
        return f"<times of {self.clip.span()} at {self.clip.fps:g} fps>"
