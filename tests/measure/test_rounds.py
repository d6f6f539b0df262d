"""Rows timed in interleaved rounds (measure/rounds.py): the median's interval, the stop rule and
its caps, the drift, and the front it gives, on synthetic timings with an artificial load (no
clock is read: the rows' times and the seconds are made up, so nothing here is a timing)."""

import random

import numpy as np
import pytest

from wgpu_lattice.measure import image_error
from wgpu_lattice.measure.rounds import (
    Settings,
    drift,
    drifted,
    fewest_rounds,
    halves_p,
    median_interval,
    time_in_rounds,
)


class Machine:
    """A made-up machine: each row costs its own ms, times a load that comes and goes (a noise
    process: loaded in a share of the calls, in bursts), with a little jitter; `seconds` adds up
    the time spent, for the cap of seconds."""

    def __init__(self, seed=1, loaded_share=0.3, slowdown=2.5, jitter=0.03, load_after=None):
        self.rng = random.Random(seed)
        self.loaded_share, self.slowdown, self.jitter = loaded_share, slowdown, jitter
        self.load_after = load_after  # calls after which a steady load comes on (x slowdown), if any
        self.calls, self.seconds, self.loaded = 0, 0.0, False

    def timer(self, cost_ms):
        def time_one():
            self.calls += 1
            if self.load_after is not None:
                factor = self.slowdown if self.calls > self.load_after else 1.0
            else:
                if self.rng.random() < 0.5:  # bursts: the load's state changes about every other call
                    self.loaded = self.rng.random() < self.loaded_share
                factor = self.slowdown if self.loaded else 1.0
            ms = cost_ms * factor * (1.0 + self.rng.uniform(-self.jitter, self.jitter))
            self.seconds += ms / 1000.0
            return ms

        return time_one

    def now(self):
        return self.seconds


@pytest.mark.parametrize("n", [6, 11, 30])
def test_the_interval_holds_the_median_as_often_as_it_says_and_is_the_narrowest_that_does(n):
    """On draws of an exponential distribution (median ln 2), the interval's order statistics hold
    the true median in the share of 40000 trials its coverage says; one rank narrower would fall
    below 95%."""
    got = median_interval(list(range(1, n + 1)))
    k = int(got.low)  # the values are their own ranks
    assert got.high == n + 1 - k and got.median == pytest.approx((n + 1) / 2)
    draws = np.sort(np.random.default_rng(7).exponential(size=(40000, n)), axis=1)
    held = np.mean((draws[:, k - 1] <= np.log(2)) & (np.log(2) <= draws[:, n - k]))
    assert held == pytest.approx(got.coverage, abs=0.006) and got.coverage >= 0.95
    if k + 1 <= (n + 1) // 2:
        narrower = np.mean((draws[:, k] <= np.log(2)) & (np.log(2) <= draws[:, n - k - 1]))
        assert narrower < 0.95


def test_too_few_times_give_their_range_with_its_lower_coverage():
    assert fewest_rounds(0.95) == 6  # 1 - 2 / 2^6 = 0.969; with 5, 0.9375
    got = median_interval([3.0, 1.0, 2.0])
    assert (got.low, got.median, got.high) == (1.0, 2.0, 3.0) and got.coverage == pytest.approx(0.75)


def test_two_rows_of_known_different_cost_separate_under_an_artificial_load():
    """Rows of 10 and 12 ms on a machine loaded (2.5x) in bursts a fifth of the time: single times
    overlap widely (10 ms loaded is 25), yet the rounds stop with each interval within 10% of its
    median, holding the row's own cost, the two apart, and the front keeps only the faster."""
    machine = Machine(seed=1, loaded_share=0.2)
    got = time_in_rounds({"fast": machine.timer(10.0), "slow": machine.timer(12.0)}, Settings(), now=machine.now)
    fast, slow = got.interval("fast"), got.interval("slow")
    assert max(got.times["fast"]) > 2 * min(got.times["slow"])  # the load: a single time says nothing
    assert got.stop == "every interval within 10% of its median" and 6 <= got.rounds < 30
    assert fast.low <= 10.3 and fast.high >= 9.7 and slow.low <= 12.36 and slow.high >= 11.64
    assert fast.width <= 0.1 and slow.width <= 0.1 and fast.high < slow.low
    rows = [{"name": n, "low": i.low, "high": i.high, "flip": 0.05} for n, i in (("fast", fast), ("slow", slow))]
    assert image_error.interval_front(rows, "low", "high", "flip") == [True, False]  # as close, and faster


@pytest.mark.parametrize("loaded_share, apart", [(0.2, 0.85), (0.3, 0.55)])
def test_under_load_the_rows_are_told_apart_or_level_never_put_the_wrong_way(loaded_share, apart):
    """Over 40 machines of bursty load: the slower row's interval never lies below the faster
    one's, each interval holds its row's cost (to the jitter), and the two are apart in most
    runs; the rest are level (measured: 188 and 138 of 200 apart)."""
    told = 0
    for seed in range(40):
        machine = Machine(seed=seed, loaded_share=loaded_share)
        got = time_in_rounds({"fast": machine.timer(10.0), "slow": machine.timer(12.0)}, now=machine.now)
        fast, slow = got.interval("fast"), got.interval("slow")
        assert not slow.high < fast.low, seed
        assert fast.low <= 10.3 and fast.high >= 9.7 and slow.low <= 12.36 and slow.high >= 11.64, seed
        told += fast.high < slow.low
    assert told >= apart * 40


