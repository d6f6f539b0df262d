"""Hard cases stay numerically stable: far along z, late in time, awkward rays, bad input.

Everything is held against the float64 reference in harness/seed_reference.py (the seed's map()
and a conservative sphere tracer: half of the twist-bounded step, 4000 steps). The tracer's
answers for the rays below are stored in tests/reference/traces/ (`pytest --regen-reference`
recomputes them), and test_stored_traces_are_the_oracles traces a few of each again.
"""

from __future__ import annotations

import functools
import itertools
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import wgpu_lattice
from harness import hard_cases
from harness import seed_reference as ref
from wgpu_lattice.render.probes import PROBE_HEIGHT
from wgpu_lattice.scene.fields import TWIST_FREQ
from wgpu_lattice.scene.model import DRIFT_Z, from_dict
from wgpu_lattice.scene.quality import PRESETS

MAX_STEPS = PRESETS["medium"]["max_steps"]  # the lattice scene's quality
EXACT = 1e-4  # sdf agreement; issue 5 asks 1e-3, lavapipe measures 2e-6 even at z = 1e7
# (for precise sin and cos: the trig_tolerance fixture, tests/conftest.py, adds Metal's fast math)
FAR = [(1e6, 0.4), (1e7, 0.4), (-1e7, 2.0), (0.0, 1e6 + 0.3), (1e6 + 0.5, 1e6 + 0.3)]
FAR_IDS = [f"z{z:g}-T{t:g}" for z, t in FAR]
AXIS_T = 0.7
OVERSTEP = [(0.0, 0.0), (1e7, 0.3)]
TRACES = Path(__file__).resolve().parents[1] / "reference" / "traces"


def random_rays(seed: int, n: int, z0: float, T: float, r_max: float = 4.0):
    """Rays from points within r_max of the axis around z0, in random directions, from outside
    the solid (at least 0.01 from it)."""
    rng = np.random.default_rng(seed)
    r = r_max * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(0, 2 * np.pi, n)
    o = np.stack([r * np.cos(a), r * np.sin(a), z0 + rng.uniform(-2, 2, n)], axis=1)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    keep = ref.lattice(o, T) > 0.01
    return o[keep], d[keep]


AXES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)


def axis_rays(z0: float, frame: str, T: float):
    """Rays along the six axes (direction components exactly 0) from integer and half-integer
    points around z0, in world coordinates or in the twisted coordinates where the cells are."""
    vals = np.arange(-1.5, 1.51, 0.5)
    grid = np.array(list(itertools.product(vals, vals, vals))) + [0.0, 0.0, z0]
    pts = grid if frame == "world" else ref.untwist(grid, T)
    return np.repeat(pts, len(AXES), axis=0), np.tile(AXES, (len(pts), 1))


# The rays whose reference traces tests/reference/traces/ stores, by file name: (rays(), T).
TRACED = {
    **{f"far-z{z0:g}-T{T:g}": (functools.partial(random_rays, 11, 800, z0, T), T) for z0, T in FAR},
    **{
        f"axis-{frame}-z{z0:g}": (functools.partial(axis_rays, z0, frame, AXIS_T), AXIS_T)
        for z0 in (0.0, 1e6)
        for frame in ("world", "twisted")
    },
    **{f"grid-z{z0:g}-T{T:g}": (functools.partial(ref.ray_grid, z0, T), T) for z0, T in OVERSTEP},
}


TRACER_SETTINGS = ("MAX_DIST", "PRECISION", "HIT_FLOOR", "REF_MAX_STEPS", "REF_SAFETY")  # recorded with each trace


