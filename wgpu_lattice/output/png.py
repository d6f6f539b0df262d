"""PNG files: the 8-bit display image through Pillow, and the 16-bit one written here; each with
text chunks that say what it shows (view_info: the scene, its time and quality, and the scene file
of that view, which `render --scene` renders again), for `render`'s PNGs and the window's S alike.

Each is encoded in memory and then written: a failed write (a full disk) raises at the write, and
no half-closed encoder is left to fail again in a finaliser. Pillow cannot write 16-bit RGB (it
holds 16 bits a channel for greyscale only), so the 16-bit PNG is put together here from its
chunks (the PNG specification, RGB of bit depth 16, zlib-compressed rows of filter type 0, text
as tEXt, or iTXt where it is not Latin-1); imageio and Pillow read it back.
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
RGB16 = (16, 2, 0, 0, 0)  # IHDR's bit depth, colour type (RGB), compression, filter, interlace
SOFTWARE = {"Software": "wgpu-lattice"}


def view_info(scene, time: float, pose=None) -> dict[str, str]:
    """The text chunks of a picture of `scene` at scene time `time` (from `pose`, a camera.Pose;
    None: the scene's own view): its name, the exact time, the quality preset and the scene file
    of that view ("scene.toml", scene/writer.py)."""
    from ..scene.writer import to_toml

    text = to_toml(scene, pose=pose, time=time)
    return {"scene": scene.name, "time": repr(float(time)), "quality": scene.quality["preset"], "scene.toml": text}


def png_bytes(image: np.ndarray, info: dict[str, str] | None = None) -> bytes:
    """An (H, W, 3 or 4) uint8 image as the bytes of a PNG, with `info` as text chunks (and
    Software: wgpu-lattice) where given."""
    from PIL import Image
    from PIL.PngImagePlugin import PngInfo

    text = None
    if info is not None:
        text = PngInfo()
        for key, value in {**SOFTWARE, **info}.items():
            text.add_text(key, value)
    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(out, format="PNG", pnginfo=text)
    return out.getvalue()


def write_png(path: Path, image: np.ndarray, info: dict[str, str] | None = None) -> None:
    """The 8-bit display image (uint8, RGBA) as a PNG, with `info` as its text chunks."""
    path.write_bytes(png_bytes(image, info))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _text_chunk(key: str, value: str) -> bytes:
    """A tEXt chunk, or an iTXt one (UTF-8) where the value is not Latin-1."""
    try:
        return _chunk(b"tEXt", key.encode("latin-1") + b"\0" + value.encode("latin-1"))
    except UnicodeEncodeError:
        return _chunk(b"iTXt", key.encode("latin-1") + b"\0\0\0\0\0" + value.encode("utf-8"))


def png16_bytes(image: np.ndarray, info: dict[str, str] | None = None) -> bytes:
    """An (H, W, 3 or 4) float image of values 0..1 as a 16-bit RGB PNG (alpha dropped), with
    `info` as text chunks where given."""
    height, width = image.shape[:2]
    rgb = np.round(np.clip(image[:, :, :3], 0.0, 1.0) * 65535.0).astype(">u2")
    rows = np.zeros((height, 1 + 6 * width), np.uint8)  # each row: its filter type (0), its samples
    rows[:, 1:] = rgb.reshape(height, 3 * width).view(np.uint8)
    header = struct.pack(">II5B", width, height, *RGB16)
    text = b"".join(_text_chunk(k, v) for k, v in {**SOFTWARE, **info}.items()) if info is not None else b""
    data = zlib.compress(rows.tobytes(), 6)
    return SIGNATURE + _chunk(b"IHDR", header) + text + _chunk(b"IDAT", data) + _chunk(b"IEND", b"")


def write_png16(path: Path, image: np.ndarray, info: dict[str, str] | None = None) -> None:
    """The display image unrounded (float32, 0..1: Renderer pixels "display-float") as a 16-bit
    PNG, with `info` as its text chunks."""
    path.write_bytes(png16_bytes(image, info))
