"""The memory layouts shared with the WGSL, one numpy structured dtype per struct, and the WGSL
consts Python sizes its dispatches by.

Each dtype mirrors a WGSL struct field by field, at the offsets WGSL's layout rules give it
(a vec3f is 12 bytes aligned to 16, so a scalar after it fills the gap). tests/render/test_layouts.py
parses the WGSL structs and checks names, offsets and sizes against these.

    FRAME               common.wgsl      Frame           the per-frame uniforms (uniforms.py fills them)
    PROBE               probe.wgsl       Probe           a point or ray for the probes (probes.py)
    PROBE_RESULT        probe.wgsl       ProbeResult     what a probe returns
    WORKGROUP_STATS     stats.wgsl       WorkgroupStats  march steps and map() evaluations per workgroup
    CONE_STOP           cone_pass.wgsl   ConeStop        where a block's cone march stopped (the cone pass)
    REFINE_LIST_HEADER  pixel.wgsl       RefineList      the refine pass's indirect dispatch and count,
                                                         then REFINE_LIST_PIXEL entries
    TRACED              pixel.wgsl       TracedColour    what a traced pixel saw, for the fill pass
    TRACED_PLANE        pixel.wgsl       TracedPlane     and its hit's plane, for the fill's seam probe
    BLOOM_WEIGHTS       post.wgsl        BloomWeights    what an upsample or the composite adds;
                                                         BLOOM_WEIGHTS_SLOT, one a dispatch
    BLOOM_TAIL_HEADER   bloom_tail.wgsl  BloomTail       the bloom tail's levels, then their weights
"""

from __future__ import annotations

import numpy as np

from ..scene import effects

F32, U32 = "<f4", "<u4"


ALIGN = {1: 4, 2: 8, 3: 16, 4: 16}  # bytes, by component count of a 4-byte scalar or vector
# WebGPU's minUniformBufferOffsetAlignment: a uniform binding's offset is a multiple of it (the
# default limit, and the most any device may ask)
UNIFORM_OFFSET_ALIGNMENT = 256


def _round_up(n: int, align: int) -> int:
    return -(-n // align) * align


def _size_align(shape: int | tuple[int]) -> tuple[int, int]:
    if isinstance(shape, tuple):  # array<scalar, n>: aligned as its scalar
        return 4 * shape[0], 4
    return 4 * shape, ALIGN[shape]


def _layout(fields: list[tuple[str, str, int | tuple[int]]]) -> np.dtype:
    """A dtype from (name, scalar type, shape) at WGSL offsets, the shape a component count (1 a
    scalar, aligned to 4; vec2 to 8; vec3 and vec4 to 16) or (n,), an array of n scalars; the
    struct's size rounds up to its largest alignment."""
    offsets, end = [], 0
    for _, _, shape in fields:
        size, align = _size_align(shape)
        offsets.append(_round_up(end, align))
        end = offsets[-1] + size
    return np.dtype(
        {
            "names": [name for name, _, _ in fields],
            "formats": [scalar if shape == 1 else (scalar, shape) for _, scalar, shape in fields],
            "offsets": offsets,
            "itemsize": _round_up(end, max(_size_align(shape)[1] for _, _, shape in fields)),
        }
    )


def _padded(dtype: np.dtype, itemsize: int) -> np.dtype:
    """The same fields, `itemsize` bytes apart in an array."""
    fields = {name: dtype.fields[name] for name in dtype.names}
    return np.dtype(
        {
            "names": list(dtype.names),
            "formats": [f[0] for f in fields.values()],
            "offsets": [f[1] for f in fields.values()],
            "itemsize": itemsize,
        }
    )


FRAME = _layout(
    [
        ("eye", F32, 3),
        ("tan_half_fov", F32, 1),
        ("right", F32, 3),
        ("z_phase", F32, 1),
        ("up", F32, 3),
        ("twist", F32, 1),
        ("forward", F32, 3),
        ("pulse", F32, 1),
        ("light", F32, 3),
        ("drift", F32, 1),
        ("march_size", F32, 2),
        ("slice_z", F32, 1),
        ("z_cell", U32, 1),
        ("epsilon_slope", F32, 1),
        ("epsilon_floor", F32, 1),
        ("normal_epsilon_slope", F32, 1),
        ("normal_epsilon_floor", F32, 1),
        ("footprint", F32, 1),
        ("band_origin", U32, 2),
        ("spin", F32, 2),
        ("x_stretch", F32, 1),
        ("accumulated", F32, 1),
        ("jitter", F32, 2),
        ("time", F32, 1),
    ]
)

PROBE = _layout(
    [("local", F32, 3), ("z_phase", F32, 1), ("dir", F32, 3), ("z_cell", U32, 1)],
)

PROBE_RESULT = _layout([("value", F32, 1), ("steps", U32, 1)])

# What the map() evaluations a pixel costs are counted for, one statistics slot each: tracing (and
# the cone marches), the normals, each effect that declares a slot (scene/effects.py: the
# thickness march's), and anti-aliasing (its edge test and the refine pass's samples). The WGSL
# indexes them by SLOT_NAME consts the loader declares (constants.codes), EVAL_SLOTS of them.
EVAL_SLOTS = ("trace", "normal", *effects.slots(), "antialias")

WORKGROUP_STATS = _layout(
    [
        ("steps_sum", U32, 1),
        ("steps_max", U32, 1),
        ("rays", U32, 1),
        ("non_finite", U32, 1),
        ("refined", U32, 1),
        ("evals", U32, (len(EVAL_SLOTS),)),  # map() evaluations, by what for (EVAL_SLOTS)
    ],
)

CONE_STOP = _layout([("t", F32, 1), ("steps", U32, 1)])

REFINE_LIST_HEADER = _layout([("dispatch", U32, (3,)), ("count", U32, 1)])  # dispatch: x, y, z workgroups
REFINE_LIST_PIXEL = np.dtype(U32)  # y * width + x, in the march pass's image
# what a traced pixel saw, for the fill pass: its colour and how near a surface came, and for the
# seam probe the plane of its hit
TRACED = _layout([("colour", F32, 3), ("near", F32, 1)])
TRACED_PLANE = _layout([("n", F32, 3), ("plane", F32, 1)])
# a ray listed for the next phase of the march, or a hit for the shading pass (phases.py)
RUNNING = _layout([("pixel", U32, 1), ("steps", U32, 1), ("t", F32, 1), ("step", F32, 1), ("safe", F32, 1),
                   ("last_d", F32, 1), ("last_t", F32, 1), ("graze", F32, 1), ("passed", F32, 1)])  # fmt: skip
# a phase's own uniforms: its round and index, the steps it gives, where its records start
PHASE = _layout([("round", U32, 1), ("index", U32, 1), ("steps", U32, 1), ("records", U32, 1), ("lanes", U32, 1)])

BLOOM_WEIGHTS = _layout([("source", F32, 1), ("level", F32, 1)])
BLOOM_TAIL_HEADER = _layout([("levels", U32, 1)])  # then a weight (f32) for each level of the tail
BLOOM_WEIGHTS_SLOT = _padded(BLOOM_WEIGHTS, _round_up(BLOOM_WEIGHTS.itemsize, UNIFORM_OFFSET_ALIGNMENT))
