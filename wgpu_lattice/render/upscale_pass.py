"""The upscale pass (upscale.wgsl): at a render scale with no post pass, the march pass's small HDR
image resampled bilinearly to the full-size output, through the display curve (not for the
linear output: plan.PIXELS)."""

from __future__ import annotations

from ..scene.model import Scene
from . import constants, shaders
from .frame_pass import FramePass

GROUP = 8  # upscale.wgsl's GROUP: workgroups of 8x8 pixels


class UpscalePass(FramePass):
    """`small` (the march pass's image) sampled by `sampler` into `output`; `linear`: the output
    is the linear HDR image, written with no display curve."""

    name, chain = "upscale", "upscale"

    def __init__(self, scene: Scene, small, output, sampler, linear: bool = False):
        self.constants = {**constants.display(scene), "GROUP": GROUP, "ENCODE_SRGB": not linear}
        self.pipeline = shaders.compute_pipeline(self.chain, self.constants, output.format)
        self.size = tuple(output.size[:2])
        resources = {"small": small.create_view(), "linear": sampler, "output": output.create_view()}
        self.bind_group = shaders.bind_group(self.pipeline, self.chain, resources)

    def encode(self, cpass, _band: int = 0) -> None:
        cpass.set_pipeline(self.pipeline)
        cpass.set_bind_group(0, self.bind_group)
        cpass.dispatch_workgroups(*shaders.covering(self.size, GROUP), 1)
