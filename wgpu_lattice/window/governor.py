"""The window's quality governor: the render scale and anti-aliasing that hold a frame budget.

Without `--quality` the window adapts: it holds a budget of 1000 / fps ms a frame (the display's
refresh, FALLBACK_HZ where it names none, or `--max-fps`) by climbing a LADDER of settings over the
scene's own quality, cheapest first: render scales 0.25 .. 1, then 4 samples a pixel on the rotated
grid. Pure Python, no window: the window gives it each frame's wall-clock time (`frame`), and
trusted GPU times where it has them, and rebuilds its Renderer with `knobs()` when it moves.

- Down: when the typical frame of the last WINDOW (the mean of their middle half) is over the
  budget by more than DOWN_SLACK.
- Up: only when the next rung's estimated cost (this rung's typical cost, GPU times where trusted,
  else the wall clock, times the ratio of traced samples) fits in UP_FIT of the budget.
- After each change it holds for HOLD_FRAMES frames and HOLD_S seconds, and forgets the times of
  the rung before. Where frames are slow, SLOW_FRAMES frames that took SLOW_S seconds in all
  judge a rung (a window at 1 fps moves within seconds, not WINDOW of them). A rung it stepped
  up to and had to leave within PROBATION_FRAMES frames is not tried again for BACKOFF_S
  seconds, doubling each time it fails (to BACKOFF_MAX_S), so a budget that falls between two
  rungs does not make it pump.
- At the cheapest rung and still over budget it says so once (`report`).
- It keeps between a `floor` and a `ceiling` (the whole ladder until the quality keys move them:
  quality_keys.py; `go` takes it to a rung at once), and remembers each rung's typical frame
  time when it last judged it (`measured`), which the keys read.

A change costs a new Renderer at the window's size (textures, buffers, bind groups): the pipelines
come from shaders.py's cache, which keys on override constants, and the render scale is none, so
moving between scales compiles nothing; the first time a process reaches scale 1 (the post pass
loads the HDR image rather than sampling it) or 4 samples (another march pipeline), that pipeline
is compiled once.
"""

from __future__ import annotations

from dataclasses import dataclass

WINDOW = 12  # frames whose middle half's mean is the rung's cost (typical)
SLOW_FRAMES, SLOW_S = 4, 1.0  # or fewer, where that many frames took this long (a slow machine)
HOLD_FRAMES = 8  # after a change, frames before the next (the new rung's times fill the window)
HOLD_S = 0.5  # and seconds
DOWN_SLACK = 1.10  # step down when the typical frame passes the budget by more than this
UP_FIT = 0.75  # step up when the next rung's estimate fits in this share of the budget
PROBATION_FRAMES = 3 * WINDOW  # a step up undone within this many frames failed
BACKOFF_S = 4.0  # a failed rung waits this long before it is tried again, doubling
BACKOFF_MAX_S = 64.0


def typical(times: list[float]) -> float:
    """The mean of the middle half of `times` (the interquartile mean): a hitch or two at either end
    does not move it, as it would a mean, and frames that alternate slow and fast give their mean,
    where a median of an odd count would jump between the two."""
    ordered = sorted(times)
    quarter = len(ordered) // 4
    middle = ordered[quarter : len(ordered) - quarter]
    return sum(middle) / len(middle)


@dataclass(frozen=True)
class Rung:
    """One setting of the ladder: a render scale, and the samples of full anti-aliasing (1: off)."""

    scale: float
    samples: int = 1

    def knobs(self) -> dict:
        """The quality knobs over the scene's own."""
        knobs = {"render_scale": self.scale, "min_height": 1}  # the rung's scale at every size
        if self.samples > 1:
            knobs.update(antialias="full", samples=self.samples)
        return knobs

    @property
    def cost(self) -> float:
        """Traced samples per output pixel: what a frame's cost goes with."""
        return self.scale * self.scale * self.samples

    def label(self) -> str:
        return f"scale {self.scale:g}" + (f" AA{self.samples}" if self.samples > 1 else "")


LADDER = tuple(Rung(s) for s in (0.25, 0.35, 0.45, 0.55, 0.7, 0.85, 1.0)) + (Rung(1.0, 4),)
START = 3  # scale 0.55: where a window starts, a few rungs from either end


