"""The settings panel's edits that survive (window/edits.py, window/scenes.py): a switch to another
scene and back keeps them, Shift and the number key drops them, a reload drops them; the saved
scene file writes the shortest float (`twist = 0.3`, not the float32 widget's 0.30000001192092896)
and a description saying what was edited from which scene. In a window on an offscreen canvas."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.render.renderer import Renderer
from wgpu_lattice.scene.model import load
from wgpu_lattice.window.edits import shortest
from wgpu_lattice.window.overlay import edited

SIZE = (64, 36)
WIDGET_03 = float(np.float32(0.3))  # what ImGui's float32 slider gives for 0.3


@pytest.fixture
def window(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", SIZE, quality="medium")
    draw(w, 2)
    w.on_key({"event_type": "key_down", "key": " ", "modifiers": ()})  # paused: the time stays
    yield w
    w.finish()


def draw(w, frames: int = 1) -> None:
    for _ in range(frames):
        w.canvas.draw()


def key(w, name: str, shift: bool = False) -> None:
    w.on_key({"event_type": "key_down", "key": name, "modifiers": ("Shift",) if shift else ()})
    draw(w, 2)  # "compiling" where it was not built before, then the pipelines


def picture(w) -> np.ndarray:
    w.renderer.render(w.playback.time)
    return w.renderer.read()


def twisted(w) -> None:
    """The settings panel's edit: twist dragged to 0.3, as its float32 widget gives it."""
    w.switch(scene=edited(w.renderer.scene, "geometry", "twist", WIDGET_03))
    draw(w, 2)


def test_an_edited_float_is_the_shortest_that_float32_reads_back_the_same():
    assert WIDGET_03 == 0.30000001192092896 and shortest(WIDGET_03, 0.5) == 0.3
    assert shortest(float(np.float32(1e6 + 0.3)), 0.0) == 1e6 + 0.3  # typed into a float32 field
    assert np.float32(shortest(WIDGET_03, 0.5)) == np.float32(WIDGET_03)  # the shaders see the same
    assert shortest(WIDGET_03, WIDGET_03) == WIDGET_03  # not edited: as it was, to the bit
    assert shortest(0.1, 0.5) == 0.1  # float64's own (no float32 holds it): as it is
    assert shortest(3, 2) == 3 and shortest(True, False) is True
    assert shortest(1e300, 0.0) == 1e300 and shortest(float("nan"), 0.0) != 0.0  # no float32 holds them


def test_a_switch_to_another_scene_and_back_keeps_the_edits(window):
    twisted(window)
    assert window.renderer.scene.geometry["twist"] == 0.3
    edited_picture = picture(window)
    key(window, "2")
    assert window.renderer.scene.name == "sdf-slice"
    assert window.reported[-1] == ("kept the settings edits of lattice: its number key brings them back", False)
    key(window, "1")
    assert window.renderer.scene.geometry["twist"] == 0.3
    assert window.reported[-1][0] == "lattice with its settings edits (Shift and its number key: its file's)"
    assert np.array_equal(picture(window), edited_picture)
    key(window, "1", shift=True)  # the file's lattice
    assert window.renderer.scene.geometry["twist"] == load("lattice").geometry["twist"]
    assert not np.array_equal(picture(window), edited_picture)
    key(window, "2")
    key(window, "1")
    assert window.renderer.scene.geometry["twist"] == load("lattice").geometry["twist"]  # dropped for good


def test_a_reload_of_the_saved_file_drops_the_edits(window):
    twisted(window)

    class Saved:  # a watcher that saw the scene file saved
        def take(self):
            return [Path("lattice.toml")]

    window.scenes.reload(Saved())
    draw(window, 2)
    assert window.renderer.scene.geometry["twist"] == load("lattice").geometry["twist"]
    key(window, "2")
    key(window, "1")
    assert window.renderer.scene.geometry["twist"] == load("lattice").geometry["twist"]


def test_the_saved_files_write_the_shortest_float_and_say_what_was_edited(window, tmp_path):
    twisted(window)
    window.switch(scene=edited(window.renderer.scene, "effects", "bloom", False))
    draw(window, 2)
    shown = picture(window)
    path = tmp_path / "mine.toml"
    assert window.save_scene(str(path)) == f"saved {path}"
    text = path.read_text(encoding="utf-8")
    assert "\ntwist = 0.3\n" in text and "0.30000001192092896" not in text
    assert text.splitlines()[0] == (
        'description = "edited from lattice: geometry.twist = 0.3, effects.bloom = false; '
        'was: the full effect (Figure 1): GGX, translucency, colour, fog, bloom and vignette"'
    )
    again = Renderer(load(path), SIZE)
    again.render(window.playback.time)
    assert np.array_equal(again.read(), shown)  # the file renders the window's picture
    window.on_key({"event_type": "key_down", "key": "s", "modifiers": ()})  # and S's scene file says the same
    draw(window)
    view = re.fullmatch(r"saved \S+: .*; its view in (\S+\.toml)", window.reported[-1][0]).group(1)
    shot = (tmp_path / view).read_text(encoding="utf-8")
    assert "\ntwist = 0.3\n" in shot and shot.splitlines()[0] == text.splitlines()[0]
