"""A float64 numpy reference of the seed's map() and a conservative sphere tracer: the oracle the
tests hold the shaders to.

Written from the seed's GLSL (see the project guide), not from the WGSL, and independent of the
package on purpose: the seed's constants (the twist's 0.15 and 0.25, the pulse's 3, the frame sizes
and thicknesses, the hash) are stated here again, not taken from wgpu_lattice.scene.model, so that a
wrong value there shows as a disagreement rather than agreeing with itself. From the package it
takes only what is not the seed's geometry: how the probes run the tracer (the lattice scene's
quality and the hit test of a frame PROBE_HEIGHT pixels tall). Positions are (N, 3) float64 world
coordinates and T is float64 seconds:

    angle = pi sin(0.15 z) + 0.25 T             twist about z; GLSL p.xy *= mat2(c, s, -s, c) is
    x' = x c + y s,  y' = -x s + y c            column-major, so this is the rotation applied
    h  = hash01(floor(x' + y' + z))             per-slab random values from the project's PCG hash
    h2 = pi hash01(floor(-x' - y' - z))         on the integer id taken mod 2^32
    outer: sdBoxFrame(mod(p, 1) - 0.5, clamp(0.35 + 0.03 h (0.6 + 0.4 sin(3 T + h2)), 0.1, 0.46), 0.028)
    inner: sdBoxFrame(turn45(mod(p, 0.5) - 0.25), 0.175, 0.016),  turn45: x' = sq (x + y), y' = sq (y - x)
    map = min(outer, inner)

Since h is in [0, 1) and 0.6 + 0.4 sin(.) in [0.2, 1], the outer frame's size lies in
[0.35, 0.38) (the clamp never acts). Float32 can put a point within rounding of a slab boundary
x' + y' + z = integer in the neighbouring slab, so the tests bound the outer frame over that whole
range there (outer_range) and compare exactly elsewhere.
"""

from __future__ import annotations

import math

import numpy as np

from wgpu_lattice.render.probes import PROBE_HEIGHT
from wgpu_lattice.scene.model import load

PI = math.pi
TWIST_FREQ = 0.15
TWIST_SPIN = 0.25
PULSE_FREQ = 3.0
OUTER_THICKNESS = 0.028
INNER_SIZE = 0.175
INNER_THICKNESS = 0.016
SQ = 0.7071  # the seed's cos(45 deg), as written
FRAME_SIZE_MIN = 0.35  # h = 0
FRAME_SIZE_MAX = 0.35 + 0.03 * 1.0 * 1.0  # h -> 1, sin -> 1 (never reached: h < 1)

# The probes trace the "lattice" scene at its own quality (medium): its far distance, and its hit
# test march.wgsl's hit_eps, max(PRECISION t, HIT_FLOOR), with the epsilon in pixel footprints of
# a frame PROBE_HEIGHT pixels tall.
_PROBED = load("lattice")
MAX_DIST = _PROBED.quality["max_dist"]
PRECISION = _PROBED.tracing(PROBE_HEIGHT)["epsilon_slope"]
HIT_FLOOR = _PROBED.tracing(PROBE_HEIGHT)["epsilon_floor"]
# The reference takes half of march.wgsl's twist-bounded step (which is up to 16% too long, see
# twist_lipschitz), so it is conservative, and it needs many more steps.
REF_MAX_STEPS = 4000
REF_SAFETY = 0.5


# --- the hash -----------------------------------------------------------------------------


def pcg(v) -> np.ndarray:
    """PCG (Jarzynski and Olano, JCGT 2020) in uint32 arithmetic, as common.wgsl's pcg()."""
    v = np.asarray(v, dtype=np.uint32)
    with np.errstate(over="ignore"):
        state = v * np.uint32(747796405) + np.uint32(2891336453)
        word = ((state >> ((state >> np.uint32(28)) + np.uint32(4))) ^ state) * np.uint32(277803737)
    return (word >> np.uint32(22)) ^ word


def pcg_int(v: int) -> int:
    """The same hash on Python integers (masked to 32 bits): an independent check of pcg()."""
    m = 0xFFFFFFFF
    state = (v * 747796405 + 2891336453) & m
    word = (((state >> ((state >> 28) + 4)) ^ state) * 277803737) & m
    return ((word >> 22) ^ word) & m


def cell_u32(cell) -> np.ndarray:
    """An integer cell id (as float64 or int) taken mod 2^32."""
    return np.mod(np.asarray(cell, dtype=np.float64).astype(np.int64), 2**32).astype(np.uint32)


