"""What the march pass counts: its per-workgroup statistics (layouts.WORKGROUP_STATS), summed on the
GPU into one record of totals (stats_total.py), as one MarchStats per frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .layouts import EVAL_SLOTS, WORKGROUP_STATS

EVALS = EVAL_SLOTS  # what map() evaluations are counted for


@dataclass(frozen=True)
class MarchStats:
    """One frame's march: steps per ray (a pixel traces `samples` rays; the legend and the SDF
    slice trace none), the pixels whose colour came out NaN or infinite (should be none), the
    pixels adaptive anti-aliasing refined, the pixels the march pass rendered (at a render scale,
    fewer than the image has) and map() evaluations by what they were for (totals)."""

    mean: float
    max: int
    rays: int
    non_finite: int = 0
    refined: int = 0
    pixels: int = 0
    evals: dict = field(default_factory=dict)

    @classmethod
    def from_workgroups(cls, data: bytes | memoryview, pixels: int) -> MarchStats:
        """The sums of the march and refine passes' workgroup records."""
        groups = np.frombuffer(data, dtype=WORKGROUP_STATS)

        def total(name: str) -> int:
            return int(groups[name].sum(dtype=np.uint64))

        rays = total("rays")
        return cls(
            mean=total("steps_sum") / rays if rays else 0.0,
            max=int(groups["steps_max"].max()),
            rays=rays,
            non_finite=total("non_finite"),
            refined=total("refined"),
            pixels=pixels,
            evals={name: int(groups["evals"][:, slot].sum(dtype=np.uint64)) for slot, name in enumerate(EVALS)},
        )

    @classmethod
    def from_totals(cls, words: np.ndarray, pixels: int) -> MarchStats:
        """The frame's statistics from the totals of its records' words (stats_total.totals): each
        word's sum, but steps_max's largest."""
        word = {name: WORKGROUP_STATS.fields[name][1] // 4 for name in WORKGROUP_STATS.names}
        rays = int(words[word["rays"]])
        evals = word["evals"]
        return cls(
            mean=int(words[word["steps_sum"]]) / rays if rays else 0.0,
            max=int(words[word["steps_max"]]),
            rays=rays,
            non_finite=int(words[word["non_finite"]]),
            refined=int(words[word["refined"]]),
            pixels=pixels,
            evals={name: int(words[evals + slot]) for slot, name in enumerate(EVALS)},
        )

    def evals_per_pixel(self) -> dict[str, float]:
        """map() evaluations per pixel the march pass rendered, by what they were for, and their total."""
        per = {name: count / self.pixels for name, count in self.evals.items()} if self.pixels else {}
        return {**per, "total": sum(per.values())}


def describe_evals(evals: dict[str, float]) -> str:
    """'32.2 (trace 17.3, normal 6.0, thickness 8.9, antialias 0.0)' from evals_per_pixel()."""
    if not evals:
        return "-"
    parts = ", ".join(f"{name} {value:.1f}" for name, value in evals.items() if name != "total")
    return f"{evals.get('total', 0.0):.1f} ({parts})"
