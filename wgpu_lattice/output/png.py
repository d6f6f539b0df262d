"""PNG files: the 8-bit display image through imageio (its v3 API, the Pillow plugin), and the
16-bit one written here.

Each is encoded in memory and then written: a failed write (a full disk) raises at the write, and
no half-closed encoder is left to fail again in a finaliser. imageio's Pillow plugin cannot write
16-bit RGB (Pillow holds 16 bits a channel for greyscale only), so the 16-bit PNG is put together
here from its chunks (the PNG specification, RGB of bit depth 16, zlib-compressed rows of filter
type 0); imageio reads it back.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
RGB16 = (16, 2, 0, 0, 0)  # IHDR's bit depth, colour type (RGB), compression, filter, interlace


def png_bytes(image: np.ndarray) -> bytes:
    """An (H, W, 3 or 4) uint8 image as the bytes of a PNG."""
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", image, extension=".png", plugin="pillow")


def write_png(path: Path, image: np.ndarray) -> None:
    """The 8-bit display image (uint8, RGBA) as a PNG."""
    path.write_bytes(png_bytes(image))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png16_bytes(image: np.ndarray) -> bytes:
    """An (H, W, 3 or 4) float image of values 0..1 as a 16-bit RGB PNG (alpha dropped)."""
    height, width = image.shape[:2]
    rgb = np.round(np.clip(image[:, :, :3], 0.0, 1.0) * 65535.0).astype(">u2")
    rows = np.zeros((height, 1 + 6 * width), np.uint8)  # each row: its filter type (0), its samples
    rows[:, 1:] = rgb.reshape(height, 3 * width).view(np.uint8)
    header = struct.pack(">II5B", width, height, *RGB16)
    data = zlib.compress(rows.tobytes(), 6)
    return SIGNATURE + _chunk(b"IHDR", header) + _chunk(b"IDAT", data) + _chunk(b"IEND", b"")


def write_png16(path: Path, image: np.ndarray) -> None:
    """The display image unrounded (float32, 0..1: Renderer pixels "display-float") as a 16-bit PNG."""
    path.write_bytes(png16_bytes(image))
