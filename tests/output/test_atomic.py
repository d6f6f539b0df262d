"""Outputs are written whole or not at all (atomic.py): a failed or interrupted re-export keeps the
file that was there, two writers of one file leave one whole file, and a full disk leaves no cut
file and says so in one line naming it.

The full-disk cases run on a small tmpfs where this process may mount one (root, in CI's
container); elsewhere they skip, and the simulated cases below (ENOSPC raised by the write layer)
still run."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import imageio.v3 as iio
import imageio_ffmpeg
import pytest

from wgpu_lattice import Renderer, signals
from wgpu_lattice.cli import main
from wgpu_lattice.output import export as export_module
from wgpu_lattice.output import png as png_module
from wgpu_lattice.output.export import ExportError, export

SIZE = (64, 36)


@pytest.fixture(scope="module")
def renderer():
    return Renderer("lattice", SIZE)


def leftovers(folder):
    return sorted(f.name for f in folder.iterdir() if ".part" in f.name)


@pytest.mark.parametrize("name, frames", [("one.png", 1), ("clip.mp4", 6), ("loop.gif", 6)])
def test_a_failed_reexport_keeps_the_earlier_file(renderer, tmp_path, monkeypatch, name, frames):
    out = tmp_path / name
    export(renderer, out, time=1.0, frames=frames, fps=10, progress=False)
    earlier = out.read_bytes()

    def fail(self, image):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(export_module._Writer, "write", fail)
    with pytest.raises(ExportError) as caught:
        export(renderer, out, time=5.0, frames=frames, fps=10, progress=False)
    assert out.exists() and out.read_bytes() == earlier
    assert leftovers(tmp_path) == []
    assert str(caught.value) == f"cannot write {out}: Input/output error"


@pytest.mark.parametrize("name", ["clip.mp4", "loop.gif"])
def test_an_interrupted_reexport_keeps_the_earlier_file(renderer, tmp_path, monkeypatch, name):
    """SIGINT on the third frame (sent to this process, handled as the command line handles it)."""
    out = tmp_path / name
    export(renderer, out, time=1.0, frames=6, fps=10, progress=False)
    earlier = out.read_bytes()
    original = export_module._Writer.write

    def interrupt_on_third(self, image):
        if self.index == 2:
            os.kill(os.getpid(), signal.SIGINT)
        original(self, image)

    monkeypatch.setattr(export_module._Writer, "write", interrupt_on_third)
    with signals.handled(), pytest.raises(signals.Interrupted) as caught:
        export(renderer, out, time=5.0, frames=12, fps=10, progress=False)
    assert caught.value.exit_status == 130
    assert caught.value.outcome.startswith(f"removed the unfinished {name} (")
    assert caught.value.outcome.endswith(f"; the earlier {name} is kept")
    assert out.read_bytes() == earlier
    assert leftovers(tmp_path) == []


def test_two_exports_to_one_mp4_leave_one_whole_file(renderer, tmp_path):
    """Two processes write one MP4 at once: the file left is one of theirs, byte for byte (x264 is
    deterministic), never a mix, and both say they wrote it."""
    frames = 45
    solo = {}
    for t in (0.0, 7.0):
        solo[t] = tmp_path / f"solo_{t:g}.mp4"
        export(renderer, solo[t], time=t, frames=frames, fps=30, progress=False)
    out = tmp_path / "same.mp4"
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "wgpu_lattice",
                "render",
                "--size",
                "64x36",
                "--time",
                str(t),
                "--frames",
                str(frames),
                "-o",
                str(out),
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        for t in solo
    ]
    results = [p.communicate(timeout=300) + (p.returncode,) for p in procs]
    for stdout, stderr, code in results:
        assert code == 0, stderr
        assert f"wrote {out}" in stdout
    assert out.read_bytes() in (solo[0.0].read_bytes(), solo[7.0].read_bytes())
    assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == frames
    assert leftovers(tmp_path) == []


def test_temporary_names_are_unique_and_beside_the_target(tmp_path):
    from wgpu_lattice.output.atomic import temporary_name

    target = tmp_path / "clip.mp4"
    names = {temporary_name(target) for _ in range(200)}
    assert len(names) == 200
    for name in names:
        assert name.parent == tmp_path and name.suffix == ".mp4" and name.name.startswith(".clip.")
        assert f".{os.getpid()}-" in name.name


def test_the_written_file_has_the_usual_permissions(renderer, tmp_path):
    """The temporary file is created as open() would create the target (umask), not 0600."""
    out = tmp_path / "one.png"
    export(renderer, out, progress=False)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


# --- full disk, simulated: the write layer raises ENOSPC ------------------------------------


def test_a_full_disk_mid_series_keeps_whole_frames_only(renderer, tmp_path, monkeypatch):
    """The third PNG's write fills the disk halfway through: no cut f_002.png is left, the two
    before it are whole, and the one-line error names the file and says what was kept."""
    original = png_module.write_png

    def fill_on_third(path, image, info=None):
        if "f_002" in str(path):
            with open(path, "wb") as f:
                f.write(b"\x89PNG\r\n\x1a\n" + b"\0" * 100)  # a cut file, as a full disk leaves one
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(path, image, info)

    monkeypatch.setattr(png_module, "write_png", fill_on_third)
    with pytest.raises(ExportError) as caught:
        export(renderer, tmp_path / "f_%03d.png", frames=5, progress=False)
    assert str(caught.value) == (
        f"cannot write {tmp_path}/f_002.png: the disk is full (no space left on device); "
        "kept 2 frames, f_000.png .. f_001.png"
    )
    assert sorted(f.name for f in tmp_path.iterdir()) == ["f_000.png", "f_001.png"]
    assert all(iio.imread(tmp_path / f).shape == (36, 64, 4) for f in ("f_000.png", "f_001.png"))


def test_a_full_disk_under_the_trace_leaves_no_cut_json(tmp_path, monkeypatch, capsys):
    from wgpu_lattice.measure import profile

    original = profile.json.dump

    def fill_halfway(data, f, **options):
        f.write(json.dumps(data, **options)[:5000])
        raise OSError(errno.ENOSPC, "No space left on device")

    trace, earlier = tmp_path / "t.json", '{"traceEvents": []}'
    trace.write_text(earlier)
    monkeypatch.setattr(profile.json, "dump", fill_halfway)
    code = main(["profile", "--size", "32x18", "--frames", "2", "--warmup", "0", "-q", "--trace", str(trace)])
    monkeypatch.setattr(profile.json, "dump", original)
    err = capsys.readouterr().err
    assert code == 2
    assert err == f"wgpu-lattice: error: cannot write {trace}: the disk is full (no space left on device)\n"
    assert trace.read_text() == earlier
    assert leftovers(tmp_path) == []


def test_ffmpeg_failing_for_a_full_disk_is_one_line(renderer, tmp_path, monkeypatch, capfd):
    """ffmpeg stopping with its own ENOSPC message (as it does on a full disk): one error line
    naming the file, none of ffmpeg's text on the terminal, no file left."""
    from wgpu_lattice.output import mp4

    script = (
        "import sys; sys.stdin.buffer.read(20000); "
        "sys.stderr.write('[out#0/mp4 @ 0x5600] Error muxing a packet\\n'"
        "'[vost#0:0/libx264 @ 0x5601] Error submitting a packet to the muxer: No space left on device\\n'"
        "'[out#0/mp4 @ 0x5600] Error writing trailer: No space left on device\\n'); sys.exit(228)"
    )
    monkeypatch.setattr(mp4, "command", lambda *args: [sys.executable, "-c", script])
    out = tmp_path / "clip.mp4"
    with pytest.raises(ExportError) as caught:
        export(renderer, out, frames=30, progress=False)
    assert str(caught.value) == f"cannot write {out}: the disk is full (no space left on device)"
    assert capfd.readouterr().err == ""
    assert list(tmp_path.iterdir()) == []


