"""The free camera in a window (an offscreen canvas, no display needed): C turns it on, W A S D
and the rest fly it while held, the overlay says where it is, P saves a view that `render` gives
again to the pixel, S flies back, Home returns to the flight path."""

from __future__ import annotations

import re

import numpy as np
import pytest
from PIL import Image

from tests.window.offscreen import offscreen_window
from wgpu_lattice.cli import main
from wgpu_lattice.scene.camera import Pose
from wgpu_lattice.window.keys import FREE_KEYS, KEYS, LISTED

SIZE = (64, 36)


@pytest.fixture
def window(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    w = offscreen_window("lattice", SIZE, quality="medium")
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    draw(w, 2)  # "compiling", then the pipelines
    yield w
    w.finish()


def down(w, name: str, *modifiers: str) -> None:
    w.on_key({"event_type": "key_down", "key": name, "modifiers": modifiers})


def up(w, name: str, *modifiers: str) -> None:
    w.on_key_up({"event_type": "key_up", "key": name, "modifiers": modifiers})


def draw(w, frames: int = 1) -> np.ndarray:
    for _ in range(frames):
        image = np.asarray(w.canvas.draw())
    return image


def held(w, name: str, frames: int = 3) -> tuple:
    """Hold `name` over a few frames, let go; returns the place before and after."""
    before = w.playback.free.position()
    down(w, name)
    draw(w, frames)
    up(w, name)
    return before, w.playback.free.position()


def test_c_then_wasd_fly_the_camera_and_the_overlay_says_where(window):
    first = draw(window)
    down(window, "c")
    assert window.playback.free is not None
    assert window.reported[-1][0].startswith("free camera on: W A S D / arrows fly")
    (x0, y0, z0), (x1, y1, z1) = held(window, "w")
    assert z1 > z0 and (x1, y1) == (x0, y0)  # forward: up the tower's axis
    (x0, _, z0), (x1, _, z1) = held(window, "a")
    assert x1 < x0 and z1 == z0
    (_, y0, _), (_, y1, _) = held(window, "PageUp")
    assert y1 > y0
    frozen = window.playback.free.position()
    draw(window, 2)
    assert window.playback.free.position() == frozen  # let go: it stays
    line = window.overlay.lines["status"][4]
    x, y, z = frozen
    assert line == f"free camera at ({x:.2f}, {y:.2f}, {z:.2f}), 1 unit/s: P saves, C or Home leaves"
    assert np.abs(draw(window)[..., :3].astype(int) - first[..., :3]).max() > 40
    down(window, "c")
    assert window.playback.free is None and window.reported[-1][0] == "free camera off: back on the flight path"


def test_the_wheel_sets_its_speed_and_the_drag_turns_it(window):
    down(window, "c")
    window.on_wheel({"event_type": "wheel", "dy": -100.0})
    assert window.playback.free.speed == 2.0 and window.playback.speed == 1.0  # the flight's stays
    window.on_pointer({"event_type": "pointer_down", "button": 1, "x": 10.0, "y": 10.0})
    window.on_pointer({"event_type": "pointer_move", "buttons": (1,), "x": 30.0, "y": 10.0})
    window.on_pointer({"event_type": "pointer_up", "button": 1, "x": 30.0, "y": 10.0})
    assert window.playback.free.yaw > 0.1 and window.playback.yaw == 0.0
    (x0, _, _), (x1, _, _) = held(window, "ArrowUp")
    assert x1 > x0  # forward is where it looks now: to the right


def saved(w) -> tuple[str, str]:
    line, error = w.reported[-1]
    found = re.fullmatch(r"saved (\S+\.png): lattice at T = \S+ s, \d+x\d+; its view in (\S+\.toml)", line)
    assert found and not error, line
    return found.group(1), found.group(2)


def test_p_saves_the_free_view_and_render_gives_it_again_while_s_flies_back(window, tmp_path):
    down(window, " ")
    down(window, "c")
    held(window, "d")
    held(window, "w")
    window.playback.look(5.0, -3.0, SIZE[1], 60.0)
    before, after = held(window, "s")
    assert after[2] < before[2] and not list(tmp_path.glob("*.png"))  # S flew back, saved nothing
    draw(window, 3)  # paused: the picture accumulates
    down(window, "p")
    draw(window)
    png, view = saved(window)
    text = (tmp_path / view).read_text(encoding="utf-8")
    x, y, z = window.playback.free.position()
    assert f"\nx = {x!r}\ny = {y!r}\nz = {z!r}\n" in text and "flight" not in text
    out = tmp_path / "again.png"
    assert main(["render", "--scene", view, "--size", f"{SIZE[0]}x{SIZE[1]}", "-q", "-o", str(out)]) == 0
    assert np.array_equal(np.asarray(Image.open(out)), np.asarray(Image.open(png)))
    down(window, "s", "Control")  # Ctrl+S saves too
    draw(window)
    assert saved(window)[0] != png


def test_home_returns_to_the_flight_path_looking_along_it(window):
    down(window, " ")
    on_path = draw(window, 2)
    window.playback.look(8.0, 0.0, SIZE[1], 60.0)
    down(window, "c")
    held(window, "e")
    down(window, "Home")
    assert window.playback.free is None and window.playback.pose() == Pose()
    assert np.array_equal(draw(window, 2), on_path)  # the same time, the path's camera: the same frame
    down(window, "c")
    down(window, "r")  # R resets everything, the free camera too
    assert window.playback.free is None and window.playback.time == 0.0


def test_the_free_keys_come_first_only_while_it_is_on_and_h_lists_them(window):
    down(window, "s")
    draw(window)
    saved(window)  # off: S saves
    assert set(FREE_KEYS.by_name) & set(KEYS.by_name) == {"s", "ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight"}
    down(window, "h")
    draw(window)
    assert window.overlay.lines["help"][-2:] == [f"{k.label}: {k.what}" for k in FREE_KEYS]
    printed = window.reported[-1][0].splitlines()[1:]
    assert [line.split("  ")[1] for line in printed] == [k.label for k in LISTED]
    down(window, " ")
    t = window.playback.time
    down(window, "ArrowRight")  # off: a step of time
    assert window.playback.time == pytest.approx(t + 1 / 60)
    down(window, "c")
    down(window, "ArrowRight")  # on: a move, no step
    assert window.playback.free.moving and window.playback.time == pytest.approx(t + 1 / 60)