def hash01(cell) -> np.ndarray:
    """A value in [0, 1) for integer cell ids: the top 24 bits of pcg over 2^24."""
    return (pcg(cell_u32(cell)) >> np.uint32(8)).astype(np.float64) / 16777216.0


# --- the distance functions ---------------------------------------------------------------


def sd_box_frame(p: np.ndarray, b, e: float) -> np.ndarray:
    """Inigo Quilez's box frame of half-size b (scalar or (N,)), edges e thick, at (N, 3) p."""
    b = np.asarray(b, dtype=np.float64)
    if b.ndim == 1:
        b = b[:, None]
    p = np.abs(p) - b
    q = np.abs(p + e) - e

    def edge(a, u, v):
        outside = np.sqrt(np.maximum(a, 0) ** 2 + np.maximum(u, 0) ** 2 + np.maximum(v, 0) ** 2)
        return outside + np.minimum(np.maximum(a, np.maximum(u, v)), 0.0)

    px, py, pz = p[:, 0], p[:, 1], p[:, 2]
    qx, qy, qz = q[:, 0], q[:, 1], q[:, 2]
    return np.minimum(np.minimum(edge(px, qy, qz), edge(qx, py, qz)), edge(qx, qy, pz))


def glsl_mod(x: np.ndarray, y: float) -> np.ndarray:
    return x - y * np.floor(x / y)


def _points(p) -> np.ndarray:
    p = np.asarray(p, dtype=np.float64)
    return p[None, :] if p.ndim == 1 else p


def twist_angle(z: np.ndarray, T: float) -> np.ndarray:
    return PI * np.sin(TWIST_FREQ * z) + TWIST_SPIN * T


def twist(p, T: float) -> np.ndarray:
    """The seed's p.xy *= mat2(c, s, -s, c): x' = x c + y s, y' = -x s + y c."""
    p = _points(p)
    a = twist_angle(p[:, 2], T)
    c, s = np.cos(a), np.sin(a)
    x, y = p[:, 0], p[:, 1]
    return np.stack([x * c + y * s, -x * s + y * c, p[:, 2]], axis=1)


def untwist(q, T: float) -> np.ndarray:
    """World points whose twisted coordinates are q (the angle depends on z only, which the twist
    keeps)."""
    q = _points(q)
    a = twist_angle(q[:, 2], T)
    c, s = np.cos(a), np.sin(a)
    x, y = q[:, 0], q[:, 1]
    return np.stack([x * c - y * s, x * s + y * c, q[:, 2]], axis=1)


def slab_sum(p, T: float) -> np.ndarray:
    """x' + y' + z: the slab ids are floor of plus and minus this."""
    q = twist(p, T)
    return q.sum(axis=1)


def frame_size_of(slab, mirror, T: float) -> np.ndarray:
    """The outer frame's half-size for slab ids floor(x' + y' + z) and floor(-x' - y' - z)."""
    h = hash01(slab)
    h2 = PI * hash01(mirror)
    return np.clip(0.35 + 0.03 * h * (0.6 + 0.4 * np.sin(PULSE_FREQ * T + h2)), 0.1, 0.46)


def frame_size(p, T: float) -> np.ndarray:
    """The outer frame's half-size at world points p: it depends on the point's slab."""
    s = slab_sum(p, T)
    return frame_size_of(np.floor(s), np.floor(-s), T)


def outer(p, T: float, size=None) -> np.ndarray:
    """The outer frame alone; at the hashed size, or at a given size (scalar or (N,))."""
    p = _points(p)
    q = twist(p, T)
    if size is None:
        size = frame_size(p, T)
    return sd_box_frame(glsl_mod(q, 1.0) - 0.5, size, OUTER_THICKNESS)


def inner(p, T: float) -> np.ndarray:
    """The inner frame alone: cell 0.5, turned 45 degrees about z. It does not use the hash."""
    q = twist(_points(p), T)
    c2 = glsl_mod(q, 0.5) - 0.25
    p2 = np.stack([SQ * (c2[:, 0] + c2[:, 1]), SQ * (c2[:, 1] - c2[:, 0]), c2[:, 2]], axis=1)
    return sd_box_frame(p2, INNER_SIZE, INNER_THICKNESS)


def lattice(p, T: float) -> np.ndarray:
    """The seed's map(): (N,) float64."""
    return np.minimum(outer(p, T), inner(p, T))


