"""Frames back to the CPU: the image, the march statistics and the pass times of a frame, copied at
the end of its command buffer into a buffer the CPU maps, with frames in flight.

A frame rendered with readback takes the next of a ring of buffers (RING by default, the caller's
choice), each holding a frame's image, its march statistics and its pass times one after the
other, so that one map reads them all. The map of frame n is asked for just before the next
submission (or when frame n is read or asked about, if that comes first), and read once it has
resolved:

    submit n  ...  encode n + 1, map n, submit n + 1  ...  read n  ...  encode n + 2, map n + 1, ...

Why then: asking for a map does not block (map_async), but wgpu-py 0.32 resolves maps on a
thread of its own that calls wgpu-native's blocking poll, which waits for every submission made
before it starts, and while it waits, the queue (write_buffer, submit) waits too. A map asked for
after submitting frame n + 1 would wait for both frames; asked for before it, its wait covers
frame n alone, and frame n + 1 is submitted the moment frame n is done. So the GPU renders frame
n + 1 while the caller reads and uses frame n, and Renderer.frames() keeps RING - 1 frames
rendered ahead of the one it reads.

A read waits only for a map not yet resolved: once the poll thread has resolved a frame's map,
reading it calls no poll and waits for nothing, and ready() says whether that is so without
waiting (the window takes a frame's pass times once they are ready). A frame stays readable until
RING more frames with readback have been rendered, or the size changes (reading it then says so).
"""

from __future__ import annotations

import numpy as np
import wgpu

from .stats import MarchStats
from .stats_total import totals

RING = 3  # buffer sets by default: the k-th frame with readback uses set k % ring
ALIGN = 256  # where each part of a readback buffer starts


# The output formats read back, and the numpy type of a channel as copied (texel_type)
CHANNELS = {"rgba8unorm": np.uint8, "rgba16float": np.float16, "rgba32float": np.float32}


def texel_type(texture_format: str) -> np.dtype:
    return np.dtype(CHANNELS[texture_format])


