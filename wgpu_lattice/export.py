"""Headless export: frames of a Renderer to PNG, MP4 (H.264, yuv420p) or GIF.

Frame k is rendered at time + k / fps, so an export is reproducible. The GPU renders frame k+1
while frame k is read back (Renderer.frames), and encoding runs on a thread of its own.
"""

from __future__ import annotations

import queue
import threading
from pathlib import Path

import imageio.v2 as imageio_v2
import imageio.v3 as iio

from .progress import Progress
from .renderer import Renderer

FORMATS = (".png", ".mp4", ".gif")


class ExportError(ValueError):
    """An output the exporter cannot write; the message is meant for the user."""


def check_output(out: str | Path, frames: int) -> Path:
    path = Path(out)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ExportError(f"cannot write {path.name!r}: the output must end in {', '.join(FORMATS)}")
    if frames < 1:
        raise ExportError(f"--frames must be at least 1, got {frames}")
    if suffix == ".png" and frames > 1:
        try:
            str(path) % 0
        except TypeError:
            raise ExportError(f"{frames} frames need a numbered name such as frame_%04d.png, "
                              f"got {path.name!r}") from None
    parent = path.parent
    if not parent.exists():
        raise ExportError(f"folder {parent} does not exist")
    return path


class _Writer:
    """Receives frames in order and writes them to one file or a numbered series."""

    def __init__(self, path: Path, fps: float, frames: int):
        self.path, self.fps, self.frames = path, fps, frames
        suffix = path.suffix.lower()
        self.video = None
        self.gif = None
        if suffix == ".mp4":
            self.video = imageio_v2.get_writer(
                str(path), format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
                macro_block_size=2, quality=8, ffmpeg_log_level="error")
        elif suffix == ".gif":
            self.gif = iio.imopen(str(path), "w", plugin="pillow")
        self.index = 0

    def write(self, image) -> None:
        rgb = image[:, :, :3]
        if self.video is not None:
            self.video.append_data(rgb)
        elif self.gif is not None:
            self.gif.write(rgb, duration=1000.0 / self.fps, loop=0, is_batch=False)
        else:
            name = str(self.path) % self.index if self.frames > 1 else str(self.path)
            iio.imwrite(name, image)
        self.index += 1

    def close(self) -> None:
        if self.video is not None:
            self.video.close()
        if self.gif is not None:
            self.gif.close()


def export(renderer: Renderer, out: str | Path, *, time: float = 0.0, frames: int = 1,
           fps: float = 30.0, progress: bool | None = None) -> list[Path]:
    """Render `frames` frames from `time` at `fps` and write them to `out`; returns the files."""
    path = check_output(out, frames)
    writer = _Writer(path, fps, frames)
    bar = Progress(frames, enabled=progress if frames > 1 else False)
    pending: queue.Queue = queue.Queue(maxsize=4)
    failure: list[BaseException] = []

    def encode() -> None:
        try:
            while (image := pending.get()) is not None:
                writer.write(image)
        except BaseException as err:  # reported on the main thread
            failure.append(err)
            while pending.get() is not None:
                pass
        finally:
            writer.close()

    thread = threading.Thread(target=encode, name="encoder", daemon=True)
    thread.start()
    try:
        for image in renderer.frames(time + k / fps for k in range(frames)):
            if failure:
                break
            pending.put(image)
            bar.step()
    finally:
        pending.put(None)
        thread.join()
        bar.close()
    if failure:
        raise ExportError(f"writing {path.name} failed: {failure[0]}")
    if path.suffix.lower() == ".png" and frames > 1:
        return [Path(str(path) % k) for k in range(frames)]
    return [path]
