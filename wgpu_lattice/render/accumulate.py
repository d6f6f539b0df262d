"""Accumulation: frames whose samples are moved by a sub-pixel jitter, added to a running mean that
converges to the supersampled picture (a paused window's frames; Renderer.render(accumulate=k)).

    jitter(k)      frame k's offset of every sample, in pixels: the `reference` preset's 4x4 rotated
                   grid for the first 16 frames (so 16 frames hold the reference's own sample
                   positions), then the R2 sequence over the pixel
    AccumulatePass the accumulate pass (accumulate.wgsl): a frame's full-size HDR image added to
                   the running mean (a storage buffer of float32 RGBA, one a pixel), written on for
                   the post pass, or, where the scene has no post pass, as the 8-bit output

An accumulating frame (frames.accumulating) is the march pass over every pixel (no render scale)
into a full-size HDR image, the refine pass where anti-aliasing is adaptive, this pass, then the
post pass from the mean where the scene has one.

What is averaged is the linear HDR colour the march pass writes, before bloom, vignette, tone map
and sRGB, as the reference's samples are. The pipelines are the Renderer's own (shaders.py caches
them by their constants; a scaled scene's march pipeline is the one a full-size one uses), so
starting to accumulate compiles only the accumulate pass, once a process.
"""

from __future__ import annotations

import math
import numbers

import wgpu

from ..scene import quality as quality_model
from ..scene.limits import ACCUMULATE_LIMIT
from ..scene.model import Scene
from . import constants, shaders
from .frame_pass import FramePass

GROUP = 8  # accumulate.wgsl's GROUP: workgroups of 8x8 pixels
GRID_SIDE = 4  # the first frames: the reference's 4x4 rotated grid (antialias.wgsl grid_offset)
MEAN_BYTES = 16  # the running mean's float32 RGBA, a pixel
JITTER_LIMIT = 1.0  # a sample moved further is another pixel's
R2 = 1.32471795724474602596  # the plastic number: R2's two steps are 1/R2 and 1/R2^2 (Roberts 2018)


def grid_offset(i: int, j: int, n: int = GRID_SIDE) -> tuple[float, float]:
    """Sample (i, j) of antialias.wgsl's rotated n x n grid over a pixel, in pixels from its centre
    (the grid turned by atan(1/2), so that no two samples share a row or a column)."""
    gx, gy = (i + 0.5) / n - 0.5, (j + 0.5) / n - 0.5
    c, s = 2.0 / math.sqrt(5.0), 1.0 / math.sqrt(5.0)
    return c * gx - s * gy, s * gx + c * gy


def _grid_order(n: int = GRID_SIDE) -> list[tuple[int, int]]:
    """The 4x4 grid's cells in the order frames take them: the grid's orbits under a quarter turn
    about the pixel's centre, each as two opposite pairs (so after every even count the samples'
    centroid is the pixel's centre), the first two orbits each a rook pattern (no two samples in a
    row or a column, as a 2x2 rotated grid), then the corners and the inner four."""
    turn = lambda c: (n - 1 - c[1], c[0])  # noqa: E731  a quarter turn, in cell indices
    order = []
    for start in ((2, 0), (1, 0), (0, 0), (1, 1)):
        a = start
        b = turn(a)
        order += [a, turn(b), b, turn(turn(b))]  # a, its opposite, a turned, its opposite
    assert sorted(order) == sorted((i, j) for i in range(n) for j in range(n))
    return order


GRID_ORDER = _grid_order()


def check_frame(k) -> int:
    """render's `accumulate` k as an int: frames 0 to ACCUMULATE_LIMIT - 1 of an accumulation;
    else a ValueError naming it."""
    if isinstance(k, bool) or not isinstance(k, numbers.Integral) or not 0 <= k < ACCUMULATE_LIMIT:
        raise ValueError(f"accumulate must be None or an integer frame from 0 to {ACCUMULATE_LIMIT - 1}, got {k!r}")
    return int(k)


def check_jitter(offset) -> tuple[float, float]:
    """render's `jitter` as (dx, dy): two finite numbers of pixels within +-JITTER_LIMIT; else a
    ValueError naming it."""
    rule = f"jitter must be (dx, dy), two finite numbers of pixels within +-{JITTER_LIMIT:g}"
    try:
        dx, dy = offset
    except (TypeError, ValueError):
        raise ValueError(f"{rule}, got {offset!r}") from None
    for v in (dx, dy):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not abs(v) <= JITTER_LIMIT:
            raise ValueError(f"{rule}, got {offset!r}")
    return float(dx), float(dy)


def jitter(k: int) -> tuple[float, float]:
    """Frame k's sub-pixel offset (x right, y down, pixels from the centre): the 4x4 rotated grid
    for k < 16, then R2 (Roberts' low-discrepancy sequence) over the pixel's square."""
    if k < len(GRID_ORDER):
        return grid_offset(*GRID_ORDER[k])
    n = k - len(GRID_ORDER)
    return (0.5 + n / R2) % 1.0 - 0.5, (0.5 + n / R2**2) % 1.0 - 0.5


def sample_tracing(scene: Scene, height: int) -> dict[str, float]:
    """The Frame's tracing fields for accumulating frames: each frame is one of GRID_SIDE^2 (or
    more) samples of the pixel, so the normals' step, the specular filter and the edge tests work
    on a sample's footprint, as the 4x4-sampled `reference` does (quality.tracing); the hit test
    keeps its share of the pixel's."""
    q = scene.quality
    side = math.isqrt(q["samples"]) if q["antialias"] != "off" else 1
    spread = {**q, "antialias": "full", "samples": (side * GRID_SIDE) ** 2}
    return quality_model.tracing(spread, scene.camera["fov"], height)


class AccumulatePass(FramePass):
    """The accumulate pass: this frame's HDR image (`samples`, the accumulating march pass's) added
    to the running mean, which it writes to `shown` (the HDR image the post pass reads, or the
    output where no post pass runs: display-encoded where `encode_srgb`); the Frame's
    `accumulated` says how many frames the mean holds already."""

    name, chain = "accumulate", "accumulate"

    def __init__(self, device, scene: Scene, uniforms, samples, shown, encode_srgb: bool):
        self.size = tuple(samples.size[:2])
        pixels = self.size[0] * self.size[1]
        self.mean = device.create_buffer(label="accumulation", size=MEAN_BYTES * pixels, usage=wgpu.BufferUsage.STORAGE)
        self.constants = {**constants.display(scene), "GROUP": GROUP, "ENCODE_SRGB": encode_srgb}
        self.pipeline = shaders.compute_pipeline(self.chain, self.constants, shown.format)
        resources = {
            "frame": {"buffer": uniforms},
            "samples": samples.create_view(),
            "mean": {"buffer": self.mean},
            "shown": shown.create_view(),
        }
        self.bind_group = shaders.bind_group(self.pipeline, self.chain, resources)

    def encode(self, cpass, _band: int = 0) -> None:
        cpass.set_pipeline(self.pipeline)
        cpass.set_bind_group(0, self.bind_group)
        cpass.dispatch_workgroups(*shaders.covering(self.size, GROUP), 1)
