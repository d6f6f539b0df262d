"""The free camera in a real window under Xvfb (tests/xwindow.py), keys held and let go with
xdotool as a person holds them: C, then W held flies the camera forward, and P saves a PNG and a
scene file whose `render` gives the PNG's pixels again."""

import tomllib

import imageio.v3 as iio
import numpy as np

from tests.xwindow import Window
from wgpu_lattice.cli import main

SIZE = (160, 90)


def differ(a, b) -> float:
    """Share of pixels that differ by more than 2 levels."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > 2).mean())


def test_w_held_flies_the_free_camera_and_p_saves_what_render_gives_again(display, tmp_path):
    w = Window(display, "--size", f"{SIZE[0]}x{SIZE[1]}", cwd=tmp_path)
    try:
        t = float(w.toggle("space", r"paused at T = (-?[\d.]+) s").group(1))
        before = w.still()
        w.key("c")
        w.wait_line(r"^wgpu-lattice: free camera on: W A S D / arrows fly")
        w._x("windowfocus", "--sync", w.wid, "keydown", "w", "sleep", "0.5", "keyup", "w")
        w.wait(lambda: differ(before, w.shot()) > 0.2, 10, "the camera to fly")
        shown = w.still()
        w.key("p")
        saved = w.wait_line(
            rf"^wgpu-lattice: saved (\S+\.png): lattice at T = \S+ s, {SIZE[0]}x{SIZE[1]}; its view in (\S+\.toml)$"
        )
        png, view = saved.group(1), tmp_path / saved.group(2)
        pose = tomllib.loads(view.read_text(encoding="utf-8"))["pose"]
        assert pose["z"] > t and (pose["x"], pose["y"]) == (0.0, 0.0)  # flown forward, up the axis
        assert differ(iio.imread(png)[..., :3], shown) < 0.01  # what the window showed
        again = tmp_path / "again.png"
        assert main(["render", "--scene", str(view), "--size", f"{SIZE[0]}x{SIZE[1]}", "-q", "-o", str(again)]) == 0
        assert np.array_equal(iio.imread(again), iio.imread(png))
    finally:
        w.close()
