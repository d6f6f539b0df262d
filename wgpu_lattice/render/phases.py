"""Tracing in phases (phases.wgsl, phase_pass.wgsl): the rays the march pass could not finish in
its first phase's steps, traced on in dispatches of their own, compacted into lists.

A SIMD group runs its loop as long as its longest ray (lanes.py measures it). The march pass gives
every ray `phases` steps (the quality knob); those still running are listed with their state, a
workgroup's together, and PHASES dispatches follow, phase j giving the rays of the last list
`phases << (j - 1)` steps and listing those still running for the next, the last giving them all
they need. Each phase's rays are a list's consecutive entries, so its SIMD groups start full, and
the long rays no longer hold up the short ones' groups. The pixels are the ones one loop gives:
a listed ray goes on from exactly where it stopped.

The refine pass's rays (with fill, one a listed pixel) go through phases of their own after it:
round 1, round 0 being the march pass's. Each dispatch is indirect, grown as the dispatch before
it lists rays (a workgroup for each 64), so a short list costs no empty workgroups (on lavapipe
about 80 us each). The lists are three buffers: two of rays running, used in turns, and the hits;
each holds a ray for each traced pixel, or as many as the adapter binds: a ray that finds its list
full is finished where it is. Each workgroup of the phases and the shading passes writes a
statistics record, after the march pass's.
"""

from __future__ import annotations

import numpy as np
import wgpu

from . import shaders
from .layouts import PHASE, RUNNING

RUNNING_BYTES = RUNNING.itemsize  # a listed ray
ROUND_COUNTS = shaders.wgsl_const("phases", "ROUND_COUNTS")  # run_counts's counts of a round
SHADE_COUNT = shaders.wgsl_const("phases", "SHADE_COUNT")  # the round's count of hits
COUNTS_BYTES = 4 * 2 * ROUND_COUNTS  # run_counts: both rounds
PHASE_GROUP = shaders.wgsl_const("phases", "PHASE_GROUP")  # rays a workgroup of a phase
ROUNDS = 2  # the march pass's rays, the refine pass's
DISPATCH = np.array([0, 1, 1], dtype=np.uint32)  # an indirect dispatch of no workgroups yet


STEPS = (1, 1, 1, 2, 2, 4, 8)  # the steps of each phase but the last, in first phase's steps
PHASES = len(STEPS) + 1  # dispatches after the pass's own phase


def steps(first: int, max_steps: int) -> list[int]:
    """The steps each phase after the pass's own gives a ray (STEPS times the first's), the last
    all it needs: a ray still running after 8 steps is most often done within 8 more, the few
    long ones go on in phases of more steps."""
    return [first * m for m in STEPS] + [max_steps]


