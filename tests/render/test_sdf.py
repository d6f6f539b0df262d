"""The shader's map() against the float64 reference of the seed's map() in
harness/seed_reference.py (computed on each run: its map() takes milliseconds, unlike its tracer).

The inner frame does not use the hash, so it must match exactly (to float32 rounding). The outer
frame's size comes from the PCG hash of the point's diagonal slab floor(+-(x' + y' + z)); away
from a slab boundary the shader must match the reference exactly too, and within float32 rounding
of a boundary it may take either neighbouring slab, so there it must lie within the range the hash
allows (frame sizes 0.35 to 0.38) and equal the value of one of the neighbouring slabs.
"""

from __future__ import annotations

import numpy as np
import pytest

import wgpu_lattice
from harness import seed_reference as ref

EXACT = 2e-5  # measured: 2.5e-6 on lavapipe (float32 rounding of the twist and the folds)
SLAB_MARGIN = 1e-4  # points closer than this (in x' + y' + z) to a slab boundary may take either slab
# Both are for precise sin and cos; the trig_tolerance fixture (tests/conftest.py) adds what an
# adapter's coarser ones move a point by (Metal's fast math), at each point's radius: 0 on lavapipe.
TIMES = (0.0, 1.3, 7.7, 123.4)


def random_points(seed: int, n: int = 4000, z0: float = 0.0) -> np.ndarray:
    """Points in the few cells around (0, 0, z0)."""
    p = np.random.default_rng(seed).uniform(-2.0, 2.0, (n, 3))
    p[:, 2] += z0
    return p


def radius(p) -> np.ndarray:
    return np.hypot(p[:, 0], p[:, 1])


@pytest.mark.parametrize("T", TIMES)
def test_matches_reference_away_from_slab_boundaries(T, trig_tolerance):
    p = random_points(int(T * 10) + 1)
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    want = ref.lattice(p, T)
    shift = trig_tolerance(radius(p))
    clear = ref.slab_distance(p, T) > SLAB_MARGIN + np.sqrt(2.0) * shift
    assert clear.mean() > 0.99
    err = (np.abs(got - want) - shift)[clear]
    assert err.max() < EXACT, f"max |gpu - reference| beyond the adapter's trigonometry = {err.max():.3g}"
    # The points are spread over surface, inside and outside: not a test of one flat region.
    assert (want < 0).mean() > 0.01 and (want > 0.05).mean() > 0.2


@pytest.mark.parametrize("T", TIMES)
def test_within_the_range_the_hash_allows_everywhere(T, trig_tolerance):
    p = random_points(int(T * 10) + 2)
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    lo, hi = ref.lattice_range(p, T)
    tol = EXACT + trig_tolerance(radius(p))
    assert np.all(got >= lo - tol) and np.all(got <= hi + tol)
    # the range is a real constraint: on the outer frame it is a few thousandths wide
    assert np.median(hi - lo) < 0.01


@pytest.mark.parametrize("T", (0.0, 7.7))
def test_inner_frame_exact_where_it_is_nearer(T, trig_tolerance):
    p = random_points(int(T * 10) + 3)
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    lo, _ = ref.outer_range(p, T)
    d2 = ref.inner(p, T)
    nearer = d2 < lo  # the inner frame wins at every frame size the hash allows
    assert nearer.mean() > 0.2
    err = (np.abs(got - d2) - trig_tolerance(radius(p)))[nearer]
    assert err.max() < EXACT, f"inner frame: max |gpu - reference| beyond the trigonometry = {err.max():.3g}"


