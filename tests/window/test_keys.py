"""The window's key table (window/keys.py): every key in it reaches its action, H's help lists
exactly its keys, and in a window (an offscreen canvas, no display needed) each key does what its
line of the help says, and the overlay (window/overlay.py) shows what it should."""

from __future__ import annotations

import dataclasses
import re

import imageio.v3 as iio
import numpy as np
import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.window.keys import FREE_KEYS, KEYS, LISTED, KeyTable, Press, help_text


def event(name: str, shift: bool = False) -> dict:
    """The key_down event rendercanvas sends: a letter in upper case while Shift is held."""
    key = name.upper() if shift and len(name) == 1 else name
    return {"event_type": "key_down", "key": key, "modifiers": ("Shift",) if shift else ()}


def help_lines(text: str) -> list[tuple[str, str]]:
    """(key, what it does) of each line of the help: the two are apart by two spaces or more."""
    return [re.fullmatch(r"  (\S.*?) {2,}(\S.*)", line).groups() for line in text.splitlines()]


@pytest.mark.parametrize(
    "keys, key",
    [pytest.param(keys, key, id=key.label) for keys in (KEYS, FREE_KEYS) for key in keys if key.names],
)
def test_every_key_in_the_table_reaches_its_action(keys, key):
    calls = []

    def noting(entry):
        return lambda window, press: calls.append((window, entry.label, press))

    table = KeyTable(*(dataclasses.replace(entry, action=noting(entry)) for entry in keys))
    window = object()
    for name in key.names:
        for shift in (False, True):
            assert table.dispatch(window, event(name, shift)) is key.redraw
            assert calls[-1] == (window, key.label, Press(name, shift))
    assert len(calls) == 2 * len(key.names)


def test_a_key_not_in_the_table_does_nothing():
    calls = []
    table = KeyTable(*(dataclasses.replace(entry, action=lambda *args: calls.append(args)) for entry in KEYS))
    for name in ("x", "0", "Tab", "F2", ""):
        assert table.dispatch(object(), event(name)) is False
    assert calls == []


def test_only_the_pointer_gestures_have_no_key():
    assert [key.label for key in KEYS if not key.names] == ["scroll", "drag"]


def test_a_key_in_two_entries_is_refused():
    first, second = list(KEYS)[:2]
    with pytest.raises(ValueError, match="'r' is both"):
        KeyTable(dataclasses.replace(first, names=("r",)), dataclasses.replace(second, names=("r",)))


def test_the_help_lists_exactly_the_table_keys():
    lines = help_lines(KEYS.help(record_fps="24"))
    assert [label for label, _ in lines] == [key.label for key in KEYS]
    assert [what for _, what in lines] == [key.what.replace("{record_fps}", "24") for key in KEYS]
    assert "at 24 fps" in dict(lines)["L"]


@pytest.fixture
def window(tmp_path, monkeypatch):
    """A LatticeWindow on an offscreen canvas, in a folder of its own; `reported` holds what it said.
    Its quality is pinned at medium (the governor's own tests are in test_governor.py and
    test_converge.py), so the keys' effects are known."""
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (64, 36), record_fps=24, quality="medium")
    draw(w, 2)  # the first frame says "compiling", the second builds
    yield w
    w.finish()


def press(w, name: str, shift: bool = False, modifiers=()) -> None:
    w.on_key({**event(name, shift), "modifiers": tuple(modifiers) + (("Shift",) if shift else ())})


def draw(w, frames: int = 1):
    """The window's pixels after `frames` frames, (H, W, 4) uint8."""
    for _ in range(frames):
        image = np.asarray(w.canvas.draw())
    return image


