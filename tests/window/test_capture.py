"""Views that reproduce (window/capture.py): S writes the PNG at a size of its own and the scene
file of that view, and `render --scene that.toml --size WxH` gives the same frame; L's MP4 carries
the metadata `render` writes, and a render of that metadata's scene gives the same packets. In a
window on an offscreen canvas (no display needed)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from tests.window.offscreen import offscreen_window
from wgpu_lattice.cli import main
from wgpu_lattice.output.join import FIELDS, metadata, packets

WINDOW = (64, 36)


@pytest.fixture
def window(tmp_path, monkeypatch):
    """A LatticeWindow on an offscreen canvas in a folder of its own, S at 96x54; `reported` holds
    what it said."""
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", WINDOW, record_fps=24, shot_size=(96, 54))
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    w.canvas.draw()
    yield w
    w.finish()


def key(w, name: str) -> None:
    w.on_key({"event_type": "key_down", "key": name, "modifiers": ()})


def moved(w) -> None:
    """Take the camera off its path: paused at another time, flown faster, turned."""
    key(w, " ")
    w.playback.set_time(1.25)
    w.playback.change_speed(1)
    w.playback.set_time(2.0)
    w.playback.look(9.0, -4.0, WINDOW[1], w.renderer.scene.camera["fov"])


def pixels(path) -> np.ndarray:
    return np.asarray(Image.open(path))


def shot(w) -> tuple:
    """Press S and draw until it is saved (a shot of its own size takes turns with the frames):
    the PNG and the scene file it reports."""
    key(w, "s")
    w.canvas.draw()
    while w.captures.shots:
        w.canvas.draw()
    line, error = w.reported[-1]
    found = re.fullmatch(r"saved (\S+\.png): lattice at T = \S+ s, (\d+)x(\d+); its view in (\S+\.toml)", line)
    assert found and not error, line
    return found.group(1), (int(found.group(2)), int(found.group(3))), found.group(4)


def render(scene, size, out, *more) -> None:
    args = ["render", "--scene", str(scene), "--size", f"{size[0]}x{size[1]}", "-q", "-o", str(out), *more]
    assert main(args) == 0


def test_s_at_its_own_size_and_render_of_its_scene_file_give_the_same_frame(window, tmp_path):
    moved(window)
    png, size, view = shot(window)
    assert size == (96, 54) and pixels(png).shape == (54, 96, 4)
    text = (tmp_path / view).read_text(encoding="utf-8")
    assert "[pose]" in text and "time = 2.0" in text and 'preset = "medium"' in text
    assert Image.open(png).text["scene.toml"] == text
    render(view, size, tmp_path / "again.png")
    assert np.array_equal(pixels(tmp_path / "again.png"), pixels(png))
    # the default camera at that time is another picture: the pose made the difference
    render("lattice", size, tmp_path / "plain.png", "--time", "2.0")
    assert not np.array_equal(pixels(tmp_path / "plain.png"), pixels(png))


def test_s_at_the_window_size_saves_the_frame_on_screen_and_render_gives_it_again(window, tmp_path):
    window.captures.shot_size = None
    moved(window)
    assert window.rebuild(quality="high")  # another quality: the scene file holds it
    png, size, view = shot(window)
    assert size == WINDOW
    text = (tmp_path / view).read_text(encoding="utf-8")
    assert 'preset = "high"' in text
    assert re.search(r"^accumulate = \d+", text, re.M)  # paused: the picture shown is an accumulation
    render(view, size, tmp_path / "again.png")
    assert np.array_equal(pixels(tmp_path / "again.png"), pixels(png))
    png2, _, view2 = shot(window)  # the same time again: names of their own
    assert (png2, view2) != (png, view) and png2.endswith("-2.png") and view2.endswith("-2.toml")


def saving(w) -> tuple[int, int] | None:
    """The overlay's 'saving 96x54 (n/N)': (n, N), or None where it says nothing of a shot."""
    found = [re.fullmatch(r"saving 96x54 \((\d+)/(\d+)\)", line) for line in w.overlay.lines["status"]]
    found = [f for f in found if f]
    return (int(found[0].group(1)), int(found[0].group(2))) if found else None


