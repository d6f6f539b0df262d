"""The output formats' table (output/formats.py) and the float outputs it adds: the EXR of the
linear HDR image and the 16-bit PNG of the display image, each through `wgpu-lattice render`."""

from __future__ import annotations

import struct
import sys
import zlib

import imageio.v3 as iio
import numpy as np
import OpenEXR
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.errors import MissingExtra
from wgpu_lattice.output.export import ExportError, check_target, export
from wgpu_lattice.output.formats import FORMATS, format_of
from wgpu_lattice.render import constants
from wgpu_lattice.render.plan import PIXELS
from wgpu_lattice.scene.clip import Clip
from wgpu_lattice.scene.model import load

SIZE = (64, 36)
RENDER = ["render", "--size", "64x36", "--time", "1", "-q"]


def read_exr(path) -> np.ndarray:
    return OpenEXR.File(str(path)).channels()["RGB"].pixels


def read_png16(path) -> np.ndarray:
    """The (H, W, 3) uint16 samples of an RGB 16-bit PNG of filter type 0 rows (png.png16_bytes
    writes no other; Pillow, under imageio, reads 16-bit RGB as 8 bits)."""
    data = path.read_bytes()
    chunks, at = {}, 8
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at : at + 8])
        chunks[kind] = chunks.get(kind, b"") + data[at + 8 : at + 8 + length]
        at += 12 + length
    width, height, depth, colour = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert (depth, colour) == (16, 2)
    rows = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), np.uint8).reshape(height, 1 + 6 * width)
    assert not rows[:, 0].any()  # filter type 0 throughout
    return rows[:, 1:].copy().view(">u2").reshape(height, width, 3).astype(np.uint16)


def display(linear: np.ndarray, scene) -> np.ndarray:
    """common.wgsl's display(): the tone curve (to the white point), then sRGB, 0..1."""
    c = constants.display(scene)
    x = np.clip(linear.astype(np.float64), 0.0, c["WHITE_POINT"])
    toned = x * (1.0 + x / c["WHITE_POINT"] ** 2) / (1.0 + x) if c["TONE_MAP"] else x
    t = np.clip(toned, 0.0, 1.0)
    return np.where(t <= 0.0031308, 12.92 * t, 1.055 * t ** (1 / 2.4) - 0.055)


def test_each_name_asks_for_one_format():
    assert format_of("still.png").name == "PNG" and format_of("A.PNG").name == "PNG"
    assert format_of("deep.16.png").name == "16-bit PNG"  # the longest suffix wins
    assert format_of("frame_%04d.exr").name == "EXR" and format_of("x.bmp") is None
    assert len({f.suffix for f in FORMATS}) == len(FORMATS)
    assert all(f.pixels in PIXELS for f in FORMATS)


def test_the_render_docs_name_every_format():
    from pathlib import Path

    docs = (Path(__file__).parents[2] / "docs" / "render.md").read_text()
    for f in FORMATS:
        assert f"`OUT{f.suffix}`" in docs, f.suffix


# the pass that writes the output: the post pass, the upscale pass (a render scale), the accumulate pass
WRITERS = {
    "post": ("lattice", []),
    "upscale": ("lattice-ggx", ["--quality", "low"]),
    "accumulate": ("lattice-ggx", ["--accumulate", "3"]),
}


@pytest.mark.parametrize("scene, options", WRITERS.values(), ids=WRITERS.keys())
def test_an_exr_holds_the_linear_image_a_png_its_display(tmp_path, scene, options):
    """`render -o f.exr` writes the pre-display HDR image: highlights above 1.0, which the PNG of
    the same frame shows tone-mapped (its display curve applied to the EXR's values)."""
    for name in ("f.exr", "f.png"):
        assert main([*RENDER, "--scene", scene, *options, "-o", str(tmp_path / name)]) == 0
    linear = read_exr(tmp_path / "f.exr")
    assert linear.dtype == np.float16 and linear.shape == (SIZE[1], SIZE[0], 3)
    assert linear.max() > 1.0
    png = iio.imread(tmp_path / "f.png")[..., :3].astype(np.float64)
    assert png.max() == 255  # where the EXR is above 1
    # the display curve of the half-float values: the 8-bit image, within one step
    assert np.abs(display(linear, load(scene)) * 255.0 - png).max() <= 1.0


def test_a_16_bit_png_is_the_display_image_unrounded(tmp_path):
    assert main([*RENDER, "-o", str(tmp_path / "f.16.png")]) == 0
    assert main([*RENDER, "-o", str(tmp_path / "f.png")]) == 0
    deep = read_png16(tmp_path / "f.16.png").astype(np.float64)
    png = iio.imread(tmp_path / "f.png")[..., :3].astype(np.float64)
    assert np.abs(deep / 257.0 - png).max() <= 0.5 + 1e-6  # the same image, rounded to 8 bits
    assert (deep % 257 != 0).mean() > 0.5  # most samples between two 8-bit steps


def test_a_series_of_exrs(tmp_path):
    renderer = Renderer("lattice-ggx", SIZE, pixels="linear")
    files = export(renderer, tmp_path / "f_%02d.exr", time=1.0, frames=2, first=3, progress=False)
    assert [f.name for f in files] == ["f_03.exr", "f_04.exr"]
    assert not np.array_equal(read_exr(files[0]), read_exr(files[1]))  # frames at two times


def test_a_renderer_of_other_pixels_is_refused(tmp_path):
    with pytest.raises(ExportError, match=r"^x.exr \(EXR: .*\) needs a Renderer of pixels='linear', this one's"):
        export(Renderer("lattice", SIZE), tmp_path / "x.exr", progress=False)
    assert list(tmp_path.iterdir()) == []


def test_an_exr_without_its_extra_is_refused_before_a_render(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "OpenEXR", None)  # as if not installed
    with pytest.raises(MissingExtra, match=r"needs the exr extra: pip install 'wgpu-lattice\[exr\]'"):
        check_target(tmp_path / "x.exr", Clip())


def test_image_names_for_many_frames_must_be_numbered(tmp_path):
    for name in ("x.exr", "x.16.png"):
        with pytest.raises(ExportError, match=rf"3 frames need a numbered name such as frame_%04d{name[1:]}"):
            check_target(tmp_path / name, Clip(frames=3))
