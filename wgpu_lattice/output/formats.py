"""The output formats, in one table: what each file type is, how it is rendered and what writes it.

    suffix  image/video  chunkable  even size  default frames  pixels         writer
    .png    image        yes        no         1               display        png.write_png
    .16.png image        yes        no         1               display-float  png.write_png16
    .exr    image        yes        no         1               linear         exr.write_exr (extra)
    .mp4    video        yes (GOPs) yes        90              display        mp4.Mp4Writer
    .gif    video        no         no         90              display        gif.GifWriter

An image format writes one file a frame: a still, or with a numbered name (frame_%04d.png) a
series; a video writes every frame into one file. `pixels` is what the Renderer's output holds
for it (render/plan.py PIXELS): the 8-bit display image, the same unrounded in float (a 16-bit
PNG's), or the linear HDR image before the display curve (an EXR's, above 1 where bright). The
exporter, the command line and the Dask client ask this table; none of them looks at a suffix.

A new format is a row here and its writer (a function for an image, a class for a video).
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the table loads with the command line's parser: the writers import the rest
    import numpy as np

    from ..scene.clip import Clip


# A printf conversion in a file name: %% (a literal %), or an integer's (flags, width, precision)
CONVERSION = re.compile(r"%(?:%|[-+ #0]*([0-9]*)(?:\.([0-9]*))?[diuoxX])")


def is_numbered(path: Path) -> bool:
    """Whether a file name is a numbered name such as frame_%04d.png: one integer conversion (d,
    i, u, o, x or X, with flags, a width and a precision), any other % written %%, so that every
    frame has a name of its own. Any other name (50%.png, x%s.png, x%c.png) is a literal one;
    folders are literal too."""
    name = path.name
    found = [m for m in CONVERSION.finditer(name) if m[0] != "%%"]
    return len(found) == 1 and "%" not in CONVERSION.sub("", name)


def widest(path: Path) -> int:
    """The largest width or precision in a numbered name's conversion (0 for none)."""
    return max((int(n) for m in CONVERSION.finditer(path.name) for n in m.groups() if n), default=0)


@dataclass(frozen=True)
class Format:
    """One output format (see the module docstring)."""

    suffix: str  # the end of the file name, lower case (".16.png": the longest that matches wins)
    name: str  # what messages call it
    what: str  # what it holds, for help and messages
    video: bool  # every frame in one file (else one file a frame: a still or a numbered series)
    chunkable: bool  # may be rendered on Dask in chunks (a video's are joined: joins)
    writer: Callable  # an image's write(path, image, info) or a video's open(path, clip, encoder, metadata)
    pixels: str = "display"  # the Renderer's output (plan.PIXELS)
    even_size: bool = False  # needs an even width and height
    default_frames: int = 1  # frames rendered where none are asked for
    joins: bool = False  # chunks join into one file without re-encoding (join.py); it carries metadata
    requires: Callable[[], None] | None = None  # raises a LatticeError where the writer cannot run (MissingExtra)
    note: Callable[[Clip], str | None] | None = None  # a line for the user on what was written, or None

    def kind(self, path: Path) -> str:
        """ "still", "series" (a numbered name) or "video"."""
        if self.video:
            return "video"
        return "series" if is_numbered(path) else "still"


def _write_png(path: Path, image: np.ndarray, info: dict | None = None) -> None:
    from .png import write_png

    write_png(path, image, info)


def _write_png16(path: Path, image: np.ndarray, info: dict | None = None) -> None:
    from .png import write_png16

    write_png16(path, image, info)


def _write_exr(path: Path, image: np.ndarray, _info: dict | None = None) -> None:  # an EXR holds no text here
    from .exr import write_exr

    write_exr(path, image)


def _gif_note(clip: Clip) -> str | None:
    from .gif import timing_note  # numpy and PIL's GIF plugin: for a GIF only

    return timing_note(clip.frames, clip.fps)


def _ffmpeg_runs() -> None:
    from .mp4 import ffmpeg_version

    ffmpeg_version()


def _exr_installed() -> None:
    from .exr import check

    check()