def stored_trace(name: str, regen: bool = False):
    """The rays TRACED names and the reference tracer's hit distances for them (inf for a miss),
    as stored in tests/reference/traces/NAME.npz (float32, with the scene time and the tracer's
    TRACER_SETTINGS); with regen, traced again and stored."""
    rays, T = TRACED[name]
    o, d = rays()
    path = TRACES / f"{name}.npz"
    settings = np.array([getattr(ref, k) for k in TRACER_SETTINGS], dtype=np.float64)
    if regen:
        t = ref.trace(o, d, T)[0].astype(np.float32)
        TRACES.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, t=t, T=T, settings=settings)
    else:
        assert path.exists(), f"no stored trace {path}: run pytest --regen-reference"
        with np.load(path) as stored:
            t, stored_T, stored_settings = stored["t"], float(stored["T"]), stored["settings"]
        assert stored_T == T and len(t) == len(o), (
            f"{path} holds {len(t)} rays at T = {stored_T:g}, the test traces {len(o)} at T = {T:g}: "
            "run pytest --regen-reference"
        )
        assert np.array_equal(stored_settings, settings), (
            f"{path} was traced with {dict(zip(TRACER_SETTINGS, stored_settings.tolist(), strict=True))}, "
            f"the reference tracer has {dict(zip(TRACER_SETTINGS, settings.tolist(), strict=True))}: "
            "run pytest --regen-reference"
        )
    return o, d, T, t.astype(np.float64)


def check_trace_sane(r, origins, directions, T):
    """No NaN; t is >= 0 for a hit and inf for a miss; steps in 1..MAX_STEPS; no hit is reported
    in the open (the reference map at every hit point is below 10 hit epsilons). Returns the share
    of hits on the surface (|map| within 10 epsilons); the rest stepped into the solid, where the
    seed's field jumps at a slab boundary (see test_safe_step_bounds_the_twist for the other
    cause)."""
    t = r.t.astype(np.float64)
    assert not np.any(np.isnan(t))
    assert np.array_equal(r.hit, np.isfinite(t))
    assert np.all(t[r.hit] >= 0.0)
    assert np.all(np.isinf(t[~r.hit]))
    assert np.all((r.steps >= 1) & (r.steps <= MAX_STEPS))
    h = r.hit
    p = origins[h] + directions[h] * t[h, None]
    m = ref.lattice(p, T)
    eps = ref.hit_eps(t[h])
    assert np.all(m < 10 * eps), f"hits in the open at t = {t[h][m >= 10 * eps]}"
    return float(np.mean(np.abs(m) <= 10 * eps)) if h.any() else 1.0


# --- far along z and late in time ---------------------------------------------------------


@pytest.mark.parametrize("z0, T", FAR, ids=FAR_IDS)
def test_sdf_far_matches_reference(z0, T, trig_tolerance):
    p = np.random.default_rng(7).uniform(-2.0, 2.0, (3000, 3))
    p[:, 2] += z0
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    want = ref.lattice(p, T)
    shift = trig_tolerance(np.hypot(p[:, 0], p[:, 1]))  # the adapter's sin and cos (conftest.py)
    clear = ref.slab_distance(p, T) > 1e-4 + np.sqrt(2.0) * shift
    err = (np.abs(got - want) - shift)[clear]
    assert err.max() < EXACT, f"max |gpu - reference| beyond the adapter's trigonometry = {err.max():.3g}"
    lo, hi = ref.lattice_range(p, T)
    assert np.all(got >= lo - EXACT - shift) and np.all(got <= hi + EXACT + shift)


@pytest.mark.parametrize("name", [f"far-{k}" for k in FAR_IDS])
def test_march_far_matches_reference_tracer(name, regen):
    o, d, T, ref_t = stored_trace(name, regen)
    r = wgpu_lattice.march(o, d, T)
    check_trace_sane(r, o, d, T)
    ref_hit = np.isfinite(ref_t)
    # Misses the reference hits are rays that ran out of MAX_STEPS (measured: 0.5-0.8%).
    assert np.mean(r.hit == ref_hit) > 0.97
    both = r.hit & ref_hit
    rel = np.abs(r.t[both] - ref_t[both]) / ref_t[both]
    assert both.sum() > 0.9 * len(o)
    assert np.mean(rel <= 0.01) > 0.99  # measured: all but 0-0.4%
    assert np.median(rel) < 1e-3


# --- hard rays ----------------------------------------------------------------------------


