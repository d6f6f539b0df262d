"""What travels between the client (dask_client.py) and the workers (dask_worker.py) of a render on
Dask: the Job sent with every task (with the scene's field file, if it has one: FieldFile), the
ChunkResult each task returns, and the progress events a task logs as it renders; and what both
sides use: Dask itself (an optional extra) and the ClusterError either raises."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import LatticeError, MissingExtra
from ..render import field_file
from ..scene import field_text, fields
from ..scene.clip import Clip
from ..scene.limits import CRF
from ..scene.model import Scene
from .formats import Format, format_of

if TYPE_CHECKING:
    from ..render.renderer import StepStats


class ClusterError(LatticeError, RuntimeError):
    """A distributed render that cannot start or cannot finish; the message says which part."""


def distributed():
    """The `distributed` package, or a MissingExtra naming the extra that brings it."""
    try:
        import distributed
    except ImportError:
        raise MissingExtra("rendering on Dask needs the cluster extra: pip install 'wgpu-lattice[cluster]'") from None
    return distributed


@dataclass(frozen=True)
class FieldFile:
    """A scene's field file as it travels with a job: the worker has no copy of the client's
    files, so it writes this text to its own cache (scene/field_text.py) and checks its sha256."""

    text: str
    sha256: str  # of the text's UTF-8 bytes, as the client read it
    shown: str  # what errors call it: the client's path, as field_file.shown gives it there


def field_file_of(scene: Scene) -> FieldFile | None:
    """The field file of `scene`, read and checked (a ShaderError naming it where it is wrong),
    or None for a built-in field."""
    if scene.geometry["kind"] != fields.FILE:
        return None
    name = field_file.field_of(scene)
    text = field_file.source(name)
    return FieldFile(text, field_text.sha256(text), field_file.shown(name))


@dataclass(frozen=True)
class Job:
    """What every task of one render needs besides its chunk's Clip."""

    scene: Scene
    size: tuple[int, int]
    name: str  # the output's file name ("flight.mp4", "frame_%04d.png")
    gop: int
    topic: str  # the progress events' topic, unique to this render
    shared: str | None  # this render's folder in the shared folder, or None: bytes come back
    crf: int = CRF  # an MP4's x264 CRF (mp4.Encoder)
    field: FieldFile | None = None  # the scene's field file (field_file_of), which the worker writes
    stats: bool = True  # the workers count the march statistics (Renderer(stats=...)): ChunkResult.steps

    @property
    def format(self) -> Format:
        return format_of(self.name)

    def chunk_name(self, chunk: Clip) -> str:
        """The name a chunk's files are written under: a chunk's own where the chunks join (an
        MP4's), else the output's name (a series' pattern)."""
        return f"chunk-{chunk.first:09d}{self.format.suffix}" if self.format.joins else self.name

    def key(self, chunk: Clip) -> str:
        """The chunk's task key on the scheduler (it names the render, and so the project)."""
        return f"{self.topic}-{chunk.first:09d}"


@dataclass(frozen=True)
class ChunkResult:
    """One chunk, rendered: its files (as bytes, or as paths in the shared folder) and its figures."""

    chunk: Clip
    worker: str  # host:pid of the worker process
    built: bool  # whether this task built the process's Renderer
    steps: StepStats | None  # of the chunk's last frame (None where none were counted, or accumulated)
    seconds: float  # the task's wall-clock time
    cpu_seconds: float  # the worker process's CPU time during the task, the encoder's included
    data: tuple[tuple[str, bytes], ...] | None = None  # (file name, contents), without a shared folder
    paths: tuple[str, ...] | None = None  # the files in the shared folder


def progress_event(chunk: Clip, done: int) -> dict:
    """A task's progress event: `done` frames of the chunk rendered."""
    return {"first": chunk.first, "done": done}


def read_progress_event(message: dict) -> tuple[int, int]:
    """(the chunk's first frame, frames rendered) of a progress event."""
    return message["first"], message["done"]
