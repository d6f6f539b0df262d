"""The quality keys: [ and ] within the governor, G back to auto, and in a pinned window the
presets in order of cost.

Adapting (no --quality), `]` takes the governor one rung up its ladder at once and makes that rung
its floor (it may still climb, not fall below), `[` one rung down and makes it the ceiling (it may
still fall, not climb above); G gives it the whole ladder again ("auto"). Down is never to a rung
the last frame times found slower than the one it leaves (at 640x360 on lavapipe scale 0.35 was
measured slower than 0.45 once): such a rung is stepped over.

Pinned (--quality, or the notebook's scene quality), `[` and `]` step the presets in order of their
cost as measured on lavapipe (PRESET_MS), the pin kept: low, medium, high, reference. seed is off
the keys, slower than medium and further from the reference (a window pinned at seed steps to medium
or high); G hands the quality to the governor, over the scene's own.

A step that the last frame times say would run under ASK_FPS asks first: it says so, and the same
key again within ASK_S seconds goes there.
"""

from __future__ import annotations

import time as clock

from .governor import Governor

ASK_FPS = 1.0  # a step estimated under this frame rate asks first
ASK_S = 5.0  # seconds in which the same key again confirms it
# ms a frame at 640x360 on lavapipe (benchmark of the presets, a loaded 2-core machine): the order
# of the pinned window's keys, and their estimate of a preset's frame time from the one shown
PRESET_MS = {"low": 70.0, "medium": 126.0, "seed": 292.0, "high": 807.0, "reference": 4169.0}
KEY_PRESETS = ("low", "medium", "high", "reference")


class QualityKeys:
    """What [ ] and G do in `window` (a LatticeWindow); `asked` is the step a press asked to
    confirm: (key, where to, until when), and `question` says it for the overlay."""

    def __init__(self, window):
        self.window = window
        self.asked: tuple[str, object, float] | None = None
        self.question: str | None = None

    def step(self, up: bool) -> None:
        """`]` (up) or `[`: within the governor where it adapts, else the next preset by cost."""
        governor = self.window.scenes.governor
        if governor is not None:
            self._rung(governor, up)
        else:
            self._preset(up)

    def auto(self) -> None:
        """G: the governor chooses again, over the whole ladder."""
        scenes, self.asked, self.question = self.window.scenes, None, None
        if scenes.governor is not None:
            scenes.governor.auto()
            return
        scenes.quality = None
        scenes.governor = Governor(scenes.budget_fps, report=self.window.report)
        self.window.switch()

    def lines(self) -> list[str]:
        """The overlay's line for a step waiting to be confirmed (none once it is out of time)."""
        if self.asked is not None and clock.monotonic() > self.asked[2]:
            self.asked = self.question = None
        return [self.question] if self.question else []

    def _rung(self, governor: Governor, up: bool) -> None:
        key = "]" if up else "["
        target = self._up(governor) if up else self._down(governor)
        if target is None:
            return
        if not self._confirmed(key, target, governor.ladder[target].label(), governor.estimate_ms(target)):
            return
        limit = {"floor": target} if up else {"ceiling": target}
        before = (governor.rung, governor.floor, governor.ceiling)
        if governor.go(target, clock.perf_counter(), **limit):
            self.window.switch(then=lambda ok: ok or governor.refused(*before))

    def _up(self, governor: Governor) -> int | None:
        if governor.rung == len(governor.ladder) - 1:
            self.window.report(f"at the top of the governor's ladder already ({governor.setting.label()})")
            return None
        return governor.rung + 1

    def _down(self, governor: Governor) -> int | None:
        """The rung below the current one that the last frame times do not find slower."""
        now = governor.estimate_ms(governor.rung)
        for rung in range(governor.rung - 1, -1, -1):
            if now is None or rung not in governor.measured or governor.measured[rung] < now:
                return rung
        what = (
            "at the cheapest rung already" if governor.rung == 0 else "no rung below is faster by the last frame times"
        )
        self.window.report(f"{what} ({governor.setting.label()})")
        return None

    def _preset(self, up: bool) -> None:
        key, window = "]" if up else "[", self.window
        shown = window.coming().quality["preset"]
        cost = PRESET_MS.get(shown, PRESET_MS["medium"])
        if up:
            found = [name for name in KEY_PRESETS if PRESET_MS[name] > cost][:1]
        else:
            found = [name for name in KEY_PRESETS if PRESET_MS[name] < cost][-1:]
        if not found:
            window.report(f"{shown} is the {'slowest' if up else 'cheapest'} preset on the keys")
            return
        frame = window.title.times.medians().get("frame")
        estimate = None if not frame else frame * PRESET_MS[found[0]] / cost
        if self._confirmed(key, found[0], found[0], estimate):
            window.switch(quality=found[0])

    def _confirmed(self, key: str, target, label: str, estimate_ms: float | None) -> bool:
        """Whether to go to `target`: at once where it is estimated at ASK_FPS or more (or not
        at all), else on the same key again within ASK_S seconds, after saying so."""
        asked, self.asked, self.question = self.asked, None, None
        if estimate_ms is None or estimate_ms <= 1000.0 / ASK_FPS:
            return True
        if asked is not None and asked[:2] == (key, target) and clock.monotonic() <= asked[2]:
            return True
        self.asked = (key, target, clock.monotonic() + ASK_S)
        self.question = (
            f"{label}: about {1000.0 / estimate_ms:.1f} fps by the last frame times "
            f"({estimate_ms / 1000.0:.1f} s a frame); {key} again to go there"
        )
        self.window.report(self.question)
        return False
