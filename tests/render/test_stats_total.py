"""The march statistics summed on the GPU (stats_total.wgsl), as a GPU adapter does: a frame reads
back one record of totals, equal to the workgroups' records summed in numpy (past 2^32 too), a few
bytes however large the frame. lavapipe reads the records and sums them in numpy
(limits.totals_on_gpu): these tests make it sum on the adapter as a GPU does, and check both."""

import numpy as np
import pytest
import wgpu

from wgpu_lattice import Renderer
from wgpu_lattice.render import gpu, limits
from wgpu_lattice.render.layouts import WORKGROUP_STATS
from wgpu_lattice.render.stats import MarchStats
from wgpu_lattice.render.stats_total import MAX_WORD, RECORD_WORDS, TOTALS_BYTES, StatsTotal, totals
from wgpu_lattice.scene.model import builtin_names


@pytest.fixture
def summing(monkeypatch):
    """Renderers made while this is on sum their statistics on the adapter, as on a GPU."""
    monkeypatch.setattr(limits, "totals_on_gpu", lambda info: True)


def records_of(r: Renderer) -> MarchStats:
    """The frame's statistics from every workgroup record as the GPU holds them, summed here."""
    raw = r.device.queue.read_buffer(r.march.stats)
    return MarchStats.from_workgroups(raw, r.stats().pixels)


@pytest.mark.parametrize("name", builtin_names())
def test_the_totals_read_back_are_the_records_summed(name, summing):
    r = Renderer(name, size=(96, 54))
    r.render(37.5)
    assert r.march.counts is r.march.total.buffer and r.stats() == records_of(r)


def test_the_adapters_own_choice_says_the_same():
    """lavapipe, a CPU adapter, reads the records; a GPU the totals: either gives the same."""
    r = Renderer("lattice", size=(96, 54))
    if gpu.adapter().info["adapter_type"] == "CPU":
        assert r.march.total is None and r.march.counts is r.march.stats
    else:
        assert r.march.counts is r.march.total.buffer
    r.render(37.5)
    with_totals = StatsTotal(r.device, r.march.stats)
    encoder = r.device.create_command_encoder()
    with_totals.encode(encoder)
    r.device.queue.submit([encoder.finish()])
    assert MarchStats.from_totals(totals(r.device.queue.read_buffer(with_totals.buffer)), 96 * 54) == r.stats()


def test_the_refine_passes_records_are_in_the_totals(summing):
    r = Renderer("lattice-ggx", size=(320, 180))  # adaptive anti-aliasing: the refine pass adds records
    r.render(2.0)
    stats = r.stats()
    assert stats.refined > 0
    assert stats == records_of(r)


def test_sums_past_two_to_the_32_carry_into_the_high_word():
    device = gpu.device()
    count = 70_000  # more records than the pass's workgroups hold at once, so each takes several
    rng = np.random.default_rng(7)
    words = rng.integers(2**31, 2**32 - 1, size=(count, RECORD_WORDS), dtype=np.uint64).astype(np.uint32)
    records = device.create_buffer_with_data(data=words.tobytes(), usage=wgpu.BufferUsage.STORAGE)
    total = StatsTotal(device, records)
    for _ in range(2):  # a second frame starts from zero, not from the first's totals
        encoder = device.create_command_encoder()
        total.encode(encoder)
        device.queue.submit([encoder.finish()])
    got = totals(device.queue.read_buffer(total.buffer))
    want = words.astype(np.uint64).sum(axis=0)
    want[MAX_WORD] = words[:, MAX_WORD].max()
    assert want.max() > 2**32 and (got == want).all()


def test_a_4k_frame_reads_back_the_totals_alone(summing):
    r = Renderer("lattice", size=(3840, 2160))
    assert r.march.stats.size >= 100_000 * WORKGROUP_STATS.itemsize  # a record a workgroup on the GPU
    assert r.march.counts.size == TOTALS_BYTES and r.readback.stats_bytes == TOTALS_BYTES
