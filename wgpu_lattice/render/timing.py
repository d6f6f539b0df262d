"""GPU time per pass from timestamp queries, and which of those times to believe.

Each compute (or render) pass writes a timestamp when it begins and when it ends. The wgpu
instance is created with wgpu-native's AutomaticTimestampNormalization flag (gpu.py), so the
resolved values are nanoseconds wherever wgpu's normaliser runs; where it does not, the queue's
timestamp period (gpu.timestamp_period, recorded in every report) says how long a tick is, and
PassTimer multiplies by it. One resolve buffer and one readback buffer per frame slot, so reading
frame k does not stall frame k+1.

Timestamps are checked before they are believed, pass by pass (rejections): a span must be a time
at all (no zero timestamps, no span that is empty or ends before it begins), it must fit in its
frame's wall time, and it must not fall far below the same pass submitted alone and timed on the
wall clock (time_isolated). trusted() decides which figures to report; the profiler and the
window both ask it. Lavapipe fails the check: llvmpipe ends a timestamp query through its
rasterizer's tile work (Mesa's lp_setup_end_query), so a pass with no raster tiles, a compute
pass, gets the time at which its command was processed, not when its work finished.
"""

from __future__ import annotations

import time as clock
from collections.abc import Iterable

import numpy as np
import wgpu

from . import gpu

REPEATS = 3  # tries per isolated pass: the least is kept

# The wall-clock check on a pass's timestamps (rejections). A span is suspicious below UNDER of the
# pass's isolated wall time: lavapipe's compute timestamps cover 0.004-0.08 ms of passes that take
# 0.3-22 ms alone (under 0.07 of it, from 32x18 to 320x180), ticks 10 times too small cover at most
# 0.1 of it (the wall time of a pass alone only adds launch and wait costs to its GPU time), and an
# honest span covers most of it: lavapipe's raster passes, whose timestamps are right, cover 0.4 to
# 1.6 of it even at 32x18, and a GPU's pass costs little beyond its own work. A fifth sits between
# the two with a factor of two to spare on each side. Below NOISE_MS of difference the wall clock
# cannot tell: the least of REPEATS submit-and-wait tries still varies by some tens of
# microseconds on a GPU (the fence, the waiting thread's wake-up), so a pass much shorter than
# that is let through rather than judged on noise; everything longer is judged (a 0.1 ms pass
# read 10 times too small differs by 0.09 ms), and the passes together are judged once more by the
# same rule, so ticks too small show on a frame of many short passes too.
UNDER = 0.2
NOISE_MS = 0.05


class PassTimer:
    """Timestamps around a fixed list of passes: where each pass writes them, their resolve into a
    buffer of the caller's (readback.py keeps one a frame), and the spans from what it read."""

    def __init__(self, device, pass_names: list[str]):
        self.names = list(pass_names)
        self.period = gpu.timestamp_period(device)  # ns per resolved tick: 1.0 where normalised
        self.count = 2 * len(self.names)
        self.bytes = 8 * self.count  # what resolve_into writes
        self.query_set = device.create_query_set(label="pass times", type="timestamp", count=self.count)
        self.resolve_buffer = device.create_buffer(
            size=self.bytes, usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC
        )

    def writes(self, name: str) -> dict:
        """The timestamp_writes argument of a pass's descriptor."""
        i = self.names.index(name)
        return {
            "query_set": self.query_set,
            "beginning_of_pass_write_index": 2 * i,
            "end_of_pass_write_index": 2 * i + 1,
        }

    def band_writes(self, name: str, band: int, bands: int) -> dict | None:
        """The timestamp_writes of band `band` of a pass in `bands` submissions: the first band's
        beginning and the last one's end (None for the bands between); None for a pass not timed."""
        if name not in self.names:
            return None
        writes = self.writes(name)
        if bands == 1:
            return writes
        ends = {0: "beginning_of_pass_write_index", bands - 1: "end_of_pass_write_index"}
        return {"query_set": writes["query_set"], ends[band]: writes[ends[band]]} if band in ends else None

    def resolve_into(self, encoder, buffer, offset: int) -> None:
        """Resolve the frame's timestamps and copy them to `buffer` at `offset` (self.bytes bytes)."""
        encoder.resolve_query_set(self.query_set, 0, self.count, self.resolve_buffer, 0)
        encoder.copy_buffer_to_buffer(self.resolve_buffer, 0, buffer, offset, self.bytes)

    def spans(self, data) -> dict[str, tuple[int, int]]:
        """(begin, end) in GPU nanoseconds of each pass, from the bytes resolve_into wrote."""
        ns = np.frombuffer(data, dtype=np.uint64).astype(np.int64)
        if self.period != 1.0:
            ns = np.round(ns * self.period).astype(np.int64)
        return {name: (int(ns[2 * i]), int(ns[2 * i + 1])) for i, name in enumerate(self.names)}


