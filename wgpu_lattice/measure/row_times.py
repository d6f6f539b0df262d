"""The accuracy rows' times: whole frames of each row's Renderer, the rows taking turns in rounds.

A row's time in a round is the wall time of whole frames (encode, submit and wait, every pass in
them, no readback), one at each of the report's times, averaged over them; with `frames` above 1
each time's frame is rendered that many times and the least counted (a busy machine only ever adds).
The rows' times are taken in interleaved rounds until their intervals are narrow enough or a cap
is reached (rounds.py), the machine's load sampled before the first round and after each
(load.py). Each row then has:

    ms         median, low and high (the interval of the median, rounds.py), coverage, width
    round_ms   its time in each round, in round order
    drift      how far its times moved from the first half of the rounds to the second (a share)
    drifted    whether that is more than the width asked for and than chance (rounds.drifted)

Rows that render the same picture in the same steps are the same work (pool_twins): the front
places them all by one interval, that of the mean of their times in each round.
"""

from __future__ import annotations

import time as clock

import numpy as np

from . import load, rounds

TIMING = "frame-wall-clock"  # a row's "timing": whole frames on the wall clock, in rounds


def frame_ms(renderer, times, frames: int = 1) -> float:
    """The mean over `times` of the least of `frames` whole frames' wall times at each, in ms."""
    total = 0.0
    for t in times:
        best = float("inf")
        for _ in range(frames):
            t0 = clock.perf_counter_ns()
            renderer.render(t, readback=False)
            renderer.wait()
            best = min(best, (clock.perf_counter_ns() - t0) / 1e6)
        total += best
    return total / len(times)


def time_rows(
    rows: list[dict],
    renderers: list,
    times,
    settings: rounds.Settings = rounds.DEFAULT,
    *,
    frames: int = 1,
    progress: bool | None = None,
    sampler: load.Sampler | None = None,
) -> dict:
    """Time each row (rows[i] by renderers[i]) in rounds, and give it ms, round_ms, drift and
    drifted (module docstring). Returns the rounds' description with the machine's load."""
    for r in renderers:
        r.wait()
    sampler = sampler or load.Sampler()
    timers = {str(i): (lambda r=r: frame_ms(r, times, frames)) for i, r in enumerate(renderers)}
    sampler()
    got = rounds.time_in_rounds(timers, settings, after_round=sampler, progress=progress)
    for i, row in enumerate(rows):
        per_round = got.times[str(i)]
        interval = got.interval(str(i))
        row["ms"] = {
            "median": interval.median,
            "low": interval.low,
            "high": interval.high,
            "coverage": interval.coverage,
            "width": interval.width,
        }
        row["round_ms"] = per_round
        row["drift"] = rounds.drift(per_round)
        row["drifted"] = rounds.drifted(per_round, settings.width)
        row["timing"] = TIMING
    return {**got.describe(), "frames": frames, "load": sampler.describe()}


def pool_twins(rows: list[dict], confidence: float = rounds.CONFIDENCE) -> None:
    """Mark each row `same_as` the first row with its picture and mean steps (None where it is the
    first), and give every row its group's place on the front: `front_ms`, `front_low` and
    `front_high`, the median and interval of the mean of the group's times in each round (a row
    alone: its own)."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault((row["picture"], round(row["mean_steps"], 3)), []).append(row)
    for group in groups.values():
        pooled = np.mean([r["round_ms"] for r in group], axis=0).tolist()
        interval = rounds.median_interval(pooled, confidence)
        for r in group:
            r["same_as"] = None if r is group[0] else group[0]["name"]
            r["front_ms"], r["front_low"], r["front_high"] = interval.median, interval.low, interval.high
