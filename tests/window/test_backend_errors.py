"""Where no window can open (window/backend.py), the library says what is missing, in words of
its own; the command line adds where to go instead (`render`, xvfb-run, --backend)."""

from __future__ import annotations

import signal
import sys

import pytest

from wgpu_lattice import signals
from wgpu_lattice.cli import main
from wgpu_lattice.window.backend import MissingToolkit, NoDisplay, WindowError, choose_backend


@pytest.fixture
def no_display(monkeypatch):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "RENDERCANVAS_FORCE_OFFSCREEN"):
        monkeypatch.delenv(name, raising=False)


def test_no_display_names_the_variables_and_no_command(no_display):
    with pytest.raises(NoDisplay) as caught:
        choose_backend()
    message = str(caught.value)
    assert message == "no display (DISPLAY or WAYLAND_DISPLAY): a window needs a desktop session"
    assert isinstance(caught.value, WindowError)


def test_the_command_line_adds_where_to_go_instead(no_display, capsys):
    assert main(["run", "--frames", "1"]) == 2
    assert capsys.readouterr().err == (
        "wgpu-lattice: error: no display (DISPLAY or WAYLAND_DISPLAY): a window needs a desktop session; "
        "use `render` for files, or run it under xvfb-run\n"
    )


def test_a_missing_toolkit_is_named_with_its_backend(monkeypatch):
    monkeypatch.setitem(sys.modules, "PySide6", None)
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.delenv("RENDERCANVAS_FORCE_OFFSCREEN", raising=False)
    with pytest.raises(MissingToolkit) as caught:
        choose_backend("qt")
    assert (caught.value.backend, caught.value.package) == ("qt", "PySide6")
    assert str(caught.value) == "the qt backend needs PySide6, which is not installed: pip install PySide6"


def test_an_import_a_signal_cut_short_is_the_signal(monkeypatch):
    """pyGLFW loads its library in a child Python, which a Ctrl-C to the process group kills: glfw
    then says it has no library. With a signal noted, that is the signal, not a missing glfw."""
    monkeypatch.setitem(sys.modules, "glfw", None)  # import glfw fails, as it then does
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.delenv("RENDERCANVAS_FORCE_OFFSCREEN", raising=False)
    with pytest.raises(MissingToolkit):
        choose_backend("glfw")
    monkeypatch.setattr(signals, "_pending", signal.SIGINT)
    with pytest.raises(signals.Interrupted) as caught:
        choose_backend("glfw")
    assert caught.value.exit_status == 130


def test_an_unknown_backend_is_refused(monkeypatch):
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.delenv("RENDERCANVAS_FORCE_OFFSCREEN", raising=False)
    with pytest.raises(WindowError, match=r"unknown backend 'tk': choose one of glfw, qt"):
        choose_backend("tk")