def boundary_points(seed: int, T: float, n: int = 2000) -> tuple[np.ndarray, np.ndarray]:
    """World points at and just beside slab boundaries x' + y' + z = integer, built in twisted
    coordinates (moving x' leaves z, so the twist angle, unchanged) and turned back."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.0, 2.0, (n, 3))
    s = q.sum(axis=1)
    offset = rng.choice([-1e-6, -1e-7, 0.0, 1e-7, 1e-6], n)
    q[:, 0] += np.round(s) - s + offset
    return ref.untwist(q, T), np.round(s)


@pytest.mark.parametrize("T", (0.0, 7.7))
def test_at_slab_boundaries_one_neighbouring_slab(T, trig_tolerance):
    p, n = boundary_points(5, T)
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    lo, hi = ref.lattice_range(p, T)
    tol = EXACT + trig_tolerance(radius(p))
    assert np.all(got >= lo - tol) and np.all(got <= hi + tol)
    # Whichever way float32 rounds x' + y' + z, the shader floors it once for both ids, so its value
    # is one of: below n (ids n-1, -n), exactly n (n, -n), above n (n, -n-1).
    d2 = ref.inner(p, T)
    candidates = np.stack(
        [np.minimum(ref.outer(p, T, ref.frame_size_of(a, b, T)), d2) for a, b in ((n - 1, -n), (n, -n), (n, -n - 1))]
    )
    err = np.min(np.abs(candidates - got[None, :]), axis=0) - (tol - EXACT)
    assert err.max() < EXACT, f"max distance to a neighbouring slab's value = {err.max():.3g}"
    # and the neighbours differ in a good share of these points, so this says something
    assert (np.ptp(candidates, axis=0) > 10 * EXACT).mean() > 0.2


def test_pcg_uint32_matches_integer_arithmetic():
    ids = np.array(
        [
            0,
            1,
            2,
            3,
            7,
            255,
            256,
            65535,
            65536,
            2**31 - 1,
            2**31,
            2**32 - 2,
            2**32 - 1,
            *np.random.default_rng(0).integers(0, 2**32, 200),
        ],
        dtype=np.uint64,
    )
    want = [ref.pcg_int(int(v)) for v in ids]
    assert ref.pcg(ids.astype(np.uint32)).tolist() == want
    # ids are taken mod 2^32: -1 is 2^32 - 1
    assert ref.hash01(np.array([-1.0, -(2.0**31)])).tolist() == ref.hash01(np.array([2.0**32 - 1, 2.0**31])).tolist()
    h = ref.hash01(np.arange(-5000, 5000))
    assert h.min() >= 0.0 and h.max() < 1.0 and abs(h.mean() - 0.5) < 0.02


@pytest.mark.parametrize("z0", (0.0, -37.0, 1e6, 2.0**31, -1e7))
def test_hash_matches_the_gpu_through_the_frame_size(z0, trig_tolerance):
    """The frame size the GPU implies, cell by cell, is the reference's hashed size.

    At twisted local position (0, y, y) in a cell (y > size), the nearest solid is the outer
    frame's edge along x, and its distance is exactly sqrt(2) (y - size): so the GPU's value gives
    its size back, and with it the hash of the cell's two slab ids (including ids that wrap
    mod 2^32 far from the origin)."""
    T = 0.9
    rng = np.random.default_rng(int(abs(z0)) % 1000)
    cells = rng.integers(-6, 6, (300, 3)).astype(np.float64)
    cells[:, 2] += np.floor(z0)
    y = 0.395
    q = cells + np.array([0.5, 0.5 + y, 0.5 + y])  # x' + y' + z is 2.29 above an integer: no boundary
    p = ref.untwist(q, T)
    size = ref.frame_size(p, T)
    assert np.all(ref.inner(p, T) > ref.outer(p, T) + 0.005), "the outer frame must be the nearer"
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    implied = y - got / np.sqrt(2.0)
    assert np.max(np.abs(implied - size) - trig_tolerance(radius(p)) / np.sqrt(2.0)) < 2e-5
    # the sizes do vary from cell to cell, so a wrong hash could not pass
    assert np.ptp(size) > 0.01


def test_packing_matches_a_per_point_float64_computation():
    """probes._pack (vectorised) against the same split done point by point in Python floats:
    the integer z cell, the offset from it, the twist's phase at that cell, the cell id mod 2^32."""
    import math

    from wgpu_lattice.render import probes
    from wgpu_lattice.scene import camera

    rng = np.random.default_rng(11)
    p = rng.uniform(-3.0, 3.0, (500, 3))
    p[:, 2] += rng.choice([0.0, -37.5, 1e6, 2.0**31 + 0.25, -1e7, 9.9e11], 500)
    d = rng.normal(size=(500, 3))
    packed = probes._pack(p, d)
    for k in range(len(p)):
        x, y, z = (float(v) for v in p[k])
        cell = math.floor(z)
        assert packed["z_cell"][k] == cell % 2**32
        assert np.array_equal(packed["local"][k], np.float32([x, y, z - cell]))
        phase = (0.15 * math.fmod(cell, 2 * math.pi / 0.15)) % (2 * math.pi)
        assert abs(float(packed["z_phase"][k]) - phase) < 1e-6
        assert np.array_equal(packed["dir"][k], np.float32(d[k]))
    assert camera.z_phase(0) == 0.0


