"""The window's frames whose pass times the title has not read yet, and which of them to read
after a frame: the newest whose readback has come in (Renderer.ready, asked without waiting), so
that the frame loop never waits for a readback it can take a frame later. The one frame it does
wait for is the oldest, where the next frame would push it out of the Renderer's readback ring
(that frame's render would wait for it anyway); the frames before the one read are not shown.
"""

from __future__ import annotations

from collections import deque


class PendingTimes:
    """The frames rendered since the last whose times were read, oldest first, of one Renderer."""

    def __init__(self):
        self.frames: deque[int] = deque()

    def add(self, n: int) -> None:
        self.frames.append(n)

    def take(self, renderer) -> int | None:
        """The frame whose times to read now (see the module docstring), forgotten here with the
        frames before it; None where none is ready and none is about to leave the ring."""
        try:
            ready = [n for n in self.frames if renderer.ready(n)]
        except RuntimeError:  # resized since: those frames' buffers are gone
            self.frames.clear()
            return None
        latest = renderer.frame_count - 1
        if ready:
            n = ready[-1]
        elif self.frames and latest - self.frames[0] >= renderer.readback.ring - 1:
            n = self.frames[0]  # the next frame would take its buffers
        else:
            return None
        while self.frames and self.frames[0] <= n:
            self.frames.popleft()
        return n
