"""How busy a GPU's SIMD lanes are kept: each invocation's map() evaluations, by slot, read back from
the cone, march and refine passes (lanes.wgsl), and the share of a SIMD group's lane-steps that do
work when its lanes run their loops together.

A SIMD group (a warp of 32 lanes, a wave of 64, lavapipe's register of 8) runs a loop as long as
its longest lane runs it, the others idle: a loop costs the group `width x max` lane-steps for
`sum` steps of work. The lanes of a group are consecutive invocations of one workgroup, so a
pass's lane efficiency at a width is

    sum over groups and loops of the lanes' steps / sum over groups and loops of width x max,

each slot of the evaluations (the trace, the normal, the thickness march, ...) taken as a loop of
its own, one after the other. Invocations that do nothing (past the image's edge) are idle lanes.

The counts are a measurement: the passes write them only inside `counting()` (the LANES override),
into a buffer that holds the cone pass's invocations, then the march pass's, then up to `pixels`
of the refine pass's list.

    with lanes.counting():
        renderer = Renderer("lattice", size=(640, 360))
    renderer.render(2.0)
    counts = lanes.read(renderer)          # {"cone": (N, slots), "march": ..., "refine": ...}
    lanes.efficiency(counts["march"], 32)
"""

from __future__ import annotations

import contextlib

import numpy as np
import wgpu

from . import phases, shaders
from .layouts import EVAL_SLOTS, REFINE_LIST_HEADER
from .phases import PHASES

WORD = 4  # bytes a word of a record
RECORD_WORDS = -(-len(EVAL_SLOTS) // 2)  # lanes.wgsl LANE_WORDS: the slots' counts two to a word
_counting = False


@contextlib.contextmanager
def counting():
    """Passes built inside it count their lanes (pipelines of their own: the frames outside it
    compile without the counts)."""
    global _counting
    outer, _counting = _counting, True
    try:
        yield
    finally:
        _counting = outer


def starts(groups: tuple[int, int], group: int, traced: tuple[int, int], pixels: int) -> dict[str, int]:
    """Where each dispatch's records start, in records of len(EVAL_SLOTS) words, for a march pass
    of `groups` workgroups of `group` invocations over a traced grid of `traced` pixels in an
    image of `pixels` pixels, in the order they run: the cone pass's, the march pass's, each phase
    after it and its shading pass (phases.py; by a listed ray's index), the refine pass's (by a
    listed pixel's index), its phases and shading pass; and the records in all ("end")."""
    block = shaders.wgsl_const("tiles", "BLOCK")
    rays = traced[0] * traced[1]
    sizes = {"cone": -(-groups[0] // block) * groups[1] * group, "march": groups[0] * groups[1] * group}
    for name in ("round 0", "round 1"):
        sizes.update({f"{name} phase {j}": rays for j in range(1, PHASES + 1)})
        sizes[f"{name} shade"] = rays
    sizes["refine"] = pixels  # last: a long list is where the adapter's largest binding may end it
    at, n = {}, 0
    for name, size in sizes.items():
        at[name], n = n, n + size
    at["end"] = n
    return at


def constants(at: dict[str, int]) -> dict:
    """The LANES override constants of a march pass whose records start `at`; outside counting(),
    off and the same at every size (one pipeline for every size, as without them)."""
    if not _counting:
        return {"LANES": False, "LANES_CONE": 0, "LANES_MARCH": 0, "LANES_REFINE": 0}
    return {"LANES": True, "LANES_CONE": at["cone"], "LANES_MARCH": at["march"], "LANES_REFINE": at["refine"]}


def buffer(device, at: dict[str, int]):
    """The counts' buffer: 16 bytes where nothing is counted, else every record (as many as the
    adapter binds: a long refine list's last records may be left out), zeroed."""
    most = int(device.limits["max-storage-buffer-binding-size"]) // 256 * 256
    record = WORD * RECORD_WORDS
    size = min(record * at["end"], most // record * record) if _counting else 16
    usage = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST
    return device.create_buffer(label="lanes", size=size, usage=usage)


def read(renderer) -> dict[str, np.ndarray]:
    """The latest frame's counts of a Renderer built inside counting(), by pass: (invocations,
    slots) uint32, in the order the GPU groups lanes; the refine pass's only as many as it listed."""
    march = renderer.own_frames.march
    if not march.constants["LANES"]:
        raise RuntimeError("this Renderer does not count its lanes: build it inside lanes.counting()")
    packed = _copied(renderer.device, march.lanes).view(np.uint16).reshape(-1, 2 * RECORD_WORDS)
    words = packed[:, : len(EVAL_SLOTS)].astype(np.uint32)  # (records, slots)
    at = march.lane_starts
    listed = (
        int(
            _copied(renderer.device, march.refine_list)[: REFINE_LIST_HEADER.itemsize].view(REFINE_LIST_HEADER)[0][
                "count"
            ]
        )
        if march.refines
        else 0
    )
    out = {
        "cone": words[at["cone"] : at["march"]] if march.cone else words[:0],
        "march": words[at["march"] : at["round 0 phase 1"]],
    }
    counts = _copied(renderer.device, march.phase_lists.counts).view(np.uint32)
    out["refine"] = words[at["refine"] : at["refine"] + listed]
    for r in range(2):
        if march.phases is None:
            continue
        listed = {f"round {r} phase {j}": phases.ROUND_COUNTS * r + j - 1 for j in range(1, PHASES + 1)}
        listed[f"round {r} shade"] = phases.ROUND_COUNTS * r + phases.SHADE_COUNT
        for name, count in listed.items():
            out[name] = words[at[name] : at[name] + min(int(counts[count]), march.phases.rays)]
    return out


def _copied(device, source) -> np.ndarray:
    """A storage buffer's bytes, once the work submitted so far has written them."""
    return np.frombuffer(device.queue.read_buffer(source), dtype=np.uint8)


def efficiency(counts: np.ndarray, width: int, slots: list[int] | None = None) -> float:
    """The share of lane-steps that do work for SIMD groups of `width` consecutive invocations
    (the module docstring), over the given slots (default all); 1.0 where nothing runs."""
    counts = np.asarray(counts, dtype=np.float64)
    if slots is not None:
        counts = counts[:, slots]
    pad = -len(counts) % width
    groups = np.concatenate([counts, np.zeros((pad, counts.shape[1]))]).reshape(-1, width, counts.shape[1])
    work, spent = groups.sum(), width * groups.max(axis=1).sum()
    return float(work / spent) if spent else 1.0