# The outer frame over the sizes the hash allows: sampled on a grid, widened by how much the field
# can change between samples (moving the size by db moves abs(p) - b by db along (1, 1, 1), and the
# box frame is 1-Lipschitz, so by at most sqrt(3) db).
_SIZE_SAMPLES = np.linspace(FRAME_SIZE_MIN, FRAME_SIZE_MAX, 31)
_SIZE_PAD = math.sqrt(3.0) * 0.5 * (_SIZE_SAMPLES[1] - _SIZE_SAMPLES[0])


def outer_range(p, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the outer frame at p over every size in [0.35, 0.38]."""
    p = _points(p)
    d = np.stack([outer(p, T, size) for size in _SIZE_SAMPLES])
    return d.min(axis=0) - _SIZE_PAD, d.max(axis=0) + _SIZE_PAD


def lattice_range(p, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of map() at p over every frame size the hash allows: whichever slab float32 rounding
    puts a point in, the shader's value lies in here."""
    lo, hi = outer_range(p, T)
    d2 = inner(p, T)
    return np.minimum(lo, d2), np.minimum(hi, d2)


def slab_distance(p, T: float) -> np.ndarray:
    """How far x' + y' + z is from the nearest integer (the slab boundaries)."""
    s = slab_sum(p, T)
    return np.abs(s - np.round(s))


# --- the tracer ---------------------------------------------------------------------------


def hit_eps(t: np.ndarray, precision: float = PRECISION, floor: float = HIT_FLOOR) -> np.ndarray:
    return np.maximum(precision * t, floor)


def step_scale(p: np.ndarray, d: np.ndarray) -> np.ndarray:
    """march.wgsl's step_scale: 1 / twist_lipschitz(r + |d|), the largest radius a step of
    length d from p can reach (r is the distance from the z axis)."""
    return 1.0 / twist_lipschitz(np.hypot(p[:, 0], p[:, 1]) + np.abs(d))


def twist_lipschitz(r, margin=0.0) -> np.ndarray:
    """The largest singular value of the twist's Jacobian at radius r (+ margin): in a frame
    turned so that d(angle)/dz * r lies along x it is the shear [[1, k], [0, 1]] on (x, z),
    k = 0.15 pi r, whose largest singular value is (k + sqrt(k^2 + 4)) / 2 (up to 16% more than
    sqrt(1 + k^2))."""
    k = TWIST_FREQ * PI * (np.asarray(r, dtype=np.float64) + margin)
    return 0.5 * (k + np.sqrt(k * k + 4.0))


def local_step_scale(p: np.ndarray, d: np.ndarray) -> np.ndarray:
    """march.wgsl's step_scale as the shader has it: the shear bound with the twist's rate of turn
    at p, A f |cos(f z)|, raised by the most it can grow within |d| of p's z (A f^2 |d|, plus the
    shader's 1e-3 A f for float32's |cos|), and never above A f."""
    k = _local_rate(p, d) * (np.hypot(p[:, 0], p[:, 1]) + np.abs(d))
    return 2.0 / (k + np.sqrt(k * k + 4.0))


def _local_rate(p: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The twist's rate of turn at p, raised by the most it can grow within |d| of p's z (and the
    shader's 1e-3 A f for float32's |cos|), never above A f: march.wgsl twist_reach's rate."""
    top = PI * TWIST_FREQ
    rate = top * np.abs(np.cos(TWIST_FREQ * p[:, 2]))
    return np.minimum(rate + top * (TWIST_FREQ * np.abs(d) + 1e-3), top)


def local_ray_step_scale(p: np.ndarray, d: np.ndarray, v: np.ndarray, moment: np.ndarray) -> np.ndarray:
    """march.wgsl's ray_step_scale: the stretch along the ray's unit direction v only,
    |J v| <= sqrt(1 + 2 |v.z| rate |m| + (|v.z| rate (r + |d|))^2), with local_step_scale's rate
    and m = cross(origin.xy, v.xy), the ray's moment about the z axis."""
    z = np.abs(v[:, 2]) * _local_rate(p, d)
    reach = np.hypot(p[:, 0], p[:, 1]) + np.abs(d)
    return 1.0 / np.sqrt(1.0 + 2.0 * z * np.abs(moment) + (z * reach) ** 2)


def trace(
    origins,
    directions,
    T: float,
    *,
    max_dist: float = MAX_DIST,
    precision: float = PRECISION,
    floor: float = HIT_FLOOR,
    max_steps: int = REF_MAX_STEPS,
    safety: float = REF_SAFETY,
    step=None,
):
    """Conservative float64 sphere tracing: steps of safety * d / stretch, hit when
    d < max(PRECISION t, 1e-4), as march.wgsl. Returns (t, steps): t is inf for a miss (past
    max_dist, or out of steps). `step(p, d)` replaces the step length (to try other bounds)."""
    o = _points(origins)
    d = _points(directions)
    d = d / np.linalg.norm(d, axis=1)[:, None]
    n = len(o)
    t = np.zeros(n)
    steps = np.zeros(n, dtype=np.int64)
    result = np.full(n, np.inf)
    active = np.arange(n)
    for i in range(max_steps):
        if len(active) == 0:
            break
        ta = t[active]
        p = o[active] + d[active] * ta[:, None]
        dist = lattice(p, T)
        steps[active] = i + 1
        hit = dist < hit_eps(ta, precision, floor)
        result[active[hit]] = ta[hit]
        ta = ta + (safety * dist * step_scale(p, dist) if step is None else step(p, dist))
        t[active] = ta
        keep = ~hit & (ta <= max_dist)
        active = active[keep]
    return result, steps


# --- the overstep measurement (shared by tests/render/test_numerics.py and benchmarks/overstep.py) ---


def ray_grid(
    z0: float = 0.0, T: float = 0.0, radii=(2, 3, 4, 5, 6, 7, 8), n_phi: int = 8, zs=(0.3, 1.7), n_dirs: int = 24
) -> tuple[np.ndarray, np.ndarray]:
    """Rays from points off the twist's axis (radius 2..8, where the twist stretches the field by
    up to 4x) in a Fibonacci spread of directions. Origins inside or within 0.01 of the solid
    are left out: a hit at t = 0 there says nothing about oversteps."""
    phi = 2 * PI * np.arange(n_phi) / n_phi
    r, a, z = np.meshgrid(np.asarray(radii, float), phi, np.asarray(zs, float) + z0, indexing="ij")
    origins = np.stack([(r * np.cos(a)).ravel(), (r * np.sin(a)).ravel(), z.ravel()], axis=1)
    k = np.arange(n_dirs) + 0.5
    cz = 1 - 2 * k / n_dirs
    ang = PI * (1 + 5**0.5) * k
    sz = np.sqrt(1 - cz * cz)
    dirs = np.stack([sz * np.cos(ang), sz * np.sin(ang), cz], axis=1)
    o = np.repeat(origins, n_dirs, axis=0)
    d = np.tile(dirs, (len(origins), 1))
    keep = lattice(o, T) > 0.01
    return o[keep], d[keep]


def tracer_report(
    t,
    steps,
    origins,
    directions,
    T: float,
    ref_t,
    *,
    max_steps: int,
    precision: float = PRECISION,
    floor: float = HIT_FLOOR,
) -> dict:
    """How a tracer's hits and misses compare with the field and with the reference tracer.

    bad_hits: share of reported hits where |map| at the hit point exceeds 10 hit epsilons (the
    tracer stepped into the solid, or stopped short of it); false_misses: share of reported misses
    the reference tracer hits (as a share of the misses, and of all rays); out_of_steps: share of
    those false misses that ran out of steps rather than past the far distance; t_mismatch: share
    of rays both hit where the distances differ by more than 1%."""
    t = np.asarray(t, dtype=np.float64)
    hit = np.isfinite(t)
    ref_hit = np.isfinite(ref_t)
    o = _points(origins)
    d = _points(directions)
    d = d / np.linalg.norm(d, axis=1)[:, None]
    p = o[hit] + d[hit] * t[hit, None]
    eps = hit_eps(t[hit], precision, floor)
    bad = np.abs(lattice(p, T)) > 10 * eps
    false_miss = ~hit & ref_hit
    both = hit & ref_hit
    rel = np.abs(t[both] - ref_t[both]) / np.maximum(ref_t[both], 1e-3)
    n_miss = int((~hit).sum())
    return {
        "rays": int(len(t)),
        "hits": int(hit.sum()),
        "bad_hits": float(bad.mean()) if hit.any() else 0.0,
        "false_misses_of_misses": float(false_miss.sum() / n_miss) if n_miss else 0.0,
        "false_misses_of_rays": float(false_miss.mean()),
        "out_of_steps": (float(np.mean(np.asarray(steps)[false_miss] >= max_steps)) if false_miss.any() else 0.0),
        "t_mismatch": float(np.mean(rel > 0.01)) if both.any() else 0.0,
        "hit_agreement": float(np.mean(hit == ref_hit)),
        "mean_steps": float(np.mean(steps)),
    }
