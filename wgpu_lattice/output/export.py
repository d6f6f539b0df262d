"""Headless export: frames of a Renderer to the files of an output format (formats.py: PNG,
16-bit PNG, EXR, MP4 (H.264, yuv420p) or GIF).

An export renders a Clip (scene/clip.py): frame k at time + k / fps, so an export is reproducible,
and frames first .. first + frames - 1 are the same frames as that part of a whole export.
The GPU renders frames k+1 and k+2 while frame k is read back (Renderer.frames, a readback ring of
three), and encoding runs on a thread of its own (but for a single still, written on the caller's
thread).

Every MP4 is encoded with the same H.264 settings (mp4.Encoder) and closed GOPs of a fixed
length, and carries its scene, clip and settings as JSON in its `comment` tag (chunk_metadata), so
that the MP4s of consecutive ranges join without re-encoding (join.py).

Every file is written whole or not at all (atomic.py): a single PNG, an MP4 or a GIF goes to a
temporary file, put in place once complete by atomic.py's policy for what stands at the target
(renamed onto a file or a link's target, streamed to a FIFO or device); each PNG of a series is
written the same way, so an interrupted or failed series keeps its finished frames and no cut
one. SIGINT and SIGTERM are acted on between frames (signals.py).
"""

from __future__ import annotations

import dataclasses
import functools
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from .. import signals
from ..errors import ExportError
from ..plural import counted
from ..scene.clip import Clip
from ..scene.limits import CRF, GOP
from . import atomic
from .atomic import check_writable
from .formats import SUFFIXES, Format, format_of, widest

if TYPE_CHECKING:  # annotations only: join and the cli load no wgpu through this module
    from ..render.renderer import Renderer
    from .mp4 import Encoder, Mp4Writer

# PIL, numpy (the writers: formats.py) and tqdm load where they are used, not with this
# module: the cli checks its target through it before it says what it renders

CHUNK_FORMAT = "wgpu-lattice-chunk/1"  # the "format" of chunk_metadata


@dataclass(frozen=True)
class Target:
    """A checked output (check_target): its path, its format and its clip; export and the Dask
    client take it as it is, without checking it again."""

    path: Path
    format: Format
    clip: Clip

    @property
    def kind(self) -> str:
        """ "still", "series" or "video" (Format.kind)."""
        return self.format.kind(self.path)

    @property
    def series(self) -> bool:
        return self.kind == "series"


def numbered(path: Path, k: int) -> Path:
    return path.with_name(path.name % k)


def as_clip(
    clip: Clip | None = None,
    *,
    time: float | None = None,
    fps: float | None = None,
    first: int | None = None,
    frames: int | None = None,
) -> Clip:
    """`clip`, or the Clip of the numbers given (Clip's defaults for the rest); an ExportError
    where a number is out of range."""
    given = {k: v for k, v in {"time": time, "fps": fps, "first": first, "frames": frames}.items() if v is not None}
    if clip is not None:
        if given:
            raise TypeError(f"give a clip or {', '.join(given)}, not both")
        return clip
    try:
        return Clip(**given)
    except ValueError as err:
        raise ExportError(str(err)) from None


def _format(path: Path, stream: bool, fmt: Format | None) -> Format:
    """The format written to `path`: the one its name ends in, or `fmt` where it ends in none (a
    device or FIFO, such as /dev/stdout, may take any); an ExportError where neither says."""
    named = format_of(path)
    if named is not None and path.name.lower() == named.suffix:
        raise ExportError(f"{path.name!r} is only an extension: give a name before it, such as out{path.name}")
    if named is not None and fmt is not None and named is not fmt:
        raise ExportError(f"{path.name!r} ends in {named.suffix}, not the {fmt.suffix} of the {fmt.name} asked for")
    if named is None and fmt is None:
        how = (
            "; for a device, a FIFO or /dev/stdout, name its format (render --format)"
            if stream or "." not in path.name
            else ""
        )
        raise ExportError(f"cannot write {path.name!r}: the output must end in {', '.join(SUFFIXES)}{how}")
    return named or fmt


