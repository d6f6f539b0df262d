"""GIF export: frame times right at any frame rate (delays in whole hundredths of a second,
rounded on the cumulative time), and memory bounded however many frames (written one by one)."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from PIL import Image, ImageSequence

from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.output.export import export

SIZE = (32, 18)


@pytest.fixture(scope="module")
def renderer():
    return Renderer("lattice", SIZE)


def delays_ms(path) -> list[int]:
    with Image.open(path) as im:
        return [frame.info.get("duration", 0) for frame in ImageSequence.Iterator(im)]


@pytest.mark.parametrize(
    "fps, frames, shown",
    [
        (60, 12, [20, 10, 20, 20, 10, 20] * 2),  # 1.67 cs a frame: 2 and 1 in turn, 20 cs in all
        (30, 9, [30, 40, 30] * 3),  # 3.33 cs: 90 ms was 100 ms short before
        (25, 4, [40] * 4),
        (7, 5, [140, 150, 140, 140, 140]),  # 14.29 cs: starts at 0, 14, 29, 43, 57, ends at 71
    ],
)
def test_delays_add_up_to_the_right_time(renderer, tmp_path, fps, frames, shown):
    out = tmp_path / "loop.gif"
    export(renderer, out, frames=frames, fps=fps, progress=False)
    got = delays_ms(out)
    assert got == shown
    assert sum(got) == round(100 * frames / fps) * 10  # the whole loop lasts frames / fps


def test_above_100_fps_no_frame_has_a_zero_delay(renderer, tmp_path):
    """At 1000 fps a frame lasts 0.1 cs: the frames that would never be on screen are left out,
    the rest keep their times (and the total is right)."""
    out = tmp_path / "fast.gif"
    export(renderer, out, frames=50, fps=1000, progress=False)
    got = delays_ms(out)
    assert got == [10] * 5  # frames 4, 14, 24, 34 and 44: 50 ms in all


def test_the_last_frame_is_always_written(renderer, tmp_path):
    out = tmp_path / "one.gif"
    export(renderer, out, frames=3, fps=1000, progress=False)
    with Image.open(out) as im:
        assert im.n_frames == 1 and im.size == SIZE


def test_frames_are_the_rendered_ones(renderer, tmp_path):
    """Each GIF frame is its render, palette-quantised: close in colour, and in the right order."""
    out = tmp_path / "loop.gif"
    export(renderer, out, time=2.0, frames=3, fps=10, progress=False)
    with Image.open(out) as im:
        gif = [np.asarray(f.convert("RGB"), dtype=int) for f in ImageSequence.Iterator(im)]
    for k, frame in enumerate(gif):
        renderer.render(2.0 + k / 10)
        rendered = renderer.read()[..., :3].astype(int)
        assert np.abs(frame - rendered).mean() < 3
    assert np.abs(gif[0] - gif[2]).mean() > 3  # and they differ from each other


@pytest.mark.parametrize("fps, note", [(60, "1 or 2 cs"), (1000, "left out"), (30, "3 or 4 cs")])
def test_the_command_line_says_how_the_delays_are_rounded(tmp_path, capsys, fps, note):
    out = tmp_path / "loop.gif"
    assert main(["render", "--size", "32x18", "--frames", "12", "--fps", str(fps), "-o", str(out)]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if line.startswith("note: GIF delays")]
    assert len(lines) == 1 and note in lines[0]
    assert ("many viewers show delays under 2 cs as 10 cs" in lines[0]) == (fps > 50)


def test_a_gif_at_an_even_rate_has_no_note(tmp_path, capsys):
    assert main(["render", "--size", "32x18", "--frames", "4", "--fps", "25", "-o", str(tmp_path / "a.gif")]) == 0
    assert "note:" not in capsys.readouterr().out


class Frames:
    """A stand-in Renderer that yields distinct frames of a given size, without the GPU."""

    def __init__(self, size):
        self.size = size
        y, x = np.mgrid[0 : size[1], 0 : size[0]]
        colours = np.random.default_rng(0).integers(0, 256, (16, 4), dtype=np.uint8)
        self.base = colours[(x // 8 + y // 8) % 16]  # 16 colours: quick to quantise

    def frames(self, times):
        for k, _ in enumerate(times):
            yield np.roll(self.base, k, axis=1)  # a fresh array per frame, as Renderer.read() returns


def test_memory_stays_bounded_however_many_frames(tmp_path):
    """Peak traced memory of a 100-frame GIF at 320x180 is that of a few frames (the exporter's
    queue), not of 100 (0.23 MB each): it was 23 MB when every frame was held to the end."""
    frames = Frames((320, 180))
    tracemalloc.start()
    try:
        export(frames, tmp_path / "long.gif", frames=100, fps=30, progress=False)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    per_frame = 320 * 180 * 4
    assert peak < 20 * per_frame, f"peak {peak / 1e6:.1f} MB"
    with Image.open(tmp_path / "long.gif") as im:
        assert im.n_frames == 100


def test_a_billion_frame_gif_costs_nothing_up_front(tmp_path):
    """Issue 23, defect 7, for GIFs: the delays are worked out frame by frame; the timing note and
    the writer build no list of a billion delays."""
    from wgpu_lattice.output.gif import GifWriter, timing_note

    tracemalloc.start()
    note = timing_note(10**9, 60)
    writer = GifWriter(tmp_path / "long.gif", 60.0, 10**9)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    writer.file.close()
    assert "2 or 1 cs" in note or "1 or 2 cs" in note
    assert peak < 4 << 20
