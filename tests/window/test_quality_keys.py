"""The quality keys (window/quality_keys.py): [ and ] move the governor's ceiling and floor and G
gives it the whole ladder back, down never goes to a rung the frame times found slower, a step the
frame times put under 1 fps asks first, and a pinned window steps the presets by cost. A window
on an offscreen canvas for what the overlay says; a stand-in window for the rules."""

from __future__ import annotations

import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.render import gpu, limits
from wgpu_lattice.window.governor import LADDER, START, Governor
from wgpu_lattice.window.quality_keys import QualityKeys
from wgpu_lattice.window.scenes import Scenes


def press(w, key: str) -> None:
    w.on_key({"event_type": "key_down", "key": key, "modifiers": ()})


def status(w) -> str:
    """The overlay's first status line after a frame (and a second, where the key's rung is new)."""
    w.canvas.draw()
    w.canvas.draw()
    return w.overlay.lines["status"][0]


@pytest.fixture
def window(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (64, 36))
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    w.canvas.draw()
    yield w
    w.finish()


def test_a_bracket_then_g_returns_to_auto(window):
    start = LADDER[START].label()
    assert status(window) == f"lattice | auto {start}"
    press(window, "]")
    up = LADDER[START + 1].label()
    assert status(window).startswith(f"lattice | {up} ({up} up; G: auto)")
    assert window.renderer.scene.quality["render_scale"] == LADDER[START + 1].scale
    press(window, "[")
    press(window, "[")
    down = LADDER[START - 1].label()
    assert status(window).startswith(f"lattice | {down} (up to {down}; G: auto)")
    press(window, "g")
    assert status(window).startswith(f"lattice | auto {down}")
    assert (window.governor.floor, window.governor.ceiling) == (0, len(LADDER) - 1)


def test_g_in_a_pinned_window_hands_the_quality_to_the_governor(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (64, 36), quality="medium")
    w.overlay.expanded = True
    w.canvas.draw()
    assert w.governor is None and status(w) == "lattice | medium, render scale 1, fill within 0, edges as 2x2 grids"
    press(w, " ")  # paused: no frame times, so no question whatever the machine's speed
    press(w, "]")  # pinned: the next preset by cost, still pinned
    assert status(w).startswith("lattice | high, render scale 1") and w.governor is None
    press(w, "g")
    assert status(w).startswith(f"lattice | auto {LADDER[START].label()}") and w.governor is not None
    w.finish()


class StandIn:
    """What the quality keys use of a window: its scenes, switch, report, title and coming()."""

    def __init__(self, governor=None, preset="medium", frame_ms=None):
        self.scenes = Scenes.__new__(Scenes)
        self.scenes.governor, self.scenes.quality, self.scenes.budget_fps = governor, preset, 60.0
        self.preset, self.frame_ms = preset, frame_ms
        self.reported, self.switched = [], []
        self.title = self

    @property
    def times(self):
        return self

    def medians(self) -> dict:
        return {} if self.frame_ms is None else {"frame": self.frame_ms}

    def coming(self):
        return type("Scene", (), {"quality": {"preset": self.preset}})()

    def report(self, line, _error=False) -> None:
        self.reported.append(line)

    def switch(self, quality=None, then=None) -> None:
        self.switched.append(quality)
        self.preset = quality or self.preset
        if then is not None:
            then(True)  # built


def test_down_steps_over_a_rung_the_frame_times_found_slower():
    g = Governor(60)
    g.measured = {START: 50.0, START - 1: 60.0, START - 2: 40.0}
    window = StandIn(g)
    keys = QualityKeys(window)
    keys.step(False)
    assert g.rung == START - 2 and g.ceiling == START - 2 and window.switched == [None]
    g.measured = {START - 2: 40.0, **dict.fromkeys(range(START - 2), 45.0)}
    keys.step(False)
    assert g.rung == START - 2 and window.reported == [
        f"no rung below is faster by the last frame times ({g.setting.label()})"
    ]