# --- full disk, for real: a 256 KiB tmpfs ---------------------------------------------------


@pytest.fixture
def small_disk():
    """A 128 KiB tmpfs (or skip where this process may not mount one), in a folder of its own
    outside pytest's, which removes old session folders while other sessions run."""
    mount = Path(tempfile.mkdtemp(prefix="wgpu-lattice-full-"))
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=128k", "tmpfs", str(mount)], capture_output=True)
    if proc.returncode != 0:
        mount.rmdir()
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.decode().strip() or proc.returncode})")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "--lazy", str(mount)], check=True)  # lazy: even with a file left open
        mount.rmdir()


@pytest.mark.parametrize("name, size", [("clip.mp4", "320x180"), ("loop.gif", "320x180"), ("f_%03d.png", "160x90")])
def test_a_full_disk_for_real(small_disk, capfd, name, size):
    """capfd: ffmpeg's own stderr would show there too."""
    code = main(["render", "--size", size, "--frames", "24", "-q", "-o", str(small_disk / name)])
    lines = capfd.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1, lines
    assert lines[0].startswith(f"wgpu-lattice: error: cannot write {small_disk}/")
    assert "the disk is full (no space left on device)" in lines[0]
    files = sorted(small_disk.iterdir())
    assert leftovers(small_disk) == []
    if "%" in name:  # the frames that fitted, each whole, and the message says so
        assert f"kept {len(files)} frames" in lines[0] and len(files) > 1
        for f in files:
            assert iio.imread(f).shape == (90, 160, 4)
    else:
        assert files == []


def test_a_full_disk_under_the_trace_for_real(small_disk, capsys):
    trace = small_disk / "t.json"
    code = main(["profile", "--size", "32x18", "--frames", "600", "--warmup", "0", "-q", "--trace", str(trace)])
    assert code == 2
    assert capsys.readouterr().err == (
        f"wgpu-lattice: error: cannot write {trace}: the disk is full (no space left on device)\n"
    )
    assert list(small_disk.iterdir()) == []


def test_a_full_disk_keeps_the_earlier_file(renderer, small_disk):
    """A re-export onto a full disk fails in one line and the earlier file is still whole."""
    out = small_disk / "one.png"
    export(renderer, out, progress=False)
    earlier = out.read_bytes()
    fd = os.open(small_disk / "filler", os.O_WRONLY | os.O_CREAT)  # fill what is left
    try:
        while os.write(fd, b"\0" * 4096):
            pass
    except OSError as err:
        assert err.errno == errno.ENOSPC
    finally:
        os.close(fd)
    with pytest.raises(ExportError, match=f"^cannot write {out}: the disk is full"):
        export(Renderer("lattice", (320, 180)), out, progress=False)
    assert out.read_bytes() == earlier and iio.imread(out).shape == (36, 64, 4)
    assert leftovers(small_disk) == []