@pytest.mark.parametrize("z0", (0.0, 1e6))
@pytest.mark.parametrize("frame", ("world", "twisted"))
def test_axis_aligned_rays_from_cell_boundaries(z0, frame, regen):
    """Directions with components exactly 0, from integer and half-integer points (in world
    coordinates, and in the twisted coordinates where the cells are): axis_rays."""
    o, d, T, ref_t = stored_trace(f"axis-{frame}-z{z0:g}", regen)
    r = wgpu_lattice.march(o, d, T)
    m0 = ref.lattice(o, T)
    inside, outside = m0 < -1e-4, m0 > 1e-4
    assert np.all(r.t[inside] == 0.0)
    on_surface = check_trace_sane(
        wgpu_lattice.MarchResult(t=r.t[outside], steps=r.steps[outside], hit=r.hit[outside]), o[outside], d[outside], T
    )
    assert on_surface > 0.99
    assert r.hit.mean() > 0.3
    disagree = r.hit != np.isfinite(ref_t)
    # Every disagreement is a ray along a face that ran out of MAX_STEPS where the reference
    # (4000 steps) hits; measured 0.3-3.5% of these rays at the medium epsilon of 0.1 px.
    assert np.all(~r.hit[disagree] & (r.steps[disagree] == MAX_STEPS))
    assert np.mean(disagree) < 0.05


