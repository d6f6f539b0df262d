"""An ffmpeg that does not run (IMAGEIO_FFMPEG_EXE pointed at nothing, at /bin/false, at a file that
is not a program): an MP4 render and a join are refused in one line with exit status 2 before any
frame is rendered or any chunk probed, and nothing is written."""

from __future__ import annotations

from pathlib import Path

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.output import mp4

RENDER = ["render", "--size", "32x18", "--frames", "2", "-q"]


@pytest.fixture
def ffmpeg(monkeypatch, tmp_path):
    """Point imageio-ffmpeg at a given binary; the version asked of it forgotten before and after."""

    def use(exe: str) -> None:
        monkeypatch.setenv(mp4.FFMPEG_ENV, exe)
        mp4.ffmpeg_version.cache_clear()

    yield use
    monkeypatch.undo()
    mp4.ffmpeg_version.cache_clear()


def not_a_program(folder: Path) -> str:
    path = folder / "ffmpeg.txt"
    path.write_text("not a program\n")
    path.chmod(0o644)
    return str(path)


CASES = {
    "missing": (lambda d: str(d / "no-ffmpeg"), "does not exist"),
    "false": (lambda d: "/bin/false", "is not a working ffmpeg (asked its -version: exit status 1)"),
    "true": (lambda d: "/bin/true", "is not a working ffmpeg (asked its -version: it printed '')"),
    "not-a-program": (not_a_program, "does not run: Permission denied"),
}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("command", ["render", "join"])
def test_an_unusable_ffmpeg_is_one_line_before_any_work(tmp_path, capsys, ffmpeg, case, command):
    make, said = CASES[case]
    out = tmp_path / "out"
    out.mkdir()
    exe = make(tmp_path)
    ffmpeg(exe)
    argv = [*RENDER, "-o", str(out / "x.mp4")] if command == "render" else ["join", "a.mp4", "-o", str(out / "j.mp4")]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # not even the "rendering ..." line
    assert captured.err == (
        f"wgpu-lattice: error: cannot write an MP4: ffmpeg {exe} {said} (the IMAGEIO_FFMPEG_EXE variable names "
        "it: point it at an ffmpeg, or unset it)\n"
    )
    assert list(out.iterdir()) == []


def test_a_png_needs_no_ffmpeg(tmp_path, ffmpeg):
    ffmpeg("/bin/false")
    assert main(["render", "--size", "32x18", "-q", "-o", str(tmp_path / "x.png")]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]
