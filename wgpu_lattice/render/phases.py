"""Tracing in phases (phases.wgsl, phase_pass.wgsl): the rays the march pass could not finish in
its first phase's steps, traced on in dispatches of their own, compacted into lists.

A SIMD group runs its loop as long as its longest ray (lanes.py measures it). The march pass gives
every ray `phases` steps (the quality knob); those still running are listed with their state, a
workgroup's together, and PHASES dispatches follow, phase j giving the rays of the last list
`phases << (j - 1)` steps and listing those still running for the next, the last giving them all
they need. Each phase's rays are a list's consecutive entries, so its SIMD groups start full, and
the long rays no longer hold up the short ones' groups. The pixels are the ones one loop gives:
a listed ray goes on from exactly where it stopped.

Between a round's phases and its shading pass, with the translucency in the shaded view, THICK
dispatches take the thickness march behind each hit apart in the same way: the first gives every
hit's march THICK_BUDGETS[0] evaluations, each after it the marches the last listed the next
budget, the last all they need; a march done is written into its hit's record, which the shading
pass reads. So a hit behind a thick joint (up to 40 evaluations, most take 3 to 12) no longer
holds up the shading of its SIMD group's other hits.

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

from ..scene.model import CODES
from . import shaders
from .layouts import PHASE, RUNNING

RUNNING_BYTES = RUNNING.itemsize  # a listed ray
ROUND_COUNTS = shaders.wgsl_const("phases", "ROUND_COUNTS")  # run_counts's counts of a round
SHADE_COUNT = shaders.wgsl_const("phases", "SHADE_COUNT")  # the round's count of hits
THICK_COUNTS = shaders.wgsl_const("phases", "THICK_COUNTS")  # the thickness dispatches' counts' first
COUNTS_BYTES = 4 * 2 * ROUND_COUNTS  # run_counts: both rounds
PHASE_GROUP = shaders.wgsl_const("phases", "PHASE_GROUP")  # rays a workgroup of a phase
ROUNDS = 2  # the march pass's rays, the refine pass's
DISPATCH = np.array([0, 1, 1], dtype=np.uint32)  # an indirect dispatch of no workgroups yet


STEPS = (1, 1, 1, 2, 2, 4, 8)  # the steps of each phase but the last, in first phase's steps
PHASES = len(STEPS) + 1  # dispatches after the pass's own phase
THICK_BUDGETS = (4, 3, 3, 4, 8)  # the evaluations of each thickness dispatch but the last
THICK = len(THICK_BUDGETS) + 1  # thickness dispatches a round
THICK_ENTRY = shaders.wgsl_const("shade", "THICK_ENTRY")  # the march's steps walking in
LANE_ENDS = shaders.wgsl_const("lanes", "LANE_ENDS")  # lanes.wgsl: the words of the lane records' ends


def steps(first: int, max_steps: int) -> list[int]:
    """The steps each phase after the pass's own gives a ray (STEPS times the first's), the last
    all it needs: a ray still running after 8 steps is most often done within 8 more, the few
    long ones go on in phases of more steps."""
    return [first * m for m in STEPS] + [max_steps]


def thick_apart(constants: dict) -> bool:
    """Whether a march pass of these override constants takes the thickness march apart: where it
    marches one (the translucency, in the shaded view)."""
    return bool(constants["TRANSLUCENCY"]) and constants["VIEW"] == CODES["view"]["shaded"]


def thick_budgets(thick_steps: int) -> list[int]:
    """The evaluations each thickness dispatch gives a march, the last all it can take: a march
    takes 3 or more, most of them are done within 12 (BENCHMARKS.md: the budgets' model)."""
    return [*THICK_BUDGETS, THICK_ENTRY + thick_steps]


def order(thick: bool) -> list[str]:
    """The dispatches after the march and refine passes, by name, in the order they run: each
    round's phases, its thickness dispatches (with `thick`) and its shading pass."""
    names = []
    for r in range(ROUNDS):
        names += [f"round {r} phase {j}" for j in range(1, PHASES + 1)]
        names += [f"round {r} thick {i}" for i in range(1, THICK + 1)] if thick else []
        names.append(f"round {r} shade")
    return names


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

        # each round's dispatch of each phase after its pass's, of its shading pass, and two nothing reads
        self.args = [[dispatch(f"round {r} phase {j}") for j in range(1, PHASES + 1)] for r in range(ROUNDS)]
        self.shading = [dispatch(f"round {r} shading") for r in range(ROUNDS)]
        # each round's dispatch of each thickness dispatch after the first (which takes the hits)
        self.thick_args = [[dispatch(f"round {r} thickness {i}") for i in range(2, THICK + 1)] for r in range(ROUNDS)]
        self.unread = dispatch("no phase")
        self.no_hits = dispatch("no hits")  # the thickness dispatches' shading dispatch: they list none

    def pass_group(self, pipeline, chain: str, round_: int):
        """Group 1 of the pass that starts round `round_` (the march pass's main, the refine pass's)."""
        lists = {"next_phase": self.args[round_][0], "shading_dispatch": self.shading[round_],
                 "runs_out": self.runs[0], "hits_out": self.hits}  # fmt: skip
        return _group(pipeline, chain, lists)

    def prepare(self, queue, lanes=None) -> None:
        """Before a frame: every list empty, no workgroups in the dispatches they grow, and where
        the frame counts its lanes (`lanes`, their buffer), no ends of their records."""
        queue.write_buffer(self.counts, 0, np.zeros(COUNTS_BYTES // 4, dtype=np.uint32))
        if lanes is not None:
            queue.write_buffer(lanes, 0, np.zeros(LANE_ENDS, dtype=np.uint32))
        for buffer in (*self.args[0], *self.args[1], *self.shading, *self.thick_args[0], *self.thick_args[1]):
            queue.write_buffer(buffer, 0, DISPATCH)

    def encode(self, cpass, round_: int) -> None:
        """Round `round_`'s dispatches: none without phases."""


class Phases(Lists):
    """The phases of one march pass, its thickness dispatches and its shading passes, for both
    rounds: their pipelines, uniforms and groups.

    march         the MarchPass (its chain, constants and resources)
    rays          the longest a list can be (capacity)
    first_record  the statistics record of the first phase's first workgroup
    """

    def __init__(self, device, march, rays: int, first_record: int):
        super().__init__(device, rays)
        self.march = march
        self.per = -(-rays // PHASE_GROUP)  # a dispatch's records at most
        self.thick = thick_apart(march.constants)
        self.lanes = {name: k for k, name in enumerate(order(self.thick))}  # each dispatch's order
        entries = ("phase_main", "thick_main", "shade_main") if self.thick else ("phase_main", "shade_main")
        self.pipelines = {e: shaders.compute_pipeline(march.chain, march.constants, march.format, entry=e)
                          for e in entries}  # fmt: skip
        self.dispatches = [[], []]  # each round's: (entry, group 1, its indirect dispatch)
        for r in range(ROUNDS):
            record = first_record + r * (PHASES + 1) * self.per
            self.dispatches[r] = [*self._phases(r, record), *self._thickness(r), self._shading(r, record)]

    def _uniform(self, values: tuple):
        """A dispatch's Phase (phase_pass.wgsl): round, index, steps, first record, lanes' order."""
        return self.device.create_buffer_with_data(
            data=np.array(values, dtype=PHASE).tobytes(), usage=wgpu.BufferUsage.UNIFORM
        )

    def _phases(self, r: int, record: int) -> list:
        """Round `r`'s phases, their statistics records from `record` on."""
        out = []
        given = steps(self.march.constants["PHASE_STEPS"], self.march.constants["MAX_STEPS"])
        for j, n in enumerate(given, 1):
            uniform = self._uniform((r, j, n, record + (j - 1) * self.per, self.lanes[f"round {r} phase {j}"]))
            buffers = {"dispatch_phase": uniform, "next_phase": self.args[r][j] if j < PHASES else self.unread,
                       "shading_dispatch": self.shading[r], "runs_out": self.runs[j % 2],
                       "hits_out": self.hits, "rays_in": self.runs[(j - 1) % 2]}  # fmt: skip
            group = _group(self.pipelines["phase_main"], self.march.chain, buffers)
            out.append(("phase_main", group, self.args[r][j - 1]))
        return out

    def _thickness(self, r: int) -> list:
        """Round `r`'s thickness dispatches (none where it marches none): the first over the hits,
        each after it over the marches the one before listed (the lists of rays running, free once
        the phases are done); they write no statistics (the shading pass counts the march)."""
        if not self.thick:
            return []
        out = []
        for i, n in enumerate(thick_budgets(self.march.constants["THICK_STEPS"]), 1):
            uniform = self._uniform((r, i, n, 0, self.lanes[f"round {r} thick {i}"]))
            buffers = {"dispatch_phase": uniform, "next_phase": self.thick_args[r][i - 1] if i < THICK else self.unread,
                       "shading_dispatch": self.no_hits, "runs_out": self.runs[i % 2],
                       "hits_out": self.hits, "rays_in": self.runs[(i - 1) % 2]}  # fmt: skip
            reads = self.shading[r] if i == 1 else self.thick_args[r][i - 2]
            out.append(("thick_main", _group(self.pipelines["thick_main"], self.march.chain, buffers), reads))
        return out

    def _shading(self, r: int, record: int):
        """Round `r`'s shading pass, its statistics records after the phases'."""
        uniform = self._uniform((r, PHASES + 1, 0, record + PHASES * self.per, self.lanes[f"round {r} shade"]))
        buffers = {"dispatch_phase": uniform, "rays_in": self.hits}
        group = _group(self.pipelines["shade_main"], self.march.chain, buffers)
        return "shade_main", group, self.shading[r]

    def bind(self, resources: dict, thick_resources: dict) -> None:
        """Group 0 of each pipeline, from the march pass's resources (the thickness dispatches' of
        `thick_resources`)."""
        chosen = {name: thick_resources if name == "thick_main" else resources for name in self.pipelines}
        self.group0 = {
            name: shaders.bind_group(p, self.march.chain, chosen[name]) for name, p in self.pipelines.items()
        }

    def encode(self, cpass, round_: int) -> None:
        """Round `round_`'s phases, thickness dispatches and shading pass, after the pass that starts it."""
        for name, group, reads in self.dispatches[round_]:
            cpass.set_pipeline(self.pipelines[name])
            cpass.set_bind_group(0, self.group0[name])
            cpass.set_bind_group(1, group)
            cpass.dispatch_workgroups_indirect(reads, 0)


def _group(pipeline, chain: str, buffers: dict):
    """A dispatch's group 1: its buffers by the names the WGSL gives them."""
    return shaders.bind_group(pipeline, chain, {name: {"buffer": b} for name, b in buffers.items()}, group=1)
