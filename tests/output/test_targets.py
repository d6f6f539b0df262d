"""What an output does to what stands at its target (atomic.py's policy): a FIFO or a character
device is streamed to and stays what it was, a symbolic link is written through and stays a link,
an existing file keeps its mode, and a read-only file, a dangling link or `-` is refused with one
line before any work. Every writer goes through the one policy: profile, accuracy, render (PNG,
MP4, GIF) and join.

None of this touches the machine's own /dev/null or /dev/stdout: the FIFOs and links are in
tmp_path, and the character device is a null device node made on a private tmpfs (root only)."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import tempfile
import threading
from pathlib import Path

import imageio.v3 as iio
import imageio_ffmpeg
import pytest

from wgpu_lattice.cli import main

PROFILE = ["profile", "--size", "32x18", "--frames", "2", "--warmup", "0", "-q"]
RENDER = ["render", "--size", "64x36", "-q"]


class FifoReader:
    """A FIFO in `folder` and a thread reading all of it, as a consumer at the other end would."""

    def __init__(self, folder: Path, name: str):
        self.path = folder / name
        os.mkfifo(self.path)
        self.data = b""
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self) -> None:
        with open(self.path, "rb") as f:
            self.data = f.read()

    def result(self, timeout: float = 10.0) -> bytes:
        """What was read; where nothing ever opened the FIFO to write, b"" (the reader unblocked)."""
        self.thread.join(timeout)
        if self.thread.is_alive():
            os.close(os.open(self.path, os.O_WRONLY | os.O_NONBLOCK))
            self.thread.join(timeout)
        return self.data


def one_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wgpu-lattice: error: "), captured.err
    assert captured.out == ""  # refused before any work: no table, no progress
    return lines[0]


def leftovers(folder: Path) -> list[str]:
    return sorted(f.name for f in folder.iterdir() if ".part" in f.name)


# --- streams: FIFOs and character devices ---------------------------------------------------


def test_profile_json_to_a_fifo_is_streamed(tmp_path, capsys):
    fifo = FifoReader(tmp_path, "figures.json")
    assert main([*PROFILE, "--json", str(fifo.path)]) == 0
    data = json.loads(fifo.result())
    assert data["frames"] == 2 and data["size"] == [32, 18]
    assert stat.S_ISFIFO(os.lstat(fifo.path).st_mode)
    assert f"wrote {fifo.path}" in capsys.readouterr().out
    assert leftovers(tmp_path) == []


def test_a_link_to_a_fifo_is_streamed_as_dev_stdout_is(tmp_path):
    """/dev/stdout is a link to the process's standard output, a pipe or a terminal: a link in
    tmp_path to a FIFO stands in for it."""
    fifo = FifoReader(tmp_path, "pipe")
    link = tmp_path / "stdout"
    link.symlink_to(fifo.path)
    assert main([*PROFILE, "--trace", str(link)]) == 0
    assert "traceEvents" in json.loads(fifo.result())
    assert link.is_symlink() and stat.S_ISFIFO(os.stat(link).st_mode)


@pytest.mark.parametrize("name, frames", [("clip.mp4", 4), ("loop.gif", 4), ("one.png", 1)])
def test_render_to_a_fifo_streams_the_whole_file(tmp_path, name, frames):
    """Every format streams, an MP4 too: it is finished (its index written) before it goes out."""
    fifo = FifoReader(tmp_path, name)
    assert main([*RENDER, "--frames", str(frames), "-o", str(fifo.path)]) == 0
    got = tmp_path / f"got-{name}"
    got.write_bytes(fifo.result())
    if name.endswith(".mp4"):
        assert imageio_ffmpeg.count_frames_and_secs(str(got))[0] == frames
    else:
        assert iio.imread(got, index=None if name.endswith(".gif") else 0).shape[-3:-1] == (36, 64)
    assert stat.S_ISFIFO(os.lstat(fifo.path).st_mode)


@pytest.fixture
def null_device():
    """A null character device node (major 1, minor 3) on a tmpfs of its own, or skip where this
    process may not mount one or make device nodes (not root)."""
    mount = Path(tempfile.mkdtemp(prefix="wgpu-lattice-dev-"))
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mount)], capture_output=True)
    if proc.returncode != 0:
        mount.rmdir()
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.decode().strip() or proc.returncode})")
    try:
        node = mount / "null"
        try:
            os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        except OSError as err:
            pytest.skip(f"cannot make a device node here ({err})")
        yield node
    finally:
        subprocess.run(["umount", "--lazy", str(mount)], check=True)
        mount.rmdir()


def test_profile_json_to_a_character_device_leaves_the_device(null_device, capsys):
    assert main([*PROFILE, "--json", str(null_device)]) == 0
    assert f"wrote {null_device}" in capsys.readouterr().out
    st = os.lstat(null_device)
    assert stat.S_ISCHR(st.st_mode) and st.st_rdev == os.makedev(1, 3)
    assert sorted(f.name for f in null_device.parent.iterdir()) == ["null"]


# --- links and existing files ----------------------------------------------------------------


def test_a_symlinked_output_is_written_through_the_link(tmp_path):
    real = tmp_path / "elsewhere" / "figures.json"
    real.parent.mkdir()
    real.write_text("{}")
    link = tmp_path / "figures.json"
    link.symlink_to(real)
    assert main([*PROFILE, "--json", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads(real.read_text())["frames"] == 2
    assert leftovers(tmp_path) == [] and leftovers(real.parent) == []


def test_a_render_through_a_link_writes_the_target(tmp_path):
    real = tmp_path / "real.png"
    real.write_bytes(b"old")
    link = tmp_path / "link.png"
    link.symlink_to(real.name)  # relative, as ln -s makes them
    assert main([*RENDER, "-o", str(link)]) == 0
    assert link.is_symlink() and iio.imread(real).shape == (36, 64, 4)


@pytest.mark.parametrize("mode", [0o600, 0o640, 0o664])
def test_an_existing_file_keeps_its_mode(tmp_path, mode):
    out = tmp_path / "figures.json"
    out.write_text("{}")
    out.chmod(mode)
    assert main([*PROFILE, "--json", str(out)]) == 0
    assert stat.S_IMODE(out.stat().st_mode) == mode and json.loads(out.read_text())["frames"] == 2


@pytest.mark.parametrize("command", [PROFILE, ["accuracy", "--size", "32x18", "-q"]], ids=["profile", "accuracy"])
def test_a_read_only_file_is_refused_before_the_run(tmp_path, capsys, command):
    out = tmp_path / "figures.json"
    out.write_text("{}")
    out.chmod(0o444)
    assert main([*command, "--json", str(out)]) == 2
    assert one_error(capsys) == (
        f"wgpu-lattice: error: {out} is read-only (mode 0444): it is not replaced; "
        "make it writable (chmod u+w) or remove it"
    )
    assert out.read_text() == "{}" and stat.S_IMODE(out.stat().st_mode) == 0o444


def test_a_read_only_file_is_refused_by_render_and_join(tmp_path, capsys):
    out = tmp_path / "clip.mp4"
    out.write_bytes(b"old")
    out.chmod(0o444)
    assert main([*RENDER, "--frames", "2", "-o", str(out)]) == 2
    assert "is read-only (mode 0444)" in one_error(capsys)
    assert main(["join", str(tmp_path / "a.mp4"), "-o", str(out)]) == 2
    assert "is read-only (mode 0444)" in one_error(capsys)
    assert out.read_bytes() == b"old"


def test_a_dangling_link_is_refused(tmp_path, capsys):
    link = tmp_path / "figures.json"
    link.symlink_to(tmp_path / "missing" / "figures.json")
    assert main([*PROFILE, "--json", str(link)]) == 2
    assert "which does not exist: not written through it" in one_error(capsys)
    assert link.is_symlink() and not (tmp_path / "missing").exists()


@pytest.mark.parametrize("command", [[*PROFILE, "--json"], [*RENDER, "-o"], ["join", "a.mp4", "-o"]])
def test_dash_is_refused_with_a_line(tmp_path, monkeypatch, capsys, command):
    monkeypatch.chdir(tmp_path)
    assert main([*command, "-"]) == 2
    assert "'-' is not an output here" in one_error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_a_folder_or_a_socket_is_refused(tmp_path, capsys):
    import socket

    assert main([*PROFILE, "--json", str(tmp_path)]) == 2
    assert one_error(capsys) == f"wgpu-lattice: error: {tmp_path} is a folder"
    sock_path = tmp_path / "s.json"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(sock_path))
        assert main([*PROFILE, "--json", str(sock_path)]) == 2
    assert one_error(capsys) == f"wgpu-lattice: error: {sock_path} is a socket: not written"
