"""The window app under Xvfb: it opens, draws through the same Renderer, shows its state and pass
times in the title, and its keys do what H says (tests/xwindow.py drives it with xdotool)."""

import importlib.util
import os
import re
import subprocess
import sys
import time

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

from tests.xwindow import Window
from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.cli import main
from wgpu_lattice.window.keys import LISTED
from wgpu_lattice.window.window import ACCUMULATE_CAP

SIZE = "160x90"
PASSES = r"march \d+\.\d\d ms( \| refine \d+\.\d\d ms)? \| post \d+\.\d\d ms"  # refine: the fill's traced pixels
# where the timestamps fail the profiler's wall-clock check (lavapipe), wall times instead
TIMES = rf"({PASSES} \| blit \d+\.\d\d ms|{PASSES} \(wall, at start: timestamps fail the check\))"


@pytest.fixture(scope="module")
def window(display, tmp_path_factory):
    """One window for the key tests, run in a folder of its own (captures land there)."""
    folder = tmp_path_factory.mktemp("window")
    w = Window(display, "--size", SIZE, cwd=folder)
    w.folder = folder
    yield w
    w.close()


def playing(w):
    w.toggle("space", r"\| T = ")


def paused(w) -> float:
    return float(w.toggle("space", r"paused at T = (-?[\d.]+) s").group(1))


