"""A Clip (frame k at time + k / fps, frames first .. first + frames - 1) is what an export, a
render on Dask and the MP4's metadata carry; the exporter's bar follows the one progress rule."""

from __future__ import annotations

import os
import signal
import time
import tracemalloc

import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.output.export import ExportError, export
from wgpu_lattice.output.join import metadata
from wgpu_lattice.render import renderer as renderer_module
from wgpu_lattice.scene.clip import Clip

SIZE = (32, 18)


@pytest.fixture(scope="module")
def renderer():
    return Renderer("lattice", SIZE)


def test_frame_times_and_parts():
    clip = Clip(time=1.0, fps=4.0, first=2, frames=5)
    assert list(clip.times()) == [1.5, 1.75, 2.0, 2.25, 2.5] and clip.time_of(10) == 3.5
    assert len(clip.times()) == 5 and clip.times()[-1] == 2.5 and clip.times()[1:3] == [1.75, 2.0]
    assert (clip.last, clip.end, clip.span()) == (6, 7, "frames 2..6")
    parts = clip.split(2)
    assert [(p.first, p.frames) for p in parts] == [(2, 2), (4, 2), (6, 1)]
    assert [t for p in parts for t in p.times()] == list(clip.times())  # the parts are the clip's frames
    assert [clip.parts(n) for n in (1, 2, 5, 6)] == [5, 3, 1, 1]
    assert Clip.from_dict(clip.as_dict()) == clip


@pytest.mark.parametrize(
    "values, message",
    [
        ({"frames": 0}, "frames must be at least 1, got 0"),
        ({"first": -1}, "first must be at least 0, got -1"),
        ({"frames": 2.5}, "frames must be an integer"),
        ({"fps": 0.0}, "fps must be between 0.01 and 1000, got 0.0"),
        ({"fps": float("nan")}, "fps must be between"),
        ({"time": float("inf")}, "time must be a finite number of seconds within +-1e+12"),
        ({"time": 1e12, "first": 30}, "frame 30 would be at time 1000000000001.0: must be a finite number"),
    ],
)
def test_a_clip_out_of_range_says_which_number(values, message):
    with pytest.raises(ValueError) as error:
        Clip(**values)
    assert str(error.value).startswith(message)


def test_export_takes_a_clip_or_its_numbers(renderer, tmp_path):
    clip = Clip(time=0.5, fps=10.0, first=3, frames=2)
    by_clip = export(renderer, tmp_path / "c_%02d.png", clip, progress=False)
    by_numbers = export(renderer, tmp_path / "n_%02d.png", time=0.5, fps=10.0, first=3, frames=2, progress=False)
    assert [p.name for p in by_clip] == ["c_03.png", "c_04.png"]
    assert [p.read_bytes() for p in by_clip] == [p.read_bytes() for p in by_numbers]
    export(renderer, tmp_path / "c.mp4", clip, progress=False)
    assert Clip.from_dict(metadata(tmp_path / "c.mp4")) == clip
    with pytest.raises(TypeError, match="give a clip or frames, not both"):
        export(renderer, tmp_path / "x.png", clip, frames=1)
    with pytest.raises(ExportError, match="^frames must be at least 1"):  # one line on the command line
        export(renderer, tmp_path / "x.png", frames=0)
    with pytest.raises(ExportError, match="^frame 2 would be at time"):
        export(renderer, tmp_path / "y.mp4", time=1e12, frames=3, fps=1.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.mp4", "c_03.png", "c_04.png", "n_03.png", "n_04.png"]


@pytest.mark.parametrize(
    "frames, progress, shown", [(3, True, True), (3, False, False), (3, None, False), (1, True, False)]
)
def test_the_bar_is_shown_when_asked_for_and_there_is_more_than_one_frame(
    renderer, tmp_path, capfd, frames, progress, shown
):
    """None leaves it to the terminal (here stderr is a pipe: no bar); one frame has nothing to count."""
    export(renderer, tmp_path / "f_%02d.png", frames=frames, progress=progress)
    err = capfd.readouterr().err
    assert (f"{frames}/{frames}" in err) == shown, err


BILLION = 10**9


@pytest.fixture
def times_as_they_come(monkeypatch):
    """Clip.time_of counted: a regression that computes every frame's time up front fails at the
    thousandth, not in swap."""
    built = [0]
    time_of = Clip.time_of

    def counted(self, k):
        built[0] += 1
        assert built[0] < 1000, "the frames' times are being computed up front"
        return time_of(self, k)

    monkeypatch.setattr(Clip, "time_of", counted)


def test_a_billion_frames_cost_nothing_up_front(times_as_they_come):
    """The times of a clip are computed as the frames come: a billion frames' clip and its times
    cost no memory, and the last frame's time was checked when the clip was made."""
    tracemalloc.start()
    try:
        clip = Clip(time=2.0, fps=30.0, frames=BILLION)
        times = clip.times()
        last = times[-1]
        first = next(iter(times))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert (len(times), first, last) == (BILLION, 2.0, clip.time_of(clip.last))
    assert peak < 1 << 16, f"{peak} bytes traced"
    with pytest.raises(ValueError, match=f"frame {BILLION - 1} would be at time"):
        Clip(time=1e12 - 1e6, fps=1.0, frames=BILLION)


def test_render_of_a_billion_frames_starts_at_once_and_stops_at_the_first_signal(
    renderer, tmp_path, monkeypatch, capsys, times_as_they_come
):
    """`render --frames 1000000000` reaches its first frame at once, having allocated next to
    nothing for the frames to come (a list of their times was gigabytes); a SIGINT there stops it
    at the next frame with exit status 130 and no output."""
    render = renderer_module.Renderer.render
    first_frame: list = []

    def render_and_interrupt(self, *args, **kwargs):
        if not first_frame:
            first_frame.append((time.monotonic() - start, tracemalloc.get_traced_memory()[1]))
            os.kill(os.getpid(), signal.SIGINT)  # noted now, acted on at the next frame
        return render(self, *args, **kwargs)

    monkeypatch.setattr(renderer_module.Renderer, "render", render_and_interrupt)
    out = tmp_path / "x.mp4"
    argv = ["render", "--size", "32x18", "--frames", str(BILLION), "-q", "-o", str(out)]
    tracemalloc.start()
    try:
        start = time.monotonic()
        code = main(argv)
    finally:
        tracemalloc.stop()
    err = capsys.readouterr().err
    assert code == 130, err
    assert err.startswith("wgpu-lattice: interrupted by SIGINT: "), err
    seconds, peak = first_frame[0]
    assert seconds < 3.0, f"the first frame came {seconds:.1f} s after the start"
    assert peak < 32 << 20, f"{peak >> 20} MiB traced before the first frame"
    assert list(tmp_path.iterdir()) == []
