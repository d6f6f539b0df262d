"""Captures from the window: the view on screen as a PNG and a scene file (S), and a recording to
MP4 (L): of the loop range where one is set (playback.py), from its in point to its out point
and then stopped, else from the time now until L again.

Captures is the window's part that makes them; the functions and Recording below write the files.
They go into the working folder, named for the scene and the scene time of their (first) frame,
e.g. ``lattice-T12.345.png``, with -2, -3, ... where that name is taken. S writes the frame at a
size of its own (`shot_size`, `run --shot-size`; by default the window's, where the frame on screen
is the one saved), rendered by a Renderer of that size from the same scene, quality, time and pose
in turns with the window's frames (shot.py: the window keeps drawing and answering keys, and the
overlay says "saving 640x360 (n/64)"; shots still saving when it closes are finished then), and
beside it the scene file of that view (writer.to_toml: ``lattice-T12.345.toml``), so
``render --scene lattice-T12.345.toml --size WxH -o x.png`` renders the same frame; the PNG's text
chunks hold the scene, the exact time and that scene file too. A recording is written through
the exporter's H.264 writer (export.mp4_writer) at its own fixed frame rate and carries the
metadata a rendered MP4 does (export.chunk_metadata: the scene with the view of its first frame,
size, clip, encoder). All are written by the outputs' one policy (output/atomic.py): whole or not
at all.

A write that fails (a full disk) ends the recording with one line and leaves nothing; a window
that dies without finishing (the GPU library aborts when the X server goes away) leaves its
temporary files, which the next window in that folder removes (clean_stale).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import re
from pathlib import Path

import imageio_ffmpeg
import numpy as np

from .. import signals
from ..errors import LatticeError
from ..output import atomic
from ..output.export import ExportError, check_writable, chunk_metadata, mp4_writer
from ..output.mp4 import ffmpeg_path, retag
from ..output.png import png_bytes, view_info
from ..plural import counted
from ..scene.camera import Pose
from ..scene.clip import Clip, range_frames
from .shot import TURN_S, Shot

RECORD_FPS = 30.0  # a recording's frame rate unless the window is given another
# A capture's temporary files (atomic.temporary_name, and a recording's .untagged.mp4 beside its own)
TEMPORARY = re.compile(r"\..*\.(\d+)-[0-9a-f]{8}\.part\.(png|toml|mp4)(\.untagged\.mp4)?")


def alive(pid: int) -> bool:
    """Whether a process `pid` runs (one of another user's too)."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, OverflowError):
        return False
    except PermissionError:  # another user's
        return True
    return True


def clean_stale(folder: str | Path | None = None) -> list[str]:
    """Remove the temporary files of captures in `folder` (default: the working folder) that a
    window which died meanwhile left (an abort of the GPU library when the X server went away,
    a SIGKILL): those named for a process that no longer runs. Returns their names."""
    folder = Path.cwd() if folder is None else Path(folder)
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        found = TEMPORARY.fullmatch(entry.name)
        if found is None or alive(int(found.group(1))) or not entry.is_file(follow_symlinks=False):
            continue
        with contextlib.suppress(OSError):
            os.unlink(entry.path)
            removed.append(entry.name)
    return removed


def capture_path(
    scene_name: str, time: float, suffix: str, folder: str | Path | None = None, also: tuple[str, ...] = ()
) -> Path:
    """A new file name in `folder` (default: the working folder) for a capture at scene time `time`,
    whose stem is free with the suffixes `also` too (the PNG's scene file beside it)."""
    folder = Path.cwd() if folder is None else Path(folder)
    stem = f"{scene_name}-T{time:.3f}"
    path, k = folder / f"{stem}{suffix}", 2
    while any(path.with_suffix(s).exists() for s in (suffix, *also)):
        path, k = folder / f"{stem}-{k}{suffix}", k + 1
    for s in also:
        check_writable(path.with_suffix(s))
    return check_writable(path)


def view_scene(scene, time: float, pose: Pose):
    """`scene` holding the view at scene time `time` from `pose` (what its scene file says)."""
    return dataclasses.replace(scene, time=float(time), pose=pose.as_dict())


def render_shot(scene, time: float, pose: Pose, size: tuple[int, int]) -> np.ndarray:
    """The frame of `scene` at `time` from `pose`, rendered by a Renderer of `size`: the frame
    `render --size WxH` gives of the view's scene file."""
    from ..render.renderer import Renderer

    renderer = Renderer(scene, size, stats=False)
    return renderer.read(renderer.picture(time, pose))


def save_view(
    scene, time: float, pose: Pose, size: tuple[int, int] | None = None, image: np.ndarray | None = None, folder=None
) -> tuple[Path, Path, np.ndarray]:
    """S's files: the frame of `scene` at `time` from `pose` as a PNG of `size` (rendered here;
    `image`, a frame already rendered at that size by a Renderer of `scene`, is saved as it is)
    and the view's scene file beside it. Returns the PNG's path, the scene file's and the image."""
    if image is None or (size is not None and (image.shape[1], image.shape[0]) != tuple(size)):
        image = render_shot(scene, time, pose, size)
    path = capture_path(scene.name, time, ".png", folder, also=(".toml",))
    view = path.with_suffix(".toml")
    info = {**view_info(scene, time, pose), "view": view.name}  # the text a rendered PNG holds, and the file's name
    save_png(image, path, info)
    with atomic.replacing(view) as tmp:
        tmp.write_text(info["scene.toml"], encoding="utf-8")
    return path, view, image


def save_png(image: np.ndarray, path: Path, info: dict[str, str]) -> Path:
    """Write an (H, W, 4) uint8 frame as a PNG with `info` as its text chunks (output/png.py)."""
    with atomic.replacing(path) as tmp:
        tmp.write_bytes(png_bytes(image, info))
    return path


class Recording:
    """Frames appended to an MP4 at `fps`, each with its scene time. H.264 in yuv420p needs an
    even size: an odd width or height loses its last column or row. Every frame has `size`. The
    finished file carries a rendered MP4's metadata (export.chunk_metadata), the scene and view
    those of its first frame (add's `scene` and `pose`): the frames a render of that scene file
    gives where the view was left alone while recording (no turn, step or speed change)."""

    def __init__(self, path: Path, fps: float, size: tuple[int, int]):
        self.path, self.fps, self.size = path, fps, (int(size[0]), int(size[1]))
        self.frames = 0
        self.wanted: int | None = None  # the frames of the loop range it records (then it stops)
        self.times: tuple[float, float] | None = None  # the first frame's and the last one's
        self.scene = None  # with the first frame's view, once it is added
        self._placing = contextlib.ExitStack()  # puts the finished file in place (atomic.replacing)
        self.tmp = self._placing.enter_context(atomic.replacing(path))
        self.untagged = self.tmp.with_name(self.tmp.name + ".untagged.mp4")  # before close adds the metadata
        self._placing.callback(self.untagged.unlink, missing_ok=True)
        try:
            self.writer = mp4_writer(self.untagged, fps)
        except OSError as err:
            self._placing.__exit__(type(err), err, err.__traceback__)
            raise ExportError(f"cannot write {path}: {err}") from None

    def _discard(self, err: Exception) -> None:
        """Leave nothing at the path: the temporary is removed, whatever stood there stays."""
        with contextlib.suppress(type(err)):
            self._placing.__exit__(type(err), err, None)

    def abandon(self, err: BaseException) -> ExportError:
        """A write that failed with `err` (a full disk, ffmpeg gone): the encoder stopped, the
        temporary files removed; returns the line that says so (atomic.write_error)."""
        with contextlib.suppress(OSError):
            self.writer.close(abort=True)
        failed = atomic.write_error(self.path, err)
        self._discard(failed)
        return failed

    def fits(self, size: tuple[int, int]) -> bool:
        return (int(size[0]), int(size[1])) == self.size

    def add(self, image: np.ndarray, time: float, scene=None, pose: Pose | None = None) -> None:
        height, width = image.shape[:2]
        if (width, height) != self.size:
            raise ValueError(f"frame of {width}x{height} in a {self.size[0]}x{self.size[1]} recording")
        if self.frames == 0 and scene is not None:
            self.scene = view_scene(scene, time, pose or Pose())
        try:
            self.writer.append_data(np.ascontiguousarray(image[: height - height % 2, : width - width % 2, :3]))
        except OSError as err:
            raise self.abandon(err) from None
        self.frames += 1
        self.times = (time if self.times is None else self.times[0], time)

    def close(self) -> str:
        """Finish the file; returns a line for the user saying what was written. A file that
        cannot be finished (a full disk) is an ExportError, with nothing left behind."""
        try:
            self.writer.close()
        except OSError as err:
            raise self.abandon(err) from None
        if self.frames == 0:
            self._discard(ExportError("no frame"))
            return f"recording ended with no frame: {self.path.name} not written"
        width, height = self.size[0] - self.size[0] % 2, self.size[1] - self.size[1] % 2
        try:
            if self.scene is not None:
                clip = Clip(self.times[0], self.fps, 0, self.frames)
                retag(self.untagged, self.tmp, chunk_metadata(self.scene, (width, height), clip, self.writer.encoder))
            else:
                self.untagged.replace(self.tmp)
            found = imageio_ffmpeg.count_frames_and_secs(ffmpeg_path(self.tmp))[0]  # never a URL
        except (RuntimeError, OSError, ValueError):
            found = None
        if found != self.frames:
            self._discard(ExportError("frames missing"))
            raise ExportError(f"writing {self.path} failed: {found} of {self.frames} frames are in it")
        self._placing.close()
        return (
            f"recorded {self.path}: {counted(self.frames, 'frame')} at {self.fps:g} fps, "
            f"T = {self.times[0]!r} .. {self.times[1]!r} s, {width}x{height}"
        )


class Captures:
    """What S and L start in the window: the next frame drawn saved as a PNG (`save_next`), and
    a Recording of the frames drawn while playing, during which `playback` (playback.Playback)
    runs on a fixed step of 1/`fps`. `report(line, error=False)` says what was written, or why not."""

    def __init__(self, playback, fps: float, report, shot_size: tuple[int, int] | None = None):
        self.playback, self.fps, self.report = playback, fps, report
        self.shot_size = shot_size  # S's PNG size; None: the window's
        self.save_next = False
        self.recording: Recording | None = None
        self.shots: list[Shot] = []  # S at shot_size, rendered in turns with the window's frames (shot.py)
        self.turn_s = TURN_S
        stale = clean_stale()
        if stale:
            self.report(
                f"removed {counted(len(stale), 'temporary file')} a window that did not finish left here: {stale[0]}"
            )

    def wanted(self) -> bool:
        """Whether the frame about to be drawn is captured (read back and given to take)."""
        return self.save_next or self._recording_now()

    def _recording_now(self) -> bool:
        return self.recording is not None and not self.playback.paused

    def take(self, image: np.ndarray, time: float, scene, pose: Pose | None = None) -> None:
        """The frame drawn at scene time `time` of `scene` from `pose` (default: the playback's
        now): saved where S asked for it, added to the recording where one runs, the playback then
        on to the next frame's time."""
        pose = self.playback.pose() if pose is None else pose
        if self.save_next:
            self.save_next = False
            self.save(image, time, scene, pose)
        if self._recording_now():
            try:
                self.recording.add(image, time, scene, pose)
            except LatticeError as err:  # nothing of it left: the recording ends here
                self.recording = None
                self.playback.fixed_step(None)
                self.report(f"recording stopped: {err}", error=True)
                return
            self.playback.advance()
            if self.recording.frames == self.recording.wanted:
                self.stop("the loop range's frames")

    def save(self, image: np.ndarray, time: float, scene, pose: Pose) -> None:
        """S's files: of the frame drawn, or at another shot size a Shot rendered in turns."""
        if self.shot_size is not None and (image.shape[1], image.shape[0]) != tuple(self.shot_size):
            self.shots.append(Shot(scene, time, pose, self.shot_size))
            return
        self.write(image, time, scene, pose)

    def turn(self) -> bool:
        """After a window's frame: a turn of the first shot waiting (shot.py), its files written
        once it is rendered; returns whether a shot still waits (the window draws again for it)."""
        if not self.shots:
            return False
        shot = self.shots[0]
        try:
            image = shot.turn(self.turn_s)
        except LatticeError as err:
            self.shots.pop(0)
            self.report(f"{shot.status()} failed: {err}", error=True)
            return bool(self.shots)
        if image is not None:
            self.shots.pop(0)
            self.write(image, shot.time, shot.scene, shot.pose)
        return bool(self.shots)

    def status(self) -> list[str]:
        """The overlay's line for the shots saving: 'saving 640x360 (12/64)', '(+1 waiting)'."""
        if not self.shots:
            return []
        more = f" (+{len(self.shots) - 1} waiting)" if len(self.shots) > 1 else ""
        return [self.shots[0].status() + more]

    def finish(self) -> None:
        """The window has closed: a recording ended, the shots waiting rendered and written (an
        interrupt leaves them unwritten, and says so)."""
        self.stop()
        try:
            while self.shots:
                signals.check()
                self.turn()
        except signals.Interrupted:
            self.report(f"{self.status()[0]}: not written, interrupted", error=True)
            self.shots.clear()

    def write(self, image: np.ndarray, time: float, scene, pose: Pose) -> None:
        try:
            path, view, image = save_view(scene, time, pose, self.shot_size, image)
        except LatticeError as err:
            self.report(str(err), error=True)
            return
        self.report(
            f"saved {path}: {scene.name} at T = {time!r} s, {image.shape[1]}x{image.shape[0]}; its view in {view.name}"
        )

    def toggle_recording(self, scene_name: str, size: tuple[int, int]) -> None:
        """Start recording frames of `size`, named for the scene and the time now; or stop."""
        if self.recording is not None:
            self.stop()
            return
        self.playback.fixed_step(self.fps)  # the first frame is at the time now, or at the loop's in
        loop = self.playback.loop
        if loop is not None:
            self.playback.set_time(loop[0])
        try:
            path = capture_path(scene_name, self.playback.time, ".mp4")
            self.recording = Recording(path, self.fps, size)
        except LatticeError as err:
            self.playback.fixed_step(None)
            self.report(str(err), error=True)
            return
        if loop is None:
            self.report(f"recording {path} at {self.fps:g} fps (L stops)")
            return
        self.recording.wanted = range_frames(*loop, self.fps)
        self.report(
            f"recording {path}: the loop range T = {loop[0]:.3f} .. {loop[1]:.3f} s, "
            f"{self.recording.wanted} frames at {self.fps:g} fps (L stops sooner)"
        )

    def fit(self, size: tuple[int, int]) -> None:
        """The window is `size` now: a recording of another size stops (a video keeps one size)."""
        if self.recording is not None and not self.recording.fits(size):
            self.stop("stopped: the window was resized, and a video keeps one size")

    def stop(self, why: str = "") -> None:
        """End the recording, if one runs, and say what it wrote (and `why` it ended)."""
        if self.recording is None:
            return
        recording, self.recording = self.recording, None
        self.playback.fixed_step(None)
        try:
            self.report(recording.close() + (f" ({why})" if why else ""))
        except LatticeError as err:
            self.report(str(err), error=True)
