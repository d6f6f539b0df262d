"""The window's key table (window/keys.py): every key in it reaches its action, H's help lists
exactly its keys, and in a window (an offscreen canvas, no display needed) each key does what its
line of the help says."""

from __future__ import annotations

import dataclasses
import re

import pytest

from wgpu_lattice.window.keys import KEYS, KeyTable, Press


def event(name: str, shift: bool = False) -> dict:
    """The key_down event rendercanvas sends: a letter in upper case while Shift is held."""
    key = name.upper() if shift and len(name) == 1 else name
    return {"event_type": "key_down", "key": key, "modifiers": ("Shift",) if shift else ()}


def help_lines(text: str) -> list[tuple[str, str]]:
    """(key, what it does) of each line of the help: the two are apart by two spaces or more."""
    return [re.fullmatch(r"  (\S.*?) {2,}(\S.*)", line).groups() for line in text.splitlines()]


@pytest.mark.parametrize("key", [key for key in KEYS if key.names], ids=lambda key: key.label)
def test_every_key_in_the_table_reaches_its_action(key):
    calls = []

    def noting(entry):
        return lambda window, press: calls.append((window, entry.label, press))

    table = KeyTable(*(dataclasses.replace(entry, action=noting(entry)) for entry in KEYS))
    window = object()
    for name in key.names:
        for shift in (False, True):
            assert table.dispatch(window, event(name, shift)) is key.redraw
            assert calls[-1] == (window, key.label, Press(name, shift))
    assert len(calls) == 2 * len(key.names)


def test_a_key_not_in_the_table_does_nothing():
    calls = []
    table = KeyTable(*(dataclasses.replace(entry, action=lambda *args: calls.append(args)) for entry in KEYS))
    for name in ("x", "0", "Tab", "F1", ""):
        assert table.dispatch(object(), event(name)) is False
    assert calls == []


def test_only_drag_has_no_key():
    assert [key.label for key in KEYS if not key.names] == ["drag"]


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
    """A LatticeWindow on an offscreen canvas, in a folder of its own; `reported` holds what it said."""
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.chdir(tmp_path)
    reported = []
    w = LatticeWindow(
        "lattice", (64, 36), canvas=RenderCanvas(size=(64, 36)), record_fps=24,
        report=lambda line, error=False: reported.append((line, error)),
    )  # fmt: skip
    w.reported = reported
    w.canvas.draw()
    yield w
    w.finish()


def press(w, name: str, shift: bool = False) -> None:
    w.on_key(event(name, shift))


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
    press(window, "2")
    assert window.renderer.scene.name == "sdf-slice"
    press(window, "q")
    assert window.renderer.scene.quality["preset"] == "high"
    press(window, "f")
    assert window.reported[-1] == ("fullscreen is not available with this backend", False)
    press(window, "h")
    line, error = window.reported[-1]
    assert not error and line == "keys:\n" + KEYS.help(record_fps="24")
    assert [label for label, _ in help_lines(line.split("\n", 1)[1])] == [key.label for key in KEYS]
    press(window, "Escape")
    assert window.canvas.get_closed()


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
    assert error and line.startswith("broken.toml: ") and line.endswith("(the last good pipeline keeps running)")
    assert window.renderer.scene.name == "lattice"
