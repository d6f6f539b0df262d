"""Sizes under the adapter's texture limit whose buffers are over what it binds as storage
(renderer.check_storage): one line before anything is built, in the Python API, `render` and
`run` (the window and --shot-size at start), a window resized past it closing with the reason, and
a paused window that cannot hold an accumulation showing its one frame. The small sizes run under
a binding limit made small (the device's limits, as wgpu reports them), the large ones under the
adapter's own."""

from __future__ import annotations

import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.cli import main
from wgpu_lattice.render import gpu
from wgpu_lattice.render.renderer import Renderer, SizeError, accumulates
from wgpu_lattice.window.states import State

SIZE = (64, 36)  # its accumulation is 36 KiB, a frame's largest storage buffer (the refine list) 9 KiB
SMALL_LIMIT = 32 << 10  # a frame at 256x144 (medium) lists up to 145 KiB of pixels for refining


@pytest.fixture
def small_limit(monkeypatch):
    monkeypatch.setitem(gpu.device().limits, "max-storage-buffer-binding-size", SMALL_LIMIT)


def test_a_renderer_refuses_a_size_whose_buffers_it_cannot_bind(small_limit):
    with pytest.raises(
        SizeError, match=r"^size 256x144 needs a 145 KiB refine list buffer for a frame of lattice, more"
    ):
        Renderer("lattice", (256, 144))
    r = Renderer("lattice", SIZE)
    with pytest.raises(SizeError, match=r"^size 256x144 needs"):
        r.resize((256, 144))
    assert r.size == SIZE  # nothing changed: it renders on at its size
    r.render(0.0)
    assert not accumulates(r)
    with pytest.raises(SizeError, match=r"^size 64x36 needs a 36 KiB accumulation buffer for an accumulation"):
        r.render(0.0, accumulate=0)


@pytest.fixture
def window(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", (32, 18), quality="low")
    yield w
    w.finish()


def test_a_window_resized_past_the_binding_limit_closes_with_the_reason(window, small_limit, monkeypatch):
    window.canvas.draw()
    monkeypatch.setattr(window.canvas, "get_physical_size", lambda: (512, 288))
    window.canvas.draw()
    assert window.states.state is State.CLOSING
    assert isinstance(window.fatal, SizeError)
    assert str(window.fatal).startswith("the window at size 512x288 needs a 145 KiB refine list buffer for a frame")


def test_a_paused_window_that_cannot_accumulate_shows_its_frame(window, small_limit, monkeypatch):
    window.canvas.draw()
    monkeypatch.setattr(window.canvas, "get_physical_size", lambda: SIZE)
    window.on_key({"key": " ", "modifiers": ()})
    window.canvas.draw()
    assert window.loop.drawing is State.ACCUMULATING and window.states.state is State.CONVERGED
    assert window.reported[-1] == (
        "at 64x36 this adapter cannot hold an accumulation: a paused picture is one frame",
        False,
    )
    window.canvas.draw()
    assert window.loop.drawing is State.CONVERGED and window.fatal is None
    window.on_key({"key": "s", "modifiers": ()})  # S saves the frame shown
    window.canvas.draw()
    line, error = window.reported[-1]
    assert not error and line.startswith("saved ") and "64x36" in line


@pytest.mark.parametrize(
    "argv, says",
    [
        (["run", "--size", "16384x16384"], "error: size 16384x16384 needs a 1025 MiB refine list buffer"),
        (["run", "--shot-size", "12000x12000"], "error: --shot-size: size 12000x12000 needs a 550 MiB refine list"),
        (["run", "--shot-size", "16385x10"], "error: --shot-size: size 16385x10 is outside 1.."),
    ],
)
def test_run_refuses_sizes_over_the_binding_limit_before_any_window(capsys, monkeypatch, argv, says):
    if gpu.device().limits["max-storage-buffer-binding-size"] >= 4 << 30:
        pytest.skip("this adapter binds buffers of any size these need")
    monkeypatch.setenv("DISPLAY", ":12345")  # a display that is not there: the size is refused first
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and says in err, err


@pytest.mark.parametrize(
    "how, frame",
    [([], "refine list buffer for a frame"), (["--workers", "2"], "refine list buffer for a frame"),
     (["--accumulate", "2"], "accumulation buffer for an accumulation")],
    ids=["here", "local-workers", "accumulate"],
)  # fmt: skip
def test_render_refuses_a_size_over_the_binding_limit_with_one_line(capsys, tmp_path, how, frame):
    """Before it says it renders, and before a local cluster starts (its workers share this adapter)."""
    if gpu.device().limits["max-storage-buffer-binding-size"] >= 4 << 30:
        pytest.skip("this adapter binds buffers of any size this needs")
    assert main(["render", "--size", "16384x16384", "-q", "-o", str(tmp_path / "big.png"), *how]) == 2
    out, err = capsys.readouterr()
    mib = 4096 if "accumulation" in frame else 1025  # 16 bytes a pixel, or 4 and the list's header
    assert out == "" and err == (
        f"wgpu-lattice: error: size 16384x16384 needs a {mib} MiB {frame} of lattice, more than "
        f"the {gpu.device().limits['max-storage-buffer-binding-size'] >> 20} MiB this adapter binds\n"
    )
    assert list(tmp_path.iterdir()) == []
