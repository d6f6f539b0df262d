"""The example field files' fields (examples/*.wgsl) in float64 numpy, a float64 sphere tracer of
any of them, and a sampler of a field's steepest slope: what the GPU's fields and renders of the
examples are checked against, and how their declared Lipschitz bounds were found."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
Field = Callable[[np.ndarray, float], np.ndarray]  # (N, 3) world points, a time -> (N,) values


def gyroid_sdf(p: np.ndarray, time: float) -> np.ndarray:
    """examples/gyroid.wgsl's sdf."""
    cell, wall, tunnel = 3.0, 0.35, 0.6
    q = p * cell + np.array([0.0, 0.0, 0.2 * time])
    g = np.sin(q[:, 0]) * np.cos(q[:, 1]) + np.sin(q[:, 1]) * np.cos(q[:, 2]) + np.sin(q[:, 2]) * np.cos(q[:, 0])
    return np.maximum((np.abs(g) - wall) / cell, tunnel - np.hypot(p[:, 0], p[:, 1]))


def smin(a: np.ndarray, b: np.ndarray, k: float) -> np.ndarray:
    """Quilez's quadratic smooth minimum, blend width k."""
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - 0.25 * k * h * h


def round_box(q: np.ndarray, b: float, r: float) -> np.ndarray:
    v = np.abs(q) - b + r
    return np.linalg.norm(np.maximum(v, 0.0), axis=1) + np.minimum(v.max(axis=1), 0.0) - r


def blob_cell(q: np.ndarray, cell: np.ndarray, time: float) -> np.ndarray:
    """examples/blobs.wgsl's cell_shape: the core and the two orbiting balls of each cell id."""
    phase = cell @ np.array([1.9, 2.7, 1.3])
    a = 0.6 * time + phase
    tilt = 0.7 * phase
    arm = 0.42 * np.stack([np.cos(a), np.sin(a) * np.cos(tilt), np.sin(a) * np.sin(tilt)], axis=1)
    balls = np.minimum(np.linalg.norm(q - arm, axis=1), np.linalg.norm(q + arm, axis=1)) - 0.18
    return smin(round_box(q, 0.2, 0.08), balls, 0.3)


def blobs_sdf(p: np.ndarray, time: float) -> np.ndarray:
    """examples/blobs.wgsl's sdf: the cell and its seven neighbours on the point's side."""
    size, offset = 1.6, np.array([0.8, 0.8, 0.0])
    c = (p - offset) / size
    cell = np.round(c)
    side = np.sign(c - cell)
    d = np.full(len(p), 0.5 * size)
    for i in range(8):
        n = cell + side * np.array([i & 1, (i >> 1) & 1, i >> 2], dtype=np.float64)
        d = np.minimum(d, blob_cell(p - offset - size * n, n, time))
    return d


def square_bars(q: np.ndarray, w: float) -> np.ndarray:
    """The distance to the three square bars of half-width w along the axes through the origin."""
    d = np.abs(q) - w
    bars = []
    for u, v in ((0, 1), (1, 2), (2, 0)):
        du, dv = d[:, u], d[:, v]
        bars.append(np.hypot(np.maximum(du, 0.0), np.maximum(dv, 0.0)) + np.minimum(np.maximum(du, dv), 0.0))
    return np.minimum.reduce(bars)


def fractal_sdf(p: np.ndarray, time: float) -> np.ndarray:
    """examples/fractal.wgsl's sdf: the endless Menger sponge, four levels of tunnels."""
    d = np.full(len(p), -1e9)
    cell = 3.0
    for _ in range(4):
        d = np.maximum(d, -square_bars(p - cell * np.round(p / cell), cell / 6.0))
        cell /= 3.0
    return d


FIELDS: dict[str, Field] = {"gyroid": gyroid_sdf, "blobs": blobs_sdf, "fractal": fractal_sdf}


def sphere_trace(sdf: Field, o, d, time, lipschitz, hit, max_steps, max_dist) -> np.ndarray:
    """Rays from o along d stepped by the field over its bound until it is below hit(t): t, or inf."""
    t = np.zeros(len(o))
    done = np.full(len(o), np.inf)
    live = np.ones(len(o), bool)
    for _ in range(max_steps):
        f = sdf(o + d * t[:, None], time)
        found = live & (f < hit(t))
        done[found] = t[found]
        live &= ~found & (t <= max_dist)
        t = np.where(live, t + f / lipschitz, t)
    return done


def slopes(sdf: Field, a: np.ndarray, time: float, spacing: float, rng) -> np.ndarray:
    """|f(a) - f(b)| / |a - b| for a b `spacing` from each a in a random direction."""
    step = rng.normal(size=a.shape)
    step *= spacing / np.linalg.norm(step, axis=1, keepdims=True)
    return np.abs(sdf(a + step, time) - sdf(a, time)) / spacing


def steepest_slope(sdf: Field, low, high, times, pairs=200_000, seed=0, rounds=8, keep=1000) -> float:
    """The largest |f(a) - f(b)| / |a - b| found over close pairs a, b in the box low..high (world
    units) at each of `times`: `pairs` random pairs 1e-4 apart, then `rounds` of as many fresh
    pairs about the steepest `keep` so far, each round within half the last one's radius (from
    1e-3). A field's slope over a short pair is its gradient's length along it, so this finds the
    steepest places the pairs come near, and refines them; a rare steeper place may be missed."""
    rng = np.random.default_rng(seed)
    best = 0.0
    for time in times:
        a = rng.uniform(np.asarray(low, float), np.asarray(high, float), (pairs, 3))
        slope = slopes(sdf, a, time, 1e-4, rng)
        radius = 1e-3
        for _ in range(rounds):
            steep = np.argsort(slope)[-keep:]
            a, slope = a[steep], slope[steep]
            near = np.repeat(a, pairs // keep, axis=0) + rng.normal(size=(keep * (pairs // keep), 3)) * radius
            a = np.concatenate([a, near])
            slope = np.concatenate([slope, slopes(sdf, near, time, min(1e-4, 0.1 * radius), rng)])
            radius *= 0.5
        best = max(best, float(slope.max()))
    return best
