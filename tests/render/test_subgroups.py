"""Where the device has subgroup operations, the march and refine passes sum their statistics over
each subgroup and list the refine pass's pixels a subgroup at a time (reduce_subgroup.wgsl), to the
same statistics, the same refine list (in another order) and so the same pixels as each
invocation on its own (reduce_plain.wgsl); WGPU_LATTICE_SUBGROUPS=off, and a device without the
feature (the OpenGL backend's), take the latter."""

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.render import gpu, limits, march_pass, shaders
from wgpu_lattice.render.layouts import REFINE_LIST_HEADER, REFINE_LIST_PIXEL
from wgpu_lattice.scene.model import builtin_names, load

SMALL = (96, 54)
REFINED = (320, 180)  # the fill runs from 180 rows up
needs_subgroups = pytest.mark.skipif(not gpu.subgroups(), reason="the device has no subgroup operations")


def listed(r: Renderer) -> np.ndarray:
    """The pixels the frame's refine list holds, in order of their index (the order they were
    listed in is the lanes')."""
    data = r.device.queue.read_buffer(r.march.refine_list)
    count = int(np.frombuffer(data, REFINE_LIST_HEADER, count=1)["count"][0])
    pixels = np.frombuffer(data, REFINE_LIST_PIXEL, count=count, offset=REFINE_LIST_HEADER.itemsize)
    return np.sort(pixels)


def frame(scene, size, monkeypatch, subgroups: bool):
    monkeypatch.setenv(gpu.SUBGROUPS_ENV, "on" if subgroups else "off")
    r = Renderer(scene, size)
    assert (shaders.SUBGROUPS in r.march.chain) is subgroups  # the variant the test means
    r.render(2.0)
    return r.read(), r.stats(), listed(r)


def same_frames(scene, size, monkeypatch):
    (image, stats, pixels), (plain_image, plain_stats, plain_pixels) = (
        frame(scene, size, monkeypatch, subgroups) for subgroups in (True, False)
    )
    assert stats == plain_stats
    assert np.array_equal(pixels, plain_pixels)
    assert np.array_equal(image, plain_image)
    return stats, pixels


@needs_subgroups
@pytest.mark.parametrize("name", builtin_names())
def test_a_built_in_scene_s_frame_is_the_same_summed_over_subgroups(name, monkeypatch):
    stats, _ = same_frames(load(name), SMALL, monkeypatch)
    assert stats.evals["trace"] > 0 or load(name).view["mode"] == "sdf-slice"


@needs_subgroups
@pytest.mark.parametrize(
    "knobs", [{}, {"fill_contrast": 0.0}, {"fill": False, "antialias": "adaptive", "samples": 4}],
    ids=["fill", "fill-refines-every-gap", "adaptive-antialiasing"],
)  # fmt: skip
def test_the_refine_list_and_its_pixels_are_the_same_listed_a_subgroup_at_a_time(knobs, monkeypatch):
    stats, pixels = same_frames(load("lattice").with_knobs(**knobs), REFINED, monkeypatch)
    assert len(pixels) > 64 and len(np.unique(pixels)) == len(pixels)
    assert stats.refined == len(pixels) or "antialias" in knobs  # fill counts the pixels it traces


@needs_subgroups
@pytest.mark.parametrize("name", ["lattice-ggx", "lattice"])
def test_a_frame_traced_in_phases_as_on_a_gpu_is_the_same_summed_over_subgroups(name, monkeypatch):
    """There a pixel is counted and listed where its ray ends, in whichever branch: the lanes
    summed are the subgroup's lanes active there."""
    monkeypatch.setattr(limits, "wide_simd", lambda info: True)
    stats, pixels = same_frames(load(name), REFINED, monkeypatch)
    assert len(pixels) > 64 and stats.rays > 0


@needs_subgroups
def test_a_list_taken_in_turns_is_counted_the_same_over_subgroups(monkeypatch):
    """Two refine workgroups take the whole list: each invocation sums many pixels first."""
    monkeypatch.setattr(march_pass, "refine_groups", lambda device: 2)
    stats, pixels = same_frames(load("lattice").with_knobs(fill_contrast=0.0), REFINED, monkeypatch)
    assert len(pixels) > 8 * 2 * 64


def test_the_device_has_subgroups_where_the_adapter_does_unless_they_are_turned_off(monkeypatch):
    assert gpu.has_feature("subgroup") == ("subgroup" in gpu.adapter().features)
    monkeypatch.delenv(gpu.SUBGROUPS_ENV, raising=False)
    assert gpu.subgroups() == gpu.has_feature("subgroup")
    r = Renderer("lattice", SMALL)
    assert (shaders.SUBGROUPS in r.march.chain) == gpu.has_feature("subgroup")
    monkeypatch.setenv(gpu.SUBGROUPS_ENV, "off")
    assert not gpu.subgroups()
