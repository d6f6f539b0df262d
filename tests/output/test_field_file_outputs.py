"""A scene's own field to every output format (output/formats.py): each file opens, holds the
frames asked for, and shows the field's picture, the same as the renderer's own."""

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import OpenEXR
import pytest

import wgpu_lattice
from wgpu_lattice.cli import main
from wgpu_lattice.output.formats import FORMATS
from wgpu_lattice.scene.model import load

GYROID = Path(__file__).resolve().parents[2] / "examples" / "gyroid.toml"
SIZE = (32, 18)


def frames_of(path: Path) -> np.ndarray:
    """(N, H, W, 3) of a file, whatever its format, in its own units."""
    if path.suffix == ".exr":
        return OpenEXR.File(str(path)).channels()["RGB"].pixels[None]
    return np.asarray(iio.imread(path, index=None))[..., :3].reshape(-1, SIZE[1], SIZE[0], 3)


@pytest.mark.parametrize("fmt", FORMATS, ids=[f.suffix for f in FORMATS])
def test_a_field_file_renders_to_every_format(tmp_path, fmt):
    count = 3 if fmt.video else 1
    out = tmp_path / f"gyroid{fmt.suffix}"
    args = ["render", "--scene", str(GYROID), "--size", f"{SIZE[0]}x{SIZE[1]}", "--time", "1", "-o", str(out), "-q"]
    assert main([*args, "--frames", str(count)]) == 0
    frames = frames_of(out)
    assert frames.shape[0] == count and frames.std() > 0
    if fmt.suffix == ".png":  # the picture itself, to the bit
        r = wgpu_lattice.Renderer(load(str(GYROID)), SIZE)
        r.render(1.0)
        assert np.array_equal(frames[0], r.read()[..., :3])
