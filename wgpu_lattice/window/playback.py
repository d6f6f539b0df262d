"""The window's playback state: scene time, pause, stepping, flight speed and look-around.

Pure Python, no window: the window calls these methods from its key and mouse handlers and asks
`time` and `pose()` for each frame.

- Time stays within the scene times the renderer takes (limits.TIME_LIMIT): it is held at the
  end of that range as a video stops at its last frame, and a time set past it is set at the end.
- Time runs with the wall clock while playing and stands still while paused. While recording,
  it runs on a fixed step instead (`fixed_step`): frame k of a recording is at T0 + k / fps
  whatever the wall clock did.
- Stepping moves it by 1/60 s while paused and by 1 s while playing, ten times that with Shift.
- The flight speed multiplies the camera's speed along its path, not time: the camera's place on
  the path (its flight time, camera.Pose) then runs ahead of or behind the scene time, and stays
  where it was when the speed changes.
- The mouse wheel steps the flight speed as Up/Down do, one step per notch (scroll).
- Look-around turns the camera by a yaw and a pitch about the flight direction; dragging across
  the window's height turns it by one field of view.
- A loop range (I sets its in point at the time now, K its out point, J the seamless one,
  Backspace clears it) is played round: a time that reaches out goes on from in, as far past in
  as it went past out (out itself is the frame at in again: clip.range_frames). A time before
  in plays on into the range.
- The free camera (`free`, free_camera.FreeCamera, while C has it on) takes the camera off the
  path: pose() is then its pose, and the drag and the wheel turn it and set its speed.
"""

from __future__ import annotations

import math
import numbers
import time as clock

from ..scene.camera import FLIGHT_LIMIT, Pose
from ..scene.limits import TIME_LIMIT, TimeError

PAUSED_STEP = 1.0 / 60.0  # seconds per Left/Right while paused: one frame at 60 fps
PLAYING_STEP = 1.0  # seconds per Left/Right while playing
BIG_STEP = 10.0  # with Shift
SPEEDS = tuple(2.0**k for k in range(-4, 5))  # flight speeds, 1/16x to 16x, Up/Down step through them
SCROLL_NOTCH = 100.0  # rendercanvas' wheel dy per notch of a mouse wheel (a touchpad sends less, more often)
PITCH_LIMIT = math.radians(85.0)  # look no further up or down than this


