"""How busy a GPU's SIMD lanes are kept: each invocation's map() evaluations, by slot, read back from
the cone, march and refine passes and the phases' dispatches (lanes.wgsl), and the share of a
SIMD group's lane-steps that do work when its lanes run their loops together.

A SIMD group (a warp of 32 lanes, a wave of 64, lavapipe's register of 8) runs a loop as long as
its longest lane runs it, the others idle: a loop costs the group `width x max` lane-steps for
`sum` steps of work. The lanes of a group are consecutive invocations of one workgroup, so a
pass's lane efficiency at a width is

    sum over groups and loops of the lanes' steps / sum over groups and loops of width x max,

each slot of the evaluations (the trace, the normal, the thickness march, ...) taken as a loop of
its own, one after the other. Invocations that do nothing (past the image's edge) are idle lanes.

The counts are a measurement: the passes write them only inside `counting()` (the LANES override),
into a buffer that holds the cone pass's invocations, then the march pass's, then up to `pixels`
of the refine pass's list, then those of each of the phases' dispatches, as many as its list
holds, after the last one's (a 1920x1080 frame's fit lavapipe's 128 MiB binding; read() refuses a
frame whose records did not).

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

WORD = 4  # bytes a word of a record
RECORD_WORDS = -(-len(EVAL_SLOTS) // 2)  # lanes.wgsl LANE_WORDS: the slots' counts two to a word
LANE_ENDS = phases.LANE_ENDS  # words before the records: the listed dispatches' ends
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
    """Where each pass's records start, in records of len(EVAL_SLOTS) words after the LANE_ENDS
    words, for a march pass of `groups` workgroups of `group` invocations over a traced grid of
    `traced` pixels in an image of `pixels` pixels: the cone pass's, the march pass's, the refine
    pass's (by a listed pixel's index), then the phases' dispatches' of both rounds ("listed": each
    after the last's, as long as its list: lanes.wgsl listed_lanes); and the records in all at
    most ("end": a ray's each in every dispatch of the phases)."""
    block = shaders.wgsl_const("tiles", "BLOCK")
    rays = traced[0] * traced[1]
    sizes = {"cone": -(-groups[0] // block) * groups[1] * group, "march": groups[0] * groups[1] * group}
    sizes["refine"] = pixels
    sizes["listed"] = len(phases.order(thick=True)) * rays
    at, n = {}, 0
    for name, size in sizes.items():
        at[name], n = n, n + size
    at["end"] = n
    return at


def constants(at: dict[str, int]) -> dict:
    """The LANES override constants of a march pass whose records start `at`; outside counting(),
    off and the same at every size (one pipeline for every size, as without them)."""
    names = ("cone", "march", "refine", "listed")
    return {"LANES": _counting, **{f"LANES_{n.upper()}": at[n] if _counting else 0 for n in names}}


def buffer(device, at: dict[str, int]):
    """The counts' buffer: 16 bytes where nothing is counted, else the LANE_ENDS words and every
    record (as many as the adapter binds: read() refuses a frame whose records went past), zeroed."""
    most = int(device.limits["max-storage-buffer-binding-size"]) // 256 * 256
    record = WORD * RECORD_WORDS
    size = WORD * LANE_ENDS + min(record * at["end"], (most - WORD * LANE_ENDS) // record * record) if _counting else 16
    usage = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST
    return device.create_buffer(label="lanes", size=size, usage=usage)


def read(renderer) -> dict[str, np.ndarray]:
    """The latest frame's counts of a Renderer built inside counting(), by pass: (invocations,
    slots) uint32, in the order the GPU groups lanes; the refine pass's and each phase's only as many
    as it listed. A RuntimeError where a record went past what the adapter binds."""
    march = renderer.own_frames.march
    if not march.constants["LANES"]:
        raise RuntimeError("this Renderer does not count its lanes: build it inside lanes.counting()")
    raw = _copied(renderer.device, march.lanes)
    ends = raw[: WORD * LANE_ENDS].view(np.uint32)
    packed = raw[WORD * LANE_ENDS :].view(np.uint16).reshape(-1, 2 * RECORD_WORDS)
    words = packed[:, : len(EVAL_SLOTS)].astype(np.uint32)  # (records, slots)
    at = march.lane_starts
    listed = 0
    if march.refines:
        header = _copied(renderer.device, march.refine_list)[: REFINE_LIST_HEADER.itemsize]
        listed = int(header.view(REFINE_LIST_HEADER)[0]["count"])
    spans = {"cone": (at["cone"], at["march"] if march.cone else at["cone"]), "march": (at["march"], at["refine"]),
             "refine": (at["refine"], at["refine"] + listed)}  # fmt: skip
    if march.phases is not None:
        start = at["listed"]
        for order, name in enumerate(phases.order(march.phases.thick)):
            if ends[order]:
                spans[name], start = (start, int(ends[order])), int(ends[order])
            else:
                spans[name] = (start, start)
    if max(end for _, end in spans.values()) > len(words):
        most = f"the adapter's largest binding ({len(raw)} bytes)"
        raise RuntimeError(f"this frame's lane records do not fit {most}: measure a smaller size")
    return {name: words[a:b] for name, (a, b) in spans.items()}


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
