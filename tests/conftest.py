"""Shared fixtures, and the suite's tiers.

`pytest -q` runs the quick tier: everything that needs no window, no Dask cluster, no wheel build,
no soak and no benchmark script. The slower tiers are marked (pyproject.toml lists them) and run
with `pytest -q -m TIER`, or all of them with `pytest -q -m slow`; .ci/run runs both. A test that
uses the `display` fixture (a private Xvfb) is in the `window` tier by that alone.
"""

import shutil

import pytest

TIERS = ("window", "cluster", "packaging", "soak", "benchmarks")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if "display" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.window)
        if any(item.get_closest_marker(tier) for tier in TIERS):
            item.add_marker(pytest.mark.slow)


def pytest_addoption(parser):
    parser.addoption(
        "--regen-reference",
        action="store_true",
        default=False,
        help="rewrite the reference PNGs under tests/reference/ and the float64 reference tracer's stored "
        "traces under tests/reference/traces/ (tests/render/test_numerics.py) instead of comparing",
    )


@pytest.fixture
def wgsl_copy(tmp_path, monkeypatch):
    """A copy of the WGSL folder that the shader loader reads (WGPU_LATTICE_SHADERS points at it),
    the shader caches cleared before and after."""
    from wgpu_lattice.render import shaders

    folder = tmp_path / "wgsl"
    shutil.copytree(shaders.wgsl_dir(), folder)
    monkeypatch.setenv(shaders.SHADERS_ENV, str(folder))
    shaders.clear()
    yield folder
    monkeypatch.delenv(shaders.SHADERS_ENV)
    shaders.clear()


@pytest.fixture
def regen(request):
    return request.config.getoption("--regen-reference")


@pytest.fixture(scope="module")
def display():
    """A private Xvfb display for a module of window tests (tests/xwindow.py), stopped after it."""
    from tests.xwindow import start_xvfb, stop

    proc, name = start_xvfb()
    yield name
    stop(proc)


# --- the float64 comparisons' tolerance for the adapter's trigonometry ---------------------------
#
# The shader twists each point about z (sdf.wgsl): a = pi sin(phase) + 0.25 T, then
# (x', y') = (x c + y s, -x s + y c) with c = cos a, s = sin a. Where sin and cos are off by up to
# eps (absolute), the angle is off by up to pi eps, which moves a point at radius r = hypot(x, y)
# by up to pi eps r (an arc), and c and s off by eps move it by r sqrt(dc^2 + ds^2) <= sqrt(2) eps r
# more. Away from a slab boundary the distance field in twisted coordinates is 1-Lipschitz (box
# frame distances and their minimum), so the distance moves by at most (pi + sqrt(2)) eps r, and
# the outer frame's pulse, 0.03 h (0.6 + 0.4 sin(.)), adds 0.012 eps. Near a boundary the slab sum
# x' + y' + z moves by up to sqrt(2) times the point's shift, so the margin that keeps points off
# the boundaries grows by that much. At the tests' radius of 2 sqrt(2) and eps = 2^-13 the shift
# is 1.6e-3: a float32 comparison of 2e-5 would fail where the image is fine.
#
# eps per adapter, beyond float32's own rounding (which the tests' base tolerances hold):
#   Metal, and Apple's GPUs on any backend (MoltenVK compiles with fast math too): fast math,
#       the Metal Shading Language's bound for sin and cos, 2^-13 for arguments in [-pi, pi]
#   Vulkan and D3D12 on NVIDIA, AMD and Intel, and lavapipe (LLVM's sinf and cosf): taken as
#       precise, 0. Vulkan's own precision rules allow 2^-11 in [-pi, pi], so an adapter that turns
#       out coarser fails these tests with its measured error, and belongs in this table with its
#       stated precision. Lavapipe measures 2.5e-6 against test_sdf's 2e-5: with 0 here the tests
#       keep that tight tolerance and still catch a real regression.
FAST_MATH_TRIG_ERROR = 2.0**-13


def trig_error(adapter: dict) -> float:
    """sin and cos's absolute error beyond float32 rounding on `adapter` (gpu.describe())."""
    names = " ".join(str(adapter.get(k, "")) for k in ("name", "vendor", "description")).lower()
    if adapter.get("backend") == "Metal" or "apple" in names:
        return FAST_MATH_TRIG_ERROR
    return 0.0


def twist_shift(eps: float):
    """The most sin and cos off by `eps` move a point at radius r, and so its distance: a
    function of r (a number or an array), 0 where eps is 0."""
    import numpy as np

    return lambda r: ((np.pi + np.sqrt(2.0)) * np.asarray(r, dtype=np.float64) + 0.012) * eps


@pytest.fixture(scope="session")
def trig_tolerance():
    """twist_shift for this adapter's trigonometry: add it (at each point's radius) to a float64
    comparison's tolerance, and sqrt(2) times it to a slab-boundary margin."""
    from wgpu_lattice.render import gpu

    return twist_shift(trig_error(gpu.describe()))