def grazing_rays(seed: int, z0: float, T: float, deltas):
    """Rays skimming the outer face of an outer-frame edge at height delta, along the edge.

    In twisted coordinates of a cell the edge along x' at (y', z') = (size, size) has its outer
    face at y' = size; the origin sits at y' = size + delta, z' mid-thickness, and the ray runs
    along +-x'. A ray with no z component keeps its twist angle, so it stays parallel to the face.
    """
    rng = np.random.default_rng(seed)
    n = 4 * len(deltas) * 25
    e = ref.OUTER_THICKNESS
    cells = rng.integers(-3, 3, (n, 3)).astype(float)
    cells[:, 2] += math.floor(z0)
    delta = np.repeat(np.asarray(deltas, float), n // len(deltas))
    x0 = rng.uniform(-0.3, 0.3, n)

    def at(size):
        return ref.untwist(cells + np.stack([0.5 + x0, 0.5 + size + delta, 0.5 + size - e], 1), T)

    size = ref.frame_size(at(np.full(n, 0.365)), T)
    o = at(size)
    keep = ref.frame_size(o, T) == size  # the origin's own slab has that size
    a = ref.twist_angle(o[:, 2], T)
    sign = rng.choice([-1.0, 1.0], n)
    d = np.stack([sign * np.cos(a), sign * np.sin(a), np.zeros(n)], axis=1)
    return o[keep], d[keep], delta[keep]


@pytest.mark.parametrize("z0, T", [(0.0, 0.7), (1e7, 0.2), (0.0, 1e6)])
def test_grazing_rays_along_frame_faces(z0, T):
    o, d, delta = grazing_rays(3, z0, T, (5e-5, 2e-4, 2e-3, 1e-2))
    assert np.allclose(ref.outer(o, T), delta, atol=1e-9)
    r = wgpu_lattice.march(o, d, T)
    check_trace_sane(r, o, d, T)
    # within the hit epsilon of the face: a hit at once
    assert np.all(r.t[delta < 1e-4] == 0.0)
    # Farther out, no ray stops on the face it skims: at every hit the field is below half the
    # height it skims at. (Where a slab boundary crosses the edge the frame can grow by up to 0.03,
    # and the ray runs into the bigger frame: those hits are fine, and inside.)
    high = (delta >= 2e-3) & r.hit
    assert high.sum() >= 5
    t = r.t[high].astype(np.float64)
    m = ref.lattice(o[high] + d[high] * t[:, None], T)
    stopped = m >= 0.5 * delta[high]
    assert not stopped.any(), f"stopped on the skimmed face at t = {t[stopped]}"


@pytest.mark.parametrize("z0, T", [(0.0, 0.3), (1e6, 5.0), (-1e7, 1e6)])
def test_origins_inside_the_solid_hit_at_zero(z0, T):
    """Origins in the core of an outer-frame edge along z': at twisted local (+-0.337, +-0.337,
    |z'| < 0.3) from the cell centre the edge is solid at every size the hash allows (0.35..0.38,
    0.028 thick)."""
    rng = np.random.default_rng(4)
    n = 300
    cells = rng.integers(-3, 3, (n, 3)).astype(float)
    cells[:, 2] += math.floor(z0)
    corner = rng.choice([-1.0, 1.0], (n, 2)) * 0.337
    q = cells + np.stack([0.5 + corner[:, 0], 0.5 + corner[:, 1], rng.uniform(0.2, 0.8, n)], 1)
    o = ref.untwist(q, T)
    assert np.all(ref.lattice_range(o, T)[1] < -0.005)
    d = rng.normal(size=(n, 3))
    r = wgpu_lattice.march(o, d, T)
    assert np.all(r.hit) and np.all(r.t == 0.0) and np.all(r.steps == 1)
    assert np.all(wgpu_lattice.sdf(o, T) < 0)


# --- bad input ----------------------------------------------------------------------------

ORIGIN = np.array([[0.1, 0.2, 0.3]])


def test_zero_length_direction_is_an_error():
    with pytest.raises(ValueError, match="1 zero-length row"):
        wgpu_lattice.march(np.repeat(ORIGIN, 2, axis=0), [[0.0, 1.0, 0.0], [-0.0, 0.0, 0.0]])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_an_error(bad):
    with pytest.raises(ValueError, match="directions holds NaN or infinite"):
        wgpu_lattice.march(ORIGIN, [[1.0, bad, 0.0]])
    with pytest.raises(ValueError, match="origins holds NaN or infinite"):
        wgpu_lattice.march([[0.0, 0.0, bad]], [[1.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="points holds NaN or infinite"):
        wgpu_lattice.sdf([[0.0, 0.0, 0.0], [bad, 0.0, 0.0]])


# --- oversteps under the twist ------------------------------------------------------------


@pytest.mark.parametrize("name", [f"grid-z{z0:g}-T{T:g}" for z0, T in OVERSTEP])
def test_safe_step_does_not_overstep(name, regen):
    """Off the axis (r = 2..8) the twist stretches the field up to 4x. With safe_step (the
    default) hits stay on the surface; without it a fifth of them land inside the solid.

    Measured on lavapipe: safe 0.1-0.4% bad hits (all near a slab boundary, where the seed's field
    jumps: the reference tracer lands there too), unsafe 20%. The safe tracer's cost is steps:
    0.5-1.5% of rays run out of the 200 and report a miss the reference hits; none of its misses
    skipped a surface."""
    o, d, T, ref_t = stored_trace(name, regen)  # ref.ray_grid
    safe = wgpu_lattice.march(o, d, T)
    unsafe = wgpu_lattice.march(o, d, T, scene=from_dict({"quality": {"safe_step": False}}, "unsafe"))
    rs = ref.tracer_report(safe.t, safe.steps, o, d, T, ref_t, max_steps=MAX_STEPS)
    ru = ref.tracer_report(unsafe.t, unsafe.steps, o, d, T, ref_t, max_steps=MAX_STEPS)
    assert rs["bad_hits"] < 0.01
    assert ru["bad_hits"] > 0.05 and ru["bad_hits"] > 5 * rs["bad_hits"]
    assert rs["t_mismatch"] < 0.01 and ru["t_mismatch"] > 10 * max(rs["t_mismatch"], 1e-3)
    assert rs["false_misses_of_rays"] < 0.03
    assert rs["out_of_steps"] == 1.0 or rs["false_misses_of_rays"] == 0.0
    assert rs["mean_steps"] > ru["mean_steps"]


def test_near_hits_stop_at_the_epsilon_of_epsilon_near():
    """Nearer the camera than epsilon_near the hit epsilon is that of epsilon_near: those hits stop
    within it of the surface (and no farther) in fewer steps; beyond it the tracer is unchanged."""
    scene = from_dict({}, "near")
    floor = scene.tracing(PROBE_HEIGHT)["epsilon_floor"]
    slope = scene.tracing(PROBE_HEIGHT)["epsilon_slope"]
    near = scene.quality["epsilon_near"]
    assert near > 0 and floor == pytest.approx(slope * near)
    rng = np.random.default_rng(21)  # camera rays: from the axis, within 30 degrees of +z
    n = 4000
    o = np.column_stack([np.zeros((n, 2)), rng.uniform(0.0, 1.0, n)])
    d = np.column_stack([rng.uniform(-0.5, 0.5, (n, 2)), np.ones(n)])
    keep = ref.lattice(o, 0.7) > 0.01
    o, d = o[keep], d[keep] / np.linalg.norm(d[keep], axis=1)[:, None]
    tight = wgpu_lattice.march(o, d, 0.7, scene=from_dict({"quality": {"epsilon_near": 0.0}}, "tight"))
    loose = wgpu_lattice.march(o, d, 0.7, scene=scene)
    both = tight.hit & loose.hit
    close = both & (tight.t < 0.8 * near)
    far = both & (tight.t > 1.2 * near)
    assert close.sum() > 300 and far.sum() > 100
    at = {name: ref.lattice(o[close] + d[close] * r.t[close, None].astype(np.float64), 0.7)
          for name, r in (("loose", loose), ("tight", tight))}  # fmt: skip
    assert np.all(at["loose"] < 1.05 * floor)  # stops within the epsilon of epsilon_near
    # and nearer it than the tight epsilon lets a ray stop (measured: medians 0.59 and 0.32 of it)
    assert np.median(at["loose"]) > 1.5 * np.median(at["tight"])
    assert loose.steps[close].mean() < 0.97 * tight.steps[close].mean()  # measured 0.947
    same = np.isclose(loose.t[far], tight.t[far], rtol=1e-3)
    assert same.mean() > 0.97  # measured 0.986


@pytest.mark.parametrize("relax", [1.25, 1.9])
def test_over_relaxed_steps_hit_what_plain_ones_do(relax, regen):
    """Steps of relax times the safe radius, taken back where the spheres do not overlap, hit the
    surfaces the reference tracer hits, at the same distances, as plain steps do; at medium's 1.25
    in a tenth fewer steps. Measured on lavapipe at grid-z0-T0: 0.5% and 0.6% bad hits (plain
    0.6%), 23.8 steps a ray against 26.5. Without the overlap test 16% and 41% of the hits land
    inside the solid."""
    o, d, T, ref_t = stored_trace("grid-z0-T0", regen)
    plain = wgpu_lattice.march(o, d, T, scene=from_dict({"quality": {"relax": 1.0}}, "plain"))
    relaxed = wgpu_lattice.march(o, d, T, scene=from_dict({"quality": {"relax": relax}}, "relaxed"))
    rp = ref.tracer_report(plain.t, plain.steps, o, d, T, ref_t, max_steps=MAX_STEPS)
    rr = ref.tracer_report(relaxed.t, relaxed.steps, o, d, T, ref_t, max_steps=MAX_STEPS)
    assert rr["bad_hits"] < 0.01 and rr["t_mismatch"] < 0.01, rr
    assert rr["hit_agreement"] >= min(rp["hit_agreement"], 0.995), (rr, rp)
    if relax == 1.25:
        assert relaxed.steps.mean() < 0.95 * plain.steps.mean()


def test_stored_traces_are_the_oracles():
    """Six hits and two misses (where there are any) of each stored trace, traced again by the
    reference tracer, give the stored distances: a change to the tracer, to the rays or to a file
    cannot pass unnoticed. One trace per scene time (a miss costs the tracer's 4000 steps)."""
    by_time = {}
    for name in TRACED:
        o, d, T, stored = stored_trace(name)
        hits, misses = np.flatnonzero(np.isfinite(stored)), np.flatnonzero(~np.isfinite(stored))
        pick = np.concatenate(
            [hits[np.linspace(0, len(hits) - 1, 6).astype(int)], misses[:: len(misses) // 2 or 1][:2]]
        )
        by_time.setdefault(T, []).append((name, o[pick], d[pick], stored[pick]))
    for T, cases in by_time.items():
        t, _ = ref.trace(np.concatenate([c[1] for c in cases]), np.concatenate([c[2] for c in cases]), T)
        start = 0
        for name, _, _, want in cases:
            got, start = t[start : start + len(want)], start + len(want)
            np.testing.assert_allclose(got, want, rtol=1e-6, err_msg=f"{name}: run pytest --regen-reference")


def test_twist_lipschitz_constant():
    """The twist's largest stretch at radius r is (k + sqrt(k^2 + 4)) / 2, k = 0.15 pi r (a shear
    [[1, k], [0, 1]] on the tangent and z), a little more than sqrt(1 + k^2):
    up to 16% more, at k near 0.7 (r near 1.5)."""
    rng = np.random.default_rng(9)
    p = rng.uniform(-4, 4, (2000, 3))
    p[:, 2] = rng.choice([0.0, 2 * np.pi / ref.TWIST_FREQ], 2000) + rng.uniform(-0.5, 0.5, 2000)  # cos(0.15 z) near 1
    h = 1e-6
    jac = np.stack([(ref.twist(p + h * e, 0.3) - ref.twist(p - h * e, 0.3)) / (2 * h) for e in np.eye(3)], axis=2)
    sigma = np.linalg.norm(jac, ord=2, axis=(1, 2))
    r = np.hypot(p[:, 0], p[:, 1])
    bound = ref.twist_lipschitz(r)
    assert np.all(sigma <= bound * (1 + 1e-6))
    assert np.max(sigma / bound) > 0.99  # and it is reached
    k = ref.TWIST_FREQ * np.pi * r
    assert np.max(sigma / np.sqrt(1 + k * k)) > 1.15


def test_local_step_bound_covers_the_ball_it_steps_in():
    """The shader bounds the stretch with the twist's rate of turn where the step starts, raised by
    the most it can grow over the step: every point within d of p (where a step of d may go)
    stretches by no more than 1 / step_scale. Float64 Jacobians at random points of such balls;
    the bound is also tight (within 10% of the worst point) and, where cos(0.15 z) is small,
    allows steps up to twice as long as the global bound."""
    rng = np.random.default_rng(11)
    n = 20000
    p = np.column_stack([rng.uniform(-6, 6, (n, 2)), rng.uniform(-30, 30, n)])
    d = rng.uniform(0.0, 1.0, n)
    u = rng.normal(size=(n, 3))
    q = p + u / np.linalg.norm(u, axis=1)[:, None] * (d * rng.uniform(0, 1, n) ** (1 / 3))[:, None]
    h = 1e-6
    jac = np.stack([(ref.twist(q + h * e, 0.3) - ref.twist(q - h * e, 0.3)) / (2 * h) for e in np.eye(3)], axis=2)
    sigma = np.linalg.norm(jac, ord=2, axis=(1, 2))
    bound = 1.0 / ref.local_step_scale(p, d)
    assert np.all(sigma <= bound * (1 + 1e-6))
    assert np.max(sigma / bound) > 0.9
    gain = ref.local_step_scale(p, d) / ref.step_scale(p, d)
    assert np.all(gain >= 1.0 - 1e-12) and np.max(gain) > 2.0


def test_the_step_along_a_ray_bounds_the_twist_along_it():
    """Sphere tracing needs only how fast the field changes along its ray: within a step of d from
    p, |J v| stays under 1 / ray_step_scale for the ray's direction v (float64 Jacobians at random
    points of the step's segment, rays from random origins). From the camera on the axis (a ray's
    moment 0) the steps are up to 1.6 times as long as the bound in every direction allows."""
    rng = np.random.default_rng(12)
    n = 20000
    o = np.column_stack([rng.uniform(-4, 4, (n, 2)), rng.uniform(-30, 30, n)])
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1)[:, None]
    p = o + v * rng.uniform(0, 6, n)[:, None]
    d = rng.uniform(0.0, 1.0, n)
    moment = o[:, 0] * v[:, 1] - o[:, 1] * v[:, 0]
    scale = ref.local_ray_step_scale(p, d, v, moment)
    q = p + v * (d * scale * rng.uniform(0, 1, n))[:, None]  # where a step of d * scale goes
    h = 1e-6
    jac = np.stack([(ref.twist(q + h * e, 0.3) - ref.twist(q - h * e, 0.3)) / (2 * h) for e in np.eye(3)], axis=2)
    stretch = np.linalg.norm(np.einsum("nij,nj->ni", jac, v), axis=1)
    assert np.all(stretch * scale <= 1 + 1e-6)
    assert np.max(stretch * scale) > 0.9
    assert np.all(scale >= ref.local_step_scale(p, d) * (1 - 1e-9))  # never shorter than in every direction
    axis = ref.local_ray_step_scale(p, d, v, np.zeros(n)) / ref.local_step_scale(p, d)
    assert np.max(axis) > 1.5


def test_safe_step_bounds_the_twist():
    """Away from slab boundaries the field is continuous, so a tracer whose steps are bounded by
    the twist's stretch never lands inside the solid there. Bad hits whose last 0.2 of ray stays
    in one slab are the step bound's fault alone (a float64 tracer with the shear bound has none
    in 1e5 such rays; with sqrt(1 + k^2) it has 30, as the shader does)."""
    clean_bad = hits = 0
    for seed, (z0, T) in enumerate([(0.0, 0.4), (0.0, 3.0), (5.0, 7.0), (1e6, 2.0)]):
        o, d = random_rays(seed, 20000, z0, T, r_max=3.0)
        r = wgpu_lattice.march(o, d, T)
        h = r.hit
        t = r.t[h].astype(np.float64)
        o, d = o[h], d[h]
        m = ref.lattice(o + d * t[:, None], T)
        bad = np.abs(m) > 10 * ref.hit_eps(t)
        slabs = np.stack(
            [np.floor(ref.slab_sum(o + d * np.maximum(t - u, 0)[:, None], T)) for u in np.linspace(0, 0.2, 21)]
        )
        one_slab = np.all(slabs == slabs[0], axis=0)
        clean_bad += int(np.sum(bad & one_slab))
        hits += int(h.sum())
    assert hits > 70000
    assert clean_bad == 0, f"{clean_bad} of {hits} hits stepped into the solid away from any slab boundary"


# --- rendered frames far away and late ----------------------------------------------------


@pytest.fixture(scope="module")
def near():
    r = hard_cases.renderer(z=0.0)
    return r, [hard_cases.frame(r, t) for t in hard_cases.TIMES]


@pytest.mark.parametrize("base", (1e6, 1e7))
def test_frames_far_along_z_match_near_ones(near, base):
    """Same phases, other cells: mean steps and luminance within 10% (measured within 3%), and the
    same view but for the hashed frame sizes: mean absolute pixel difference below 8 (measured
    1.3-4; moving the camera by 1/16 of a cell gives 25)."""
    r_near, near_frames = near
    far = hard_cases.renderer(z=hard_cases.same_phase_z(base))
    for t, (img_n, st_n) in zip(hard_cases.TIMES, near_frames, strict=True):
        img_f, st_f = hard_cases.frame(far, t)
        assert st_f.mean == pytest.approx(st_n.mean, rel=0.10)
        assert hard_cases.luminance(img_f) == pytest.approx(hard_cases.luminance(img_n), rel=0.10)
        assert np.abs(img_f.astype(int) - img_n).mean() < 8.0


def test_frames_late_in_time_match_early_ones(near):
    """After 1.1e6 s of flight (camera at z = 1.1e6, T = 1.1e6): within 10% (measured 1%), and
    the same view in other cells (pixel difference measured 1.4-2.5)."""
    late = hard_cases.LATE  # whole cells of flight, and the z phases by whole turns
    assert abs(late - round(late)) < 1e-4
    assert abs(hard_cases.wrap(TWIST_FREQ * late)) < 1e-4 and abs(hard_cases.wrap(DRIFT_Z * late)) < 1e-4
    r_near, near_frames = near
    for t, (img_n, st_n) in zip(hard_cases.TIMES, near_frames, strict=True):
        img_f, st_f = hard_cases.frame(r_near, hard_cases.LATE + t)
        assert st_f.mean == pytest.approx(st_n.mean, rel=0.10)
        assert hard_cases.luminance(img_f) == pytest.approx(hard_cases.luminance(img_n), rel=0.10)
        assert np.abs(img_f.astype(int) - img_n).mean() < 8.0


def test_late_time_alone_changes_nothing():
    """Camera held at z = 2 while T = 1e6: the time phases are reduced in float64, so the frame
    is the early frame (a float32 T would quantise the twist, pulse and drift to 0.06 s steps)."""
    late = 40 * math.pi * 7958
    early, held = hard_cases.renderer(z=0.0), hard_cases.renderer(z=-late)
    for t in (2.0, 2.3):
        img_e, st_e = hard_cases.frame(early, t)
        img_l, st_l = hard_cases.frame(held, late + t)
        assert np.abs(img_e.astype(int) - img_l).mean() < 0.5
        assert st_l.mean == pytest.approx(st_e.mean, rel=0.01)


def test_frames_advance_as_much_late_as_early(near):
    """Two frames 1/60 s apart differ as much at T = 1.1e6 as at T = 10 (within 2x)."""
    r = near[0]

    def change(t):
        a, _ = hard_cases.frame(r, t)
        b, _ = hard_cases.frame(r, t + 1 / 60)
        return np.abs(a.astype(int) - b).mean()

    early, late = change(10.0), change(hard_cases.LATE + 10.0)
    assert early > 0.2
    assert 0.5 < late / early < 2.0


def test_an_unsound_hard_case_frame_is_refused():
    """hard_cases.frame, which the frames above go through, says what is wrong with a frame."""

    class Stub:  # a renderer that hands back this image and these step statistics
        def __init__(self, img, **steps):
            self.img = img
            self.st = SimpleNamespace(**{"non_finite": 0, "mean": 20.0, "max": 60, **steps})

        def render(self, time):
            pass

        def read(self):
            return self.img

        def stats(self):
            return self.st

    fine = np.full((4, 4, 4), 9, np.uint8)
    assert hard_cases.frame(Stub(fine), 1.0)[0] is fine
    black = fine.copy()
    black[1, 2, :3] = 0
    with pytest.raises(hard_cases.UnsoundFrame, match="T = 2.5: 1 black pixels"):
        hard_cases.frame(Stub(black), 2.5)
    with pytest.raises(hard_cases.UnsoundFrame, match="counted 3 NaN or infinite colours"):
        hard_cases.frame(Stub(fine, non_finite=3), 0.0)
    with pytest.raises(hard_cases.UnsoundFrame, match=f"steps out of 1..{hard_cases.MAX_STEPS}"):
        hard_cases.frame(Stub(fine, max=hard_cases.MAX_STEPS + 1), 0.0)


def test_huge_and_tiny_directions_normalise():
    """A direction is only a direction: (1e200, 0, 0) and (1e-300, 0, 0) trace as (1, 0, 0)."""
    o = np.array([[0.3, 0.2, 0.1]] * 3)
    d = np.array([[1e200, 0.0, 0.0], [1e-300, 0.0, 0.0], [1.0, 0.0, 0.0]])
    r = wgpu_lattice.march(o, d)
    assert r.hit.all()
    assert r.t[0] == r.t[2] and r.t[1] == r.t[2]


def test_sharp_specular_stays_finite_through_the_post_pass():
    """A GGX peak at roughness 0.05, squared by the bright pass, passes the half floats' range;
    the passes clamp, so nothing turns into infinity and then NaN (black pixels: the scene has
    none otherwise). Without post.wgsl's clamp these frames have 169 black pixels on lavapipe."""
    r = wgpu_lattice.Renderer(from_dict({"effects": {"roughness": 0.05}}, "sharp"), (320, 180))
    for t in (0.0, 1.0, 2.0, 3.0):
        r.render(t)
        img = r.read()
        assert r.stats().non_finite == 0
        assert not np.any(img[..., :3].max(axis=-1) == 0), f"black (NaN) pixels at T = {t}"
