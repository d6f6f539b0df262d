"""The machine's load while rows are timed, and a line where it moved the figures.

Sampled before the first round and after each round: the 1-minute load average, the CPU time the
whole machine spent busy (Linux's /proc/stat: every CPU's user, nice, system, interrupt and
steal time) and this process's own CPU time (os.times). The machine's busy time less this
process's is what other processes took: on lavapipe the GPU is this process's own threads, so
that difference is the load that competed with the frames being timed, which the load average
alone cannot tell apart from the renderer's own threads. Where /proc/stat is missing (not Linux),
only the load average is there.
"""

from __future__ import annotations

import dataclasses
import os
import time as clock
from collections.abc import Callable

from ..plural import counted

# Other processes busy on more than a quarter of the CPUs, on average over the rounds: a loaded machine.
LOADED_SHARE = 0.25
# A load average that rose by more than this (and by half a CPU's worth or more) over the rounds.
ROSE_BY = 1.0


@dataclasses.dataclass(frozen=True)
class Sample:
    wall: float  # seconds, monotonic
    load_average: float | None  # 1 minute
    busy: float | None  # CPU seconds the machine spent busy, all CPUs together
    own: float  # CPU seconds this process spent, all its threads


def _busy_seconds() -> float | None:
    """The machine's busy CPU seconds since boot (/proc/stat's first line), None where unreadable."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = f.readline().split()
    except OSError:
        return None
    if not fields or fields[0] != "cpu" or len(fields) < 9:
        return None
    user, nice, system, _idle, _iowait, irq, softirq, steal = (int(v) for v in fields[1:9])
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _load_average() -> float | None:
    try:
        return os.getloadavg()[0]
    except OSError:
        return None


def read() -> Sample:
    """The machine's load now."""
    t = os.times()
    return Sample(clock.monotonic(), _load_average(), _busy_seconds(), t.user + t.system)


class Sampler:
    """The load sampled when called (read, or a stand-in for tests), and what it came to."""

    def __init__(self, reader: Callable[[], Sample] | None = None, cpus: int | None = None):
        self.reader = reader or read
        self.cpus = cpus or os.cpu_count() or 1
        self.samples: list[Sample] = []

    def __call__(self) -> None:
        self.samples.append(self.reader())

    def describe(self) -> dict:
        """cpus; each sample's load average; the CPUs' worth other processes and this one kept
        busy between the first sample and the last (None where not measured)."""
        s = self.samples
        others = own = None
        if len(s) >= 2 and s[-1].wall > s[0].wall:
            wall = s[-1].wall - s[0].wall
            own = (s[-1].own - s[0].own) / wall
            if s[0].busy is not None and s[-1].busy is not None:
                others = max((s[-1].busy - s[0].busy) / wall - own, 0.0)
        return {
            "cpus": self.cpus,
            "load_average": [x.load_average for x in s],
            "others_cpus": others,
            "own_cpus": own,
        }


def summary_line(load: dict) -> str | None:
    """The load as one line of a table's head: the load average at the first and last samples
    (and its most), the CPUs' worth the others and this process kept busy."""
    averages = [a for a in load["load_average"] if a is not None]
    parts = []
    if averages:
        parts.append(f"load average {averages[0]:.1f} before the first round, {averages[-1]:.1f} after the last")
        if max(averages) > max(averages[0], averages[-1]) + 0.05:
            parts[-1] += f" (at most {max(averages):.1f})"
    if load["others_cpus"] is not None:
        parts.append(
            f"other processes kept {load['others_cpus']:.1f} of the {counted(load['cpus'], 'CPU')} busy, "
            f"this one {load['own_cpus']:.1f}"
        )
    return "; ".join(parts) or None


def loaded_line(load: dict) -> str | None:
    """A warning where the machine's load moved the figures: other processes busy on more than
    LOADED_SHARE of the CPUs, or (where that is not measured, or as well) a load average that rose
    over the rounds; None on a quiet machine."""
    averages = [a for a in load["load_average"] if a is not None]
    why = []
    if len(averages) >= 2:
        first, top = averages[0], max(averages)
        if top - first > max(ROSE_BY, 0.5 * first):
            why.append(f"the load average rose from {first:.1f} to {top:.1f} during the run")
    others = load["others_cpus"]
    if others is not None and others > LOADED_SHARE * load["cpus"]:
        why.append(f"other processes kept {others:.1f} of the {counted(load['cpus'], 'CPU')} busy")
    if not why:
        return None
    return f"warning: {'; '.join(why)}: times are from a loaded machine"