def test_each_key_does_what_its_line_says(window):
    play = window.playback
    press(window, " ")
    assert play.paused and window.title.due == 0.0  # the title is written at the next frame
    t = play.time
    press(window, "ArrowRight")
    assert play.time == pytest.approx(t + 1 / 60)
    press(window, "ArrowLeft", shift=True)
    assert play.time == pytest.approx(t - 9 / 60)
    press(window, "ArrowUp")
    press(window, "ArrowUp")
    press(window, "ArrowDown")
    assert play.speed == 2.0
    press(window, "r")
    assert (play.time, play.speed, play.paused) == (0.0, 1.0, True)
    press(window, "2")  # a scene not built yet: one frame says "compiling", the next builds it
    draw(window)
    assert window.overlay.lines["compiling"] == ["compiling sdf-slice (medium)..."]
    assert window.renderer.scene.name == "lattice"
    draw(window)
    assert window.renderer.scene.name == "sdf-slice" and "compiling" not in window.overlay.lines
    press(window, "]")
    draw(window, 2)
    assert window.renderer.scene.quality["preset"] == "high"
    press(window, "[")  # built before: at once
    assert window.renderer.scene.quality["preset"] == "medium"
    press(window, "[")
    draw(window, 2)
    assert window.renderer.scene.quality["preset"] == "low"
    t = play.time
    press(window, ".")
    press(window, ".")
    press(window, ",")
    assert play.time == pytest.approx(t + 1 / 60)
    for key in ("f", "F11"):
        press(window, key)
        assert window.reported[-1] == ("fullscreen is not available with this backend", False)
    press(window, "h")
    line, error = window.reported[-1]
    assert not error and line == "keys:\n" + help_text(record_fps="24")
    assert [label for label, _ in help_lines(line.split("\n", 1)[1])] == [key.label for key in LISTED]
    press(window, "Escape")
    assert window.canvas.get_closed()


@pytest.mark.parametrize("keys", [("q", ()), ("q", ("Control",)), ("Escape", ())], ids=["Q", "Ctrl+Q", "Esc"])
def test_q_and_esc_quit(window, keys):
    press(window, keys[0], modifiers=keys[1])
    assert window.canvas.get_closed()


def test_the_wheel_changes_the_flight_speed(window):
    window.on_wheel({"event_type": "wheel", "dy": -100.0})  # one notch away from the user
    assert window.playback.speed == 2.0
    for _ in range(4):  # a touchpad: a notch in small steps
        window.on_wheel({"event_type": "wheel", "dy": 50.0})
    assert window.playback.speed == 0.5


def test_the_overlay_shows_the_state_help_and_hint_and_o_hides_it(window):
    play = window.playback
    window.overlay.expanded = True  # a window this small shows one line until it is clicked
    press(window, " ")
    shown = draw(window)
    status = window.overlay.lines["status"]
    assert status[0] == "lattice | medium, render scale 1 (paused: every pixel traced)"
    assert status[3] == f"T = {play.time:.3f} s, paused, 1/64 samples"
    assert status[2] == "GPU times: checking..." or status[2].startswith(("GPU march ", "GPU times untrusted"))
    press(window, "h")  # the keys panel: every key of the table, as the table says it
    draw(window)
    assert window.overlay.lines["help"] == [f"{k.label}: {k.what.format(record_fps='24')}" for k in LISTED]
    press(window, "h")
    draw(window)
    assert "help" not in window.overlay.lines
    press(window, "x")  # not a key: a hint in the overlay, and once on the terminal
    press(window, "y")
    draw(window)
    assert window.overlay.lines["status"][-1] == "unknown key: H for help"
    assert [line for line, _ in window.reported if "H for help" in line] == ["no key 'x' here: H for help"]
    press(window, "Shift")  # a modifier alone is no unknown key
    assert len([line for line, _ in window.reported if "H for help" in line]) == 1
    press(window, "o")
    hidden = draw(window)
    assert window.overlay.lines == {}
    # (the status panel covers most of a window this small)
    moved = np.abs(shown[..., :3].astype(int) - hidden[..., :3].astype(int)).max(axis=-1) > 8
    assert moved[:20, :40].mean() > 0.2
    # what S saves holds no overlay: the Renderer's frame (here the paused window's accumulation)
    press(window, "o")
    press(window, "s")
    on_screen = draw(window)
    saved = iio.imread(re.fullmatch(r"saved (\S+\.png): .*", window.reported[-1][0]).group(1))[..., :3]
    assert np.array_equal(saved, window.renderer.read()[..., :3])
    assert (np.abs(on_screen[:20, :40, :3].astype(int) - saved[:20, :40]).max(axis=-1) > 8).mean() > 0.2


def test_s_saves_the_next_frame_and_l_records(window, tmp_path):
    press(window, "s")
    window.canvas.draw()
    saved = re.match(r"saved (\S+\.png): lattice at T = \S+ s, 64x36; its view in ", window.reported[-1][0])
    assert saved and (tmp_path / saved.group(1)).is_file()
    press(window, "l")
    assert re.fullmatch(r"recording \S+\.mp4 at 24 fps \(L stops\)", window.reported[-1][0])
    for _ in range(3):
        window.canvas.draw()
    assert window.captures.recording.frames == 3 and "| REC " in window.title.text
    press(window, "l")
    assert re.fullmatch(r"recorded \S+\.mp4: 3 frames at 24 fps, .*, 64x36", window.reported[-1][0])