class Playback:
    def __init__(self, start: float = 0.0, clock_fn=clock.perf_counter):
        self.clock = clock_fn
        self.start = float(start)
        self.paused = False
        self.fixed_fps: float | None = None
        self.loop_in: float | None = None  # the loop range's in and out points, scene times
        self.loop_out: float | None = None
        self._motion, self._motion_frames = (self.clock(), 0.0), 0  # motion_clock's anchor
        self.reset()

    # --- time -------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """The scene time of the frame to draw now, seconds."""
        if self.paused:
            return self.looped(self._anchor)
        if self.fixed_fps is not None:
            return self.looped(held(self._anchor + self._frames / self.fixed_fps))
        return self.looped(held(self._anchor + (self.clock() - self._since)))

    def set_time(self, t: float) -> float:
        """Jump to scene time t (held within +-TIME_LIMIT); the camera's flight follows at the
        current speed. Returns the time set; a t that is not a number is a TimeError."""
        if isinstance(t, bool) or not isinstance(t, numbers.Real) or math.isnan(t):
            raise TimeError(f"T must be a number of seconds, got {t!r}")
        self._anchor, self._since, self._frames = held(float(t)), self.clock(), 0
        return self._anchor

    def _hold(self) -> None:
        """Re-anchor at the current time (before the way time runs changes)."""
        self._anchor, self._since, self._frames = self.time, self.clock(), 0

    def toggle_pause(self) -> bool:
        """Pause or resume; returns whether it is now paused."""
        self._hold()
        self._hold_motion()
        self.paused = not self.paused
        return self.paused

    def step(self, direction: int, big: bool = False) -> None:
        """Move time by one step forwards (direction 1) or back (-1)."""
        size = (PAUSED_STEP if self.paused else PLAYING_STEP) * (BIG_STEP if big else 1.0)
        self.set_time(self.time + direction * size)

    def fixed_step(self, fps: float | None) -> None:
        """Run time on a fixed step of 1/fps per frame (advance()), or on the wall clock (None)."""
        self._hold()
        self._hold_motion()
        self.fixed_fps = fps

    def advance(self) -> None:
        """On a fixed step, move on to the next frame's time (a no-op while paused)."""
        if self.fixed_fps is not None and not self.paused:
            self._frames += 1
            self._motion_frames += 1

    def motion_clock(self) -> float:
        """The seconds the free camera flies by: the wall clock's, but 1/fps a frame while time
        runs on a fixed step (a recording), so that a flight recorded moves in the video at the
        speed it flies, however slowly the window draws."""
        wall, then = self._motion
        if self.fixed_fps is not None and not self.paused:
            return then + self._motion_frames / self.fixed_fps
        return then + (self.clock() - wall)

    def _hold_motion(self) -> None:
        """Re-anchor motion_clock at its reading now (before the way time runs changes)."""
        self._motion, self._motion_frames = (self.clock(), self.motion_clock()), 0

    def reset(self) -> None:
        """Back to the start: time, flight speed and view (the pause stays as it is)."""
        self._anchor, self._since, self._frames = self.start, self.clock(), 0
        self.speed = 1.0
        self._scrolled = 0.0  # wheel movement not yet a whole notch
        self._flight_shift = 0.0  # flight time = speed * time + shift
        self.yaw = self.pitch = 0.0
        self.free = None  # the free camera (free_camera.FreeCamera) while it is on

    # --- the loop range -------------------------------------------------------------------

    @property
    def loop(self) -> tuple[float, float] | None:
        """The loop range (in, out), where both points are set; else None."""
        if self.loop_in is None or self.loop_out is None:
            return None
        return self.loop_in, self.loop_out

    def looped(self, t: float) -> float:
        """Time t within the loop range: past its out point, on from its in point."""
        loop = self.loop
        if loop is None or t < loop[1]:
            return t
        return loop[0] + math.fmod(t - loop[0], loop[1] - loop[0])

    def mark_in(self) -> str:
        """The in point at the time now (within a range, always before its out point, which
        stays); returns what happened, for the user."""
        self.loop_in = now = self.time
        if self.loop is not None:
            return f"loop range T = {now:.3f} .. {self.loop_out:.3f} s"
        return f"loop in at T = {now:.3f} s"

    def mark_out(self) -> str:
        """The out point at the time now, where that is after the in point (or there is none:
        then the in point is the start's); returns what happened, for the user."""
        now = self.time
        start = self.start if self.loop_in is None else self.loop_in
        if now <= start:
            return f"loop out not set: T = {now:.3f} s is not after the in point, T = {start:.3f} s"
        self.loop_in, self.loop_out = start, now
        return f"loop range T = {start:.3f} .. {now:.3f} s"

    def set_loop(self, start: float, end: float) -> None:
        """The loop range start .. end (end after start, both within the renderer's times)."""
        start, end = held(float(start)), held(float(end))
        if not end > start:
            raise ValueError(f"a loop range ends after it starts, got {start!r} .. {end!r}")
        self.loop_in, self.loop_out = start, end

    def clear_loop(self) -> None:
        self.loop_in = self.loop_out = None

    # --- flight speed and view ---------------------------------------------------------

    def change_speed(self, steps: int) -> float:
        """Up (+1) or down (-1) through SPEEDS; the camera stays where it is. Returns the speed."""
        i = min(max(SPEEDS.index(self.speed) + steps, 0), len(SPEEDS) - 1)
        now = self.time
        flight = self.flight(now)
        self.speed = SPEEDS[i]
        self._flight_shift = flight - self.speed * now
        return self.speed

    def scroll(self, dy: float) -> float:
        """The mouse wheel: each SCROLL_NOTCH of `dy` (rendercanvas' units, negative away from
        the user) one step up through SPEEDS, towards the user one down (a `dy` that is not a
        finite number is none). Returns the speed (the free camera's, while it is on)."""
        if self.free is not None:
            return self.free.scroll(dy)
        if not math.isfinite(dy):
            return self.speed
        self._scrolled = min(max(self._scrolled - dy, -len(SPEEDS) * SCROLL_NOTCH), len(SPEEDS) * SCROLL_NOTCH)
        steps = int(self._scrolled / SCROLL_NOTCH)
        self._scrolled -= steps * SCROLL_NOTCH
        return self.change_speed(steps) if steps else self.speed

    def flight(self, t: float | None = None) -> float:
        """The camera's flight time (its place on the scene's camera path) at scene time t."""
        t = self.time if t is None else t
        return self.speed * t + self._flight_shift

    def look(self, dx: float, dy: float, height: float, fov_degrees: float) -> None:
        """Turn by a drag of (dx, dy) pixels (y down) in a window `height` pixels tall (a drag that
        is not finite numbers turns nothing); the free camera, while it is on."""
        if self.free is not None:
            return self.free.look(dx, dy, height, fov_degrees)
        if not all(math.isfinite(v) for v in (dx, dy, height, fov_degrees)):
            return
        per_pixel = math.radians(fov_degrees) / max(height, 1.0)
        self.yaw = math.remainder(self.yaw + dx * per_pixel, 2.0 * math.pi)
        self.pitch = min(max(self.pitch - dy * per_pixel, -PITCH_LIMIT), PITCH_LIMIT)

    def pose(self) -> Pose:
        """The camera pose for this frame: None for the flight while it is the scene time itself;
        the free camera's, while it is on."""
        if self.free is not None:
            return self.free.pose()
        t = self.time
        flight = min(max(self.flight(t), -FLIGHT_LIMIT), FLIGHT_LIMIT)
        return Pose(flight=None if flight == t else flight, yaw=self.yaw, pitch=self.pitch)


def held(t: float) -> float:
    """A scene time within the renderer's range, +-TIME_LIMIT (infinities held at its ends)."""
    return min(max(t, -TIME_LIMIT), TIME_LIMIT)
