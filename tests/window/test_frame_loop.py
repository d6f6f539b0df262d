"""The window's frame loop (window/frames.py) on an offscreen canvas, no display needed: the state
each frame is in as keys and sizes come, and the window closing itself where it cannot go on."""

from __future__ import annotations

import pytest

from wgpu_lattice.render import gpu, limits
from wgpu_lattice.render.renderer import SizeError
from wgpu_lattice.window.states import ACCUMULATE_CAP, State

SIZE = (64, 36)


@pytest.fixture
def window(tmp_path, monkeypatch):
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.chdir(tmp_path)
    w = LatticeWindow("lattice", SIZE, canvas=RenderCanvas(size=SIZE), quality="low", report=lambda *_a, **_k: None)
    yield w
    w.finish()


def press(w, key: str) -> None:
    w.on_key({"key": key, "modifiers": ()})


def draws(w, n: int) -> list[State]:
    """`n` frames drawn; the state each was drawn in."""
    seen = []
    for _ in range(n):
        w.canvas.draw()
        seen.append(w.loop.drawing)
    return seen


def test_a_paused_window_converges_and_a_key_plays_it_again(window):
    assert draws(window, 2) == [State.PLAYING, State.PLAYING]  # a given canvas is built at once
    press(window, " ")
    assert draws(window, ACCUMULATE_CAP) == [State.ACCUMULATING] * ACCUMULATE_CAP
    # converged, and the title says so at once: no frame may come after to write it
    assert window.states.state is State.CONVERGED and window.title.text.endswith("| 64 samples")
    assert draws(window, 1) == [State.CONVERGED]  # asked to draw: nothing rendered, nothing added
    press(window, "ArrowRight")  # another time: another picture
    assert draws(window, 1) == [State.ACCUMULATING] and window.accumulated == 1
    press(window, "s")
    assert draws(window, 1) == [State.CAPTURING] and window.states.state is State.ACCUMULATING
    press(window, " ")
    assert draws(window, 1) == [State.PLAYING]


def test_esc_closes_and_nothing_is_drawn_after(window):
    draws(window, 1)
    press(window, "Escape")
    assert window.states.state is State.CLOSING and window.fatal is None
    window.loop.draw()  # a draw the backend still sends: nothing drawn
    assert window.loop.drawing is None


def test_a_window_made_larger_than_the_adapter_renders_closes_with_the_reason(window, monkeypatch):
    draws(window, 1)
    monkeypatch.setattr(window.canvas, "get_physical_size", lambda: (1 << 20, 64))
    assert draws(window, 1) == [None]
    assert window.states.state is State.CLOSING
    assert isinstance(window.fatal, SizeError) and str(window.fatal).startswith("the window at size 1048576x64")


@pytest.mark.skipif(limits.loop_limit(gpu.adapter().info) is None, reason="no loop limit is known on this adapter")
def test_a_window_made_smaller_than_its_loops_allow_closes_with_the_reason(tmp_path, monkeypatch):
    """medium at 20,000 steps fits 640x360, not 320x180, where it traces edges as grids."""
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.render.limits import LoopLimitError
    from wgpu_lattice.scene.model import load
    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.chdir(tmp_path)
    scene = load("lattice-ggx").with_quality("medium").with_knobs(max_steps=20000)
    w = LatticeWindow(scene, (640, 360), canvas=RenderCanvas(size=(640, 360)), quality="medium",
                      report=lambda *_a, **_k: None)  # fmt: skip
    try:
        draws(w, 1)
        monkeypatch.setattr(w.canvas, "get_physical_size", lambda: (320, 180))
        assert draws(w, 1) == [None]
        assert w.states.state is State.CLOSING
        assert isinstance(w.fatal, LoopLimitError) and str(w.fatal).startswith("the window at 320x180: ")
        assert "4 samples of up to 20000 steps" in str(w.fatal)
    finally:
        w.finish()


@pytest.mark.skipif(limits.loop_limit(gpu.adapter().info) is None, reason="the adapter runs loops without a limit")
def test_a_governor_rung_whose_loops_do_not_fit_leaves_it_where_it_was(tmp_path, monkeypatch):
    """A governed window at 320x180 of medium at 20,000 steps: scale 1 traces its edges as grids,
    more loops than the adapter runs, so that rung does not build. The governor goes back to the
    rung whose pipelines still run, capped there (it once went on at scale 1, its frames those of
    the rung before; the cap's rule: tests/window/test_governor.py)."""
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.scene.model import load
    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.chdir(tmp_path)
    said = []
    scene = load("lattice-ggx").with_quality("medium").with_knobs(max_steps=20000)
    w = LatticeWindow(scene, (320, 180), canvas=RenderCanvas(size=(320, 180)), report=lambda *a, **_k: said.append(a))
    try:
        draws(w, 2)
        g = w.governor
        before, full = g.rung, next(i for i, rung in enumerate(g.ladder) if rung.scale == 1.0)
        assert g.setting.scale < 1.0 and w.renderer.scene.quality["render_scale"] == g.setting.scale
        monkeypatch.setattr(g, "frame", lambda now, gpu_ms=None: g.go(full, now))  # fast frames: up to scale 1
        draws(w, 1)
        assert g.rung == before and g.buildable == before
        assert w.renderer.scene.quality["render_scale"] == g.setting.scale
        assert any("20000 steps" in str(line) for line, *_ in said)  # the reason, said
        assert w.states.state is not State.CLOSING
    finally:
        w.finish()


def test_an_interrupt_in_the_first_wall_clock_check_ends_the_frame_not_the_loop(window, monkeypatch):
    """A signal noted during the title's wall-clock check (its frames check for one between a
    heavy pass's bands) ends that frame; raised out of the draw callback it was "Task exception
    was never retrieved" with a traceback (issue 35, defect 16). The loop's watch closes the
    window after (cli.cmd_run); the check runs again on the next frames."""
    import signal

    from wgpu_lattice import signals
    from wgpu_lattice.window import title

    called = []

    def interrupted(*_args):
        called.append(True)
        raise signals.Interrupted(signal.SIGTERM)

    checks = title.time_isolated
    monkeypatch.setattr(title, "time_isolated", interrupted)
    for _ in range(10):
        window.loop.draw()  # the draw callback itself, as the loop calls it: the check raises inside it
        window.canvas.draw()  # (presents what it drew)
        if called:
            break
    assert called and window.title.timing is None
    monkeypatch.setattr(title, "time_isolated", checks)
    draws(window, window.renderer.readback.ring)  # the times of a frame back by then (pending_times.py)
    assert window.title.timing is not None
