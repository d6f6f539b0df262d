"""The march pass in bands: several dispatches, each over some rows of workgroups from the Frame's
band_origin on (the cone pass's and the march pass's), render the image and write the statistics
records that one dispatch does."""

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.render import shaders, uniforms
from wgpu_lattice.render.layouts import FRAME, WORKGROUP_STATS
from wgpu_lattice.scene import camera
from wgpu_lattice.scene.model import load

BAND_ORIGIN = FRAME.fields["band_origin"][1]  # its offset in the Frame buffer


def march_records(r: Renderer) -> np.ndarray:
    """The march pass's statistics records (one a workgroup), as the GPU holds them now."""
    columns, rows = r.march.groups
    data = np.frombuffer(r.device.queue.read_buffer(r.march.stats), dtype=WORKGROUP_STATS)
    return data[: columns * rows].copy()


def render_in_bands(r: Renderer, time: float, bands) -> None:
    """Frame `time` with its march pass dispatched in `bands`, ((column, row), (columns, rows))
    workgroups each, a submission each (the cone pass's workgroups over the same tiles, then the
    march pass's), then the frame's other passes. It starts over a frame of another time, so that
    no pixel, cone or record the bands miss is left right."""
    r.render(time + 23.0, readback=False)
    device = r.device
    view = camera.view_at(r.scene, time)
    device.queue.write_buffer(r.uniforms, 0, uniforms.frame_uniforms(view, r.march_size, r.tracing, r.size))
    encoder = device.create_command_encoder()
    r.march.prepare(encoder)
    device.queue.submit([encoder.finish()])
    for origin, groups in bands:
        device.queue.write_buffer(r.uniforms, BAND_ORIGIN, np.array(origin, dtype=np.uint32))
        encoder = device.create_command_encoder()
        cpass = encoder.begin_compute_pass()
        if r.march.cone_pipeline is not None:
            columns, rows = groups
            cpass.set_pipeline(r.march.cone_pipeline)
            cpass.set_bind_group(0, r.march.cone_bind_group)
            cpass.dispatch_workgroups(-(-columns // shaders.wgsl_const("tiles", "BLOCK")), rows, 1)
        cpass.set_pipeline(r.march.pipeline)
        cpass.set_bind_group(0, r.march.bind_group)
        cpass.set_bind_group(1, r.march.main_group1)  # the lists of the phases (none here)
        cpass.dispatch_workgroups(*groups, 1)
        cpass.end()
        device.queue.submit([encoder.finish()])
    r.render(time, passes=[name for name in r.passes if name != "march"])


def row_bands(first_rows, columns, rows):
    """Bands of whole workgroup rows starting at each of `first_rows`."""
    ends = [*first_rows[1:], rows]
    return [((0, a), (columns, b - a)) for a, b in zip(first_rows, ends, strict=True)]


# (scene, knobs, size): the default scene (bloom and vignette), and adaptive
# anti-aliasing with the march pass writing the output (its refine pass adds records after the
# march pass's), at sizes that leave partial workgroups at the right and bottom edges. Neither
# fills (render_in_bands dispatches no fill pass): a banded frame with fill is
# tests/render/test_submissions.py's.
CASES = [
    ("lattice", {"fill": False}, (200, 130)),
    ("lattice-ggx", {"antialias": "adaptive", "samples": 4, "render_scale": 1.0}, (90, 70)),
]


@pytest.mark.parametrize("name, knobs, size", CASES)
def test_bands_render_the_frame_one_dispatch_does(name, knobs, size):
    r = Renderer(load(name).with_knobs(**knobs), size)
    columns, rows = r.march.groups
    assert rows >= 5
    r.render(7.0)
    image, stats, records = r.read(), r.stats(), march_records(r)

    for first_rows in ([0, 2, rows - 1], [0, rows // 2]):
        render_in_bands(r, 7.0, row_bands(first_rows, columns, rows))
        assert np.array_equal(r.read(), image), first_rows
        assert r.stats() == stats, first_rows
        assert np.array_equal(march_records(r), records), first_rows


def test_bands_may_split_rows_and_reach_past_the_image():
    """A band may start at any workgroup (column, row); workgroups dispatched past the image's grid
    render nothing and write no record (the refine pass's records follow the march pass's)."""
    r = Renderer(load("lattice-ggx").with_knobs(antialias="adaptive", samples=4, render_scale=1.0), (90, 70))
    columns, rows = r.march.groups
    r.render(11.0)
    image, stats = r.read(), r.stats()
    half = columns // 2
    bands = [((0, 0), (half, 3)), ((half, 0), (columns - half + 2, 3)), ((0, 3), (columns, rows - 3 + 2))]
    render_in_bands(r, 11.0, bands)
    assert np.array_equal(r.read(), image)
    assert r.stats() == stats