def test_s_at_its_own_size_renders_in_turns_while_the_window_answers_keys(window, tmp_path):
    moved(window)
    for _ in range(5):  # paused: the shot holds the accumulation shown
        window.canvas.draw()
    window.captures.turn_s = 0.0  # a turn renders one frame of the shot
    key(window, "s")
    window.canvas.draw()  # the frame S saves, and the shot's first turn after it
    window.canvas.draw()
    done, total = saving(window)
    assert done == 1 and total > 3 and not any(line.startswith("saved") for line, _ in window.reported)
    key(window, "ArrowRight")  # a key while it saves: the overlay shows it at the next frame
    window.canvas.draw()
    assert f"T = {2.0 + 1 / 60:.3f} s, paused, 1/64 samples, flight speed 2x" in window.overlay.lines["status"]
    assert saving(window) == (2, total)
    for _ in range(total - 3):
        window.canvas.draw()
    assert not window.captures.shots
    window.canvas.draw()
    assert saving(window) is None
    found = re.fullmatch(
        r"saved (\S+\.png): lattice at T = 2\.0 s, 96x54; its view in (\S+\.toml)", window.reported[-1][0]
    )
    assert found, window.reported[-1]
    text = (tmp_path / found.group(2)).read_text(encoding="utf-8")
    assert re.search(rf"^accumulate = {total}(\s|$)", text, re.M)  # the picture shown when S was pressed
    render(found.group(2), (96, 54), tmp_path / "again.png")
    assert np.array_equal(pixels(tmp_path / "again.png"), pixels(tmp_path / found.group(1)))


def test_a_shot_still_saving_when_the_window_closes_is_written(window, tmp_path):
    window.captures.turn_s = 0.0
    key(window, " ")
    window.canvas.draw()
    window.canvas.draw()
    key(window, "s")
    window.canvas.draw()
    assert window.captures.shots
    window.finish()
    found = re.fullmatch(r"saved (\S+\.png): lattice at T = \S+ s, 96x54; its view in \S+", window.reported[-1][0])
    assert found and pixels(tmp_path / found.group(1)).shape == (54, 96, 4)


def test_l_records_the_metadata_render_writes_and_render_gives_the_same_packets(window, tmp_path):
    window.playback.look(-6.0, 3.0, WINDOW[1], window.renderer.scene.camera["fov"])
    key(window, "l")
    for _ in range(3):
        window.canvas.draw()
    key(window, "l")
    found = re.fullmatch(r"recorded (\S+\.mp4): 3 frames at 24 fps, .*, 64x36", window.reported[-1][0])
    assert found, window.reported[-1]
    recorded = metadata(tmp_path / found.group(1))
    assert recorded is not None and set(FIELDS) <= set(recorded)
    assert (recorded["frames"], recorded["fps"], recorded["first"], recorded["size"]) == (3, 24.0, 0, [64, 36])
    assert recorded["scene"]["pose"]["yaw"] != 0.0 and recorded["scene"]["time"] == recorded["time"]
    # the scene it names, as a file: render's MP4 of it holds the same metadata and the same packets
    from wgpu_lattice.scene.model import Scene
    from wgpu_lattice.scene.writer import to_toml

    view = tmp_path / "recorded.toml"
    view.write_text(to_toml(Scene(**recorded["scene"])), encoding="utf-8")
    render(view, WINDOW, tmp_path / "r.mp4", "--frames", "3", "--fps", "24")
    rendered = metadata(tmp_path / "r.mp4")
    assert set(rendered) == set(recorded)
    assert {k: v for k, v in rendered.items() if k != "scene"} == {k: v for k, v in recorded.items() if k != "scene"}
    assert {**rendered["scene"], "name": "lattice"} == recorded["scene"]
    assert packets(tmp_path / "r.mp4")[1] == packets(tmp_path / found.group(1))[1]
