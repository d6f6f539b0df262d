"""A one-line progress bar on stderr: count, rate and time left. Silent when not a terminal
unless forced, so logs stay clean."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, label: str = "frames", stream=None, enabled: bool | None = None):
        self.total, self.label = total, label
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.start = time.perf_counter()
        self.done = 0

    def step(self, n: int = 1) -> None:
        self.done += n
        if self.enabled:
            self.stream.write("\r" + self.line())
            self.stream.flush()

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (width - filled)
        eta = f"{left:5.0f}s" if left == left else "    ?"
        return f"{self.label} {self.done:>{len(str(self.total))}}/{self.total} [{bar}] {rate:5.2f} fps  ETA {eta}"

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
