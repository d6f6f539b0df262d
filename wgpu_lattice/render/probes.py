"""Probes: the scene's own WGSL map() and tracer, run on the GPU at points the caller gives.

    d = wgpu_lattice.sdf(points, time=0.0)                  # (N,) float32
    r = wgpu_lattice.march(origins, directions, time=0.0)   # r.t, r.steps, r.hit

Positions are float64 world coordinates. Each is split here, in float64, into an integer z cell
and a small offset from it (as the camera is, see camera.py), so probes far along z are as precise
as probes near the origin. x and y are not reduced (the twist turns about the z axis, and the
camera stays on it): there float32 spacing applies, about 1e-4 at |x| = 1e3. So positions must lie
within |x|, |y| <= 1e4 and |z| <= 1e12 (limits.py), and times within the renderer's bounds: outside
them the probes raise a ValueError rather than answer for some other point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import wgpu

from ..scene import camera
from ..scene.limits import PROBE_XY_LIMIT, PROBE_Z_LIMIT, check_time
from ..scene.model import Scene, load
from . import constants, gpu, shaders, uniforms
from .layouts import PROBE, PROBE_RESULT

PROBE_GROUP = 64  # probe.wgsl's GROUP: workgroups of 64 probes
PROBE_HEIGHT = 360  # rays are traced with the hit epsilon of a frame this many pixels tall
CHUNK = 1 << 20  # probes per dispatch: well inside the workgroup-count and binding-size limits


@dataclass(frozen=True)
class MarchResult:
    t: np.ndarray  # float32 hit distance, inf where the ray missed
    steps: np.ndarray  # uint32 steps taken
    hit: np.ndarray  # bool


POSITION_BOUNDS = np.array([PROBE_XY_LIMIT, PROBE_XY_LIMIT, PROBE_Z_LIMIT])


def _as_points(name: str, a, n: int | None = None, bounds: np.ndarray | None = None) -> np.ndarray:
    """(N, 3) float64 rows, finite, and within `bounds` per axis where given (positions: see the
    module docstring); else a ValueError naming `name` and the first row that is not."""
    try:
        arr = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (N, 3) numbers, got {type(a).__name__} holding others") from None
    if arr.ndim == 1 and arr.shape[0] == 3:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {np.shape(a)}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name} has {arr.shape[0]} rows, expected {n}")
    # one pass: within finite bounds implies finite (NaN compares false)
    inside = np.isfinite(arr) if bounds is None else np.abs(arr) <= bounds
    if inside.all():
        return arr
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} holds NaN or infinite values")
    row, axis = np.argwhere(~inside)[0]
    raise ValueError(
        f"{name}[{row}] has {'xyz'[axis]} = {arr[row, axis]:g}, beyond what the probes can represent: "
        f"|x| and |y| up to {PROBE_XY_LIMIT:g} (float32 on the GPU), |z| up to {PROBE_Z_LIMIT:g}"
    )


def _pack(points: np.ndarray, directions: np.ndarray | None) -> np.ndarray:
    """The Probe structs of probe.wgsl (layouts.PROBE): each point split into its integer z cell
    and the offset from it, with the twist's phase at that cell."""
    z_cell = np.floor(points[:, 2])
    out = np.zeros(len(points), dtype=PROBE)
    out["local"] = np.column_stack([points[:, 0], points[:, 1], points[:, 2] - z_cell])
    out["z_phase"] = camera.z_phase(z_cell)
    if directions is not None:
        out["dir"] = directions
    out["z_cell"] = (z_cell.astype(np.int64) % 2**32).astype(np.uint32)
    return out


def _probe_constants(scene: Scene, entry: str) -> dict:
    values = {**constants.field(scene), "GROUP": PROBE_GROUP}
    if entry == "march_main":
        values.update(constants.tracer(scene))
    return values


def _run(scene: Scene, entry: str, probes: np.ndarray, time: float) -> np.ndarray:
    chunks = [_run_chunk(scene, entry, probes[i : i + CHUNK], time) for i in range(0, len(probes), CHUNK)]
    return np.concatenate(chunks)


def _run_chunk(scene: Scene, entry: str, probes: np.ndarray, time: float) -> np.ndarray:
    device = gpu.device()
    n = probes.shape[0]
    frame = device.create_buffer_with_data(
        data=uniforms.probe_uniforms(scene, time, PROBE_HEIGHT), usage=wgpu.BufferUsage.UNIFORM
    )
    inputs = device.create_buffer_with_data(data=probes, usage=wgpu.BufferUsage.STORAGE)
    results = device.create_buffer(
        size=PROBE_RESULT.itemsize * n, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC
    )
    module = shaders.of_scene("probe", scene)
    pipeline = shaders.compute_pipeline(module, _probe_constants(scene, entry), entry=entry)
    bind = device.create_bind_group(
        layout=pipeline.get_bind_group_layout(0),
        entries=[
            {"binding": 0, "resource": {"buffer": frame}},
            {"binding": 1, "resource": {"buffer": inputs}},
            {"binding": 2, "resource": {"buffer": results}},
        ],
    )
    encoder = device.create_command_encoder()
    cpass = encoder.begin_compute_pass()
    cpass.set_pipeline(pipeline)
    cpass.set_bind_group(0, bind)
    cpass.dispatch_workgroups((n + PROBE_GROUP - 1) // PROBE_GROUP, 1, 1)
    cpass.end()
    device.queue.submit([encoder.finish()])
    return np.frombuffer(device.queue.read_buffer(results), dtype=PROBE_RESULT).copy()


def sdf(points, time: float = 0.0, scene: Scene | str = "lattice") -> np.ndarray:
    """The scene's distance field at (N, 3) float64 world positions: (N,) float32."""
    time = check_time(time)
    pts = _as_points("points", points, bounds=POSITION_BOUNDS)
    if len(pts) == 0:
        return np.zeros(0, dtype=np.float32)
    return _run(load(scene), "sdf_main", _pack(pts, None), time)["value"]


def march(origins, directions, time: float = 0.0, scene: Scene | str = "lattice") -> MarchResult:
    """Trace rays with the scene's tracer and quality. Directions are normalised here; a
    zero-length or non-finite direction is a ValueError."""
    time = check_time(time)
    o = _as_points("origins", origins, bounds=POSITION_BOUNDS)
    d = _as_points("directions", directions, len(o))
    # scale each row by its largest component first, so huge or tiny directions normalise too
    biggest = np.max(np.abs(d), axis=1)
    if np.any(biggest == 0.0):
        raise ValueError(f"directions has {int(np.sum(biggest == 0.0))} zero-length rows")
    d = d / biggest[:, None]
    d = d / np.linalg.norm(d, axis=1)[:, None]
    if len(o) == 0:
        empty = np.zeros(0, dtype=np.float32)
        return MarchResult(t=empty, steps=empty.astype(np.uint32), hit=empty.astype(bool))
    out = _run(load(scene), "march_main", _pack(o, d), time)
    hit = out["value"] >= 0.0
    t = np.where(hit, out["value"], np.inf).astype(np.float32)
    return MarchResult(t=t, steps=out["steps"].astype(np.uint32), hit=hit)
