"""S at a size of its own (`run --shot-size`), rendered in turns with the window's frames.

The shot of a paused window holds its accumulation (64 frames once converged): rendered at once, it
froze a window for 21-31 s at 640x360 on lavapipe, keys queued behind it. A Shot has a Renderer of
its own at the shot's size and renders the frames Renderer.picture renders (so `render --size WxH`
of the view's scene file gives the same pixels), a few at a time: each turn, after one of the
window's frames, renders frames until `budget_s` of wall clock have passed (at least one), waiting
for each, so the window goes on drawing and answering keys in between; the overlay says "saving
640x360 (n/64)". The turn that renders the last frame reads the image back.
"""

from __future__ import annotations

import time as clock

import numpy as np

TURN_S = 0.1  # a turn's wall clock: frames of the shot between two of the window's


class Shot:
    """The picture of `scene` (its `accumulate` frames, or one) at scene time `time` from `pose`,
    at `size`; `done` of `total` frames rendered so far."""

    def __init__(self, scene, time: float, pose, size: tuple[int, int]):
        self.scene, self.time, self.pose = scene, time, pose
        self.size = (int(size[0]), int(size[1]))
        self.total = scene.accumulate or 1
        self.done = 0
        self.renderer = None

    def turn(self, budget_s: float = TURN_S) -> np.ndarray | None:
        """Render the next frames for `budget_s` seconds (at least one); the image once the last
        is rendered, else None."""
        from ..render.renderer import Renderer

        start = clock.perf_counter()
        if self.renderer is None:
            self.renderer = Renderer(self.scene, self.size, stats=False)
        while True:
            n = self._next()
            if self.done == self.total:
                return self.renderer.read(n)
            self.renderer.wait()
            if clock.perf_counter() - start >= budget_s:
                return None

    def _next(self) -> int:
        """The next frame, as Renderer.picture renders it; its frame number."""
        k, self.done = self.done, self.done + 1
        if self.scene.accumulate is None:
            return self.renderer.render(self.time, pose=self.pose)
        return self.renderer.render(self.time, pose=self.pose, accumulate=k, readback=self.done == self.total)

    def status(self) -> str:
        """The overlay's line, e.g. 'saving 640x360 (12/64)'."""
        return f"saving {self.size[0]}x{self.size[1]} ({self.done}/{self.total})"
