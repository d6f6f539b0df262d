"""A Renderer made with stats=False compiles the march statistics out (COUNT_STATS false: no
counting, no record written, none copied back) and renders the same pixels, bit for bit; its
stats() says in one line how to get them."""

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.render.layouts import WORKGROUP_STATS
from wgpu_lattice.scene.model import builtin_names, load

SMALL = (96, 54)
REFINED = (320, 180)  # the fill runs from 180 rows up: the refine pass traces what it lists


def image(scene, size, stats: bool) -> np.ndarray:
    r = Renderer(scene, size, stats=stats)
    assert r.march.constants["COUNT_STATS"] is stats  # the pipeline the test means
    r.render(2.0)
    return r.read()


@pytest.mark.parametrize("name", builtin_names())
def test_a_built_in_scene_s_pixels_are_the_same_with_its_statistics_compiled_out(name):
    assert np.array_equal(image(name, SMALL, stats=False), image(name, SMALL, stats=True))


@pytest.mark.parametrize(
    "knobs", [{}, {"fill_contrast": 0.0}, {"fill": False, "antialias": "adaptive", "samples": 4}],
    ids=["fill", "fill-refines-every-gap", "adaptive-antialiasing"],
)  # fmt: skip
def test_the_refined_pixels_are_the_same_with_the_statistics_compiled_out(knobs):
    scene = load("lattice").with_knobs(**knobs)
    assert np.array_equal(image(scene, REFINED, stats=False), image(scene, REFINED, stats=True))


def test_a_renderer_that_counts_nothing_reads_none_back_and_says_how_to_get_them():
    r = Renderer("lattice", REFINED, stats=False)
    assert r.march.counts is None and r.readback.stats_bytes == 0
    assert r.march.stats.size == WORKGROUP_STATS.itemsize  # bound, never written: one record
    r.render(2.0)  # render(stats=True), the default, asks for nothing it does not have
    r.read()
    with pytest.raises(RuntimeError) as caught:
        r.stats()
    message = str(caught.value)
    assert "\n" not in message and "stats=True" in message
    counting = Renderer("lattice", REFINED)
    counting.render(2.0)
    assert counting.stats().rays > 0 and counting.march.constants["COUNT_STATS"] is True


def test_accumulating_frames_count_nothing():
    """Their statistics are never read (render(accumulate=k) keeps none)."""
    r = Renderer("lattice", SMALL)
    r.render(2.0, accumulate=0)
    assert r._accumulating().march.constants["COUNT_STATS"] is False
    assert r.march.constants["COUNT_STATS"] is True
