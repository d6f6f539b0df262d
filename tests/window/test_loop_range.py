"""The timeline in a window (an offscreen canvas, no display needed): I, K, J and Backspace set and
clear the loop range the overlay's timeline shows, the window plays round it, L records exactly
its frames and `render --loop` renders the same; the seamless period's frames are the same
pixels, and a scene without one says why."""

from __future__ import annotations

import math
import re

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

from tests.screenshot import ATOL, MAX_BAD_FRACTION
from tests.window.offscreen import Clock, offscreen_window
from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import Scene, load
from wgpu_lattice.window.timeline import seamless

WINDOW = (64, 36)
FPS = 24.0


@pytest.fixture
def window(tmp_path, monkeypatch):
    """A window on an offscreen canvas in a folder of its own, quality pinned at medium, L at 24 fps."""
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", WINDOW, record_fps=FPS, quality="medium")
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    w.canvas.draw()
    w.canvas.draw()
    yield w
    w.finish()


def key(w, name: str) -> None:
    w.on_key({"event_type": "key_down", "key": name, "modifiers": ()})
    w.canvas.draw()


def shown_time(w) -> float:
    """The time the overlay's status panel shows."""
    line = next(line for line in w.overlay.lines["status"] if line.startswith("T = "))
    return float(re.match(r"T = (\S+) s", line).group(1))


def frames_of(path) -> np.ndarray:
    assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == len(iio.imread(path))
    return iio.imread(path)


def near(video_frame: np.ndarray, picture: np.ndarray, tolerance: float = 4.0) -> bool:
    """A decoded frame is the picture up to H.264's error (tests/video.py's tolerance)."""
    return np.abs(video_frame.astype(int) - picture[..., :3].astype(int)).mean() < tolerance


def test_i_k_and_backspace_set_and_clear_the_range_the_timeline_shows(window):
    assert window.overlay.lines["timeline"][0] == "no loop: I sets in, K out, J the seamless loop"
    key(window, " ")  # paused: the times are the ones set
    window.playback.set_time(1.0)
    key(window, "i")
    assert window.overlay.lines["timeline"][0] == "loop in at T = 1.000 s: K sets out"
    window.playback.set_time(1.5)
    key(window, "k")
    assert window.overlay.lines["timeline"][0] == "loop T = 1.000 .. 1.500 s: 12 frames at 24 fps"
    assert [line for line, _ in window.reported[-2:]] == ["loop in at T = 1.000 s", "loop range T = 1.000 .. 1.500 s"]
    key(window, "Backspace")
    assert window.playback.loop is None and window.overlay.lines["timeline"][0].startswith("no loop:")


def test_the_window_plays_round_the_range(window):
    clock = Clock()
    window.playback.clock = clock
    window.playback.set_time(2.0)
    window.playback.set_loop(2.0, 2.5)
    seen = []
    for _ in range(8):  # 0.15 s a frame: past out twice
        clock.now += 0.15
        window.canvas.draw()
        seen.append(shown_time(window))
    # 2.15, 2.30, 2.45, then 2.60 is 2.10 again, ..., shown to 0.1 s
    assert seen == pytest.approx([2.15, 2.30, 2.45, 2.10, 2.25, 2.40, 2.05, 2.20], abs=0.051)
    assert seen[3] < seen[2] and seen[6] < seen[5]


def test_l_records_exactly_the_range_and_render_loop_renders_the_same_frames(window, tmp_path):
    start, end = 1.0, 1.2  # 5 frames at 24 fps: 1.0 .. 1.0 + 4/24, 1.2 is not one
    window.playback.set_loop(start, end)
    window.playback.set_time(3.0)  # L starts at in whatever the time now
    key(window, "l")
    assert window.reported[-1][0].endswith("the loop range T = 1.000 .. 1.200 s, 5 frames at 24 fps (L stops sooner)")
    for _ in range(8):  # it stops by itself after the fifth
        window.canvas.draw()
    line = window.reported[-1][0]
    found = re.fullmatch(
        r"recorded (\S+\.mp4): 5 frames at 24 fps, T = 1\.0 \.\. (\S+) s, 64x36 \(the loop range's frames\)", line
    )
    assert found and float(found.group(2)) == pytest.approx(start + 4 / FPS, abs=1e-12), line
    assert window.captures.recording is None
    recorded = frames_of(found.group(1))
    assert len(recorded) == 5
    medium = load("lattice").with_quality("medium")
    renderer = Renderer(medium, WINDOW)
    first, last = (renderer.read(renderer.picture(t)) for t in (start, start + 4 / FPS))
    assert near(recorded[0], first) and near(recorded[-1], last) and not near(recorded[-1], first)
    # render --loop: the same frames
    args = ["render", "--quality", "medium", "--size", "64x36", "-q", "--fps", "24", "--loop", "1", "1.2"]
    assert main([*args, "-o", str(tmp_path / "r.mp4")]) == 0
    rendered = frames_of(tmp_path / "r.mp4")
    assert len(rendered) == 5 and near(rendered[0], first) and near(rendered[-1], last)
    assert np.abs(rendered.astype(int) - recorded.astype(int)).mean() < 2.0


def still_lattice() -> Scene:
    """The seed's lattice from a camera that does not fly: it repeats every 8 pi s."""
    return Scene.from_dict({"camera": {"speed": 0.0}, "effects": {"colour": False}}, name="still")


