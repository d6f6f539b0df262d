"""The passes of a frame at one size, in the order they run, built from the frame plan (plan.py):

    march      tracing and shading (march_pass.py), into the output, the full-size HDR image or
               the small one at a render scale
    refine     the pixels the march pass listed, traced again (refine_pass.py)
    upscale    the small image to the full-size output where no post pass runs (upscale_pass.py)
    accumulate accumulating frames only: the frame added to the running mean (accumulate.py)
    post       bloom and vignette into the output (post_pass.py)

Frames holds the list and what the Frame uniforms of its frames need (the traced size, the hit
test); the Renderer iterates it. A frame's own passes and an accumulating frame's are two Frames
over the same output.
"""

from __future__ import annotations

from dataclasses import dataclass

import wgpu

from ..scene.model import Scene
from . import gpu, limits
from .accumulate import MEAN_BYTES, AccumulatePass, sample_tracing
from .frame_pass import FramePass
from .march_pass import MarchPass, buffer_bytes
from .plan import HDR_FORMAT, FramePlan
from .post_pass import PostPass
from .refine_pass import RefinePass
from .upscale_pass import UpscalePass


@dataclass
class Frames:
    """One kind of frame's passes at one size (see the module docstring)."""

    passes: list[FramePass]
    march_size: tuple[int, int]  # the pixels the march pass traces
    tracing: dict  # the Frame's hit-test, normal-step and footprint fields (Scene.tracing)
    target: object  # the texture the march pass writes
    counted: bool = True  # the march pass's statistics are counted and read back with the frame

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.passes]

    def select(self, names=None) -> list[FramePass]:
        """The passes a frame dispatches: all, or those named in `names` (a ValueError for a name
        that is none of them), in their order."""
        if names is not None and (isinstance(names, str) or not isinstance(names, (list, tuple, set, frozenset))):
            raise ValueError(f"passes must be None or a list of pass names ({', '.join(self.names)}), got {names!r}")
        unknown = [name for name in names or () if name not in self.names]
        if unknown:
            raise ValueError(f"unknown pass {unknown[0]!r}: this Renderer's passes are {', '.join(self.names)}")
        return [p for p in self.passes if names is None or p.name in names]

    def get(self, name: str) -> FramePass | None:
        return next((p for p in self.passes if p.name == name), None)

    @property
    def march(self) -> MarchPass:
        return self.passes[0]

    @property
    def counts(self):
        """The statistics buffer read back with a frame (their totals), or None."""
        return self.march.counts if self.counted else None

    def counted_into(self, encoder):
        """`counts` for a frame that reads them back, the records summed into them first where the
        adapter sums them (limits.totals_on_gpu); None where this kind of frame keeps none."""
        if self.counts is not None and self.march.total is not None:
            self.march.total.encode(encoder)
        return self.counts

    def cost(self) -> float:
        """Estimated map() evaluations of one frame, erring high."""
        return sum(p.cost() for p in self.passes)


def texture(device, label: str, size: tuple[int, int], format: str, extra_usage: int = 0):
    """A storage texture the passes write and sample."""
    usage = wgpu.TextureUsage.STORAGE_BINDING | wgpu.TextureUsage.TEXTURE_BINDING | extra_usage
    return device.create_texture(label=label, size=(*size, 1), format=format, usage=usage)


def output(device, plan: FramePlan, size: tuple[int, int]):
    """The texture a frame ends in (the plan's output format), which the readback copies."""
    return texture(device, "output", size, plan.output_format, wgpu.TextureUsage.COPY_SRC)


def build(device, scene: Scene, plan: FramePlan, march_size, uniforms, output, sampler) -> Frames:
    """A frame's passes at the plan's size (FramePlan.of(scene, size)), into `output`: the march
    pass writes the small image at a render scale, else the full-size HDR image the post pass
    reads, else the output itself."""
    size = tuple(output.size[:2])
    target = output
    if plan.scaled:
        target = texture(device, "small", march_size, HDR_FORMAT)
    elif plan.full_size_hdr:
        target = texture(device, "hdr", size, HDR_FORMAT)
    march = MarchPass(device, scene, plan, uniforms, target, limits.submit_evals(gpu.adapter().info))
    passes: list[FramePass] = [march]
    if plan.refines:
        passes.append(RefinePass(device, march))
    if "upscale" in plan.passes:
        passes.append(UpscalePass(scene, target, output, sampler, plan.linear))
    if plan.post:
        passes.append(PostPass(device, scene, target, output, sampler, plan.scaled, plan.linear))
    assert [p.name for p in passes] == list(plan.passes), (passes, plan.passes)
    return Frames(passes, march_size, scene.tracing(march_size[1]), target, counted=plan.stats)


def storage_bytes(scene: Scene, plan: FramePlan, size, march_size, accumulating: bool = False) -> dict[str, int]:
    """The bytes of each storage buffer the frame's passes make (build) at `size` (the march
    pass's at `march_size`), or with `accumulating` an accumulating frame's (accumulating): the
    sizes a storage binding must hold."""
    if not accumulating:
        return buffer_bytes(scene, plan, march_size)
    mean = {"accumulation": MEAN_BYTES * size[0] * size[1]}
    return {**buffer_bytes(scene, plan.accumulating(), size), **mean}


def accumulating(device, scene: Scene, plan: FramePlan, uniforms, output, sampler) -> Frames:
    """An accumulating frame's passes (plan.accumulating()): every pixel traced into a full-size
    HDR image, refined where anti-aliasing is adaptive, added to the running mean, and the post
    pass from the mean where the scene has one, else the mean written as the output. Their
    statistics are not read back (the readback holds the frame's own march pass's records)."""
    plan = plan.accumulating()
    size = tuple(output.size[:2])
    hdr = texture(device, "accumulating frame", size, HDR_FORMAT)
    march = MarchPass(device, scene, plan, uniforms, hdr, limits.submit_evals(gpu.adapter().info))
    passes: list[FramePass] = [march]
    if plan.refines:
        passes.append(RefinePass(device, march))
    shown = texture(device, "accumulated", size, HDR_FORMAT) if plan.post else output
    encode = not plan.post and not plan.linear  # the accumulate pass writes the display image
    passes.append(AccumulatePass(device, scene, uniforms, hdr, shown, encode_srgb=encode))
    if plan.post:
        passes.append(PostPass(device, scene, shown, output, sampler, scaled=False, linear=plan.linear))
    assert [p.name for p in passes] == list(plan.passes), (passes, plan.passes)
    return Frames(passes, size, sample_tracing(scene, size[1]), hdr, counted=False)
