"""The bloom pyramid's plan for an image size: how many levels, and what each adds.

Level i (1 = half resolution) blurs over about 2^i pixels, a share s_i = 2^i / height of the
image. The glow is a sum over scales with a bell of weights on a log scale, centred on a share
`radius` of the height and one octave wide:

    weight of level i = Phi(x_i + 1/2) - Phi(x_i - 1/2),   x_i = log2(s_i / radius)

(Phi: the normal distribution's CDF), the finest level also taking the weight of all finer
scales and the coarsest that of all coarser ones. The weights add up to 1 at any size, and a
level covers the same share of the image whatever its size, so one frame at 640x360 and at
1920x1080 glows alike, scaled.

The coarsest levels, each too small to keep a GPU busy with a dispatch of its own, are its tail:
on a GPU (limits.bloom_tail) taken down and back up in one dispatch (bloom_tail.wgsl), their
weights as they were. They carry
most of the glow at the default radius (0.03 of the height: 0.82 of it at 640x360, 0.70 at
3840x2160), so the chain cannot end before them.
"""

from __future__ import annotations

import math

SMALLEST = 8  # the coarsest level is about this many texels tall
FINEST_SHARE = 0.05  # level 1's weight below which the glow is made from level 2 up
# A level whose dispatch would have fewer workgroups than this (about one for each SM of a big
# GPU: an H100 has 132) is left to the tail, and so is every coarser one
TAIL_GROUPS = 128
TAIL_MOST = 12  # levels in the tail at most (bloom_tail.wgsl TAIL_MOST)


def level_count(height: int) -> int:
    return max(1, int(math.floor(math.log2(max(height, 2) / SMALLEST))))


def level_sizes(size: tuple[int, int]) -> list[tuple[int, int]]:
    """(width, height) of levels 1..N: each half the one above, rounded up."""
    sizes, (w, h) = [], size
    for _ in range(level_count(size[1])):
        w, h = max(1, -(-w // 2)), max(1, -(-h // 2))
        sizes.append((w, h))
    return sizes


def _phi(x: float) -> float:
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


def level_weights(height: int, radius: float) -> list[float]:
    """Weights of levels 1..N for an image `height` pixels tall and a glow `radius` (a share of
    the height); they add up to 1."""
    n = level_count(height)
    x = [math.log2(2.0**i / height / radius) for i in range(1, n + 1)]
    low = [-math.inf] + [xi - 0.5 for xi in x[1:]]
    high = [xi + 0.5 for xi in x[:-1]] + [math.inf]
    return [_phi(hi) - _phi(lo) for lo, hi in zip(low, high, strict=True)]


def chain_top(weights: list[float]) -> int:
    """The finest level (0 for level 1) the upsampling climbs back to and the composite samples:
    level 1, unless its weight is below FINEST_SHARE (from 640x360 up at the default radius:
    its texels are finer than the glow) and a level below it is left; then level 2, which takes
    level 1's weight too, and level 1 only feeds the downsampling. The composite samples a level
    a quarter of the output's size at the coarsest."""
    return 1 if len(weights) > 1 and weights[0] < FINEST_SHARE else 0


def chain_weights(weights: list[float]) -> list[float]:
    """The levels' weights as the chain adds them: level 1's moved to level 2 where it ends there."""
    if chain_top(weights) == 0:
        return list(weights)
    return [0.0, weights[0] + weights[1], *weights[2:]]


def tail_start(sizes: list[tuple[int, int]], top: int, group: int) -> int | None:
    """The first level (0 for level 1) of the tail, done in one dispatch: the first from the
    chain's top down, past level 1 (whose upsample is its own), whose dispatch of `group` x `group`
    workgroups would number fewer than TAIL_GROUPS, and every coarser one, TAIL_MOST at most; None
    where that is fewer than two levels (one dispatch would save none)."""
    n = len(sizes)
    for i in range(max(1, top, n - TAIL_MOST), n - 1):
        w, h = sizes[i]
        if -(-w // group) * -(-h // group) < TAIL_GROUPS:
            return i
    return None