def differ(a, b) -> float:
    """Share of pixels that differ by more than 2 levels."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > 2).mean())


def render(scene, time, size=(160, 90)):
    renderer = Renderer(scene, size)
    renderer.render(time)
    return renderer.read()


def converged(scene, time, size=(160, 90), quality="medium"):
    """What a paused window shows once it has converged: ACCUMULATE_CAP jittered frames."""
    renderer = Renderer(load_scene(scene).with_quality(quality), size)
    for k in range(ACCUMULATE_CAP):
        renderer.render(time, accumulate=k, readback=k == ACCUMULATE_CAP - 1)
    return renderer.read()


def test_uncapped_window_runs_and_shows_pass_times(display):
    env = {**os.environ, "DISPLAY": display}
    env.pop("WAYLAND_DISPLAY", None)
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "run", "--size", "96x54", "--frames", "6", "--max-fps", "0"],
        capture_output=True,
        text=True,
        env=env,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    title = proc.stdout.strip().splitlines()[-1]
    state = r"wgpu-lattice: lattice \| medium \| 96x54 \| T = [\d.]+ s \| auto scale [\d.]+[^|]*"
    assert re.fullmatch(rf"{state} \| {TIMES} \| frame [\d.]+ ms \(\d+ fps\)", title), title


def test_one_frame_still_gets_a_title(display):
    env = {**os.environ, "DISPLAY": display}
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "run", "--size", "48x27", "--frames", "1"],
        capture_output=True,
        text=True,
        env=env,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert re.match(
        rf"wgpu-lattice: lattice \| medium \| 48x27 \| T = [\d.]+ s \| auto scale [\d.]+[^|]* \| {TIMES}",
        proc.stdout.splitlines()[-1],
    )


def test_space_freezes_the_picture_and_idles_then_moves_it_again(window):
    playing(window)
    paused(window)
    a = window.still()
    busy = window.cpu_share(1.0)
    b = window.shot()
    assert np.array_equal(a, b), "the picture moved while paused"
    assert busy < 0.15, f"a paused window kept {busy:.0%} of a core busy"
    window.key("space")
    window.wait_title(r"\| T = ")
    window.wait(lambda: differ(a, window.shot()) > 0.05, 10, "the picture to move again")
    c = window.shot()
    time.sleep(0.3)
    assert differ(c, window.shot()) > 0.05, "the picture stopped again"


def test_steps_and_reset_move_the_paused_time(window):
    t = paused(window)
    window.key("Right")
    stepped = window.wait_title(rf"paused at T = (?!{t:.3f} )(-?[\d.]+)")
    assert float(stepped.group(1)) == pytest.approx(t + 1 / 60, abs=2e-3)
    window.key("shift+Left")
    back = window.wait_title(rf"paused at T = (?!{float(stepped.group(1)):.3f} )(-?[\d.]+)")
    assert float(back.group(1)) == pytest.approx(t - 9 / 60, abs=2e-3)
    window.key("r")
    window.wait_title(r"paused at T = 0\.000 s")


def test_s_saves_the_frame_it_shows(window):
    paused(window)
    window.key("Right")  # a time of its own, whatever the earlier tests did
    shown = window.still()  # converged: the paused window's accumulation is complete
    window.key("s")
    saved = window.wait_line(r"^wgpu-lattice: saved (\S+\.png): lattice at T = (\S+) s, 160x90; its view in \S+\.toml$")
    path, t = saved.group(1), float(saved.group(2))
    assert os.path.dirname(path) == str(window.folder) and f"-T{t:.3f}" in path
    image = iio.imread(path)
    assert image.shape == (90, 160, 4)
    assert differ(image[..., :3], converged("lattice", t)[..., :3]) < 0.002
    assert differ(image[..., :3], shown) < 0.01  # what the window shows


def test_s_at_a_shot_size_keeps_the_window_answering_keys(display, tmp_path):
    w = Window(display, "--size", SIZE, "--shot-size", "640x360", cwd=tmp_path)
    try:
        t = paused(w)
        w.still()  # converged: the shot holds its 64 frames
        w.key("s", "Right")
        w.wait_title(rf"paused at T = (?!{t:.3f} )-?[\d.]+ s")  # 1/60 s on
        assert not [line for line in w.out if "saved" in line]  # answered while the shot saves
        saved = w.wait_line(r"^wgpu-lattice: saved (\S+\.png): lattice at T = \S+ s, 640x360; its view in (\S+)$", 300)
        assert iio.imread(saved.group(1)).shape == (360, 640, 4)
        assert "accumulate = 64" in (tmp_path / saved.group(2)).read_text(encoding="utf-8")
    finally:
        w.close()


def test_dragging_looks_around(window):
    paused(window)
    a = window.still()
    window.drag((60, 45), (100, 45))
    window.wait(lambda: differ(a, window.shot()) > 0.2, 10, "the view to turn")
    window.key("r")  # the view back to the start


def test_l_records_an_mp4_at_a_fixed_step(window):
    playing(window)
    window.key("l")
    window.wait_line(r"^wgpu-lattice: recording \S+\.mp4 at 30 fps")
    window.wait_title(r"REC ([1-9]\d) frames")  # at least 10 frames
    window.key("l")
    done = window.wait_line(
        r"^wgpu-lattice: recorded (\S+\.mp4): (\d+) frames at 30 fps, T = (\S+) \.\. (\S+) s, 160x90$"
    )
    path, frames, first, last = done.group(1), int(done.group(2)), float(done.group(3)), float(done.group(4))
    assert imageio_ffmpeg.count_frames_and_secs(path)[0] == frames
    # one frame each 1/30 s of scene time, however fast the window drew
    assert last - first == pytest.approx((frames - 1) / 30, abs=1e-9)
    video = iio.imread(path, index=None)  # (frames, 90, 160, 3)
    shown, early = render("lattice", last)[..., :3], render("lattice", last - 0.5)[..., :3]
    error = np.abs(video[-1].astype(int) - shown).mean()
    assert error < 6 and error < 0.5 * np.abs(video[-1].astype(int) - early).mean()


def test_minimised_window_idles_and_comes_back(window):
    playing(window)
    window.iconify(True)
    time.sleep(0.2)
    busy = window.cpu_share(0.6)
    window.iconify(False)
    assert busy < 0.15, f"a minimised window kept {busy:.0%} of a core busy"
    a = window.shot()
    window.wait(lambda: differ(a, window.shot()) > 0.05, 10, "the picture to move again")


def test_resizing_a_paused_window_redraws_it_at_its_new_size(window):
    paused(window)
    window.key("r")  # T = 0 exactly
    window.wait_title(r"paused at T = 0\.000 s")
    window._x("windowsize", "--sync", window.wid, "200", "120")
    window.wait_title(r"\| 200x120 \| paused at T = 0\.000 s")
    window.wait(lambda: window.still().shape == (120, 200, 3), 10, "a 200x120 picture")
    assert differ(window.still(), converged("lattice", 0.0, (200, 120))[..., :3]) < 0.01
    window._x("windowsize", "--sync", window.wid, "160", "90")
    window.wait_title(r"\| 160x90 \|")


def test_f_toggles_fullscreen_and_the_picture_follows(window):
    window.key("f")
    window.wait_title(r"\| 640x480 \|")
    assert window.geometry() == (640, 480)
    window.key("f")
    window.wait_title(r"\| 160x90 \|")


def test_a_bracket_raises_the_quality_and_a_number_key_changes_the_scene(window):
    window.key("bracketright")  # where the frame times put high under 1 fps it asks first: ] again
    asked = r"^wgpu-lattice: high: about [\d.]+ fps by the last frame times .*\] again to go there$"
    window.wait(lambda: "| high |" in window.title() or any(re.match(asked, line) for line in window.out), 60, "high")
    if "| high |" not in window.title():
        window.key("bracketright")
    window.wait_title(r"^wgpu-lattice: lattice \| high \|")
    paused(window)
    lattice = window.still()
    window.key("2")  # the seed's figure 3: the SDF slice
    window.wait_title(r"^wgpu-lattice: sdf-slice \| high \| 160x90 \| paused at")
    window.wait(lambda: differ(lattice, window.shot()) > 0.5, 10, "the picture to change")


def test_h_prints_the_keys(window):
    window.key("h")
    window.wait_line(r"^wgpu-lattice: keys:$")
    for key in LISTED:
        what = key.what.format(record_fps="30")  # the window records at 30 fps by default
        window.wait_line(rf"^\s+{re.escape(key.label)}\s+{re.escape(what)}$")


def test_escape_quits_with_status_0(window):
    window.key("Escape")
    assert window.proc.wait(timeout=5) == 0


def test_a_window_destroyed_by_another_client_while_recording_ends_cleanly(display, tmp_path):
    w = Window(display, "--size", "96x54", cwd=tmp_path)
    try:
        w.key("l")
        w.wait_line(r"^wgpu-lattice: recording \S+\.mp4")
        w.wait_title(r"REC [1-9]\d* frames")
        w._x("windowclose", w.wid)  # XDestroyWindow, as xkill or a crashed window manager would
        assert w.proc.wait(timeout=30) == 0, w.log()
    finally:
        w.close()
    end = time.monotonic() + 10  # the readers may not have the last lines of the exited process yet
    while not (
        done := [m for line in w.out if (m := re.match(r"wgpu-lattice: recorded (\S+\.mp4): (\d+) frames", line))]
    ):
        assert time.monotonic() < end, w.log()
        time.sleep(0.05)
    done = done[0]
    assert imageio_ffmpeg.count_frames_and_secs(done.group(1))[0] == int(done.group(2))
    assert "panicked" not in "\n".join(w.err)


def test_qt_backend(display, tmp_path):
    if importlib.util.find_spec("PySide6") is None:
        pytest.skip("PySide6 is not installed (pip install PySide6): the Qt backend is untested here")
    w = Window(display, "--size", SIZE, "--backend", "qt", cwd=tmp_path)
    paused(w)
    a = w.still()
    time.sleep(0.5)
    assert np.array_equal(a, w.shot())
    assert w.close() == 0  # (F: Qt asks a window manager for fullscreen, and Xvfb runs none)


def test_qt_backend_without_pyside6_is_a_clear_error(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "PySide6", None)
    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.delenv("RENDERCANVAS_FORCE_OFFSCREEN", raising=False)
    assert main(["run", "--backend", "qt", "--frames", "1"]) == 2
    assert capsys.readouterr().err.strip() == (
        "wgpu-lattice: error: --backend qt needs PySide6, which is not installed: pip install PySide6"
    )


def test_run_with_a_dead_display_is_a_clear_error(monkeypatch, capsys):
    monkeypatch.setenv("DISPLAY", ":59")
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("RENDERCANVAS_FORCE_OFFSCREEN", raising=False)
    assert main(["run", "--frames", "1"]) == 2
    err = capsys.readouterr().err
    assert "cannot open a window on :59" in err and "Traceback" not in err, err


def test_run_without_a_display_is_a_clear_error(monkeypatch, capsys):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "RENDERCANVAS_FORCE_OFFSCREEN"):
        monkeypatch.delenv(name, raising=False)
    assert main(["run", "--frames", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wgpu-lattice: error: no display") and "\n" not in err, err