def check_target(
    out: str | Path | Target, clip: Clip, size: tuple[int, int] | None = None, fmt: Format | None = None
) -> Target:
    """The output for `clip` (at `size`, where known) as a Target, or an ExportError saying why it
    cannot be written (a MissingExtra where its writer's library is not installed). Its format is
    the one its name ends in, or `fmt` for a name that ends in none (a device, /dev/stdout). A
    Target given is taken as checked."""
    if isinstance(out, Target):
        return out
    checked = atomic.target(out)
    path = checked.path
    fmt = _format(path, checked.stream, fmt)
    target = Target(path, fmt, clip)
    if not fmt.video and clip.frames > 1 and not target.series:
        example = f"frame_%04d{fmt.suffix}"
        how = " (one %d, with a width such as %04d, and any other % written %%)" if "%" in path.name else ""
        raise ExportError(f"{clip.frames} frames need a numbered name such as {example}{how}, got {path.name!r}")
    if target.series and widest(path) > atomic.NAME_MAX:
        raise ExportError(f"{path.name!r} pads its numbers to {widest(path)} characters, more than a name may have")
    if target.series:  # the names the pattern makes, the longest (the most digits) among them
        for k in (clip.first, clip.last):
            check_writable(numbered(path, k))
    if fmt.even_size and size is not None and (size[0] % 2 or size[1] % 2):
        raise ExportError(f"{fmt.name} ({fmt.what}) needs an even width and height, got {size[0]}x{size[1]}")
    if fmt.requires is not None:
        fmt.requires()
    return target


def chunk_metadata(scene, size, clip: Clip, encoder: Encoder) -> dict:
    """What an MP4 holds, as join.py checks it: scene, size, clip (frame k at time + k / fps) and
    encoder settings."""
    from .._version import __version__

    return {
        "format": CHUNK_FORMAT,
        "wgpu_lattice": __version__,
        "scene": dataclasses.asdict(scene),
        "size": list(size),
        **clip.as_dict(),
        "encoder": encoder.metadata(),
    }


def mp4_writer(path: Path, fps: float, gop: int = GOP, metadata: dict | None = None, crf: int = CRF) -> Mp4Writer:
    """The project's H.264 writer (mp4.py: the Encoder settings with closed GOPs of `gop` frames, at
    `crf`), `metadata` in its comment tag; for the exporter, the window's recorder and the overlap
    benchmark's plain loop."""
    from .mp4 import Encoder, Mp4Writer

    return Mp4Writer(path, fps, Encoder(gop=gop, crf=crf), metadata)


class _Writer:
    """Receives frames in order and writes them to `target`'s files: a numbered series, each
    written whole (atomic.replacing), or one file (a still or a video), written to `into` (the
    temporary file that becomes the target's path). The format's writer does the writing."""

    def __init__(
        self, target: Target, into: Path | None = None, encoder: Encoder | None = None, metadata: dict | None = None,
        info: Callable[[int], dict] | None = None,
    ):  # fmt: skip
        self.format, self.target, self.first = target.format, target.path, target.clip.first
        self.info = info  # an image's text of frame k of the clip (png.view_info)
        self.path = into if into is not None else target.path
        self.series = target.series
        self.video = self.format.writer(self.path, target.clip, encoder, metadata) if self.format.video else None
        self.index = 0  # frames written

    def write(self, image) -> None:
        if self.video is not None:
            self.video.write(image[:, :, :3])
        elif self.series:
            with atomic.replacing(numbered(self.target, self.first + self.index)) as tmp:
                self.format.writer(tmp, image, self.info and self.info(self.index))
        else:
            self.format.writer(self.path, image, self.info and self.info(self.index))
        self.index += 1

    def close(self, abort: bool = False) -> None:
        """Finish the file; with abort (an interrupt: the file is thrown away) stop at once."""
        if self.video is not None:
            self.video.close(abort=abort)

    def files(self) -> list[Path]:
        if self.series:
            return [numbered(self.target, self.first + k) for k in range(self.index)]
        return [self.target]

    def check(self) -> None:
        """Raise if a single file's frames are not all in it, before it replaces the target (a
        series' frames are each written whole); the MP4's frames are counted back."""
        if not self.path.is_file() or self.path.stat().st_size == 0:
            raise ExportError(f"writing {self.target} failed: the encoder wrote nothing")
        if self.video is not None and self.video.count is not None:
            try:
                count = self.video.count(self.path)
            except (RuntimeError, OSError):
                # a Ctrl-C reaches the counting ffmpeg too (it shares this process group): that
                # is the interrupt, not a file that does not read back
                signals.check()
                count = None
            if count != self.index:
                found = "it does not read back" if count is None else f"{count} of {self.index} frames are in it"
                raise ExportError(f"writing {self.target} failed: {found}")


