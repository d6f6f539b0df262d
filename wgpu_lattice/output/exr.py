"""OpenEXR files: the linear HDR image (Renderer pixels "linear", read back from rgba16float) as
half-float RGB, through the OpenEXR Python bindings (the `exr` extra). imageio writes EXR only
through plugins that need a system library (FreeImage's, or OpenCV), so these bindings it is."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from ..errors import MissingExtra

MISSING = "an EXR output needs the exr extra: pip install 'wgpu-lattice[exr]'"


def check() -> None:
    """A MissingExtra where the OpenEXR bindings are not installed (before a render starts)."""
    if importlib.util.find_spec("OpenEXR") is None:
        raise MissingExtra(MISSING)


def write_exr(path: Path, image: np.ndarray) -> None:
    """An (H, W, 3 or 4) float image as a ZIP-compressed half-float RGB EXR (the values as they
    are: above 1 where bright)."""
    try:
        import OpenEXR
    except ImportError:
        raise MissingExtra(MISSING) from None
    rgb = np.ascontiguousarray(image[:, :, :3], dtype=np.float16)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    OpenEXR.File(header, {"RGB": rgb}).write(str(path))