def test_rows_whose_intervals_overlap_are_level_not_ordered():
    """Two rows of the same cost, one closer: neither's interval lies wholly below the other's, so
    both stay on the front and the farther one is level with the closer one; a row whose
    interval does lie wholly above a closer one's is off it."""
    machine = Machine(seed=3, loaded_share=0.2)
    got = time_in_rounds({n: machine.timer(c) for n, c in (("a", 20.0), ("b", 20.0), ("c", 40.0))}, now=machine.now)
    a, b = got.interval("a"), got.interval("b")
    assert a.overlaps(b)
    rows = [{"name": n, "low": got.interval(n).low, "high": got.interval(n).high} for n in "abc"]
    for row, flip in zip(rows, (0.03, 0.05, 0.04), strict=True):
        row["flip"] = flip
    assert image_error.interval_front(rows, "low", "high", "flip") == [True, True, False]
    assert image_error.level_rows(rows, "low", "high", "flip") == [[], [0], []]


def test_the_cap_of_rounds_stops_rows_that_never_settle():
    """A row whose times are spread over 1x to 3x its cost, at random, never has an interval
    within 1% of its median: the rounds stop at the cap, and say so."""
    rng = random.Random(5)
    got = time_in_rounds({"noisy": lambda: 10.0 * rng.uniform(1.0, 3.0)}, Settings(width=0.01, max_rounds=9))
    assert got.rounds == 9 and got.stop == "the cap of 9 rounds" and len(got.times["noisy"]) == 9
    assert got.interval("noisy").width > 0.01


def test_the_cap_of_seconds_stops_the_rounds_after_the_round_that_passes_it():
    """Rows of 1 s each: after the third round 6 s have passed the cap of 5 s, and no fourth
    starts; the interval is then the range, and says its lower coverage."""
    machine = Machine(loaded_share=0.0, jitter=0.2)
    timers = {"a": machine.timer(1000.0), "b": machine.timer(1000.0)}
    got = time_in_rounds(timers, Settings(width=0.01, max_seconds=5.0), now=machine.now)
    assert got.rounds == 3 and got.stop == "the cap of 5 s" and got.seconds == pytest.approx(machine.seconds)
    assert got.interval("a").coverage == pytest.approx(0.75)
    assert got.describe()["stop"] == "the cap of 5 s" and got.describe()["max_seconds"] == 5.0


def test_quiet_rows_stop_as_soon_as_an_interval_can_be_had():
    machine = Machine(loaded_share=0.0, jitter=0.01)
    got = time_in_rounds({"a": machine.timer(5.0), "b": machine.timer(7.0)}, now=machine.now)
    assert got.rounds == fewest_rounds() == 6 and got.stop.startswith("every interval within")


def test_every_round_times_every_row_once_in_a_shuffled_order():
    called = []
    timers = {name: (lambda name=name: called.append(name) or 1.0) for name in "abcdef"}
    got = time_in_rounds(timers, Settings(seed=2))
    orders = [tuple(called[i : i + 6]) for i in range(0, len(called), 6)]
    assert len(orders) == got.rounds == 6 and all(sorted(o) == list("abcdef") for o in orders)
    assert len(set(orders)) > 1  # not the same order each round
    rerun = []
    time_in_rounds({name: (lambda name=name: rerun.append(name) or 1.0) for name in "abcdef"}, Settings(seed=2))
    assert rerun == called  # seeded: a run's orders repeat


def test_a_load_that_came_on_during_the_rounds_is_a_drift_and_leaves_the_rows_level():
    """A steady load (2x) comes on halfway: every row's second half is twice its first; the
    drift says so, and the two rows of 10 and 11 ms, their intervals spanning both halves, are
    level rather than ordered by whichever half a single time came from."""
    machine = Machine(slowdown=2.0, jitter=0.01, load_after=20)
    timers = {"a": machine.timer(10.0), "b": machine.timer(11.0)}
    got = time_in_rounds(timers, Settings(width=0.001, max_rounds=20), now=machine.now)
    for name in "ab":
        times = got.times[name]
        assert drift(times) == pytest.approx(2 / 3, rel=0.05)  # (20 - 10) / 15, the median between the halves
        assert drifted(times, 0.1) and halves_p(times) < 0.001  # every time of one half above the other's
    assert got.interval("a").overlaps(got.interval("b"))
    assert drift([1.0, 2.0, 3.0]) == 0.0 and halves_p([1.0, 2.0, 3.0]) == 1.0


def test_a_drift_is_told_from_chance():
    """Times spread at random (uniform, 1x to 1.5x) differ between their halves by more than 10%
    often enough; the rank-sum test says a drift in about 1% of 2000 such rows, as its p does."""
    rng = random.Random(11)
    said = 0
    for _ in range(2000):
        times = [10.0 * rng.uniform(1.0, 1.5) for _ in range(20)]
        said += drifted(times, 0.0)
    assert 5 <= said <= 45
    steady = [10.0, 10.1, 9.9, 10.0, 10.2, 9.8, 10.0, 10.1]
    assert not drifted(steady, 0.1) and drifted([10.0] * 5 + [11.5] * 5, 0.1)


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"width": 0.0}, "the interval's width must be above 0, got 0"),
        ({"max_rounds": 1}, "the rounds' cap must be at least 2, got 1"),
        ({"max_seconds": -1.0}, "the seconds' cap must be above 0, got -1"),
    ],
)
def test_settings_out_of_range_are_one_line(settings, message):
    with pytest.raises(ValueError, match=message):
        Settings(**settings)