def kept(files: list[Path]) -> str:
    """What a series left behind, for the user: 'kept 12 frames f_0000.png .. f_0011.png'."""
    if not files:
        return "kept no frames"
    if len(files) == 1:
        return f"kept 1 frame, {files[0].name}"
    return f"kept {counted(len(files), 'frame')}, {files[0].name} .. {files[-1].name}"


class _EncoderThread:
    """Hands frames to a writer on a thread of its own: put() queues a frame, finish() closes the
    writer once the queued frames are written. After a failure (kept in `failure`, to be raised
    on the caller's thread) or stop() the frames still queued are dropped."""

    def __init__(self, writer: _Writer):
        self.writer = writer
        self.pending: queue.Queue = queue.Queue(maxsize=4)
        self.failure: list[BaseException] = []
        self.stopped = threading.Event()  # interrupted or failed: the queued frames are dropped
        self.thread = threading.Thread(target=self._encode, name="encoder", daemon=True)
        self.thread.start()

    def _encode(self) -> None:
        # Take every frame until the end marker; after a failure or a stop drop them, and close
        # the writer whatever happened.
        try:
            while (image := self.pending.get()) is not None:
                if not self.failure and not self.stopped.is_set():
                    try:
                        self.writer.write(image)
                    except BaseException as err:
                        self.failure.append(err)
        finally:
            try:
                self.writer.close(abort=self.stopped.is_set() and not self.writer.series)
            except BaseException as err:
                self.failure.append(err)

    def put(self, image) -> None:
        self.pending.put(image)

    def stop(self) -> None:
        self.stopped.set()

    def finish(self) -> None:
        self.pending.put(None)
        self.thread.join()


class _InPlace:
    """_EncoderThread's calls for a single still, on the caller's thread: no thread for one frame."""

    def __init__(self, writer: _Writer):
        self.writer = writer
        self.failure: list[BaseException] = []
        self.stopped = threading.Event()

    def stop(self) -> None:
        self.stopped.set()

    def put(self, image) -> None:
        try:
            self.writer.write(image)
        except BaseException as err:
            self.failure.append(err)

    def finish(self) -> None:
        try:
            self.writer.close(abort=self.stopped.is_set() and not self.writer.series)
        except BaseException as err:
            self.failure.append(err)


def _pump(
    renderer: Renderer,
    times: list[float],
    writer: _Writer,
    progress: bool | None = None,
    on_frame: Callable[[int], None] | None = None,
) -> None:
    """Render at `times` and hand the frames to `writer` on an encoder thread, calling on_frame(k)
    once k frames are handed over; raise the first failure (on this thread) or an interrupt
    (signals.check, between frames). The bar counts frames, or the samples of pictures that
    accumulate N (render --accumulate: one picture is N samples)."""
    from ..progress import bar as progress_bar  # tqdm, once frames are to be counted

    samples = getattr(getattr(renderer, "scene", None), "accumulate", None) or 1
    if samples > 1:
        bar = progress_bar(len(times) * samples, "rendering", "sample", progress)
        frames = renderer.frames(times, on_sample=bar.update)
    else:
        bar = progress_bar(len(times), "rendering", "frame", progress)
        frames = renderer.frames(times)
    encoder = _EncoderThread(writer) if len(times) > 1 else _InPlace(writer)
    try:
        signals.check()
        for k, image in enumerate(frames, 1):
            signals.check()
            if encoder.failure:
                break
            encoder.put(image)
            if samples == 1:
                bar.update()
            if on_frame is not None:
                on_frame(k)
    except BaseException:
        encoder.stop()
        raise
    finally:
        encoder.finish()
        bar.close()
    signals.check()  # an interrupt that stopped the encoder (its pipe) is an interrupt, not a failure
    if encoder.failure:
        raise atomic.write_error(writer.target, encoder.failure[0])


