"""The state the overlay shows as well as the title (window/overlay_status.py): REC with frames and
seconds while L records, the samples in a paused picture (the count S writes), the render scale
actually traced (every pixel while paused, whatever the governor's rung), and the frame-time graph
(window/frame_graph.py) with the governor's budget. In process, on offscreen canvases."""

from __future__ import annotations

import re
import tomllib

import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.window.frame_graph import FrameGraph
from wgpu_lattice.window.overlay_status import compact_parts


def press(w, key: str) -> None:
    w.on_key({"event_type": "key_down", "key": key, "modifiers": ()})


def draw(w, frames: int = 1) -> None:
    for _ in range(frames):
        w.canvas.draw()


@pytest.fixture
def window(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (64, 36), record_fps=24, quality="seed")
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    draw(w, 2)
    yield w
    w.finish()


def test_rec_shows_the_frames_and_seconds_recorded(window):
    press(window, "l")
    draw(window, 3)
    status = window.overlay.lines["status"]
    assert "REC 3 frames, 0.1 s" in status  # 3 frames at 24 fps
    window.title.update(0.0, window.renderer.size, window.renderer.scene, 0.0, force=True)
    assert "| REC 3 frames, 0.1 s |" in window.title.text  # (written twice a second)
    press(window, "l")
    draw(window)
    assert not any(line.startswith("REC") for line in window.overlay.lines["status"])


def test_the_samples_shown_are_those_s_writes(window, tmp_path):
    press(window, " ")
    draw(window, 5)
    assert window.overlay.lines["status"][3].endswith(", paused, 5/64 samples")
    press(window, "s")
    draw(window)  # the frame saved: its samples, the sixth
    shown = re.search(r"(\d+)/64 samples", window.overlay.lines["status"][3]).group(1)
    saved = re.match(r"saved (\S+\.png)", next(line for line, _ in window.reported if line.startswith("saved ")))
    scene_file = tmp_path / saved.group(1).replace(".png", ".toml")
    assert tomllib.loads(scene_file.read_text())["accumulate"] == int(shown) == 6
    assert f"| {shown} samples" in window.title.text


def test_a_paused_window_says_it_traces_every_pixel_whatever_the_governor_chose(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (64, 36))  # the governor, at its start rung: scale 0.55
    try:
        w.overlay.expanded = True
        draw(w, 3)
        assert w.overlay.lines["status"][0].startswith("lattice | auto scale 0.55")
        assert "auto scale 0.55" in w.title.text and compact_parts(w)[-1] == "auto scale 0.55"
        assert w.renderer.march_size[1] < 36  # traced at the governor's scale
        press(w, " ")
        draw(w)
        assert re.fullmatch(
            r"lattice \| auto scale 0\.55[^;]* playing; render scale 1 \(paused: every pixel traced\)",
            w.overlay.lines["status"][0],
        )
        assert re.search(r"\| auto scale 0\.55[^|]* \(paused: scale 1\) \|", w.title.text), w.title.text
        assert compact_parts(w)[-1] == "scale 1"  # the one line's last part
    finally:
        w.finish()


@pytest.mark.parametrize(
    "size, fill",
    [
        ((640, 360), "fill within 0.07"),
        ((320, 180), "fill within 0.04, edges as 2x2 grids"),
        ((96, 54), "fill within 0, edges as 2x2 grids"),  # below 64 rows: every pixel whose neighbours differ
    ],
)
def test_the_status_says_how_this_size_fills(size, fill, tmp_path, monkeypatch):
    """medium pinned: below 360 rows it traces edges as grids, found at edge_contrast."""
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice-ggx", size, quality="medium")
    try:
        w.overlay.expanded = True
        draw(w)
        assert w.overlay.lines["status"][0] == f"lattice-ggx | medium, render scale 1, {fill}"
    finally:
        w.finish()


def test_the_graph_shows_frame_times_against_the_governors_budget(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (64, 36))
    try:
        w.overlay.expanded = True
        draw(w, 6)
        w.title.restart()  # a new pipeline (the governor's move): the title has no frames yet
        draw(w)
        assert re.fullmatch(r"\d+\.\d fps, \d+\.\d ms a frame", w.overlay.lines["status"][1])  # the graph's
        first, *gpu = w.overlay.lines["graph"]
        assert re.fullmatch(r"frame \d+\.\d ms, slowest \d+\.\d ms in 5 s, budget 16\.7 ms", first), first
        assert gpu == [] or gpu[0].startswith("GPU march "), gpu  # (which: the unit test below)
        assert len(w.overlay.graph.frames) >= 4
    finally:
        w.finish()


def test_the_graph_keeps_the_last_seconds_and_trusted_pass_times_only():
    graph = FrameGraph(keep_s=5.0)
    for i in range(70):  # 7 s at 10 fps: 20 ms, then 40 ms frames from 4 s on
        graph.add(i / 10, {"frame": 20.0 if i < 40 else 40.0, "march": 3.0}, trusted=i >= 60)
    graph.add(7.0, {"march": 3.0}, trusted=True)  # no wall time (paused): not a frame
    assert len(graph.frames) == 51 and graph.frames[0][0] == pytest.approx(1.9)
    assert graph.lines(16.7) == ["frame 40.0 ms, slowest 40.0 ms in 5 s, budget 16.7 ms", "GPU march 3.00 ms"]
    for i in range(70, 121):  # the timestamps untrusted since (a new pipeline's check): frame times only
        graph.add(i / 10, {"frame": 30.0, "march": 3.0}, trusted=False)
    assert graph.lines(None) == ["frame 30.0 ms, slowest 30.0 ms in 5 s, no budget (quality pinned)"]
    assert graph.median_ms(1.0) == 30.0 and graph.median_ms(5.0) == 30.0
    graph.clear()
    assert graph.lines(16.7) == ["frame times: none in the last 5 s (paused)"] and graph.median_ms(1.0) is None
