"""The post pass (post.wgsl) for one output size: the bright pass, the bloom pyramid and the
composite, as the dispatches of one compute pass.

    bright_down   the HDR image's bright part, filtered to level 1 (half the output's size) with
                  the Karis average, in one dispatch
    down          each level to the next, half its size
    up            from the coarsest level back to level 2: the level below, tent-upsampled and
                  weighted, plus the level's own downsample, weighted
    up_top        the same into level 1, whose own texels are tent-filtered as well; not where the
                  chain ends at level 2 (bloom.chain_top: where level 1's weight is small)
    tail_main     on a GPU (limits.bloom_tail), in place of the down and up dispatches of the
                  coarsest levels, each too small to fill it (bloom.tail_start): one workgroup
                  taking them down and back up
    composite     the HDR image plus the chain's glow (level 1's or 2's), vignetted, into the
                  output (display-encoded, or linear for the linear output: plan.PIXELS)

bloom.py plans the levels and their weights. The pass owns its textures (the pyramid's levels)
and the weights; it reads an HDR image and writes an output it is given.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..scene.model import Scene
from . import bloom, constants, gpu, limits, shaders
from .frame_pass import FramePass
from .layouts import BLOOM_TAIL_HEADER, BLOOM_WEIGHTS, BLOOM_WEIGHTS_SLOT
from .plan import HDR_FORMAT

GROUP = 8  # post.wgsl's GROUP: workgroups of 8x8 pixels
ENTRIES = ("bright_down", "down", "up", "up_top", "tail_main", "composite")


class PostPass(FramePass):
    """Bloom and vignette from `source` (an HDR texture, smaller than `output` at a render scale)
    into `output` (the output's size, of the plan's output format); see the module docstring.

    scene     the scene: which effects, their strengths, the glow's radius
    source    the HDR image the march pass wrote
    output    the image this pass writes
    sampler   the bilinear sampler of the taps
    scaled    the source is the march pass's image at a render scale below 1: sampled, not loaded
    linear    write the linear HDR image (no tone map, no sRGB), for the linear output
    """

    name, chain = "post", "post"

    def __init__(self, device, scene: Scene, source, output, sampler, scaled: bool, linear: bool = False):
        self.device, self.sampler = device, sampler
        size = tuple(output.size[:2])
        values = {**constants.post(scene), **constants.display(scene), "GROUP": GROUP, "SCALED": scaled}
        self.constants = values = {**values, "ENCODE_SRGB": not linear}
        sizes = bloom.level_sizes(size)
        self.level_weights = weights = bloom.level_weights(size[1], scene.effects["bloom_radius"])
        self.top = bloom.chain_top(weights)  # the finest level the chain climbs back to
        self.weights = self._weights_buffer(bloom.chain_weights(weights))
        self.tail = None  # the first level of the coarsest levels' one dispatch, on a GPU
        if limits.bloom_tail(gpu.adapter().info):
            self.tail = bloom.tail_start(sizes, self.top, GROUP)
        entries = ENTRIES if scene.effects["bloom"] else ("composite",)  # the pyramid's only with bloom
        entries = [e for e in entries if e != "tail_main" or self.tail is not None]
        self.pipelines = {e: shaders.compute_pipeline(self.chain, values, output.format, entry=e) for e in entries}
        self.down = [self._texture(f"bloom down {i + 1}", s) for i, s in enumerate(sizes)]
        self.up = [self._texture(f"bloom up {i + 1}", s) for i, s in enumerate(sizes[self.top : -1], self.top)]
        self.dispatches = (self._bloom(source, sizes) if scene.effects["bloom"] else []) + [
            self._composite(source, output, len(weights))
        ]

    def encode(self, cpass, _band: int = 0) -> None:
        for pipeline, group, workgroups in self.dispatches:
            cpass.set_pipeline(pipeline)
            cpass.set_bind_group(0, group)
            cpass.dispatch_workgroups(*workgroups, 1)

    def _texture(self, label: str, size):
        usage = wgpu.TextureUsage.STORAGE_BINDING | wgpu.TextureUsage.TEXTURE_BINDING
        return self.device.create_texture(label=label, size=(*size, 1), format=HDR_FORMAT, usage=usage)

    def _weights_buffer(self, weights: list[float]):
        """post.wgsl's BloomWeights of each upsample, coarsest first, then the composite's: what it
        adds of the level below (the coarsest level's own weight at the bottom of the chain) and of
        its own level."""
        n, top = len(weights), self.top
        entries = [(weights[-1] if i == n - 2 else 1.0, weights[i]) for i in range(n - 2, top - 1, -1)]
        entries.append((1.0, 0.0) if n - 1 > top else (weights[top], 0.0))
        data = np.zeros(len(entries), dtype=BLOOM_WEIGHTS_SLOT)
        data["source"], data["level"] = np.transpose(entries)
        return self.device.create_buffer_with_data(data=data, usage=wgpu.BufferUsage.UNIFORM)

    def _tail_buffers(self, sizes, weights: list[float]) -> dict:
        """bloom_tail.wgsl's BloomTail (its levels, then their weights) and the texels it keeps:
        each tail level's downsample and its upsampled sum, a vec4f a texel."""
        levels = sizes[self.tail :]
        header = np.zeros(1, dtype=BLOOM_TAIL_HEADER)
        header["levels"] = len(levels)
        data = header.tobytes() + np.asarray(weights[self.tail :], dtype="<f4").tobytes()
        storage = wgpu.BufferUsage.STORAGE
        texels = 2 * 16 * sum(w * h for w, h in levels)
        return {
            "tail": {"buffer": self.device.create_buffer_with_data(data=data, usage=storage)},
            "texels": {"buffer": self.device.create_buffer(label="bloom tail", size=texels, usage=storage)},
        }

    def _bind(self, entry: str, **resources):
        """A bind group of one entry point, its resources named as post.wgsl names its bindings;
        `weights` is the index of a BloomWeights entry."""
        for name, resource in resources.items():
            if name == "weights":
                offset = resource * BLOOM_WEIGHTS_SLOT.itemsize
                resources[name] = {"buffer": self.weights, "offset": offset, "size": BLOOM_WEIGHTS.itemsize}
            elif name not in ("linear", "tail", "texels"):
                resources[name] = resource.create_view()
        return shaders.bind_group(self.pipelines[entry], "post", resources)

    def _bloom(self, source, sizes) -> list[tuple]:
        p, linear, n = self.pipelines, self.sampler, len(sizes)
        first = self._bind("bright_down", src=source, linear=linear, dst=self.down[0])
        work = [(p["bright_down"], first, shaders.covering(sizes[0], GROUP))]
        tail = n if self.tail is None else self.tail
        for i in range(1, tail):
            group = self._bind("down", src=self.down[i - 1], linear=linear, dst=self.down[i])
            work.append((p["down"], group, shaders.covering(sizes[i], GROUP)))
        up = {self.top + j: texture for j, texture in enumerate(self.up)}
        if self.tail is not None:
            buffers = self._tail_buffers(sizes, bloom.chain_weights(self.level_weights))
            group = self._bind("tail_main", src=self.down[tail - 1], linear=linear, dst=up[tail], **buffers)
            work.append((p["tail_main"], group, (1, 1)))
        for k, i in enumerate(range(n - 2, self.top - 1, -1)):
            if i >= tail:
                continue  # the tail's
            below = self.down[n - 1] if i == n - 2 else up[i + 1]
            entry = "up_top" if i == 0 else "up"
            group = self._bind(entry, src=below, linear=linear, dst=up[i], level=self.down[i], weights=k)
            work.append((p[entry], group, shaders.covering(sizes[i], GROUP)))
        return work

    def _composite(self, source, output, levels: int) -> tuple:
        top = self.up[0] if self.up else self.down[self.top]
        group = self._bind(
            "composite", src=source, linear=self.sampler, weights=levels - 1 - self.top, output=output, bloom=top
        )
        return self.pipelines["composite"], group, shaders.covering(output.size, GROUP)
