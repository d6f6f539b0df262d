"""Rows timed in interleaved rounds, until each row's interval is narrow enough or a cap is reached.

A round times every row once, in an order shuffled afresh each round (seeded, so that a run's
orders can be repeated): whatever else the machine does while a round runs falls on all its rows
alike, not on whichever row happened to be timed then, and no row always follows the same one.
After each round, from the fewest rounds that give an interval at the confidence asked for (6 at
95%), every row's interval of the median is computed; the rounds stop when each row's is at most
`width` of its median wide, or at the cap of rounds, or at the cap of seconds, whichever comes
first, and say which (`Rounds.stop`).

The interval is the distribution-free one of the median from order statistics: with the n times
sorted, x(1) <= ... <= x(n), the interval [x(k), x(n + 1 - k)] holds the median of the
distribution they are drawn from with probability 1 - 2 P(B <= k - 1), B ~ Binomial(n, 1/2) (each
time falls below that median with probability 1/2, whatever the distribution's shape), and k is
the largest for which that is at least the confidence. It needs no model of the noise, only
that the rounds are draws of one distribution: a machine whose load moved over the rounds breaks
that, and `drift` measures how far a row's times moved between the first and second half of the
rounds (a rank-sum test tells such a move from chance: `drifted`). Where the rounds stop before
there are enough of them (a cap), the interval is the range of the times, with its own, lower,
coverage.
"""

from __future__ import annotations

import dataclasses
import math
import random
import statistics
import time as clock
from collections.abc import Callable, Mapping, Sequence

from .. import signals

CONFIDENCE = 0.95
WIDTH = 0.10  # stop when every interval is at most a tenth of its median wide (+-5%)
MAX_ROUNDS = 30
MAX_SECONDS = 300.0
DRIFT_P = 0.01  # a drift is said where one half of the rounds is slower than chance would make it


@dataclasses.dataclass(frozen=True)
class Settings:
    """When the rounds stop: every interval at most `width` (relative to its median) wide, or
    `max_rounds` rounds, or `max_seconds` seconds of timing, whichever comes first."""

    width: float = WIDTH
    max_rounds: int = MAX_ROUNDS
    max_seconds: float = MAX_SECONDS
    confidence: float = CONFIDENCE
    seed: int = 0

    def __post_init__(self):
        if not self.width > 0:
            raise ValueError(f"the interval's width must be above 0, got {self.width:g}")
        if self.max_rounds < 2:
            raise ValueError(f"the rounds' cap must be at least 2, got {self.max_rounds}")
        if not self.max_seconds > 0:
            raise ValueError(f"the seconds' cap must be above 0, got {self.max_seconds:g}")
        if not 0 < self.confidence < 1:
            raise ValueError(f"the confidence must be between 0 and 1, got {self.confidence:g}")


DEFAULT = Settings()


@dataclasses.dataclass(frozen=True)
class Interval:
    """A row's median time and the interval about it, in ms, with the interval's coverage."""

    median: float
    low: float
    high: float
    coverage: float  # the probability that [low, high] holds the true median

    @property
    def width(self) -> float:
        """(high - low) / median: the interval's width as a share of the median."""
        return (self.high - self.low) / self.median if self.median > 0 else math.inf

    def overlaps(self, other: Interval) -> bool:
        return self.low <= other.high and other.low <= self.high


def _coverage(n: int, k: int) -> float:
    """The probability that [x(k), x(n + 1 - k)] of n draws holds their distribution's median."""
    tail = sum(math.comb(n, i) for i in range(k)) / 2.0**n  # P(B <= k - 1), B ~ Binomial(n, 1/2)
    return 1.0 - 2.0 * tail


def median_interval(times: Sequence[float], confidence: float = CONFIDENCE) -> Interval:
    """The median of `times` and its order-statistic interval (module docstring): the narrowest
    [x(k), x(n + 1 - k)] whose coverage is at least `confidence`, or the whole range, with its
    coverage, where there are too few times for that."""
    xs = sorted(times)
    n = len(xs)
    if n == 0:
        raise ValueError("no times to take an interval of")
    k = 1
    while k + 1 <= (n + 1) // 2 and _coverage(n, k + 1) >= confidence:
        k += 1
    return Interval(statistics.median(xs), xs[k - 1], xs[n - k], _coverage(n, k))