def same_pixels(a: np.ndarray, b: np.ndarray) -> bool:
    """tests/screenshot.py's tolerance: 2/255 a channel, all but 0.2% of the pixels."""
    return np.any(np.abs(a.astype(int) - b.astype(int)) > ATOL, axis=-1).mean() <= MAX_BAD_FRACTION


def test_j_sets_the_seamless_range_whose_ends_are_the_same_pixels(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window(still_lattice(), WINDOW, record_fps=FPS, quality="medium")
    try:
        w.canvas.draw()
        key(w, " ")
        w.playback.set_time(0.5)
        key(w, "j")
        assert w.playback.loop == pytest.approx((0.5, 0.5 + 8.0 * math.pi), rel=1e-15)
        assert w.overlay.lines["timeline"][1] == "seamless loop every 25.133 s (J)"
        assert w.overlay.lines["timeline"][0] == "loop T = 0.500 .. 25.633 s: 604 frames at 24 fps"
    finally:
        w.finish()
    renderer = Renderer(still_lattice().with_quality("medium"), WINDOW)
    at_in, at_out, between = (renderer.read(renderer.picture(0.5 + d)) for d in (0.0, 8.0 * math.pi, 4.0 * math.pi))
    assert same_pixels(at_out, at_in)
    assert not same_pixels(between, at_in)


def test_a_flight_s_seamless_period_s_frames_are_the_same_pixels():
    """Four cells flown and a quarter turn of the spin: the same picture (far out too)."""
    tables = {"geometry": {"twist": 0.0, "variation": 0.0, "twist_spin": math.pi / 8}, "effects": {"colour": False}}
    flight = Scene.from_dict(tables, name="flight").with_quality("medium")
    period = seamless(flight).period
    assert period == pytest.approx(4.0, rel=1e-12)
    renderer = Renderer(flight, WINDOW)
    for start in (0.5, 1000.3):
        at_in, at_out, between = (renderer.read(renderer.picture(start + d)) for d in (0.0, period, period / 2))
        assert same_pixels(at_out, at_in)
        assert not same_pixels(between, at_in)


def test_j_on_a_scene_without_a_seamless_loop_says_why(window):
    key(window, "j")
    why = "no seamless loop: the cells vary in size (variation 0.03): a flight never repeats"
    assert window.playback.loop is None
    assert window.reported[-1] == (why, False)
    assert window.overlay.lines["timeline"][1] == why


def test_render_seamless_renders_one_period_or_says_why_not(tmp_path, capsys):
    still = tmp_path / "still.toml"
    still.write_text("[camera]\nspeed = 0.0\n[effects]\ncolour = false\n", encoding="utf-8")
    args = ["render", "--size", "32x18", "-q", "--fps", "1", "--seamless", "--time", "2"]
    assert main([*args, "--scene", str(still), "-o", str(tmp_path / "s.mp4")]) == 0
    assert len(frames_of(tmp_path / "s.mp4")) == 26  # 2 + k s before 2 + 8 pi
    assert main([*args, "-o", str(tmp_path / "none.mp4")]) == 2
    assert capsys.readouterr().err.splitlines()[-1] == (
        "wgpu-lattice: error: --seamless: no seamless loop: the cells vary in size (variation 0.03): a flight "
        "never repeats"
    )
    assert not (tmp_path / "none.mp4").exists()
    assert main(["render", "--loop", "2", "1", "-o", str(tmp_path / "x.mp4")]) == 2
    assert main(["render", "--loop", "1", "2", "--frames", "3", "-o", str(tmp_path / "x.mp4")]) == 2
    assert capsys.readouterr().err.splitlines()[-2:] == [
        "wgpu-lattice: error: --loop: a range ends after it starts, got 2.0 .. 1.0",
        "wgpu-lattice: error: --loop sets the frames: give no --frames",
    ]


def test_the_scrub_bar_sets_the_time_and_marks_the_range(tmp_path, monkeypatch):
    """A click three quarters along the bar over the range 1 .. 3 s (which spans 0.8 .. 3.2 s) sets
    the time there, and turns no view; the in and out points are amber ticks on it."""
    from wgpu_lattice.window import timeline_panel

    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (480, 270), quality="low")
    try:
        w.canvas.draw()
        key(w, " ")
        w.playback.set_loop(1.0, 3.0)
        w.playback.set_time(2.0)
        w.canvas.draw()
        image = np.asarray(w.canvas.draw())
        left, top, right, bottom = timeline_panel.BAR["rect"]
        row = int((top + bottom) / 2)
        for t in (1.0, 3.0):
            x = left + (t - 0.8) / 2.4 * (right - left)
            ticks = image[row, int(x) - 2 : int(x) + 3, :3].astype(int)
            assert any(r > 200 and 150 < g < 230 and b < 120 for r, g, b in ticks), (t, ticks)
        x, y = left + 0.75 * (right - left), row

        def pointer(kind: str, buttons=(1,)) -> None:
            w.canvas.submit_event(
                {"event_type": kind, "x": x, "y": y, "button": 1, "buttons": buttons, "modifiers": (), "ntouches": 0}
            )
            w.canvas._process_events()  # rendercanvas hands events on as its loop would
            w.canvas.draw()

        pointer("pointer_move", ())
        pointer("pointer_down")
        pointer("pointer_up", ())
        assert w.playback.time == pytest.approx(0.8 + 0.75 * 2.4, abs=0.06)
        assert (w.playback.yaw, w.playback.pitch) == (0.0, 0.0)
        assert shown_time(w) == pytest.approx(w.playback.time, abs=5e-4)
    finally:
        w.finish()
