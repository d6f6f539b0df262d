"""Messages that said the wrong thing, each now saying what is so (issue 35, defect 18): a time
just past the limit shown in full, not rounded into it; the frames a command times named for
what they are, not at an fps the user never gave; ffmpeg killed by SIGXFSZ said as the file size
limit; a read-only file system called one; a chunk cut short called that; a size no adapter
here renders refused before "rendering ..."; a port past 65535 and a GOP past x264's refused as
arguments, before any work."""

from __future__ import annotations

import os
import resource
import shutil
import signal
import subprocess
import sys

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.errors import ExportError
from wgpu_lattice.output import child_process, dask_client
from wgpu_lattice.output.dask_job import ClusterError
from wgpu_lattice.output.join import JoinError, join
from wgpu_lattice.output.mp4 import Encoder
from wgpu_lattice.scene.limits import GOP_MOST


def said(capsys) -> tuple[str, str]:
    out, err = capsys.readouterr()
    return out, err.strip().splitlines()[-1]


def test_a_frame_just_past_the_time_limit_shows_its_time_in_full(tmp_path, capsys):
    assert (
        main(["render", "--size", "16x8", "-q", "--time", "1e12", "--frames", "2", "-o", str(tmp_path / "a.mp4")]) == 2
    )
    assert said(capsys)[1] == (
        "wgpu-lattice: error: frame 1 would be at time 1000000000000.0333: must be a finite number of seconds "
        "within +-1e+12"
    )


def test_a_size_this_adapter_cannot_render_is_refused_before_rendering_is_said(tmp_path, capsys):
    assert main(["render", "--size", "99999999999999999999x9", "-q", "-o", str(tmp_path / "a.png")]) == 2
    out, err = said(capsys)
    assert out == "" and err.startswith("wgpu-lattice: error: size 99999999999999999999x9 is outside 1..")


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--cluster", "tcp://127.0.0.1:99999"], "argument --cluster: the port must be from 1 to 65535, got 99999"),
        (["--gop", "99999999999999"], f"argument --gop: must be at most {GOP_MOST} (x264's limit), got 99999999999999"),
    ],
)
def test_a_port_or_gop_out_of_range_is_an_argument_error(tmp_path, capsys, option, message):
    with pytest.raises(SystemExit) as exit_:
        main(["render", "--size", "16x8", "-q", *option, "-o", str(tmp_path / "a.mp4")])
    assert exit_.value.code == 2
    assert message in said(capsys)[1]
    assert os.listdir(tmp_path) == []


def test_the_library_refuses_them_too():
    with pytest.raises(ClusterError, match="the port must be from 1 to 65535, got 99999"):
        dask_client._host_port("tcp://127.0.0.1:99999")
    with pytest.raises(ExportError, match="gop must be from 1 to"):
        Encoder(gop=GOP_MOST + 1)


def limit_file_size():
    resource.setrlimit(resource.RLIMIT_FSIZE, (20 * 1024, 20 * 1024))


def test_a_file_size_limit_is_named(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "render", "--size", "320x180", "--frames", "30", "-q", "-o", "x.mp4"],
        cwd=tmp_path, capture_output=True, text=True, preexec_fn=limit_file_size, timeout=120,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert out.stderr.splitlines()[-1] == (
        "wgpu-lattice: error: cannot write x.mp4: it is over this process's file size limit (ulimit -f)"
    )
    assert os.listdir(tmp_path) == []
    assert "SIGXFSZ: the file reached this process's file size limit" in child_process.exit_text(-signal.SIGXFSZ)


def test_a_read_only_file_system_is_called_one(tmp_path):
    if shutil.which("unshare") is None or subprocess.run(["unshare", "-rm", "true"]).returncode != 0:
        pytest.skip("no private mount namespace here")
    folder = tmp_path / "ro"
    folder.mkdir()
    (folder / "a.png").write_bytes(b"earlier")
    render = f"'{sys.executable}' -m wgpu_lattice render --size 16x8 -q -o"
    script = (
        f"mount --bind {folder} {folder} && mount -o remount,ro,bind {folder} && "
        f"{render} {folder}/a.png; {render} {folder}/b.png"
    )
    out = subprocess.run(["unshare", "-rm", "sh", "-c", script], capture_output=True, text=True, timeout=120)
    assert out.stderr.splitlines() == [
        f"wgpu-lattice: error: {folder}/a.png is on a read-only file system: it is not replaced",
        f"wgpu-lattice: error: folder {folder} is on a read-only file system",
    ]
    assert os.listdir(folder) == ["a.png"]


def test_a_chunk_cut_short_is_called_that(tmp_path):
    from wgpu_lattice import Renderer
    from wgpu_lattice.output.export import export

    renderer = Renderer("lattice", (32, 18))
    export(renderer, tmp_path / "c0.mp4", frames=4, gop=4, progress=False)
    export(renderer, tmp_path / "whole.mp4", first=4, frames=4, gop=4, progress=False)
    data = (tmp_path / "whole.mp4").read_bytes()
    (tmp_path / "c4.mp4").write_bytes(data[: len(data) - 100])  # its index's tail (the tags) cut off
    with pytest.raises(JoinError, match=r"^c4.mp4 is cut short: it ends part way through its last MP4 box"):
        join([tmp_path / "c0.mp4", tmp_path / "c4.mp4"], tmp_path / "out.mp4")
    assert not (tmp_path / "out.mp4").exists()
