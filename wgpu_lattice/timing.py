"""GPU time per pass from timestamp queries.

Each compute (or render) pass writes a timestamp when it begins and when it ends. The device is
created with wgpu-native's AutomaticTimestampNormalization (gpu.py), so the resolved values are
nanoseconds on every backend rather than raw ticks. One resolve buffer and one readback buffer per
frame slot, so reading frame k does not stall frame k+1.
"""

from __future__ import annotations

import numpy as np
import wgpu


class PassTimer:
    """Timestamps around a fixed list of passes, for a given number of frame slots."""

    def __init__(self, device, pass_names: list[str], slots: int = 2):
        self.device = device
        self.names = list(pass_names)
        count = 2 * len(self.names)
        self.query_set = device.create_query_set(label="pass times", type="timestamp", count=count)
        self.resolve_buffer = device.create_buffer(
            size=8 * count, usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC)
        self.readback = [
            device.create_buffer(size=8 * count, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
            for _ in range(slots)
        ]

    def writes(self, name: str) -> dict:
        """The timestamp_writes argument of a pass's descriptor."""
        i = self.names.index(name)
        return {"query_set": self.query_set,
                "beginning_of_pass_write_index": 2 * i, "end_of_pass_write_index": 2 * i + 1}

    def encode_resolve(self, encoder, slot: int) -> None:
        count = 2 * len(self.names)
        encoder.resolve_query_set(self.query_set, 0, count, self.resolve_buffer, 0)
        encoder.copy_buffer_to_buffer(self.resolve_buffer, 0, self.readback[slot], 0, 8 * count)

    def read(self, slot: int) -> dict[str, float]:
        """Milliseconds per pass of the frame in this slot."""
        buf = self.readback[slot]
        buf.map_sync(wgpu.MapMode.READ)
        ns = np.frombuffer(buf.read_mapped(), dtype=np.uint64).astype(np.int64)
        buf.unmap()
        begin, end = ns[0::2], ns[1::2]
        return {name: float(max(e - b, 0)) / 1e6 for name, b, e in zip(self.names, begin, end)}
