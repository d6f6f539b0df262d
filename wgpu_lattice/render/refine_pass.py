"""The refine pass (refine_pass.wgsl refine_main): the pixels the march pass listed, traced again.

With adaptive anti-aliasing, each listed pixel is supersampled on the rotated grid; with fill, each
pixel the fill pass could not fill in gets its own ray. REFINE_GROUP listed pixels a workgroup,
dispatched indirectly from the list's count: the march pass's list header holds the dispatch,
copied first into a buffer of this pass's own (an indirect dispatch cannot come from a buffer the
pass binds). Its workgroups write their statistics records after the march pass's.
"""

from __future__ import annotations

import wgpu

from . import limits, shaders
from .frame_pass import FramePass
from .layouts import REFINE_LIST_HEADER
from .march_pass import MarchPass, estimated_evals

DISPATCH_BYTES = REFINE_LIST_HEADER.fields["dispatch"][0].itemsize  # the refine list's indirect dispatch


class RefinePass(FramePass):
    """The refine pass over the list of `march` (a MarchPass that refines), into its image."""

    name, chain = "refine", "march"

    def __init__(self, device, march: MarchPass):
        self.march, self.constants, self.chain = march, march.constants, march.chain
        self.pipeline = shaders.compute_pipeline(self.chain, self.constants, march.format, entry="refine_main")
        self.bind_group = shaders.bind_group(self.pipeline, self.chain, march.used("refine_main"))
        self.group1 = march.phase_lists.pass_group(self.pipeline, self.chain, 1)  # its lists for round 1 of the phases
        usage = wgpu.BufferUsage.INDIRECT | wgpu.BufferUsage.COPY_DST
        self.dispatch = device.create_buffer(label="refine dispatch", size=DISPATCH_BYTES, usage=usage)

    def prepare(self, encoder) -> None:
        """The list's dispatch where this pass reads it."""
        encoder.copy_buffer_to_buffer(self.march.refine_list, 0, self.dispatch, 0, DISPATCH_BYTES)

    def encode(self, cpass, _band: int = 0) -> None:
        cpass.set_pipeline(self.pipeline)
        cpass.set_bind_group(0, self.bind_group)
        cpass.set_bind_group(1, self.group1)
        cpass.dispatch_workgroups_indirect(self.dispatch, 0)
        self.march.phase_lists.encode(cpass, 1)  # the phases of its rays, where it has them

    def cost(self) -> float:
        """Erring high: every pixel listed, each traced as the march pass traces one (each of its
        edge_samples' rays, where fill traces a grid at an edge)."""
        rays = self.march.constants["EDGE_SIDE"] ** 2  # 1 without fill, or without its grid
        return self.march.size[0] * self.march.size[1] * estimated_evals(self.march.scene) * rays

    def loops(self) -> int:
        return limits.loop_iterations(self.march.scene, self.march.plan)["refine"]