class Governor:
    """Chooses the rung of `ladder` that holds `budget_fps`; see the module docstring.

    Fields for a reader (the title, an overlay): budget_fps, budget_ms, rung (its index), ladder,
    frame_ms (the current rung's typical frame time, None until WINDOW frames), changes (how many
    moves so far) and cheapest (whether it sits at the cheapest rung over budget, said once).
    """

    def __init__(self, budget_fps: float, *, ladder=LADDER, start: int = START, report=None):
        self.budget_fps = float(budget_fps)
        self.budget_ms = 1000.0 / self.budget_fps
        self.ladder, self.rung = tuple(ladder), min(max(start, 0), len(ladder) - 1)
        self.report = report or (lambda _line: None)
        self.changes = 0
        self.cheapest = False  # said "at its cheapest"
        self.frame_ms: float | None = None
        self._blocked: dict[int, tuple[float, float]] = {}  # rung -> (until, backoff seconds)
        self._went_up = False  # the last move was up (undoing it soon blocks that rung a while)
        self.floor, self.ceiling = 0, len(self.ladder) - 1  # the rungs it keeps between
        self.measured: dict[int, float] = {}  # rung -> its typical frame ms when last judged
        self.buildable = len(self.ladder) - 1  # the highest rung that builds at this size (refused)
        self.stuck = False  # a broken file refused its last move: none until it is reloaded
        self._restart(None)

    @property
    def setting(self) -> Rung:
        return self.ladder[self.rung]

    def knobs(self) -> dict:
        return self.setting.knobs()

    def _restart(self, now: float | None) -> None:
        self._last = None  # the previous frame's wall-clock time
        self._walls: list[float] = []
        self._gpus: list[float] = []
        self._held_frames, self._changed_at = 0, now
        self.frame_ms = None

    def forget_costs(self) -> None:
        """Another size or scene, or a file reloaded: the rungs' measured times no longer hold,
        nor the frames', nor what could not be built."""
        self.measured.clear()
        self.buildable, self.stuck = len(self.ladder) - 1, False
        self.restart()

    def refused(self, rung: int, floor: int | None = None, ceiling: int | None = None, limit: bool = True) -> None:
        """The rung it moved to from `rung` could not be built (the window says why): back to
        `rung` (and to the `floor` and `ceiling` it had, where a quality key moved them). Where a
        `limit` refused it (at this size its loops or buffers pass the adapter's) and it had moved
        up, no higher; where a broken file did, no move at all; either until the size, the scene
        or a file changes (forget_costs) or a quality key moves it (go)."""
        if self.rung > rung and limit:
            self.buildable = rung
        self.stuck = not limit
        self.rung, self._went_up = rung, False  # not stepped up to: leaving it soon blocks nothing
        self.floor = self.floor if floor is None else floor
        self.ceiling = self.ceiling if ceiling is None else ceiling

    def restart(self) -> None:
        """Forget the frame times (a pause, a resize, a new scene: the next intervals are not the
        rung's cost); the rung stays."""
        self._restart(self._changed_at)

    def frame(self, now: float, gpu_ms: float | None = None) -> bool:
        """A frame drawn at wall-clock time `now` (seconds), `gpu_ms` its trusted GPU time if
        any. Returns whether the rung changed (the window then rebuilds with knobs())."""
        last, self._last = self._last, now
        self._held_frames += 1
        if last is None or self.stuck:
            return False
        self._walls = (self._walls + [(now - last) * 1000.0])[-WINDOW:]
        if gpu_ms is not None:
            self._gpus = (self._gpus + [gpu_ms])[-WINDOW:]
        slow = len(self._walls) >= SLOW_FRAMES and sum(self._walls) >= 1000.0 * SLOW_S
        if len(self._walls) < WINDOW and not slow:
            return False
        wall = typical(self._walls)
        self.frame_ms = self.measured[self.rung] = wall
        held = self._held_frames >= HOLD_FRAMES or slow
        if not held or (self._changed_at is not None and now - self._changed_at < HOLD_S):
            return False
        if wall > self.budget_ms * DOWN_SLACK:
            return self._down(now, wall)
        cost = typical(self._gpus) if len(self._gpus) == WINDOW else wall
        return self._up(now, cost)

    def _down(self, now: float, wall: float) -> bool:
        if self.rung <= self.floor:
            if self.rung == 0 and not self.cheapest:
                self.cheapest = True
                self.report(
                    f"at its cheapest ({self.setting.label()}) and still {1000.0 / wall:.0f} fps "
                    f"under its {self.budget_fps:g} fps budget"
                )
            return False
        if self._changed_at is not None and self._held_frames <= PROBATION_FRAMES and self._went_up:
            until, backoff = self._blocked.get(self.rung, (0.0, BACKOFF_S / 2))
            backoff = min(2 * backoff, BACKOFF_MAX_S)
            self._blocked[self.rung] = (now + backoff, backoff)
        return self._move(now, -1)

    def _up(self, now: float, cost: float) -> bool:
        if self.rung >= min(self.ceiling, self.buildable):
            return False
        estimate = cost * self.ladder[self.rung + 1].cost / self.setting.cost
        if estimate > self.budget_ms * UP_FIT or now < self._blocked.get(self.rung + 1, (0.0, 0.0))[0]:
            return False
        self.cheapest = False
        return self._move(now, +1)

    def _move(self, now: float, step: int) -> bool:
        self.rung += step
        self._went_up = step > 0
        self.changes += 1
        self._restart(now)
        return True

    @property
    def limited(self) -> bool:
        """Whether a quality key keeps it above a floor or below a ceiling (G: no longer)."""
        return self.floor > 0 or self.ceiling < len(self.ladder) - 1

    def estimate_ms(self, rung: int) -> float | None:
        """Rung `rung`'s frame time by the last frame times: its own, where it was judged, else the
        current rung's times the ratio of traced samples; None where no frame was judged yet."""
        if rung in self.measured:
            return self.measured[rung]
        known = self.frame_ms if self.frame_ms is not None else self.measured.get(self.rung)
        return None if known is None else known * self.ladder[rung].cost / self.setting.cost

    def go(self, rung: int, now: float, floor: int | None = None, ceiling: int | None = None) -> bool:
        """To `rung` at once (a quality key), with a new `floor` or `ceiling` where given (the other
        let go where it would meet or cross it); returns whether the rung changed."""
        if floor is not None:
            self.floor = floor
            self.ceiling = self.ceiling if self.ceiling > floor else len(self.ladder) - 1
        if ceiling is not None:
            self.ceiling = ceiling
            self.floor = self.floor if self.floor < ceiling else 0
        self.cheapest = False
        self.buildable, self.stuck = max(self.buildable, rung), False  # asked for: tried again
        if rung == self.rung:
            return False
        self._blocked.pop(rung, None)
        self._move(now, rung - self.rung)
        self._went_up = False  # chosen, not tried: leaving it soon blocks nothing
        return True

    def auto(self) -> None:
        """The whole ladder again (G): no floor, no ceiling; the rung stays until the times move it."""
        self.floor, self.ceiling = 0, len(self.ladder) - 1

    def bounds(self) -> str:
        """The floor and ceiling a quality key set, in words ('' where none)."""
        if not self.limited:
            return ""
        low, high = self.ladder[self.floor].label(), self.ladder[self.ceiling].label()
        if self.floor == self.ceiling:
            return f"held at {low}"
        if self.floor == 0:
            return f"up to {high}"
        return f"{low} up" if self.ceiling == len(self.ladder) - 1 else f"{low} to {high}"

    def describe(self) -> str:
        """A short line for the title: e.g. 'auto scale 0.55, 21/17 ms', or where a quality key
        set a floor or a ceiling, 'scale 0.7 (scale 0.7 up; G: auto), 40/17 ms'."""
        text = f"{self.setting.label()} ({self.bounds()}; G: auto)" if self.limited else f"auto {self.setting.label()}"
        if self.frame_ms is not None:
            text += f", {self.frame_ms:.0f}/{self.budget_ms:.0f} ms"
        return text + (" (cheapest)" if self.cheapest else "")
