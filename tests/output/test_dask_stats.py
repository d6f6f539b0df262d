"""A Dask worker counts the march statistics only where the job asks (`render --stats` on Dask):
else its Renderer compiles them out, to the same files."""

import dataclasses

from wgpu_lattice.output.dask_job import Job
from wgpu_lattice.output.dask_worker import render_chunk
from wgpu_lattice.scene.clip import Clip
from wgpu_lattice.scene.model import load


def test_a_chunk_counts_the_statistics_only_where_its_job_asks():
    """The task a worker runs (outside a cluster here: the same function)."""
    scene = load("lattice").with_knobs(fill=False)  # a ray a pixel: the last frame's rays are known
    job = Job(scene, (32, 18), "f_%03d.png", 2, "test-stats", None)
    counted = render_chunk(job, Clip(frames=2))
    assert counted.steps is not None and counted.steps.rays == 32 * 18
    uncounted = render_chunk(dataclasses.replace(job, stats=False), Clip(frames=2))
    assert uncounted.steps is None and uncounted.built  # another Renderer: its pipelines count none
    assert [name for name, _ in uncounted.data] == ["f_000.png", "f_001.png"]
    assert uncounted.data == counted.data