class CoarseTrig:
    """numpy with sin and cos off by exactly +-eps (signs at random): what a GPU whose
    trigonometry is good to eps may return, for the float64 reference to run on."""

    def __init__(self, eps: float, seed: int):
        self.eps, self.rng = eps, np.random.default_rng(seed)

    def __getattr__(self, name):
        return getattr(np, name)

    def _off(self, x) -> np.ndarray:
        return self.eps * self.rng.choice([-1.0, 1.0], np.shape(x))

    def sin(self, x):
        return np.sin(x) + self._off(x)

    def cos(self, x):
        return np.cos(x) + self._off(x)


@pytest.mark.parametrize("T", (0.0, 7.7))
def test_the_trig_tolerance_bounds_what_fast_math_moves(T, monkeypatch):
    """tests/conftest.py's derivation, held against the reference with sin and cos off by 2^-13
    (Metal's fast math): the distance moves by no more than twist_shift says, and by a good part
    of it, so the bound is neither wrong nor idle."""
    from tests.conftest import FAST_MATH_TRIG_ERROR, twist_shift

    p = random_points(int(T * 10) + 4)
    exact = ref.lattice(p, T)
    shift = twist_shift(FAST_MATH_TRIG_ERROR)(radius(p))
    clear = ref.slab_distance(p, T) > SLAB_MARGIN + np.sqrt(2.0) * shift
    monkeypatch.setattr(ref, "np", CoarseTrig(FAST_MATH_TRIG_ERROR, seed=int(T * 10)))
    moved = np.abs(ref.lattice(p, T) - exact)[clear]
    assert np.all(moved <= shift[clear]), f"moved {np.max(moved / shift[clear]):.3g} times the bound"
    assert np.max(moved / shift[clear]) > 0.5


def test_the_tolerance_follows_the_adapters_stated_precision(trig_tolerance):
    """Metal's fast math gets its 2^-13; lavapipe keeps the tight float32 tolerance."""
    from tests.conftest import FAST_MATH_TRIG_ERROR, trig_error, twist_shift
    from wgpu_lattice.render import gpu

    assert trig_error({"backend": "Metal", "name": "Apple M1"}) == FAST_MATH_TRIG_ERROR
    assert trig_error({"backend": "Vulkan", "name": "NVIDIA H100 PCIe", "vendor": "NVIDIA"}) == 0.0
    assert 1.5e-3 < twist_shift(FAST_MATH_TRIG_ERROR)(2.0 * np.sqrt(2.0)) < 1.7e-3  # 80 times EXACT
    if gpu.describe()["name"].startswith("llvmpipe"):
        assert trig_tolerance(2.0) == 0.0


@pytest.mark.parametrize("T", (0.0, 7.7))
def test_the_phase_wrapped_for_loose_fast_math_keeps_to_the_reference(T, monkeypatch, trig_tolerance):
    """REDUCE_PHASE, as an adapter with Metal's fast math gets it: the twist's phase wrapped into
    [-pi, pi] before its sine gives the same field, here where the phase is past pi (0.15 z of
    5.3 to 5.9 rad about z = 37)."""
    from wgpu_lattice.render import constants, limits
    from wgpu_lattice.scene.model import load

    monkeypatch.setattr(limits, "loose_fast_math", lambda info: True)
    assert constants.field(load("lattice"))["REDUCE_PHASE"] is True
    p = random_points(int(T * 10) + 5, z0=37.0)
    assert np.all(np.mod(0.15 * p[:, 2], 2 * np.pi) > np.pi)
    got = wgpu_lattice.sdf(p, T).astype(np.float64)
    want = ref.lattice(p, T)
    shift = trig_tolerance(radius(p))
    clear = ref.slab_distance(p, T) > SLAB_MARGIN + np.sqrt(2.0) * shift
    assert clear.mean() > 0.99
    assert ((np.abs(got - want) - shift)[clear]).max() < EXACT


def test_a_frame_with_the_phase_wrapped_is_the_same_picture(monkeypatch):
    """The march pass's twist takes the same wrapped phase: a frame at T = 37.5 (rays 60 units
    along, phases to 12 rad) is the same picture within a level where the sine is precise."""
    from wgpu_lattice.render import limits

    plain = wgpu_lattice.Renderer("lattice", (96, 54))
    plain.render(37.5)
    monkeypatch.setattr(limits, "loose_fast_math", lambda info: True)
    wrapped = wgpu_lattice.Renderer("lattice", (96, 54))
    assert wrapped.march.constants["REDUCE_PHASE"] is True
    wrapped.render(37.5)
    diff = np.abs(plain.read().astype(int) - wrapped.read().astype(int))
    assert diff.mean() < 0.5 and (diff > 2).mean() < 0.002
