"""The window's free camera (C): a place anywhere and a look, flown with held keys.

Pure Python, no window: the window's keys hold and let go of its moves (hold), its drag turns it
(look), its wheel sets its speed (scroll), and each frame asks pose() for the camera.Pose with
the place in it. The place is float64 (x, y, z), as the camera path's is, so it stays as steady a
million units out as near the origin (the renderer splits z into a cell and an offset).

- While a move key is held the camera flies at `speed` units a second (FAST times that with
  Shift): forward and back along the look, left and right along its level right-hand side, up and
  down along +y (the flight path's up). Keys held together add up.
- Like Playback's time, the place is an anchor and a velocity since a reading of the clock: a key
  held or let go, a turn or a new speed re-anchors it, so the place follows the clock exactly,
  whatever the frame rate.
- x and y stay within +-limits.POSE_XY_LIMIT and z within +-limits.POSE_Z_LIMIT (what a scene
  file's [pose] holds): the camera stops at their edges.
"""

from __future__ import annotations

import math
import time as clock

from ..scene.camera import Pose, camera_position, look_axes
from ..scene.limits import POSE_XY_LIMIT, POSE_Z_LIMIT
from .playback import PITCH_LIMIT, SCROLL_NOTCH

# key name -> (right, up, forward) of the move it holds
MOVES = {
    "w": (0, 0, 1), "ArrowUp": (0, 0, 1), "s": (0, 0, -1), "ArrowDown": (0, 0, -1),
    "d": (1, 0, 0), "ArrowRight": (1, 0, 0), "a": (-1, 0, 0), "ArrowLeft": (-1, 0, 0),
    "PageUp": (0, 1, 0), "e": (0, 1, 0), "PageDown": (0, -1, 0), "z": (0, -1, 0),
}  # fmt: skip
FAST = 8.0  # with Shift held
SPEEDS = tuple(2.0**k for k in range(-3, 13))  # units a second, 1/8 to 4096: the wheel steps through them
LIMITS = (POSE_XY_LIMIT, POSE_XY_LIMIT, POSE_Z_LIMIT)


def nearest_speed(speed: float) -> float:
    """The step of SPEEDS nearest `speed` (by ratio)."""
    return min(SPEEDS, key=lambda s: abs(math.log2(s) - math.log2(max(abs(speed), SPEEDS[0]))))


class FreeCamera:
    """A free camera at `position` (x, y, z), turned by `yaw` and `pitch` (radians, as
    camera.Pose's), flying at `speed` units a second while a move key is held."""

    def __init__(self, position, yaw: float = 0.0, pitch: float = 0.0, speed: float = 1.0, clock_fn=clock.perf_counter):
        self.clock = clock_fn
        self.yaw, self.pitch = float(yaw), float(pitch)
        self.speed = nearest_speed(speed)
        self.held: set[str] = set()  # the move keys held, and "Shift"
        self._at, self._since = tuple(float(v) for v in position), self.clock()
        self._scrolled = 0.0  # wheel movement not yet a whole notch

    @classmethod
    def from_view(cls, scene, time: float, pose: Pose, speed: float, clock_fn=clock.perf_counter) -> FreeCamera:
        """A free camera where `pose` puts the camera of `scene` at scene time `time`, looking
        as it looks, at the speed nearest `speed` (units a second)."""
        return cls(camera_position(scene, time, pose), pose.yaw, pose.pitch, speed, clock_fn)

    # --- the place ----------------------------------------------------------------------------

    def velocity(self) -> tuple[float, float, float]:
        """Units a second along x, y and z from the keys held now."""
        right, up, forward = look_axes(self.yaw, self.pitch)
        level = (right[0], 0.0, right[2])
        moves = [MOVES[name] for name in self.held if name in MOVES]
        r, u, f = (sum(m[i] for m in moves) for i in range(3))
        rate = self.speed * (FAST if "Shift" in self.held else 1.0)
        return tuple(rate * (r * level[i] + u * (0.0, 1.0, 0.0)[i] + f * forward[i]) for i in range(3))

    def position(self) -> tuple[float, float, float]:
        """Where the camera is now (float64), held within LIMITS."""
        dt = self.clock() - self._since
        moved = (a + v * dt for a, v in zip(self._at, self.velocity(), strict=True))
        return tuple(min(max(p, -limit), limit) for p, limit in zip(moved, LIMITS, strict=True))

    def _anchor(self) -> None:
        """Re-anchor at the place now (before what the velocity depends on changes)."""
        self._at, self._since = self.position(), self.clock()

    @property
    def moving(self) -> bool:
        return any(name in MOVES for name in self.held)

    def hold(self, name: str, down: bool) -> bool:
        """A key held (`down`) or let go: a move key, or Shift; returns whether it was one."""
        if name not in MOVES and name != "Shift":
            return False
        self._anchor()
        if down:
            self.held.add(name)
        else:
            self.held.discard(name)
        return True

    def stop(self) -> None:
        """Let go of every key (the camera stays where it is)."""
        self._anchor()
        self.held.clear()

    # --- the look and the speed ---------------------------------------------------------------

    def look(self, dx: float, dy: float, height: float, fov_degrees: float) -> None:
        """Turn by a drag of (dx, dy) pixels as Playback.look does (one field of view per window
        height; a drag that is not finite numbers turns nothing)."""
        if not all(math.isfinite(v) for v in (dx, dy, height, fov_degrees)):
            return
        self._anchor()
        per_pixel = math.radians(fov_degrees) / max(height, 1.0)
        self.yaw = math.remainder(self.yaw + dx * per_pixel, 2.0 * math.pi)
        self.pitch = min(max(self.pitch - dy * per_pixel, -PITCH_LIMIT), PITCH_LIMIT)

    def scroll(self, dy: float) -> float:
        """The mouse wheel: each SCROLL_NOTCH of `dy` away from the user (negative) one step up
        through SPEEDS, towards the user one down. Returns the speed."""
        if not math.isfinite(dy):
            return self.speed
        self._scrolled = min(max(self._scrolled - dy, -len(SPEEDS) * SCROLL_NOTCH), len(SPEEDS) * SCROLL_NOTCH)
        steps = int(self._scrolled / SCROLL_NOTCH)
        self._scrolled -= steps * SCROLL_NOTCH
        if steps:
            self._anchor()
            i = min(max(SPEEDS.index(self.speed) + steps, 0), len(SPEEDS) - 1)
            self.speed = SPEEDS[i]
        return self.speed

    def pose(self) -> Pose:
        """The camera pose for this frame: the place now and the look."""
        return Pose(yaw=self.yaw, pitch=self.pitch, position=self.position())

    def describe(self) -> str:
        """A line for the overlay: where it is, its speed, the key that saves and those that leave it."""
        x, y, z = self.position()
        units = "unit" if self.speed == 1.0 else "units"
        return f"free camera at ({x:.2f}, {y:.2f}, {z:.2f}), {self.speed:g} {units}/s: P saves, C or Home leaves"
