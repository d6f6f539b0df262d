"""Captures that cannot be finished leave nothing behind: a recording on a full disk (a small
tmpfs of its own, where this process may mount one) ends with one line, the next L starts
afresh and Esc closes cleanly; the temporary files of a window that died while recording (its X
server gone) are removed by the next window in that folder."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from tests.window.offscreen import offscreen_window
from tests.xwindow import Window, start_xvfb
from wgpu_lattice.window.capture import clean_stale


@pytest.fixture
def full_disk():
    """A folder on a 1 MiB tmpfs of its own, filled but for `room` bytes by a file named filler:
    fill(room) leaves that much free. Skips where this process may not mount one."""
    mount = Path(tempfile.mkdtemp(prefix="wgpu-lattice-full-"))
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount)], capture_output=True)
    if proc.returncode != 0:
        mount.rmdir()
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.decode().strip() or proc.returncode})")

    def fill(room: int) -> None:
        info = os.statvfs(mount)
        (mount / "filler").write_bytes(b"\0" * max(0, info.f_bavail * info.f_frsize - room))

    try:
        yield mount, fill
    finally:
        subprocess.run(["umount", "--lazy", str(mount)], check=True)
        mount.rmdir()


def window_in(folder: Path, size, monkeypatch):
    """A drawn offscreen window at `size` in `folder`."""
    monkeypatch.chdir(folder)
    w = offscreen_window("lattice", size, quality="seed")
    w.canvas.draw()
    return w


def key(w, name: str) -> None:
    w.on_key({"key": name, "modifiers": ()})


def errors(w) -> list[str]:
    return [line for line, error in w.reported if error]


def test_a_recording_that_fills_the_disk_stops_with_one_line(full_disk, monkeypatch):
    folder, fill = full_disk
    w = window_in(folder, (320, 180), monkeypatch)
    fill(4096)
    key(w, "l")
    for _ in range(200):  # the encoded frames soon fill the room left, and ffmpeg stops
        w.canvas.draw()
        if errors(w):
            break
    [line] = errors(w)
    full = "the disk is full \\(no space left on device\\)"
    assert re.fullmatch(rf"recording stopped: cannot write {folder}/lattice-T\S+\.mp4: {full}", line)
    assert w.captures.recording is None and w.playback.fixed_fps is None
    assert os.listdir(folder) == ["filler"]
    key(w, "l")  # a second L starts a recording again, and Esc ends it
    assert w.captures.recording is not None
    key(w, "Escape")
    w.finish()
    assert w.reported[-1][0].startswith("recording ended with no frame")
    assert os.listdir(folder) == ["filler"]


def test_a_recording_the_disk_cannot_finish_is_one_line_at_l(full_disk, monkeypatch):
    folder, fill = full_disk
    w = window_in(folder, (64, 36), monkeypatch)
    fill(8192)
    key(w, "l")
    for _ in range(10):  # small frames: ffmpeg holds them until the file is finished
        w.canvas.draw()
    key(w, "l")
    [line] = errors(w)
    assert re.fullmatch(rf"cannot write {folder}/lattice-T\S+\.mp4: the disk is full \(no space left on device\)", line)
    assert os.listdir(folder) == ["filler"]
    key(w, "Escape")
    w.finish()
    assert len(errors(w)) == 1


def dead_pid() -> int:
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    return int(proc.stdout)


def test_the_next_window_removes_what_a_dead_one_left(tmp_path, monkeypatch):
    dead, mine = dead_pid(), os.getpid()
    left = [
        f".lattice-T1.000.{dead}-0123abcd.part.mp4",
        f".lattice-T1.000.{dead}-0123abcd.part.mp4.untagged.mp4",
        f".lattice-T2.000.{dead}-89abcdef.part.png",
    ]
    kept = [f".lattice-T3.000.{mine}-0123abcd.part.mp4", ".notes.part.mp4", f"lattice-T1.000.{dead}-0123abcd.part.mp4"]
    for name in left + kept:
        (tmp_path / name).write_bytes(b"x")
    w = window_in(tmp_path, (32, 18), monkeypatch)
    w.finish()
    assert sorted(os.listdir(tmp_path)) == sorted(kept)
    [(line, error)] = [r for r in w.reported if "temporary" in r[0]]
    assert not error and line.startswith("removed 3 temporary files a window that did not finish left here: .lattice")


@pytest.mark.window
def test_a_window_whose_x_server_dies_while_recording_leaves_nothing_for_long(tmp_path):
    proc, display = start_xvfb()
    try:
        w = Window(display, "--size", "96x54", cwd=tmp_path)
        w.key("l")
        w.wait_line(r"^wgpu-lattice: recording \S+\.mp4")
        w.wait_title(r"REC [1-9]\d* frames")
    finally:
        proc.kill()
        proc.wait()
    assert w.proc.wait(timeout=60) != 0
    left = os.listdir(tmp_path)
    assert left and all(name.startswith(".lattice-T") for name in left)  # what the next window finds
    assert sorted(clean_stale(tmp_path)) == sorted(left)
    assert os.listdir(tmp_path) == []


def test_a_recording_named_with_a_colon_is_counted_and_kept(tmp_path, monkeypatch):
    """ffmpeg takes 'take-12:30.mp4' for a URL of protocol 'take-12': the frame count reads it by a
    path it cannot (mp4.ffmpeg_path)."""
    import imageio.v3 as iio
    import numpy as np

    from wgpu_lattice.window.capture import Recording

    monkeypatch.chdir(tmp_path)
    rec = Recording(Path("take-12:30.mp4"), 24.0, (32, 18))
    for k in range(3):
        rec.add(np.full((18, 32, 4), 40 * k, np.uint8), k / 24.0)
    rec.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take-12:30.mp4"]
    assert len(iio.imread(tmp_path / "take-12:30.mp4", index=None)) == 3
