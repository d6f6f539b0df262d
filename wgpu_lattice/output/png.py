"""PNG files: the 8-bit display image through imageio (its v3 API, the Pillow plugin).

Each is encoded in memory and then written: a failed write (a full disk) raises at the write, and
no half-closed encoder is left to fail again in a finaliser.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def png_bytes(image: np.ndarray) -> bytes:
    """An (H, W, 3 or 4) uint8 image as the bytes of a PNG."""
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", image, extension=".png", plugin="pillow")


def write_png(path: Path, image: np.ndarray) -> None:
    """The 8-bit display image (uint8, RGBA) as a PNG."""
    path.write_bytes(png_bytes(image))