def _frame_info(scene, times, k: int) -> dict:
    """The text of an image of frame k: its scene, time and the scene file of its view."""
    from .png import view_info

    return view_info(scene, times[k])


def _export_series(target: Target, pump: Callable[[_Writer], None], info=None) -> list[Path]:
    """A numbered series: each frame's file whole; the files written so far are kept on failure or
    interrupt, and the message says which."""
    writer = _Writer(target, info=info)
    try:
        pump(writer)
    except signals.Interrupted as err:
        err.outcome = kept(writer.files())
        raise
    except ExportError as err:
        raise ExportError(f"{err}; {kept(writer.files())}") from None
    return writer.files()


def _export_file(
    target: Target, pump: Callable[[_Writer], None], encoder: Encoder | None, metadata: dict | None, info=None
) -> list[Path]:
    """One file (a still or a video), written to a temporary file that replaces the target's path
    once complete; the earlier file there is kept on failure or interrupt."""
    path, clip = target.path, target.clip
    existed, stream = path.is_file(), atomic.target(path).stream
    writer = None
    try:
        with atomic.replacing(path) as tmp:
            try:
                writer = _Writer(target, into=tmp, encoder=encoder, metadata=metadata, info=info)
            except OSError as err:
                raise atomic.write_error(path, err) from None
            pump(writer)
            writer.check()
    except signals.Interrupted as err:
        done = writer.index if writer is not None else 0
        if stream:  # the frames were in a private temporary file, never at the target
            err.outcome = f"nothing written to {path}" + (f" ({done} of {clip.frames} frames rendered)" if done else "")
        else:
            err.outcome = (
                f"removed the unfinished {path.name} ({done} of {clip.frames} frames)" if done else "nothing written"
            )
        if existed:
            err.outcome += f"; the earlier {path.name} is kept"
        raise
    return [path]


def export(
    renderer: Renderer,
    out: str | Path | Target,
    clip: Clip | None = None,
    *,
    time: float | None = None,
    frames: int | None = None,
    fps: float | None = None,
    first: int | None = None,
    gop: int = GOP,
    crf: int = CRF,
    progress: bool | None = None,
    on_frame: Callable[[int], None] | None = None,
    described=None,
) -> list[Path]:
    """Render `clip` (or the Clip of time, frames, fps and first: frames first .. first + frames
    - 1, frame k at time + k / fps) and write it to `out` (a file name of a format in formats.py,
    or a Target checked already, which brings its clip; a numbered name counts from the clip's
    first frame; an MP4 has closed GOPs of `gop` frames, x264's CRF `crf`, and the clip in its
    metadata); the Renderer's pixels must be those the format needs (Format.pixels). Returns the
    files. `progress` shows a bar (progress.py); on_frame(k) is called once k frames
    are rendered and handed to the encoder. `described`: the scene the images' text names (default
    the Renderer's; a Dask worker gives the client's, whose field file is where the client has it).

    On failure (ExportError) or interrupt (signals.Interrupted, whose `outcome` then says what
    was kept) a single file's target is left as it was before, and a series keeps the frames it
    finished."""
    if isinstance(out, Target):
        target = out  # checked, with its clip
    else:
        target = check_target(out, as_clip(clip, time=time, frames=frames, fps=fps, first=first), renderer.size)
    fmt, clip = target.format, target.clip
    pixels = getattr(renderer, "pixels", "display")  # a stand-in that makes frames makes display ones
    if pixels != fmt.pixels:
        raise ExportError(
            f"{target.path.name} ({fmt.name}: {fmt.what}) needs a Renderer of pixels={fmt.pixels!r}, this one's are "
            f"{pixels!r}"
        )
    encoder = None
    if fmt.joins:
        from .mp4 import Encoder

        encoder = Encoder(gop=gop, crf=crf)
    signals.check()  # before a temporary file exists
    pump = functools.partial(_pump, renderer, clip.times(), progress=progress, on_frame=on_frame)
    scene = described or getattr(renderer, "scene", None)  # a stand-in that makes frames has none
    info = functools.partial(_frame_info, scene, clip.times()) if scene is not None and not fmt.video else None
    if target.series:
        return _export_series(target, pump, info)
    metadata = chunk_metadata(renderer.scene, renderer.size, clip, encoder) if fmt.joins else None
    return _export_file(target, pump, encoder, metadata, info)