def durations_ms(spans: dict[str, tuple[int, int]]) -> dict[str, float]:
    return {name: max(end - begin, 0) / 1e6 for name, (begin, end) in spans.items()}


def summary(values_ms) -> dict[str, float]:
    """min, median, p95 and max of a list of milliseconds."""
    a = np.asarray(list(values_ms), dtype=np.float64)
    if a.size == 0:
        return {"min_ms": 0.0, "median_ms": 0.0, "p95_ms": 0.0, "max_ms": 0.0}
    return {
        "min_ms": float(a.min()),
        "median_ms": float(np.median(a)),
        "p95_ms": float(np.percentile(a, 95)),
        "max_ms": float(a.max()),
    }


def _wall_ms(fn) -> float:
    t0 = clock.perf_counter_ns()
    fn()
    return (clock.perf_counter_ns() - t0) / 1e6


EMPTY = "empty frame"  # time_isolated's tries of the frame with no pass in it


def time_isolated(renderer, time: float, repeats: int = REPEATS, tries: dict | None = None) -> dict[str, float]:
    """Wall milliseconds of each of a Renderer's passes submitted on its own and waited for, less
    the cost of the same frame with no pass in it (encoding, submit, wait): the wall-clock check
    on the timestamps, and per-pass figures where they fail it. The least of `repeats` tries,
    since a busy machine only ever adds to a wall-clock time; 0 where the pass alone took no
    longer than the empty frame, which confirms nothing (rejections). Every try is added to
    `tries` where given (EMPTY's and each pass's ms), so a report can hold them."""

    def frame_ms(name, passes) -> float:
        got = [
            _wall_ms(lambda: (renderer.render(time, readback=False, passes=passes), renderer.wait()))
            for _ in range(repeats)
        ]
        if tries is not None:
            tries.setdefault(name, []).extend(got)
        return min(got)

    renderer.wait()
    overhead = frame_ms(EMPTY, [])
    return {name: max(frame_ms(name, [name]) - overhead, 0.0) for name in renderer.passes}


def span_faults(spans: dict[str, tuple[int, int]], wall_ms: float | None = None) -> dict[str, str]:
    """Each pass of one frame whose (begin, end) timestamps cannot be its time, and why: a zero
    timestamp (all-zero compute timestamps are a known wgpu bug on Metal), an empty span, one
    that ends before it begins, or, given the frame's wall time, one longer than the frame (a
    pass's GPU time cannot exceed the wall time from encoding to the results being readable);
    "frame" where the passes together, first begin to last end, outlast it."""
    faults = {}
    for name, (begin, end) in spans.items():
        ms = (end - begin) / 1e6
        if begin == 0 and end == 0:
            faults[name] = "both timestamps are 0"
        elif begin == 0 or end == 0:
            faults[name] = "a timestamp is 0"
        elif end == begin:
            faults[name] = "empty: it begins and ends on the same tick"
        elif end < begin:
            faults[name] = f"it ends {-ms:.3f} ms before it begins"
        elif wall_ms is not None and ms > wall_ms:
            faults[name] = f"it spans {ms:.3f} ms, more than its frame's {wall_ms:.3f} ms on the wall clock"
    if wall_ms is not None and spans and not faults:
        extent = (max(e for _, e in spans.values()) - min(b for b, _ in spans.values())) / 1e6
        if extent > wall_ms:
            faults["frame"] = f"the passes span {extent:.3f} ms, more than the frame's {wall_ms:.3f} ms wall time"
    return faults


