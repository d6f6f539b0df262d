"""The window's paused accumulation and its governor (window/window.py, window/governor.py): on an
offscreen canvas (quick tier), and one real window under Xvfb (window tier)."""

import re

import imageio.v3 as iio

from tests.xwindow import Window
from wgpu_lattice import Renderer
from wgpu_lattice.measure.image_error import flip_error
from wgpu_lattice.scene.model import load

SIZE = (96, 54)


def make_window(tmp_path, monkeypatch, **options):
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.chdir(tmp_path)
    reported = []
    w = LatticeWindow(
        "lattice", SIZE, canvas=RenderCanvas(size=SIZE), report=lambda line, error=False: reported.append(line),
        **options,
    )  # fmt: skip
    w.reported = reported
    w.canvas.draw()
    return w


def press(w, key: str) -> None:
    w.on_key({"key": key, "modifiers": ()})


def test_a_paused_window_converges_and_s_saves_the_accumulated_picture(tmp_path, monkeypatch):
    w = make_window(tmp_path, monkeypatch)
    press(w, " ")
    t = w.playback.time
    reference = Renderer(load("lattice").with_quality("reference"), SIZE)
    reference.render(t, pose=w.playback.pose())
    truth = reference.read()[..., :3]
    press(w, "s")
    w.canvas.draw()  # frame 1 of the accumulation, saved
    one = iio.imread(tmp_path / re.search(r"saved (\S+\.png)", w.reported[-1]).group(1))[..., :3]
    for _ in range(15):
        w.canvas.draw()
    assert "| 16 samples" in w.title.compose(w.renderer.scene, SIZE, t, None)
    press(w, "s")
    w.canvas.draw()
    many = iio.imread(tmp_path / re.search(r"saved (\S+\.png)", w.reported[-1]).group(1))[..., :3]
    assert flip_error(truth, many) < 0.8 * flip_error(truth, one)
    press(w, "ArrowRight")  # time moves: the accumulation starts again
    w.canvas.draw()
    assert w.accumulated == 1
    w.finish()


def test_the_window_adapts_by_default_and_a_quality_pins_it(tmp_path, monkeypatch):
    w = make_window(tmp_path, monkeypatch)
    assert w.governor is not None and w.renderer.scene.quality["render_scale"] == w.governor.setting.scale
    assert "auto scale " in w.title.compose(w.renderer.scene, SIZE, 0.0, None)
    w.finish()
    pinned = make_window(tmp_path, monkeypatch, quality="high")
    assert pinned.governor is None and "auto" not in pinned.title.compose(pinned.renderer.scene, SIZE, 0.0, None)
    pinned.finish()


def test_the_window_starts_adaptive_and_its_title_names_the_setting(display, tmp_path):
    w = Window(display, "--size", "160x90", cwd=tmp_path, adapt=True)
    try:
        match = w.wait_title(r"\| auto scale (0\.\d+|1)")
        assert float(match.group(1)) in (0.25, 0.35, 0.45, 0.55, 0.7, 0.85, 1.0)
    finally:
        w.close()