def test_a_step_the_frame_times_put_under_1_fps_asks_first():
    g = Governor(60, start=len(LADDER) - 2)  # scale 1: the next rung traces 4 samples a pixel
    g.measured = {g.rung: 600.0}
    window = StandIn(g)
    keys = QualityKeys(window)
    keys.step(True)
    question = f"{LADDER[-1].label()}: about 0.4 fps by the last frame times (2.4 s a frame); ] again to go there"
    assert g.rung == len(LADDER) - 2 and window.reported == [question] and keys.lines() == [question]
    keys.step(True)
    assert g.rung == len(LADDER) - 1 and g.floor == g.rung and keys.lines() == []
    keys.step(True)
    assert window.reported[-1] == f"at the top of the governor's ladder already ({LADDER[-1].label()})"


def test_a_pinned_window_steps_the_presets_by_cost_and_asks_before_a_slow_one():
    window = StandIn(preset="seed")  # off the keys: slower than medium, so [ goes to medium
    keys = QualityKeys(window)
    keys.step(False)
    assert window.switched == ["medium"]
    keys.step(False)
    keys.step(False)
    assert window.switched == ["medium", "low"] and window.reported == ["low is the cheapest preset on the keys"]
    window = StandIn(preset="medium", frame_ms=300.0)  # high costs 6.4 times medium: about 0.5 fps
    keys = QualityKeys(window)
    keys.step(True)
    assert window.switched == [] and window.reported[-1].startswith("high: about 0.5 fps by the last frame times")
    keys.step(True)
    assert window.switched == ["high"]


def test_the_question_is_in_the_overlay_until_answered(window):
    governor = window.governor
    governor.measured = {governor.rung: 2000.0}  # frames of 2 s: the next rung is slower still
    press(window, "]")
    status(window)
    lines = [line for line in window.overlay.lines["status"] if "again to go there" in line]
    assert lines and lines[0].startswith(f"{LADDER[START + 1].label()}: about 0.") and window.governor.rung == START
    press(window, "]")
    status(window)
    assert window.governor.rung == START + 1
    assert not [line for line in window.overlay.lines["status"] if "again to go there" in line]


@pytest.mark.skipif(limits.loop_limit(gpu.adapter().info) is None, reason="the adapter runs loops without a limit")
def test_a_bracket_to_a_rung_that_does_not_build_leaves_the_governor_as_it_was(tmp_path, monkeypatch):
    """] from scale 0.85 at 320x180 to scale 1, where medium at 20,000 steps traces its edges as
    grids of more loops than the adapter runs: the reason is said and the governor is back at
    0.85, its floor and ceiling as they were, the pictures those of 0.85."""
    from wgpu_lattice.scene.model import load

    monkeypatch.chdir(tmp_path)
    scene = load("lattice-ggx").with_quality("medium").with_knobs(max_steps=20000)
    w = offscreen_window(scene, (320, 180))
    try:
        w.canvas.draw()
        g = w.governor
        below = next(i for i, rung in enumerate(g.ladder) if rung.scale == 1.0) - 1
        g.go(below, 0.0)
        assert w.rebuild() and w.renderer.scene.quality["render_scale"] == g.ladder[below].scale
        w.canvas.draw()
        press(w, "]")
        w.canvas.draw()
        w.canvas.draw()
        assert (g.rung, g.floor, g.ceiling) == (below, 0, len(g.ladder) - 1)
        assert w.renderer.scene.quality["render_scale"] == g.setting.scale
        assert any("20000 steps" in line for line, _error in w.reported)
    finally:
        w.finish()


def test_a_switch_that_replaces_a_pending_one_calls_both_callbacks_newest_first():
    """Two ] pressed while the first's pipelines compile: one build, and where it fails both
    undos, the second's first, so the governor lands where the first key started."""
    from wgpu_lattice.window.scenes import chained

    calls = []
    both = chained(lambda ok: calls.append(("second", ok)), lambda ok: calls.append(("first", ok)))
    both(False)
    assert calls == [("second", False), ("first", False)]
    chained(None, lambda ok: calls.append(("only", ok)))(True)
    assert calls[-1] == ("only", True)
