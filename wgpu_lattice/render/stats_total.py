"""The march statistics summed on the GPU (stats_total.wgsl): the march and refine passes write a
record a workgroup (layouts.WORKGROUP_STATS, 5.8 MB at 3840x2160), and a frame whose statistics
are read back copies only their totals, a 64-bit pair a word, which MarchStats.from_totals reads.
The Renderer encodes it into a frame only when the frame's statistics are read back."""

from __future__ import annotations

import numpy as np
import wgpu

from . import shaders
from .layouts import WORKGROUP_STATS

RECORD_WORDS = WORKGROUP_STATS.itemsize // 4
MAX_WORD = WORKGROUP_STATS.fields["steps_max"][1] // 4  # the one word whose total is the largest
TOTALS_BYTES = 8 * RECORD_WORDS  # a (low, high) pair of u32s a word
GROUPS = 256  # workgroups of stats_total.wgsl's GROUP at most (a GPU's SMs busy): the records shared out


def totals(data: bytes | memoryview | np.ndarray) -> np.ndarray:
    """The totals buffer's words as uint64 (one a record word), from its (low, high) pairs."""
    pairs = np.frombuffer(data, dtype=np.uint32)[: 2 * RECORD_WORDS].astype(np.uint64).reshape(RECORD_WORDS, 2)
    return pairs[:, 0] | (pairs[:, 1] << np.uint64(32))


class StatsTotal:
    """Sums the records of `records` (a storage buffer of WORKGROUP_STATS) into `buffer`."""

    chain = "stats_total"

    def __init__(self, device, records):
        most = shaders.wgsl_const(self.chain, "MOST_WORDS")
        if most < RECORD_WORDS:
            raise RuntimeError(f"a statistics record has {RECORD_WORDS} words; stats_total.wgsl sums {most} at most")
        self.device = device
        self.buffer = device.create_buffer(
            label="stats totals",
            size=TOTALS_BYTES,
            usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST,
        )
        self.pipeline = shaders.compute_pipeline(self.chain, {"RECORD_WORDS": RECORD_WORDS, "MAX_WORD": MAX_WORD})
        resources = {"records": {"buffer": records}, "totals": {"buffer": self.buffer}}
        self.bind_group = shaders.bind_group(self.pipeline, self.chain, resources)
        group = shaders.wgsl_const(self.chain, "GROUP")
        self.groups = max(1, min(GROUPS, -(-(records.size // WORKGROUP_STATS.itemsize) // group)))

    def encode(self, encoder) -> None:
        """The totals of the records as the frame's passes left them, into `buffer`."""
        encoder.clear_buffer(self.buffer)
        cpass = encoder.begin_compute_pass(label="stats total")
        cpass.set_pipeline(self.pipeline)
        cpass.set_bind_group(0, self.bind_group)
        cpass.dispatch_workgroups(self.groups, 1, 1)
        cpass.end()
