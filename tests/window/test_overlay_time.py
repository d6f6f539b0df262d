"""A time typed or scrubbed into the overlay's T field (overlay.set_time) that the renderer cannot
take: one past +-1e12 s is set at the end of the range, one that is no number is refused, each
with one line, and the window draws on and takes its keys. In a window on an offscreen canvas,
the field's ImGui call made to give what a user typed."""

from __future__ import annotations

import numpy as np
import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.scene.limits import TIME_LIMIT


@pytest.fixture
def window(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (48, 27), quality="seed")
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    w.canvas.draw()
    yield w
    w.finish()


def typed(window, monkeypatch, value: float) -> None:
    """The next frame's T field gives `value`, as one typed into it does, and is drawn."""
    imgui = window.overlay.imgui
    real = imgui.drag_float
    calls = []

    def field(label, v, *args, **kwargs):
        if label.startswith("T ") and not calls:
            calls.append(v)
            return True, value
        return real(label, v, *args, **kwargs)

    monkeypatch.setattr(imgui, "drag_float", field)
    np.asarray(window.canvas.draw())
    assert calls, "the T field was not laid out"
    monkeypatch.setattr(imgui, "drag_float", real)


@pytest.mark.parametrize("value, end", [(1e20, TIME_LIMIT), (5e15, TIME_LIMIT), (-float("inf"), -TIME_LIMIT)])
def test_a_time_beyond_the_range_is_set_at_its_end_with_one_line(window, monkeypatch, value, end):
    window.toggle_pause()
    typed(window, monkeypatch, value)
    assert window.playback.time == end
    errors = [line for line, error in window.reported if error]
    assert errors == [f"T = {value:g} s is beyond +-1e+12 s: set to {end:g} s"]
    window.canvas.draw()  # the frames at the end of the range draw
    window.toggle_pause()  # and, playing, time runs no further than the end
    window.canvas.draw()
    assert abs(window.playback.time) <= TIME_LIMIT and (end < 0 or window.playback.time == end)
    window.on_key({"event_type": "key_down", "key": "r", "modifiers": ()})
    assert abs(window.playback.time) < 1.0
    window.on_key({"event_type": "key_down", "key": "Escape", "modifiers": ()})
    assert window.canvas.get_closed()


def test_a_time_that_is_no_number_is_refused_with_one_line(window, monkeypatch):
    window.toggle_pause()
    t = window.playback.time
    typed(window, monkeypatch, float("nan"))
    assert window.playback.time == t
    errors = [line for line, error in window.reported if error]
    assert errors == [f"T must be a number of seconds, got nan: T stays at {t:g} s"]
    window.on_key({"event_type": "key_down", "key": "q", "modifiers": ()})
    assert window.canvas.get_closed()


def test_a_time_typed_is_the_shortest_decimal_and_s_writes_it(window, monkeypatch, tmp_path):
    window.toggle_pause()
    typed(window, monkeypatch, float(np.float32(2.04)))  # the float32 field's 2.0399999618530273
    assert window.playback.time == 2.04
    window.on_key({"event_type": "key_down", "key": "s", "modifiers": ()})
    window.canvas.draw()
    assert [p.name for p in tmp_path.glob("*.toml")] == ["lattice-T2.040.toml"]
    assert "\ntime = 2.04\n" in (tmp_path / "lattice-T2.040.toml").read_text(encoding="utf-8")
