"""The refine pass's indirect dispatch never asks for more workgroups than the adapter allows a
dimension (past which wgpu drops the dispatch: at 3840x2160 with fill_contrast = 0 nothing was
refined and 57% of the pixels came out dark); a longer list is taken in turns, to the same picture
and statistics."""

import numpy as np
import pytest

import wgpu_lattice
from wgpu_lattice.render import march_pass, shaders
from wgpu_lattice.scene.model import load

SIZE = (320, 180)  # the fill runs from 180 rows up


def frame(scene, monkeypatch=None, groups=None):
    if groups is not None:
        monkeypatch.setattr(march_pass, "refine_groups", lambda device: groups)
    r = wgpu_lattice.Renderer(scene, SIZE)
    r.render(2.0)
    return r.read(), r.stats()


@pytest.mark.parametrize(
    "knobs",
    [{"fill_contrast": 0.0}, {"fill": False, "antialias": "adaptive", "samples": 4}],
    ids=["fill-refines-every-gap", "adaptive-antialiasing"],
)
def test_a_list_longer_than_the_dispatch_is_taken_in_turns_to_the_same_frame(monkeypatch, knobs):
    scene = load("lattice").with_knobs(**knobs)
    want, want_stats = frame(scene)
    assert want_stats.refined > 8 * 64  # far more pixels listed than two workgroups take at once
    got, got_stats = frame(scene, monkeypatch, groups=2)
    assert np.array_equal(got, want)
    assert (got_stats.refined, got_stats.mean, got_stats.non_finite) == (
        want_stats.refined,
        want_stats.mean,
        want_stats.non_finite,
    )


@pytest.mark.soak
def test_a_4k_frame_that_lists_every_gap_is_refined_whole():
    """3840x2160 with fill_contrast = 0 lists 6.2 million pixels, 97,000 workgroups of them: past
    the 65,535 a dispatch may ask for, once dropped whole (57% of the pixels dark)."""
    scene = load("lattice").with_knobs(fill_contrast=0.0)
    r = wgpu_lattice.Renderer(scene, (3840, 2160))
    r.render(2.0)
    image, stats = r.read(), r.stats()
    assert stats.refined > 64 * march_pass.refine_groups(wgpu_lattice.render.gpu.device())
    assert (image[..., :3].max(axis=2) < 8).mean() < 0.01


def test_a_workgroup_has_room_for_every_pixel_it_may_list():
    """The fill pass lists up to four pixels an invocation into its workgroup's own list first (its
    three untraced ones, and with edge_samples its traced one)."""
    assert shaders.wgsl_const("pixel", "LISTED_MOST") >= 4 * march_pass.GROUP**2  # the traced pixel too
