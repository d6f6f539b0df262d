"""`render`'s PNGs, 8-bit and 16-bit, carry what the window's S writes: the scene, the exact time,
the quality and the scene file of that view, which renders the same picture again."""

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image

from tests.output.test_formats import read_png16
from wgpu_lattice.cli import main
from wgpu_lattice.output.png import view_info
from wgpu_lattice.scene.camera import Pose
from wgpu_lattice.scene.model import load
from wgpu_lattice.window.capture import save_view

SIZE = ["--size", "48x27", "-q"]


def _text(path) -> dict:
    with Image.open(path) as image:
        return dict(image.text)


@pytest.mark.parametrize("suffix", [".png", ".16.png"])
def test_a_rendered_png_holds_its_view_which_renders_it_again(tmp_path, monkeypatch, suffix):
    monkeypatch.chdir(tmp_path)
    assert main(["render", *SIZE, "--scene", "normals", "--time", "3.25", "--set", "geometry.twist=0.5",
                 "-o", f"a{suffix}"]) == 0  # fmt: skip
    text = _text(f"a{suffix}")
    assert {k: text[k] for k in ("Software", "scene", "time", "quality")} == {
        "Software": "wgpu-lattice", "scene": "normals", "time": "3.25", "quality": "medium",
    }  # fmt: skip
    assert "time = 3.25" in text["scene.toml"] and "twist = 0.5" in text["scene.toml"]
    (tmp_path / "view.toml").write_text(text["scene.toml"])
    assert main(["render", *SIZE, "--scene", "view.toml", "-o", f"b{suffix}"]) == 0  # no --time: the file's
    read = (lambda name: read_png16(tmp_path / name)) if suffix == ".16.png" else iio.imread  # 16 bits kept
    first, again = read(f"a{suffix}"), read(f"b{suffix}")
    assert first.dtype == (np.uint16 if suffix == ".16.png" else np.uint8) and np.array_equal(first, again)


def test_each_frame_of_a_series_holds_its_own_time(tmp_path):
    out = tmp_path / "f_%02d.png"
    assert main(["render", *SIZE, "--time", "1", "--fps", "4", "--frames", "2", "--first", "3", "-o", str(out)]) == 0
    times = [_text(tmp_path / f"f_{k:02d}.png")["time"] for k in (3, 4)]
    assert times == ["1.75", "2.0"]  # frame k at TIME + k / FPS


def test_s_and_render_write_the_same_text(tmp_path):
    scene, pose = load("lattice"), Pose(yaw=0.25)
    png, view, _ = save_view(scene, 2.5, pose, (16, 9), folder=tmp_path)
    assert _text(png) == {"Software": "wgpu-lattice", **view_info(scene, 2.5, pose), "view": view.name}
    assert view.read_text() == view_info(scene, 2.5, pose)["scene.toml"]


def test_a_description_beyond_latin_1_reads_back_from_a_16_bit_png(tmp_path):
    from wgpu_lattice.output.png import write_png16

    info = {"scene": "mine", "note": "tw\u00efst \u2192 0.5"}
    write_png16(tmp_path / "x.16.png", np.zeros((2, 3, 4), np.float32), info)
    assert _text(tmp_path / "x.16.png") == {"Software": "wgpu-lattice", **info}
    assert read_png16(tmp_path / "x.16.png").shape == (2, 3, 3) and iio.imread(tmp_path / "x.16.png").shape == (2, 3, 3)
