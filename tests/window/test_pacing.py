"""The window's pacing (window/backend.py): by default the display's refresh rate with vsync (no cap
of our own below it), `--max-fps N` a cap with vsync still on, 0 uncapped without vsync. What
the window passes to its canvas, in-process on a recording offscreen canvas (no display)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from rendercanvas.offscreen import RenderCanvas as OffscreenCanvas

from wgpu_lattice.cli import build_parser
from wgpu_lattice.window import backend

PACING_KEYS = ("update_mode", "max_fps", "vsync")


class Recording(OffscreenCanvas):
    """An offscreen canvas that keeps the pacing arguments it was made with."""

    made: list[dict] = []

    def __init__(self, *args, **kwargs):
        Recording.made.append({k: kwargs[k] for k in PACING_KEYS if k in kwargs})
        super().__init__(*args, **kwargs)


class GlfwLike(Recording):
    """Stands for glfw's canvas, which presents to the screen through vsync."""

    __module__ = "rendercanvas.glfw"


class QtLike(Recording):
    """Stands for Qt's canvas, which rendercanvas presents by bitmap."""

    __module__ = "rendercanvas.qt"


def passed(canvas_class, max_fps, monkeypatch, refresh_hz=144.0) -> dict:
    """The pacing arguments a LatticeWindow gives its canvas, on a display of `refresh_hz`."""
    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.setattr(backend, "refresh_rate", lambda module: refresh_hz)
    Recording.made.clear()
    w = LatticeWindow("lattice", (32, 18), backend=SimpleNamespace(RenderCanvas=canvas_class), max_fps=max_fps)
    w.finish()
    (made,) = Recording.made
    return made


def test_glfw_by_default_presents_at_the_displays_refresh(monkeypatch):
    """vsync on, and the scheduler's cap above the refresh rate (144 Hz here), so vsync paces:
    no 60 cap at 120 or 144 Hz, and no cap at the refresh itself to fall behind it."""
    made = passed(GlfwLike, None, monkeypatch)
    assert made == {"update_mode": "continuous", "max_fps": 144.0 * backend.HEADROOM, "vsync": True}
    assert made["max_fps"] > 144.0
    assert passed(GlfwLike, None, monkeypatch, refresh_hz=120.0)["max_fps"] > 120.0


def test_a_cap_keeps_vsync_on(monkeypatch):
    assert passed(GlfwLike, 72.0, monkeypatch) == {"update_mode": "continuous", "max_fps": 72.0, "vsync": True}
    assert passed(QtLike, 72.0, monkeypatch) == {"update_mode": "continuous", "max_fps": 72.0, "vsync": True}


def test_zero_is_uncapped_without_vsync(monkeypatch):
    """For benchmarks: rendercanvas' "fastest" mode and no vsync (it tears); a paused window's
    draws on request still come at most at the display's rate."""
    assert passed(GlfwLike, 0.0, monkeypatch) == {"update_mode": "fastest", "max_fps": 144.0, "vsync": False}


def test_qt_is_paced_by_its_scheduler_at_the_refresh(monkeypatch):
    """Qt presents by bitmap, where vsync has no effect: the scheduler's cap is the refresh rate."""
    assert passed(QtLike, None, monkeypatch) == {"update_mode": "continuous", "max_fps": 144.0, "vsync": True}


def test_a_canvas_that_knows_no_display_falls_back_to_60():
    """An offscreen canvas names no refresh rate: FALLBACK_HZ, vsync on (where it has no effect)."""
    offscreen = SimpleNamespace(RenderCanvas=OffscreenCanvas)
    assert backend.refresh_rate(offscreen) is None
    assert backend.pacing(None, backend.refresh_rate(offscreen), vsync_paces=False) == {
        "update_mode": "continuous",
        "max_fps": backend.FALLBACK_HZ,
        "vsync": True,
    }


@pytest.mark.parametrize("args, want", [([], None), (["--max-fps", "100"], 100.0), (["--max-fps", "0"], 0.0)])
def test_the_command_line_passes_the_display_default_a_cap_and_zero(args, want):
    assert build_parser().parse_args(["run", *args]).max_fps == want


def test_run_help_says_what_each_backend_does(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["run", "--help"])
    out = capsys.readouterr().out
    assert backend.PACING_HELP in out
    for words in ("glfw: vsync paces the frames", "Qt draws", "vsync has no effect", "tears; for benchmarks only"):
        assert words in out