def test_a_broken_scene_is_reported_as_an_error_and_the_window_keeps_its_own(window, tmp_path):
    (tmp_path / "broken.toml").write_text('[geometry]\nkind = "latice"\n')
    assert window.rebuild(source=str(tmp_path / "broken.toml")) is False
    line, error = window.reported[-1]
    assert error == "reload failed"
    # named relative to the working folder (the window's, tmp_path) that holds it
    assert line.startswith("broken.toml:2:8: geometry.kind = 'latice': expected one of"), line
    assert line.endswith('(the last good pipeline keeps running)\n    2 | kind = "latice"\n      |        ^'), line
    assert window.renderer.scene.name == "lattice"


def test_a_settings_edit_rebuilds_the_picture_and_keeps_the_rest(window):
    from wgpu_lattice.scene.rules import SceneError
    from wgpu_lattice.window.overlay import edited, settings_rules

    scene = window.renderer.scene
    offered = {(table, key) for table, key, _ in settings_rules(scene)}
    assert {("geometry", "twist"), ("effects", "colour"), ("quality", "samples")} <= offered
    assert ("geometry", "lipschitz") not in offered  # a field file's key, not the lattice's
    press(window, " ")
    before = draw(window)
    untwisted = edited(scene, "geometry", "twist", 0.0)
    assert untwisted.geometry["twist"] == 0.0 and untwisted.effects == scene.effects
    window.switch(scene=untwisted)
    after = draw(window, 2)  # "compiling", then the new pipelines
    assert window.renderer.scene.geometry["twist"] == 0.0
    assert np.abs(after[..., :3].astype(int) - before[..., :3].astype(int)).max() > 40
    press(window, "]")  # a quality key keeps the edit
    draw(window, 2)
    assert window.renderer.scene.quality["preset"] == "high" and window.renderer.scene.geometry["twist"] == 0.0
    sharper = edited(window.renderer.scene, "quality", "samples", 9)
    assert sharper.quality["samples"] == 9 and sharper.quality_overrides["samples"] == 9
    with pytest.raises(SceneError, match="geometry.twist"):
        edited(scene, "geometry", "twist", 9.0)


def test_the_settings_panel_saves_the_edited_scene_as_a_file_that_renders_it(window, tmp_path):
    from wgpu_lattice.scene.model import load
    from wgpu_lattice.window.overlay import edited

    window.switch(scene=edited(window.renderer.scene, "geometry", "twist", 0.0))
    draw(window, 2)
    path = tmp_path / "untwisted.toml"
    assert window.save_scene(str(path)) == f"saved {path}"
    again = load(path)
    assert again.geometry == window.renderer.scene.geometry and again.quality == window.renderer.scene.quality
    assert "could not write" in window.save_scene(str(tmp_path / "no such folder" / "x.toml"))
    assert window.save_scene("a\x00.toml").startswith("could not write a\x00.toml: ")  # a name Path refuses
    assert sorted(p.name for p in tmp_path.iterdir()) == ["untwisted.toml"]


def test_a_window_of_its_own_says_compiling_before_its_first_picture(tmp_path, monkeypatch):
    from types import SimpleNamespace

    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.window.window import LatticeWindow

    class Titled(RenderCanvas):  # an offscreen canvas that keeps its title
        def _rc_set_title(self, title):
            self.title = title

    monkeypatch.chdir(tmp_path)
    w = LatticeWindow("lattice", (160, 90), backend=SimpleNamespace(RenderCanvas=Titled), report=print)
    try:
        first = draw(w)
        assert w.renderer is None and w.overlay.lines == {"compiling": ["compiling lattice (medium)..."]}
        assert w.canvas.title == "wgpu-lattice: compiling lattice (medium)..."
        lit = first[..., :3].max(axis=-1) > 0
        assert 0.05 < lit.mean() < 0.5 and not lit[:10].any() and not lit[-10:].any()  # mid-height, on black
        picture = draw(w)
        assert w.renderer is not None and "compiling" not in w.overlay.lines
        assert (picture[..., :3].max(axis=-1) > 0).mean() > 0.5
    finally:
        w.finish()