def row_bytes(width: int, texture_format: str = "rgba8unorm") -> int:
    """Bytes per row of an RGBA image of `texture_format` copied to a buffer (rows are 256-byte aligned)."""
    return -(-4 * texel_type(texture_format).itemsize * width // 256) * 256


def _aligned(n: int) -> int:
    return -(-n // ALIGN) * ALIGN


def resolved(promise) -> bool:
    """Whether a map's promise has resolved (or failed), so that sync_wait() waits for nothing.
    wgpu-py 0.32 has no public check: its poll thread moves the promise out of "pending"."""
    return promise is None or promise._state != "pending"


def check_ring(ring) -> int:
    """`ring` as the number of buffer sets, or a ValueError: a whole number, 1 or more."""
    if isinstance(ring, bool) or not isinstance(ring, int) or ring < 1:
        raise ValueError(f"ring must be a whole number of frames, 1 or more, got {ring!r}")
    return ring


def read_mapped(buffer, offset: int = 0, size: int | None = None) -> np.ndarray:
    """The bytes of (a range of) a MAP_READ buffer, waiting for the GPU to finish writing it."""
    buffer.map_sync(wgpu.MapMode.READ, offset, size)
    data = np.frombuffer(buffer.read_mapped(offset, size), dtype=np.uint8).copy()
    buffer.unmap()
    return data


class _Copied:
    """What one frame copied into its buffer, its map once asked for, and what it held once read."""

    def __init__(self, k: int, image: bool, stats: bool):
        self.k, self.image, self.stats = k, image, stats
        self.submitted = False
        self.mapping = None  # the buffer's map: (promise, offset, size)
        self.contents: dict | None = None  # {"image": ..., "stats": ..., "spans": ...} once read


class Readback:
    """The readback buffers of one Renderer, made anew for each size (resize)."""

    def __init__(self, device, timer=None, ring: int = RING):
        self.device, self.timer, self.ring = device, timer, check_ring(ring)
        self.size = None
        self.count = 0  # frames rendered with readback: they take turns at the ring's buffer sets
        self.frames: dict[int, _Copied] = {}  # frame number -> what it copied, for the readable frames
        self.dropped: dict[int, tuple[int, int]] = {}  # frame number -> the size a resize dropped it for
        self.in_use: list[_Copied | None] = [None] * self.ring  # the frame each buffer holds, until read
        self.fence = None  # what wait() maps

    def resize(
        self, size: tuple[int, int], stats_bytes: int, pixels: int, texture_format: str = "rgba8unorm",
        summed: bool = False,
    ) -> None:  # fmt: skip
        """Buffers for images of `size` and `texture_format` and statistics of `stats_bytes` (for
        `pixels` traced pixels: their totals where `summed`, else the workgroups' records); the
        frames still in the old ones cannot be read any more."""
        width, height = size
        self.summed = summed
        self.size, self.pixels, self.stride = size, pixels, row_bytes(width, texture_format)
        self.texel = texel_type(texture_format)
        # the parts of each buffer: the image, the statistics, the pass times
        self.stats_at = _aligned(self.stride * height)
        self.spans_at = _aligned(self.stats_at + stats_bytes)
        self.stats_bytes = stats_bytes
        self.spans_bytes = 0 if self.timer is None else self.timer.bytes
        read = wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST
        total = _aligned(self.spans_at + max(self.spans_bytes, 4))
        self.buffers = [self.device.create_buffer(size=total, usage=read) for _ in range(self.ring)]
        self.in_use = [None] * self.ring
        self.dropped = dict.fromkeys(self.frames, size)
        self.frames = {}

    def encode(self, encoder, frame: int, output, stats, image: bool, march_stats: bool = True) -> None:
        """Copy frame `frame`'s pass times, and its output (`image`) and march statistics
        (`march_stats`) where asked, into the next buffer set. The set's previous frame must have
        been read out of it by then: this reads it, if nobody has (it is `ring` frames old)."""
        k = self.count % self.ring
        if self.in_use[k] is not None:
            self._read(self.in_use[k])
        buffer = self.buffers[k]
        if image:
            width, height = self.size
            encoder.copy_texture_to_buffer(
                {"texture": output},
                {"buffer": buffer, "bytes_per_row": self.stride, "rows_per_image": height},
                (width, height, 1),
            )
        if march_stats:
            encoder.copy_buffer_to_buffer(stats, 0, buffer, self.stats_at, stats.size)
        if self.timer is not None:
            self.timer.resolve_into(encoder, buffer, self.spans_at)
        self.frames = {n: c for n, c in self.frames.items() if c.k != k}
        self.frames[frame] = self.in_use[k] = _Copied(k, image, march_stats)
        self.count += 1

    def before_submit(self) -> None:
        """Ask for the maps of the frames submitted so far, before the next submission (see the
        module docstring); call it just before every queue.submit of the frames' device."""
        for copied in self.in_use:
            if copied is not None and copied.submitted and copied.mapping is None:
                self._map(copied)

    def wait(self) -> None:
        """Block until the device has finished all work submitted so far and the maps of the frames
        in the ring have resolved (asked for first, as before every submission)."""
        if self.fence is None:
            self.fence = self.device.create_buffer(size=8, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
        encoder = self.device.create_command_encoder(label="wait")
        encoder.clear_buffer(self.fence)
        self.before_submit()
        self.device.queue.submit([encoder.finish()])
        self.fence.map_sync(wgpu.MapMode.READ)
        self.fence.unmap()
        for copied in self.in_use:  # resolved with the fence or just before it: none waits long
            if copied is not None and copied.mapping is not None and copied.mapping[0] is not None:
                copied.mapping[0].sync_wait()

    def ready(self, frame: int) -> bool:
        """Whether reading frame `frame` would wait for nothing (read already, or its map resolved),
        asked without waiting; its map is asked for here if it was not yet (as the next submission
        would)."""
        copied = self._copied(frame)
        if copied.contents is None and copied.mapping is None:
            self._map(copied)
        return copied.contents is not None or resolved(copied.mapping[0])

    def submitted(self, frame: int) -> None:
        self.frames[frame].submitted = True

    def _range(self, copied: _Copied) -> tuple[int, int]:
        """The part of the frame's buffer that holds what it copied: (offset, size); size 0 for none."""
        start = 0 if copied.image else self.stats_at if copied.stats else self.spans_at
        if self.timer is not None:
            end = self.spans_at + self.spans_bytes
        elif copied.stats:
            end = self.stats_at + self.stats_bytes
        else:
            end = self.stride * self.size[1] if copied.image else start
        return start, _aligned(end - start)

    def _map(self, copied: _Copied) -> None:
        start, size = self._range(copied)
        promise = self.buffers[copied.k].map_async(wgpu.MapMode.READ, start, size) if size else None
        copied.mapping = promise, start, size

    def _read(self, copied: _Copied) -> dict:
        """What a frame's buffer holds, mapped (once the GPU has finished the frame), copied out and
        unmapped; the buffer is free for another frame after it."""
        if copied.contents is None:
            if copied.mapping is None:
                self._map(copied)
            promise, start, size = copied.mapping
            if promise is None:
                copied.contents = self._parts(copied, np.zeros(0, dtype=np.uint8), start)
            else:
                promise.sync_wait()
                buffer = self.buffers[copied.k]
                # the mapped memory itself, no copy: _parts copies out what it keeps, before the unmap
                mapped = np.frombuffer(buffer.read_mapped(start, size, copy=False), dtype=np.uint8)
                try:
                    copied.contents = self._parts(copied, mapped, start)
                finally:
                    del mapped
                    buffer.unmap()
            if self.in_use[copied.k] is copied:
                self.in_use[copied.k] = None
        return copied.contents

    def _parts(self, copied: _Copied, data: np.ndarray, start: int) -> dict:
        """What a frame's bytes (`data`, from offset `start` of its buffer: the mapped memory,
        released after this) hold, each part copied or parsed out of them."""
        out = {}
        if copied.image:
            width, height = self.size
            rows = data[: self.stride * height].reshape(height, self.stride)
            image = np.array(rows[:, : 4 * self.texel.itemsize * width])  # the one copy, out of the mapping
            if self.texel != np.uint8:  # floats as float32 (a half float's every value is a float32)
                image = image.view(self.texel).astype(np.float32)
            out["image"] = image.reshape(height, width, 4)
        if copied.stats:
            part = data[self.stats_at - start : self.stats_at - start + self.stats_bytes]
            summed = MarchStats.from_totals(totals(part), self.pixels) if self.summed else None
            out["stats"] = summed if summed is not None else MarchStats.from_workgroups(part, self.pixels)
        if self.timer is not None:
            out["spans"] = self.timer.spans(data[self.spans_at - start : self.spans_at - start + self.spans_bytes])
        return out

    def _copied(self, frame: int) -> _Copied:
        if frame in self.dropped:
            w, h = self.dropped[frame]
            raise RuntimeError(
                f"frame {frame} was dropped by the resize to {w}x{h}: its buffers are gone; "
                "read a frame before resizing"
            )
        if frame not in self.frames or not self.frames[frame].submitted:
            raise RuntimeError(
                f"frame {frame} is not readable: the readback ring of {self.ring} holds the last {self.ring} "
                "frames rendered with readback=True; read a frame before that many more are rendered"
            )
        return self.frames[frame]

    def image(self, frame: int) -> np.ndarray:
        """The frame's output as (H, W, 4) uint8 (display) or float32 (a float output), once the
        GPU has finished it."""
        copied = self._copied(frame)
        if not copied.image:
            raise RuntimeError(f"frame {frame} was rendered with image=False: its image was not copied")
        return self._read(copied)["image"]

    def march_stats(self, frame: int) -> MarchStats:
        copied = self._copied(frame)
        if not copied.stats:
            raise RuntimeError(f"frame {frame} was rendered with stats=False: its statistics were not copied")
        return self._read(copied)["stats"]

    def spans(self, frame: int) -> dict[str, tuple[int, int]] | None:
        """(begin, end) GPU nanoseconds per pass, or None without timestamp queries."""
        if self.timer is None:
            return None
        return self._read(self._copied(frame))["spans"]
