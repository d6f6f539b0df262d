"""The soak's short version (the full one is benchmarks/soak.py): one Renderer for 1,500 frames, an
MP4 and a GIF export of 200 frames, and 40 window resizes under Xvfb, each within the soak's fixed
bound on resident memory gained after its warm-up (soak.GROWTH_BOUND_MB)."""

from __future__ import annotations

import shutil

import pytest

from harness import soak

pytestmark = pytest.mark.soak


def check(result):
    assert result["growth_mb"] <= soak.GROWTH_BOUND_MB, (
        f"grew {result['growth_mb']:.1f} MB (bound {soak.GROWTH_BOUND_MB} MB): "
        f"{[(x, round(mb, 1)) for x, mb in result['samples']]}"
    )
    assert len(result["samples"]) >= 5  # sampled along the way, not only at the ends


def test_one_renderer_for_many_frames():
    result = soak.renderer_run(1500, (32, 18), every=100)
    assert result["frames"] == 1500
    check(result)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_a_long_export(tmp_path, suffix):
    result = soak.export_run(suffix, 200, (64, 36), tmp_path)
    assert result["bytes"] > 0
    check(result)


def test_many_window_resizes():
    pytest.importorskip("glfw")
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (.ci/run installs it)")
    with soak.Xvfb() as server:
        result = soak.window_resizes_in_subprocess(40, server.display)
    assert result["resizes"] == 40 and len(result["sizes"]) == len(soak.WINDOW_SIZES)
    check(result)
