"""`render --crf N`: the MP4's x264 CRF, in one Encoder for the MP4 and for the chunks rendered on
Dask; a higher CRF gives a smaller file of the same frames; chunks of another CRF do not join; a
CRF out of range is one line."""

from __future__ import annotations

import imageio_ffmpeg
import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.errors import ExportError
from wgpu_lattice.output.join import JoinError, join, metadata
from wgpu_lattice.output.mp4 import Encoder

RENDER = ["render", "--size", "96x54", "-q"]


def test_a_higher_crf_gives_a_smaller_file_of_the_same_frames(tmp_path):
    sizes = {}
    for crf in (10, 35):
        out = tmp_path / f"crf{crf}.mp4"
        assert main([*RENDER, "--frames", "6", "--gop", "6", "--crf", str(crf), "-o", str(out)]) == 0
        assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == 6
        assert metadata(out)["encoder"]["crf"] == crf
        sizes[crf] = out.stat().st_size
    assert sizes[35] < sizes[10] / 2, sizes


def test_the_default_crf_is_10(tmp_path):
    out = tmp_path / "a.mp4"
    assert main([*RENDER, "--frames", "2", "--gop", "2", "-o", str(out)]) == 0
    assert metadata(out)["encoder"]["crf"] == 10


def test_chunks_of_another_crf_do_not_join(tmp_path):
    a, b = tmp_path / "a.mp4", tmp_path / "b.mp4"
    assert main([*RENDER, "--frames", "2", "--gop", "2", "-o", str(a)]) == 0
    assert main([*RENDER, "--first", "2", "--frames", "2", "--gop", "2", "--crf", "20", "-o", str(b)]) == 0
    with pytest.raises(JoinError, match=r"encoder\.crf is 20 in b\.mp4, 10 in a\.mp4"):
        join([a, b], tmp_path / "ab.mp4")
    assert not (tmp_path / "ab.mp4").exists()


def test_a_dask_chunk_is_encoded_at_the_jobs_crf(tmp_path):
    """The task a worker runs (outside a cluster here: the same function)."""
    from wgpu_lattice.output.dask_job import Job
    from wgpu_lattice.output.dask_worker import render_chunk
    from wgpu_lattice.scene.clip import Clip
    from wgpu_lattice.scene.model import load

    job = Job(load("lattice"), (64, 36), "x.mp4", 2, "test-crf", None, crf=30)
    result = render_chunk(job, Clip(frames=2))
    ((name, data),) = result.data
    (tmp_path / name).write_bytes(data)
    assert metadata(tmp_path / name)["encoder"]["crf"] == 30


@pytest.mark.parametrize("given", ["-1", "52", "9.5", "high"])
def test_a_crf_out_of_range_is_one_line(tmp_path, capsys, given):
    with pytest.raises(SystemExit) as done:  # argparse's: its usage, then the one line
        main([*RENDER, f"--crf={given}", "-o", str(tmp_path / "x.mp4")])
    assert done.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith("wgpu-lattice render: error: argument --crf: ") and given in last, last
    assert not (tmp_path / "x.mp4").exists()


@pytest.mark.parametrize("crf", [-1, 52, 9.5, True])
def test_the_library_refuses_a_crf_out_of_range(crf):
    with pytest.raises(ExportError, match="crf must be an integer from 0 to 51"):
        Encoder(crf=crf)