def capacity(rays: int, binding_bytes: int) -> int:
    """The rays a list holds: one for each of `rays`, or as many as a binding of `binding_bytes` holds."""
    return max(1, min(rays, binding_bytes // RUNNING_BYTES))


def records(rays: int) -> int:
    """The statistics records the phases and shading passes of both rounds write at most, for
    lists of up to `rays` rays: a workgroup's each."""
    return ROUNDS * (PHASES + 1) * -(-rays // PHASE_GROUP)


def buffer_bytes(rays: int) -> dict[str, int]:
    """The lists' storage, for lists of `rays` rays: two of rays running, one of hits, and the counts."""
    return {"rays running": 2 * RUNNING_BYTES * rays, "hits": RUNNING_BYTES * rays, "run counts": COUNTS_BYTES}


class Lists:
    """The lists of up to `rays` rays, their counts and the dispatches they grow; with no phases, a
    ray's worth, which the march and refine passes bind but do not use."""

    def __init__(self, device, rays: int):
        self.device, self.rays = device, rays
        storage = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST
        size = RUNNING_BYTES * rays
        self.runs = [device.create_buffer(label=f"rays running {i}", size=size, usage=storage) for i in range(2)]
        self.hits = device.create_buffer(label="hits", size=size, usage=storage)
        self.counts = device.create_buffer(
            label="run counts", size=COUNTS_BYTES, usage=storage | wgpu.BufferUsage.COPY_SRC
        )
        usage = storage | wgpu.BufferUsage.INDIRECT

        def dispatch(label):
            return device.create_buffer(label=label, size=16, usage=usage)

        # each round's dispatch of each phase after its pass's, of its shading pass, and one nothing reads
        self.args = [[dispatch(f"round {r} phase {j}") for j in range(1, PHASES + 1)] for r in range(ROUNDS)]
        self.shading = [dispatch(f"round {r} shading") for r in range(ROUNDS)]
        self.unread = dispatch("no phase")

    def pass_group(self, pipeline, chain: str, round_: int):
        """Group 1 of the pass that starts round `round_` (the march pass's main, the refine pass's)."""
        lists = {"next_phase": self.args[round_][0], "shading_dispatch": self.shading[round_],
                 "runs_out": self.runs[0], "hits_out": self.hits}  # fmt: skip
        return _group(pipeline, chain, lists)

    def prepare(self, queue) -> None:
        """Before a frame: every list empty, and no workgroups in the dispatches they grow."""
        queue.write_buffer(self.counts, 0, np.zeros(COUNTS_BYTES // 4, dtype=np.uint32))
        for buffer in (*self.args[0], *self.args[1], *self.shading):
            queue.write_buffer(buffer, 0, DISPATCH)

    def encode(self, cpass, round_: int) -> None:
        """Round `round_`'s dispatches: none without phases."""


class Phases(Lists):
    """The phases of one march pass and its shading passes, for both rounds: their pipelines,
    uniforms and groups.

    march         the MarchPass (its chain, constants and resources)
    rays          the longest a list can be (capacity)
    first_record  the statistics record of the first phase's first workgroup
    lane_starts   where the lane measurement's records of each dispatch start, by its name
                  ("round 0 phase 1" ... "round 1 shade")
    """

    def __init__(self, device, march, rays: int, first_record: int, lane_starts: dict[str, int]):
        super().__init__(device, rays)
        self.march = march
        per = -(-rays // PHASE_GROUP)  # a dispatch's records at most
        given = steps(march.constants["PHASE_STEPS"], march.constants["MAX_STEPS"])
        self.pipelines = {e: shaders.compute_pipeline(march.chain, march.constants, march.format, entry=e)
                          for e in ("phase_main", "shade_main")}  # fmt: skip
        self.dispatches = [[], []]  # each round's: (entry, group 1, its indirect dispatch)
        record = first_record
        for r in range(ROUNDS):
            for j, n in enumerate([*given, 0], 1):
                name = f"round {r} phase {j}" if j <= PHASES else f"round {r} shade"
                values = np.array((r, j, n, record, lane_starts[name]), dtype=PHASE)
                record += per
                uniform = device.create_buffer_with_data(data=values.tobytes(), usage=wgpu.BufferUsage.UNIFORM)
                if j <= PHASES:
                    buffers = {"dispatch_phase": uniform, "next_phase": self.args[r][j] if j < PHASES else self.unread,
                               "shading_dispatch": self.shading[r], "runs_out": self.runs[j % 2],
                               "hits_out": self.hits, "rays_in": self.runs[(j - 1) % 2]}  # fmt: skip
                    entry, reads = "phase_main", self.args[r][j - 1]
                else:
                    buffers, entry, reads = (
                        {"dispatch_phase": uniform, "rays_in": self.hits},
                        "shade_main",
                        self.shading[r],
                    )
                group = _group(self.pipelines[entry], march.chain, buffers)
                self.dispatches[r].append((entry, group, reads))

    def bind(self, resources: dict) -> None:
        """Group 0 of each pipeline, from the march pass's resources."""
        self.group0 = {name: shaders.bind_group(p, self.march.chain, resources) for name, p in self.pipelines.items()}

    def encode(self, cpass, round_: int) -> None:
        """Round `round_`'s phases and shading pass, after the pass that starts it."""
        for name, group, reads in self.dispatches[round_]:
            cpass.set_pipeline(self.pipelines[name])
            cpass.set_bind_group(0, self.group0[name])
            cpass.set_bind_group(1, group)
            cpass.dispatch_workgroups_indirect(reads, 0)


def _group(pipeline, chain: str, buffers: dict):
    """A dispatch's group 1: its buffers by the names the WGSL gives them."""
    return shaders.bind_group(pipeline, chain, {name: {"buffer": b} for name, b in buffers.items()}, group=1)