class _Mp4:
    """An MP4 opened for frames (mp4.Mp4Writer: the Encoder's settings, metadata in its tags)."""

    def __init__(self, path: Path, clip: Clip, encoder, metadata: dict | None):
        from .mp4 import Mp4Writer

        self.writer = Mp4Writer(path, clip.fps, encoder, metadata)

    def write(self, rgb: np.ndarray) -> None:
        self.writer.append_data(rgb)

    def close(self, abort: bool = False) -> None:
        self.writer.close(abort=abort)

    @staticmethod
    def count(path: Path) -> int:
        """The frames in a written MP4, as ffmpeg counts them back."""
        import imageio_ffmpeg

        from .mp4 import ffmpeg_path

        return imageio_ffmpeg.count_frames_and_secs(ffmpeg_path(path))[0]


class _Gif:
    """A GIF opened for frames (gif.GifWriter: each frame's delay right at the clip's rate)."""

    def __init__(self, path: Path, clip: Clip, _encoder=None, _metadata=None):
        from .gif import GifWriter

        self.writer = GifWriter(path, clip.fps, clip.frames)

    def write(self, rgb: np.ndarray) -> None:
        self.writer.write(rgb)

    def close(self, abort: bool = False) -> None:  # noqa: ARG002  a GIF's close is quick either way
        self.writer.close()

    count = None  # its frames are not counted back


FORMATS = (
    Format(".png", "PNG", "8-bit, the display image", video=False, chunkable=True, writer=_write_png),
    Format(
        ".16.png",
        "16-bit PNG",
        "the display image unrounded",
        video=False,
        chunkable=True,
        writer=_write_png16,
        pixels="display-float",
    ),  # fmt: skip
    Format(
        ".exr",
        "EXR",
        "half float, the linear HDR image before the display curve",
        video=False,
        chunkable=True,
        writer=_write_exr,
        pixels="linear",
        requires=_exr_installed,
    ),  # fmt: skip
    Format(
        ".mp4",
        "MP4",
        "H.264, yuv420p",
        video=True,
        chunkable=True,
        writer=_Mp4,
        even_size=True,
        default_frames=90,
        joins=True,
        requires=_ffmpeg_runs,
    ),  # fmt: skip
    Format(
        ".gif",
        "GIF",
        "animated, 256 colours a frame",
        video=True,
        chunkable=False,
        writer=_Gif,
        default_frames=90,
        note=_gif_note,
    ),
)
SUFFIXES = tuple(f.suffix for f in FORMATS)


def format_of(path: str | Path) -> Format | None:
    """The format a file name asks for (the longest suffix its name ends in), or None."""
    name = Path(path).name.lower()
    found = [f for f in FORMATS if name.endswith(f.suffix)]
    return max(found, key=lambda f: len(f.suffix)) if found else None


def named(name: str) -> Format:
    """The format of a suffix without its dot ("png", "16.png", "mp4"): what `render --format`
    takes, for a target whose name has no format's suffix (a device, /dev/stdout)."""
    found = [f for f in FORMATS if f.suffix[1:] == name.lower().lstrip(".")]
    if not found:
        raise ValueError(f"no format is called {name!r}: {', '.join(f.suffix[1:] for f in FORMATS)}")
    return found[0]


def names() -> str:
    """The formats' names for help: "PNG, 16-bit PNG, EXR, MP4 or GIF"."""
    return ", ".join(f.name for f in FORMATS[:-1]) + f" or {FORMATS[-1].name}"


def examples() -> str:
    """Output names for help: "out.png, frame_%04d.png, ... or out.gif"."""
    images = [f for f in FORMATS if not f.video]
    shown = [f"out{images[0].suffix}", f"frame_%04d{images[0].suffix}"]
    shown += [f"out{f.suffix}" for f in FORMATS if f is not images[0]]
    return ", ".join(shown[:-1]) + f" or {shown[-1]}"


def default_frames(path: str | Path) -> int:
    """The frames rendered to `path` where none are asked for (a series' one, like a still's; a
    name of no format's: a video's, and check_target says why it cannot be written)."""
    fmt = format_of(path)
    return fmt.default_frames if fmt is not None else max(f.default_frames for f in FORMATS)
