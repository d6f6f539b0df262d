"""MP4 (H.264, yuv420p): frames piped to ffmpeg (the binary imageio-ffmpeg ships), its messages kept.

ffmpeg runs in a session of its own, so a Ctrl-C in the terminal reaches this process only (which
then stops at its next safe point, signals.py), and its messages go to a log of their own rather
than the terminal: a failure is raised as one OSError carrying ffmpeg's last error line, with
errno ENOSPC where that line says the disk is full.

The encoder settings are one object, Encoder: the same value gives ffmpeg its arguments and an
MP4's metadata its record of them, so chunks that join (join.py) are chunks whose settings match.
The settings: libx264 at CRF 10 (`render --crf`: 0 to 51, lower is closer to the frames and
larger), yuv420p, any even size, x264's "superfast" preset (light on the CPU, which the renderer
shares on a software adapter; BENCHMARKS.md, Export, has the presets measured) and closed GOPs of
a fixed length.

An MP4's tags (the chunk metadata, export.py) reach ffmpeg in an ffmetadata file (tag_file), not
on its command line, so a tag of any size fits.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import json
import os
import re
import signal
import subprocess
import tempfile
from dataclasses import asdict, dataclass
from fractions import Fraction
from pathlib import Path

import imageio_ffmpeg
import numpy as np

from ..errors import ExportError
from ..scene.limits import CRF, CRF_RANGE, GOP, GOP_MOST
from .child_process import exit_text

FFMPEG_ENV = "IMAGEIO_FFMPEG_EXE"  # imageio-ffmpeg's choice of binary, where the user makes one
VERSION_TIMEOUT = 30.0  # seconds for `ffmpeg -version`


def _unusable(exe: str, why: str) -> ExportError:
    named = (
        f" (the {FFMPEG_ENV} variable names it: point it at an ffmpeg, or unset it)" if os.getenv(FFMPEG_ENV) else ""
    )
    return ExportError(f"cannot write an MP4: ffmpeg {exe} {why}{named}")


@functools.cache
def ffmpeg_version() -> str:
    """The version of the ffmpeg that writes MP4s, or an ExportError in one line where none is
    found or the one found does not run as ffmpeg: asked before any frame is rendered."""
    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError as err:
        raise ExportError(f"cannot write an MP4: {err}") from None
    try:
        proc = subprocess.run(
            [exe, "-version"], capture_output=True, stdin=subprocess.DEVNULL, timeout=VERSION_TIMEOUT,
            start_new_session=True,
        )  # fmt: skip
    except FileNotFoundError:
        raise _unusable(exe, "does not exist") from None
    except subprocess.TimeoutExpired:
        raise _unusable(exe, f"did not answer -version in {VERSION_TIMEOUT:g} s") from None
    except OSError as err:
        raise _unusable(exe, f"does not run: {err.strerror or err}") from None
    line = (proc.stdout.splitlines() or [b""])[0].decode("utf-8", "replace").strip()
    if proc.returncode != 0 or not line.startswith("ffmpeg version"):
        said = f"exit status {proc.returncode}" if proc.returncode != 0 else f"it printed {line[:60]!r}"
        raise _unusable(exe, f"is not a working ffmpeg (asked its -version: {said})")
    return (line.split("version", 1)[1].split() or [""])[0]


def ffmpeg_path(path: str | Path) -> str:
    """A path as ffmpeg is given it: absolute, or relative from ./, so that no name is taken for
    a protocol (ffmpeg reads take-12:30.mp4 as a URL of the protocol take-12)."""
    text = os.fspath(path)
    return text if os.path.isabs(text) else os.path.join(".", text)


def check_crf(value) -> int:
    """`value` as a CRF, or an ExportError saying what a CRF is."""
    if isinstance(value, bool) or not isinstance(value, int) or not CRF_RANGE[0] <= value <= CRF_RANGE[1]:
        raise ExportError(
            f"crf must be an integer from {CRF_RANGE[0]} to {CRF_RANGE[1]} (lower: closer to the frames and a "
            f"larger file; default {CRF}), got {value!r}"
        )
    return value


@dataclass(frozen=True)
class Encoder:
    """The H.264 settings of an MP4: what ffmpeg is told (arguments) and what the MP4's metadata
    records (metadata); chunks join only where these are identical, the ffmpeg build included."""

    codec: str = "libx264"
    pixelformat: str = "yuv420p"
    crf: int = CRF  # x264's constant rate factor (CRF_RANGE)
    preset: str = "superfast"  # x264's speed against file size
    gop: int = GOP  # frames per GOP, closed: each starts with an IDR frame no later frame looks past

    def __post_init__(self):
        if not 1 <= self.gop <= GOP_MOST:
            raise ExportError(f"gop must be from 1 to {GOP_MOST} frames (x264's limit), got {self.gop}")
        check_crf(self.crf)

    def arguments(self) -> list[str]:
        """ffmpeg's output options: a keyframe every gop frames and at no scene cut, x264's open
        GOPs off, so that consecutive ranges join by stream copy (join.py)."""
        return [
            "-vcodec", self.codec, "-pix_fmt", self.pixelformat, "-crf", str(self.crf), "-preset", self.preset,
            "-g", str(self.gop), "-keyint_min", str(self.gop), "-sc_threshold", "0", "-x264-params", "open-gop=0",
        ]  # fmt: skip

    def metadata(self) -> dict:
        """The settings as an MP4's chunk metadata records them."""
        return {**asdict(self), "ffmpeg": ffmpeg_version()}


