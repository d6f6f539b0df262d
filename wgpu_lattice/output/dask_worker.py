"""What a Dask worker runs for each chunk of a render on Dask (dask_client.py): render_chunk, through
the process's one Renderer for the scene and size (kept between tasks), reporting progress events
to the client. A scene's field file comes as text with the job: the worker checks its sha256 and
writes it to its own cache (scene/field_text.py), and its scene names that copy."""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import shutil
import socket
import tempfile
import threading
import time as clock
from collections.abc import Callable
from pathlib import Path

from ..render.renderer import Renderer
from ..scene import field_text
from ..scene.clip import Clip
from ..scene.model import Scene
from .dask_job import ChunkResult, ClusterError, Job, distributed, progress_event
from .export import export

REPORT_EVERY = 0.25  # seconds between a task's progress events

_renderers: dict[tuple, Renderer] = {}  # this process's Renderer, by scene, size, pixels and stats
_lock = threading.Lock()  # one task at a time uses the Renderer (a worker may run several threads)


def worker_renderer(
    scene: Scene, size: tuple[int, int], pixels: str = "display", stats: bool = True
) -> tuple[Renderer, bool]:
    """This process's Renderer for the scene, size, pixels (plan.PIXELS) and statistics counted or
    not, built on first use and kept (another scene, size, pixels or stats replaces it, so GPU
    memory stays bounded), and whether this call built it."""
    key = (json.dumps(dataclasses.asdict(scene), sort_keys=True), tuple(size), pixels, stats)
    built = key not in _renderers
    if built:
        _renderers.clear()
        _renderers[key] = Renderer(scene, size, pixels=pixels, stats=stats)
    return _renderers[key], built


def worker_scene(job: Job) -> Scene:
    """The job's scene as this worker renders it: with its field file, if it has one, written to
    this worker's cache from the text that came with the job, once the text's sha256 is the one
    the client sent (a ClusterError where it is not)."""
    if job.field is None:
        return job.scene
    found = field_text.sha256(job.field.text)
    if found != job.field.sha256:
        raise ClusterError(
            f"the field file {job.field.shown} reached {where()} changed: its text's sha256 is {found[:16]}..., "
            f"the client's {job.field.sha256[:16]}..."
        )
    try:
        path = field_text.store(job.field.text, shown=job.field.shown)
    except OSError as err:
        raise ClusterError(f"cannot write the field file {job.field.shown} on {where()}: {err}") from None
    return dataclasses.replace(job.scene, geometry={**job.scene.geometry, "wgsl": str(path)})


def cpu_seconds() -> float:
    """CPU time of this process and of its finished children (ffmpeg), user and system."""
    me, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + children.ru_utime + children.ru_stime


def where() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def _reporter(topic: str, chunk: Clip) -> Callable[[int], None] | None:
    """on_frame(k) for the exporter: a progress event for the client after the k-th frame, at
    most every REPORT_EVERY s and at the last; None outside a Dask task."""
    try:
        worker = distributed().get_worker()
    except ValueError:  # not in a Dask task
        return None
    last = [0.0]

    def report(k: int) -> None:
        now = clock.monotonic()
        if k == chunk.frames or now - last[0] >= REPORT_EVERY:
            last[0] = now
            worker.log_event(topic, progress_event(chunk, k))

    return report


def _try_folder(job: Job, chunk: Clip) -> Path:
    """A new folder for this try's files: in the shared folder, or a temporary one."""
    if job.shared is not None and not Path(job.shared).is_dir():
        raise ClusterError(f"the shared folder {job.shared} is not there on {where()}: is it shared?")
    folder = Path(tempfile.mkdtemp(prefix=f"try-{chunk.first:09d}-", dir=job.shared))
    os.chmod(folder, 0o755)  # the client, perhaps another user, reads it
    return folder


def render_chunk(job: Job, chunk: Clip) -> ChunkResult:
    """Render one chunk of a job on this worker. Its files come back as (name, bytes), or, with a
    shared folder, as paths there, written by this try alone."""
    start, cpu = clock.perf_counter(), cpu_seconds()
    folder = _try_folder(job, chunk)
    try:
        with _lock:
            renderer, built = worker_renderer(worker_scene(job), job.size, job.format.pixels, job.stats)
            on_frame = _reporter(job.topic, chunk)
            files = export(
                renderer,
                folder / job.chunk_name(chunk),
                chunk,
                gop=job.gop,
                crf=job.crf,
                progress=False,
                on_frame=on_frame,
                described=job.scene,  # its field file named where the client has it, as one process would
            )
            counted = job.stats and renderer.scene.accumulate is None  # an accumulated picture keeps none
            steps = renderer.stats() if counted else None
        if job.shared is not None:
            found = {"paths": tuple(str(f) for f in files)}
        else:
            found = {"data": tuple((f.name, f.read_bytes()) for f in files)}
    finally:
        if job.shared is None:
            shutil.rmtree(folder, ignore_errors=True)
    return ChunkResult(
        chunk=chunk,
        worker=where(),
        built=built,
        steps=steps,
        seconds=clock.perf_counter() - start,
        cpu_seconds=cpu_seconds() - cpu,
        **found,
    )