def _under(stamped: float, isolated: float) -> bool:
    """A span far below what the wall clock sees of the same work (UNDER, NOISE_MS)."""
    return stamped < UNDER * isolated and isolated - stamped > NOISE_MS


def rejections(
    stamped_ms: dict[str, float],
    isolated_ms: dict[str, float],
    frames: Iterable[tuple[dict[str, tuple[int, int]], float]] = (),
) -> dict[str, str]:
    """The passes whose timestamps are not believed, each with the reason: given each pass's
    timestamp figure (a median of durations_ms), its isolated wall time (time_isolated) and,
    where the caller has them, `frames`, each frame's raw spans and its wall time in ms
    (span_faults). A figure of 0 is an empty span however it was read; an isolated time of 0 (the
    pass alone no longer than an empty frame) confirms nothing, so cannot vouch for any figure; a
    figure far below the isolated wall time (UNDER, NOISE_MS) misses the work. Pass by pass, since one right pass
    (lavapipe's post pass) must not vouch for a wrong one (its march pass); then, where every pass
    passes, "all passes" holds the passes' sum to the same rule. Keys of `stamped_ms` without an
    isolated time (the window's "frame") are not passes and are left alone."""
    reasons: dict[str, str] = {}
    for spans, wall_ms in frames:
        for name, why in span_faults(spans, wall_ms).items():
            reasons.setdefault(name, why)
    names = [n for n in isolated_ms if n in stamped_ms]
    for n in names:
        s, w = stamped_ms[n], isolated_ms[n]
        if n in reasons:
            continue
        if s <= 0:
            reasons[n] = "its timestamps span 0 ms"
        elif w <= 0:  # an empty frame took as long: the wall clock cannot tell its figure from none
            reasons[n] = "the wall clock cannot confirm its timestamps: alone it took no longer than an empty frame"
        elif _under(s, w):
            reasons[n] = f"its timestamps span {s:.3f} ms, under {UNDER:.0%} of the {w:.3f} ms it takes alone"
    if not reasons and len(names) > 1:
        s, w = sum(stamped_ms[n] for n in names), sum(isolated_ms[n] for n in names)
        if _under(s, w):
            reasons["all passes"] = f"their timestamps span {s:.3f} ms, under {UNDER:.0%} of their {w:.3f} ms alone"
    return reasons


def untrusted(names: Iterable[str], reasons: dict[str, str]) -> dict[str, str]:
    """The passes among `names` whose timestamps are not believed, each with why, given the
    reasons rejections() found: a pass's own, or one found for the whole frame ("frame", "all
    passes"), which holds for each of its passes."""
    whole = reasons.get("frame") or reasons.get("all passes")
    return {name: reasons.get(name) or whole for name in names if name in reasons or whole}


def shares(ms: dict[str, float]) -> dict[str, float]:
    """Each figure's percentage of their sum, so that the shares add up to 100 (a pass's share of
    the passes' time); {} where they sum to nothing. Figures of one kind only: the timestamps'
    among themselves, or the wall clock's among themselves."""
    total = sum(ms.values())
    return {name: 100.0 * value / total for name, value in ms.items()} if total > 0 else {}


def trusted(
    stamped_ms: dict[str, float] | None,
    isolated_ms: dict[str, float],
    frames: Iterable[tuple[dict[str, tuple[int, int]], float]] = (),
) -> tuple[dict[str, float], str]:
    """The pass times to report and where they come from, given the timestamp figures (None
    without timestamp queries), each pass's isolated wall time and, where the caller has them,
    each frame's raw spans and wall time (rejections):

        "timestamp-query"      the timestamps, which pass the check
        "isolated-wall-clock"  the wall times, since some pass's timestamps fail it (lavapipe)
        "wall-clock"           the wall times, since there are no timestamps
    """
    if stamped_ms is None:
        return isolated_ms, "wall-clock"
    if rejections(stamped_ms, isolated_ms, frames):
        return isolated_ms, "isolated-wall-clock"
    return stamped_ms, "timestamp-query"
