"""What travels between the client (dask_client.py) and the workers (dask_worker.py) of a render on
Dask: the Job sent with every task, the ChunkResult each task returns, and the progress events a
task logs as it renders; and what both sides use: Dask itself (an optional extra) and the
ClusterError either raises."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..errors import LatticeError, MissingExtra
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
class Job:
    """What every task of one render needs besides its chunk's Clip."""

    scene: Scene
    size: tuple[int, int]
    name: str  # the output's file name ("flight.mp4", "frame_%04d.png")
    gop: int
    topic: str  # the progress events' topic, unique to this render
    shared: str | None  # this render's folder in the shared folder, or None: bytes come back
    crf: int = CRF  # an MP4's x264 CRF (mp4.Encoder)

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
    steps: StepStats  # of the chunk's last frame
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