def fewest_rounds(confidence: float = CONFIDENCE) -> int:
    """The fewest times whose range holds the median with at least `confidence` (6 at 95%)."""
    n = 1
    while _coverage(n, 1) < confidence:
        n += 1
    return n


def drift(times: Sequence[float]) -> float:
    """How far a row's times moved over the rounds: the median of the second half of the rounds
    less that of the first half, as a share of the median of all (0 with fewer than 4 rounds; an
    odd middle round is in neither half)."""
    n = len(times)
    if n < 4:
        return 0.0
    first, second = times[: n // 2], times[(n + 1) // 2 :]
    return (statistics.median(second) - statistics.median(first)) / statistics.median(times)


def halves_p(times: Sequence[float]) -> float:
    """How likely, were the rounds draws of one distribution, the two halves of `times` (as drift
    takes them) would differ as much as they do: the two-sided p of the rank-sum (Mann-Whitney)
    test, by its normal approximation (1 with fewer than 4 rounds)."""
    n = len(times)
    if n < 4:
        return 1.0
    first, second = times[: n // 2], times[(n + 1) // 2 :]
    u = sum((b > a) + 0.5 * (b == a) for a in first for b in second)
    n1, n2 = len(first), len(second)
    z = (u - n1 * n2 / 2) / math.sqrt(n1 * n2 * (n1 + n2 + 1) / 12)
    return math.erfc(abs(z) / math.sqrt(2))


def drifted(times: Sequence[float], width: float) -> bool:
    """Whether a row's times moved over the rounds: its halves' medians differ by more than the
    width asked for (drift), and by more than chance would make them (halves_p below DRIFT_P)."""
    return abs(drift(times)) > width and halves_p(times) < DRIFT_P


@dataclasses.dataclass
class Rounds:
    """What the rounds measured: each row's times in round order (ms), the rounds run, why they
    stopped, and the seconds they took."""

    times: dict[str, list[float]]
    rounds: int
    stop: str
    seconds: float
    settings: Settings

    def interval(self, name: str) -> Interval:
        return median_interval(self.times[name], self.settings.confidence)

    def describe(self) -> dict:
        s = self.settings
        return {
            "rounds": self.rounds,
            "stop": self.stop,
            "seconds": self.seconds,
            "width": s.width,
            "confidence": s.confidence,
            "max_rounds": s.max_rounds,
            "max_seconds": s.max_seconds,
            "seed": s.seed,
        }


def _narrow(times: Mapping[str, list[float]], settings: Settings) -> bool:
    return all(median_interval(t, settings.confidence).width <= settings.width for t in times.values())


def time_in_rounds(
    timers: Mapping[str, Callable[[], float]],
    settings: Settings = DEFAULT,
    *,
    after_round: Callable[[], None] | None = None,
    now: Callable[[], float] = clock.monotonic,
    progress: bool | None = None,
) -> Rounds:
    """Call every timer (each returns one time of its row, ms) once a round, in a shuffled order,
    until the intervals are narrow enough or a cap is reached (module docstring); `after_round`
    is called after each round (the load's sampler), `now` is the clock the cap of seconds reads."""
    from ..progress import bar as progress_bar  # tqdm, here: the command line reads this module's defaults

    if not timers:
        raise ValueError("no rows to time")
    least = min(fewest_rounds(settings.confidence), settings.max_rounds)
    order = random.Random(settings.seed)
    names = list(timers)
    times: dict[str, list[float]] = {name: [] for name in names}
    bar = progress_bar(settings.max_rounds, "timing", "round", progress)
    start = now()
    rounds, stop = 0, ""
    while not stop:
        order.shuffle(names)
        for name in names:
            signals.check()
            times[name].append(float(timers[name]()))
        rounds += 1
        if after_round is not None:
            after_round()
        bar.update()
        elapsed = now() - start
        if rounds >= least and _narrow(times, settings):
            stop = f"every interval within {settings.width:.0%} of its median"
        elif rounds >= settings.max_rounds:
            stop = f"the cap of {settings.max_rounds} rounds"
        elif elapsed >= settings.max_seconds:
            stop = f"the cap of {settings.max_seconds:g} s"
    bar.close()
    return Rounds(times, rounds, stop, now() - start, settings)