def ffmetadata(metadata: dict) -> str:
    """`metadata` as JSON in the comment tag of an ffmetadata file (ffmpeg's own format, its `=;#\\`
    and newlines escaped with a backslash). ffmpeg reads the tags from this file rather than from
    its command line, where one argument may hold at most 128 KiB (MAX_ARG_STRLEN) and a scene's
    description alone may be larger."""
    text = json.dumps(metadata, sort_keys=True)
    return ";FFMETADATA1\ncomment=" + re.sub(r"([=;#\\\n])", r"\\\1", text) + "\n"


@contextlib.contextmanager
def tag_file(metadata: dict | None):
    """ffmpeg's input options for the tags of `metadata` (an ffmetadata file, removed at the end,
    as input 1: its tags mapped onto the output's), or none for None."""
    if metadata is None:
        yield []
        return
    with tempfile.TemporaryDirectory(prefix="wgpu-lattice-tags-") as folder:
        file = Path(folder) / "tags.txt"
        file.write_text(ffmetadata(metadata), encoding="utf-8")
        yield ["-f", "ffmetadata", "-i", ffmpeg_path(file), "-map_metadata", "1"]


def retag(source: Path, path: Path, metadata: dict) -> None:
    """Copy the MP4 `source` into `path` with `metadata` in its comment tag (tag_file), its packets
    as they are: for a file whose metadata is known only once its frames are (the window's
    recording). A failure is an OSError carrying ffmpeg's last line."""
    with tag_file(metadata) as tags:
        proc = subprocess.run(
            [
                imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-nostdin", "-y", "-v", "error", "-i",
                ffmpeg_path(source), *tags, "-map", "0:v:0", "-c", "copy", "-f", "mp4", ffmpeg_path(path),
            ],
            capture_output=True, text=True, start_new_session=True,
        )  # fmt: skip
    if proc.returncode != 0:
        lines = proc.stderr.strip().splitlines()
        raise OSError(f"ffmpeg: {lines[-1] if lines else f'exit status {proc.returncode}'}")


def command(path: Path, size: tuple[int, int], fps: float, encoder: Encoder, tags: list[str] = ()) -> list[str]:
    """ffmpeg's arguments: raw RGB frames of `size` on its standard input, encoded with `encoder`
    into `path` as an MP4 whatever its name ends in (a stream's temporary file has no extension),
    with `tags` (tag_file's options)."""
    rate = str(Fraction(fps).limit_denominator())
    return [
        imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error",
        "-f", "rawvideo", "-vcodec", "rawvideo", "-s", f"{size[0]}x{size[1]}", "-pix_fmt", "rgb24", "-r", rate,
        "-i", "-", *tags, "-map", "0:v", "-an", *encoder.arguments(), "-f", "mp4", ffmpeg_path(path),
    ]  # fmt: skip


class Mp4Writer:
    """append_data((H, W, 3) uint8) frame by frame, then close(); ffmpeg starts with the first."""

    def __init__(self, path: str | Path, fps: float, encoder: Encoder | None = None, metadata: dict | None = None):
        self.path, self.fps, self.metadata = Path(path), fps, metadata
        self.encoder = encoder if encoder is not None else Encoder()
        self.size: tuple[int, int] | None = None
        self.process: subprocess.Popen | None = None
        self.log = tempfile.TemporaryFile()  # noqa: SIM115 - ffmpeg's stderr, closed by close()
        self.tags = contextlib.ExitStack()  # the tag file, removed by close()

    def append_data(self, rgb) -> None:
        frame = np.ascontiguousarray(rgb, dtype=np.uint8)
        size = (frame.shape[1], frame.shape[0])
        if self.process is None:
            self.size = size
            tags = self.tags.enter_context(tag_file(self.metadata))
            self.process = subprocess.Popen(
                command(self.path, size, self.fps, self.encoder, tags),
                stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL,
                stderr=self.log,
                start_new_session=True,
            )
        elif size != self.size:
            raise ValueError(f"frame of {size[0]}x{size[1]} in a video of {self.size[0]}x{self.size[1]}")
        try:
            self.process.stdin.write(frame.data)
        except BrokenPipeError:  # ffmpeg has stopped: say why
            self.process.wait()
            raise self._failure() from None

    def close(self, abort: bool = False) -> None:
        """Finish the file (or, with abort, stop ffmpeg at once: the file is to be thrown away)."""
        try:
            if self.process is None:
                return
            if abort:
                self.process.kill()
                self.process.wait()
                return
            with contextlib.suppress(BrokenPipeError):
                self.process.stdin.close()
            if self.process.wait() != 0:
                raise self._failure()
        finally:
            self.log.close()
            self.tags.close()

    def _failure(self) -> OSError:
        self.log.seek(0)
        text = self.log.read().decode("utf-8", "replace")
        # "[out#0/mp4 @ 0x55...] Error opening output file ...": the message without its origin
        lines = [re.sub(r"^\[[^]]*\]\s*", "", line).strip() for line in text.splitlines()]
        lines = [line for line in lines if line]
        full = next((line for line in lines if "no space left on device" in line.lower()), None)
        if full is not None:
            return OSError(errno.ENOSPC, f"ffmpeg: {full}")
        if self.process.returncode == -signal.SIGXFSZ:
            return OSError(errno.EFBIG, f"ffmpeg: {exit_text(self.process.returncode)}")
        first = lines[0] if lines else exit_text(self.process.returncode)
        return OSError(f"ffmpeg: {first}")
