"""Rendering across processes and machines on Dask, the client's side: a clip split into chunks,
one task each.

    result = render(scene, (640, 360), "flight.mp4", Clip(fps=60, frames=36000), workers=4)
    result = render(scene, (640, 360), "flight.mp4", frames=36000, fps=60, address="tcp://host:8786")

With `workers` a local Dask cluster of that many worker processes is started (and stopped after);
with `address` a running Dask scheduler is used. The client checks the workers, cuts the clip into
chunks (whole GOPs for an MP4) and submits a task per chunk; each runs on a worker (dask_worker.py:
the exporter through that process's one Renderer for the scene and size, kept between tasks, so no
pipeline is built per chunk). The chunk's files come back to the client as bytes, or, with
`shared_dir` (a folder the client and every worker can write, such as a network file system), the
worker writes them there and only their paths travel (dask_job.py: what travels). Once every chunk
is in, the client joins the MP4 chunks without re-encoding (join.py) or moves the numbered PNGs
into place. A task that fails is retried (`retries`); a chunk that fails for good ends the render
with a ClusterError naming it, and nothing is left of the output. A progress bar counts the frames
rendered across the cluster, from the workers' events as they render. The client looks for
SIGINT and SIGTERM (signals.py) while it waits for chunks: the first cancels the job's tasks (and
ends a local cluster's worker processes: dask_local.py), and nothing is left of the output.

Dask is the optional extra `cluster` (`pip install 'wgpu-lattice[cluster]'`).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import shutil
import socket
import struct
import tempfile
import threading
import time as clock
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import TYPE_CHECKING

from .. import signals
from .._version import __version__
from ..errors import ExportError
from ..plural import counted
from ..progress import bar as progress_bar
from ..scene.clip import Clip
from ..scene.limits import CRF, GOP
from ..scene.model import Scene, load
from . import atomic
from .dask_job import ChunkResult, ClusterError, Job, distributed, field_file_of, read_progress_event
from .dask_local import local_cluster
from .dask_worker import cpu_seconds, render_chunk
from .export import Target, as_clip, check_target, kept
from .formats import FORMATS
from .join import join
from .mp4 import check_crf

__all__ = [
    "ClusterError",
    "Result",
    "check_address",
    "check_shared_dir",
    "check_workers",
    "checked_workers",
    "connect",
    "cpu_seconds",
    "default_chunk",
    "render",
]
# cpu_seconds is how Result's render_cpu is measured on the workers: a caller timing one process
# measures it alike

if TYPE_CHECKING:
    from ..render.renderer import StepStats

CONNECT_TIMEOUT = 5.0  # seconds to reach a scheduler
WORKER_TIMEOUT = 30.0  # seconds to wait for a scheduler's first worker
RETRIES = 2  # tries of a failed task after the first
CHUNKS_PER_WORKER = 4  # default chunk size: about this many tasks per worker, for balance and retries
PROTOCOLS = ("tcp", "tls", "ws", "wss")  # what a Dask client connects to another machine with
HANDSHAKE_MOST = 1 << 20  # bytes: a scheduler's first message (its handshake) is far smaller
WORKERS_PER_CORE = 4  # local workers beyond this many per CPU core are refused
WAIT_S = 0.1  # how often the client looks for a finished chunk and a signal (signals.py) while it waits
MOST_CHUNKS = 100_000  # tasks one render submits (each a future on the client, a task on the scheduler)

Task = Callable[[Job, Clip], ChunkResult]  # what a worker runs for each chunk: worker.render_chunk


@dataclass
class Result:
    files: list[Path]
    frames: int
    workers: int
    chunks: int
    chunk: int  # frames per chunk (the last may be shorter)
    steps: StepStats | None  # of the last frame (None for accumulated pictures, or where none were counted)
    builds: dict[str, int]  # worker -> Renderers its process built for this render (1 at most)
    seconds: dict[str, float]  # total, connect (and cluster start), render and render_cpu (summed over
    # the tasks: wall and CPU time), collect (moving chunks to the client), join (or moving PNGs)


def default_chunk(frames: int, workers: int, gop: int | None) -> int:
    """About CHUNKS_PER_WORKER chunks per worker, rounded up to whole GOPs when there are GOPs."""
    size = max(1, math.ceil(frames / (max(1, workers) * CHUNKS_PER_WORKER)))
    return size if gop is None else max(gop, math.ceil(size / gop) * gop)


def check_shared_dir(path: str | Path) -> Path:
    """A folder this process can write in, or a ClusterError saying why not."""
    path = Path(path)
    if not path.exists():
        raise ClusterError(f"shared folder {path} does not exist")
    if not path.is_dir():
        raise ClusterError(f"shared folder {path} is not a folder")
    try:
        probe = Path(tempfile.mkdtemp(prefix=".wgpu-lattice-probe-", dir=path))
        probe.rmdir()
    except OSError as err:
        raise ClusterError(f"shared folder {path} is not writable (making a folder: {err.strerror or err})") from None
    return path


def _check_chunking(target: Target, chunk: int | None, gop: int) -> None:
    """A ClusterError where the output or the chunk size cannot be rendered in chunks."""
    fmt, clip = target.format, target.clip
    if not fmt.chunkable:
        chunkable = ", ".join(f.suffix for f in FORMATS if f.chunkable)
        raise ClusterError(f"a {fmt.name} cannot be rendered in chunks: render one of {chunkable} (images numbered)")
    if chunk is not None and chunk < 1:
        raise ClusterError(f"chunk must be at least 1 frame, got {chunk}")
    if chunk is not None and fmt.joins and chunk % gop:
        raise ClusterError(
            f"chunks of {counted(chunk, 'frame')} are not whole GOPs of {counted(gop, 'frame')}: "
            "make the chunk a multiple of the GOP"
        )
    if chunk is not None and clip.parts(chunk) > MOST_CHUNKS:
        least = -(-clip.frames // MOST_CHUNKS)
        raise ClusterError(
            f"{clip.frames} frames in chunks of {chunk} are {clip.parts(chunk)} tasks, more than {MOST_CHUNKS}: "
            f"make the chunk at least {least} frames"
        )


class Workers(int):
    """A local cluster's size that check_workers has passed (the command line's --workers), with
    its warning or None; render() does not check it again."""

    warning: str | None = None


def checked_workers(workers: int) -> Workers:
    """`workers` as Workers, once check_workers passes it (a ClusterError where it does not)."""
    checked = Workers(workers)
    checked.warning = check_workers(workers)
    return checked


def check_workers(workers: int) -> str | None:
    """A ClusterError where a local cluster of `workers` processes is far more than this machine's
    CPU cores (WORKERS_PER_CORE a core) could run; a warning to show where it is more than one a
    core (the workers then share the cores); else None."""
    cores = os.cpu_count() or 1
    if workers > WORKERS_PER_CORE * cores:
        raise ClusterError(
            f"{workers} workers is far more than this machine's {cores} CPU cores (at most {WORKERS_PER_CORE * cores})"
        )
    if workers > cores:
        return f"{workers} workers is more than this machine's {cores} CPU cores: the workers will share them"
    return None


def check_address(address: str) -> str:
    """`address` if a Dask client can connect to it across machines (PROTOCOLS, or HOST:PORT for
    tcp://), else a ClusterError naming its protocol."""
    protocol = address.split("://", 1)[0] if "://" in address else "tcp"
    if protocol not in PROTOCOLS:
        raise ClusterError(
            f"protocol {protocol}:// is not one a Dask client connects to a scheduler with: "
            f"use {', '.join(p + '://' for p in PROTOCOLS)}"
        )
    return address


def _host_port(address: str) -> tuple[str, int]:
    where = address.split("://", 1)[-1]
    match = re.fullmatch(r"\[?(.*?)\]?:([0-9]+)", where)
    if match is None:
        raise ClusterError(f"cannot read HOST:PORT in {address!r}")
    if not 1 <= int(match[2]) <= 65535:  # the socket layer would take it modulo 65536
        raise ClusterError(f"the port must be from 1 to 65535, got {match[2]} in {address!r}")
    return match[1], int(match[2])


def _probe(address: str, timeout: float) -> None:
    """A ClusterError unless something listens at `address` within `timeout` seconds and, over
    plain tcp://, sends what a Dask scheduler sends first: its handshake, a message's 8-byte
    length and that many bytes. (An HTTP server, the dashboard's port included, sends nothing
    until asked; Dask's own client would wait for it without end.)"""
    deadline = clock.monotonic() + timeout
    host, port = _host_port(address)
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except OSError as err:
        reason = "timed out" if isinstance(err, TimeoutError) else err.strerror or type(err).__name__
        raise ClusterError(f"cannot reach a Dask scheduler at {address} within {timeout:g} s ({reason})") from None
    not_dask = f"{address} is not a Dask scheduler"
    with sock:
        if not address.startswith("tcp://") and "://" in address:
            return  # tls and websockets: the client itself speaks first
        try:
            length = struct.unpack("<Q", _read(sock, 8, deadline))[0]
            if not 0 < length <= HANDSHAKE_MOST:
                raise ClusterError(f"{not_dask}: what it sent first is not a Dask message")
            _read(sock, length, deadline)
        except TimeoutError:
            raise ClusterError(f"{not_dask}: it sent no Dask handshake within {timeout:g} s") from None
        except ConnectionError:
            raise ClusterError(f"{not_dask}: it closed the connection without a Dask handshake") from None


def _read(sock: socket.socket, n: int, deadline: float) -> bytes:
    """n bytes from `sock` by `deadline` (TimeoutError), or ConnectionError if it closes first."""
    data = b""
    while len(data) < n:
        sock.settimeout(max(deadline - clock.monotonic(), 1e-3))
        part = sock.recv(n - len(data))
        if not part:
            raise ConnectionError
        data += part
    return data


def connect(workers: int | None = None, address: str | None = None):
    """A Dask client: of a local cluster of `workers` processes (one thread each; refused far
    above the CPU cores, check_workers), or of the scheduler at `address` (its protocol checked,
    and what answers there, within CONNECT_TIMEOUT)."""
    if address is not None:
        check_address(address)
    elif workers is not None:
        check_workers(workers)
    return _connect(workers, address)


@contextlib.contextmanager
def _connect(workers: int | None, address: str | None):
    """connect() for options render() has checked."""
    dask = distributed()
    if address is not None:
        _probe(address, CONNECT_TIMEOUT)
        try:
            client = dask.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError) as err:
            raise ClusterError(
                f"cannot reach a Dask scheduler at {address} within {CONNECT_TIMEOUT:g} s "
                f"({(str(err).strip().splitlines() or [type(err).__name__])[0]})"
            ) from None
        with client:
            yield client
        return
    if workers is None or workers < 1:
        raise ClusterError(f"workers must be at least 1, got {workers}")
    with local_cluster(dask, workers) as client:
        yield client


def _check_workers(client) -> int:
    """The number of workers, once there is one; and the same wgpu-lattice on each."""
    try:
        client.wait_for_workers(1, timeout=WORKER_TIMEOUT)
    except TimeoutError:
        raise ClusterError(
            f"the Dask scheduler at {client.scheduler.address} has no workers after {WORKER_TIMEOUT:g} s "
            f"(start some with: dask worker {client.scheduler.address})"
        ) from None
    for worker, found in client.run(version, "wgpu-lattice", on_error="return").items():
        if isinstance(found, PackageNotFoundError):
            raise ClusterError(f"worker {worker} does not have wgpu-lattice installed")
        if isinstance(found, BaseException):
            raise ClusterError(f"worker {worker} cannot report its wgpu-lattice version: {found}")
        if found != __version__:
            raise ClusterError(
                f"worker {worker} has wgpu-lattice {found}, this client {__version__}: "
                "every worker needs the same version"
            )
    return len(client.nthreads())


class _Progress:
    """The client's progress bar: frames rendered across the cluster, from the workers' progress
    events (which run on the client's event-loop thread) and each chunk's result."""

    def __init__(self, client, topic: str, total: int, workers: int, progress: bool | None):
        self.client, self.topic = client, topic
        self.bar = progress_bar(total, f"rendering on {counted(workers, 'worker')}", "frame", progress)
        self.done: dict[int, int] = {}  # chunk's first frame -> frames rendered so far
        self.finished: set[int] = set()  # chunks whose result is in: later events are stale
        self.lock = threading.Lock()

    def __enter__(self) -> _Progress:
        self.client.subscribe_topic(self.topic, self._on_event)
        return self

    def __exit__(self, *exc) -> None:
        self.client.unsubscribe_topic(self.topic)
        self.bar.close()

    def _on_event(self, event) -> None:
        first, done = read_progress_event(event[1])
        self._show(first, done, final=False)

    def finished_chunk(self, chunk: Clip) -> None:
        self._show(chunk.first, chunk.frames, final=True)

    def _show(self, first: int, done: int, final: bool) -> None:
        with self.lock:
            if first in self.finished:  # a late event of a finished chunk, or of a failed try
                return
            if final:
                self.finished.add(first)
            self.done[first] = done
            self.bar.n = sum(self.done.values())
            self.bar.refresh()


@contextlib.contextmanager
def _folders(path: Path, job: Job):
    """The staging folder beside the output (chunk bytes land there; the temporary folder for an
    output streamed to a device or FIFO, whose folder may take no files) and this render's folder
    in the shared folder, if any; both removed at the end, whatever happened."""
    beside = None if atomic.target(path).stream else path.parent
    staging = Path(tempfile.mkdtemp(prefix=".wgpu-lattice-chunks-", dir=beside))  # any output name fits
    try:
        if job.shared is not None:
            Path(job.shared).mkdir()
        yield staging
    finally:
        shutil.rmtree(staging, ignore_errors=True)
        if job.shared is not None:
            shutil.rmtree(job.shared, ignore_errors=True)


def _failure(future, index: int, count: int, chunk: Clip, retries: int) -> str:
    """One line for a chunk's task that ended without a result."""
    what = f"chunk {index} of {count} ({chunk.span()})"
    error = future.exception() if future.status == "error" else None
    if error is None:
        return f"{what} was {future.status} by the scheduler"
    text = str(error).strip().splitlines()
    reason = f"{type(error).__name__}: {text[0]}" if text else type(error).__name__
    # a KilledWorker is Dask giving up on workers that died with the task, not on failed tries
    tries = "" if type(error).__name__ == "KilledWorker" else f" after {retries + 1} tries"
    return f"{what} failed{tries}: {reason}"


def _receive(result: ChunkResult, index: int, staging: Path) -> list[Path]:
    """A chunk's files on this machine: its bytes written to `staging`, or its paths in the shared
    folder, which must be visible here."""
    if result.data is not None:
        files = []
        for name, data in result.data:
            files.append(staging / name)
            files[-1].write_bytes(data)
        return files
    files = [Path(p) for p in result.paths]
    for f in files:
        if not f.is_file():
            raise ClusterError(
                f"chunk {index} ({result.chunk.span()}) was written to {f} on {result.worker}, "
                "which this client cannot see: the shared folder must be shared by every worker"
            )
    return files


def _gather(client, job: Job, chunks: list[Clip], task: Task, retries: int, staging: Path, bar: _Progress):
    """Run `task` for each chunk and take in each result as it comes; returns the results and
    their files in the chunks' order, and the seconds spent taking them in. A chunk that fails for
    good raises a ClusterError naming it, and the other tasks are cancelled."""
    futures = {
        client.submit(task, job, chunk, key=job.key(chunk), retries=retries, pure=False): (index, chunk)
        for index, chunk in enumerate(chunks, 1)
    }
    received: dict[int, tuple[ChunkResult, list[Path]]] = {}
    collect = 0.0
    try:
        for future in _as_completed(client, futures):
            index, chunk = futures[future]
            if future.status != "finished":
                signals.check()  # a Ctrl-C reaches a local cluster's workers too: that is the interrupt
                raise ClusterError(_failure(future, index, len(chunks), chunk, retries))
            t0 = clock.perf_counter()
            result = future.result()
            future.release()
            received[chunk.first] = (result, _receive(result, index, staging))
            collect += clock.perf_counter() - t0
            bar.finished_chunk(chunk)
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    return [received[chunk.first] for chunk in chunks], collect


def _as_completed(client, futures):
    """The futures as they finish, looking for a signal (signals.check) every WAIT_S while none
    has: the first SIGINT or SIGTERM ends the wait at once, not when the job is done."""
    waiting = distributed().as_completed(futures, loop=client.loop)
    while not waiting.is_empty():
        signals.check()
        if waiting.has_ready():
            yield from waiting.next_batch(block=False)
        else:
            clock.sleep(WAIT_S)
    signals.check()


def _assemble(files: list[Path], path: Path, joins: bool) -> list[Path]:
    """The output from the chunks' files in order: the chunks joined (an MP4's: Format.joins), or
    a series' files moved into place by the outputs' policy (atomic.py). Every name of a series is
    checked before any file is moved, so a name that cannot be written (a folder made there
    meanwhile) leaves every earlier file as it was; a failure while they are moved (a full disk)
    keeps the files moved so far, each whole, as a series rendered in one process does, and the
    message says which."""
    if joins:
        return [join(files, path)]
    dests = [path.parent / f.name for f in files]
    for dest in dests:
        atomic.check_writable(dest)
    placed: list[Path] = []
    try:
        for f, dest in zip(files, dests, strict=True):
            with atomic.replacing(dest) as tmp:
                shutil.copyfile(f, tmp)  # into the temporary the policy made (its mode kept)
            placed.append(dest)
    except ExportError as err:  # replacing() says an OSError as one
        raise ExportError(f"{err}; {kept(placed)}") from None
    return placed


def _run(
    client, job: Job, path: Path, clip: Clip, chunk: int | None, retries: int, progress: bool | None, task: Task,
    begin: float,
) -> Result:  # fmt: skip
    """The render on a connected client (see render)."""
    workers = _check_workers(client)
    seconds = {"connect": clock.perf_counter() - begin}
    chunk = chunk or default_chunk(clip.frames, workers, job.gop if job.format.joins else None)
    chunks = clip.split(chunk)
    with _Progress(client, job.topic, clip.frames, workers, progress) as bar, _folders(path, job) as staging:
        received, seconds["collect"] = _gather(client, job, chunks, task, retries, staging, bar)
        t0 = clock.perf_counter()
        files = _assemble([f for _, paths in received for f in paths], path, job.format.joins)
        seconds["join"] = clock.perf_counter() - t0
    results = [result for result, _ in received]
    builds: dict[str, int] = {}
    for r in results:
        builds[r.worker] = builds.get(r.worker, 0) + r.built
    seconds["render"] = sum(r.seconds for r in results)
    seconds["render_cpu"] = sum(r.cpu_seconds for r in results)
    seconds["total"] = clock.perf_counter() - begin
    return Result(files, clip.frames, workers, len(chunks), chunk, results[-1].steps, builds, seconds)


def render(
    scene: Scene | str,
    size: tuple[int, int],
    out: str | Path | Target,
    clip: Clip | None = None,
    *,
    workers: int | None = None,
    address: str | None = None,
    client=None,
    time: float | None = None,
    first: int | None = None,
    frames: int | None = None,
    fps: float | None = None,
    gop: int = GOP,
    crf: int = CRF,
    chunk: int | None = None,
    shared_dir: str | Path | None = None,
    retries: int = RETRIES,
    progress: bool | None = None,
    task: Task = render_chunk,
    stats: bool = True,
) -> Result:
    """Render `clip` (or the Clip of time, first, frames and fps) to `out` (a file name, or a
    Target checked already, which brings its clip) on a Dask cluster: a local one of `workers`
    processes, the scheduler at `address`, or a connected `client`. Each
    chunk's task runs `task(job, chunk)` on a worker: render_chunk, or a function that wraps it
    (to log, or to time, each chunk). See the module docstring; the output is what export()
    would write, an MP4 up to H.264's frame-by-frame differences between separately encoded
    chunks. Without `stats`, the workers count no march statistics (Renderer(stats=False)) and
    Result.steps is None."""
    begin = clock.perf_counter()
    if address is not None:
        check_address(address)
    if workers is not None and not isinstance(workers, Workers):
        check_workers(workers)
    scene = load(scene)
    if isinstance(out, Target):
        target = out  # checked, with its clip
    else:
        target = check_target(out, as_clip(clip, time=time, first=first, frames=frames, fps=fps), size)
    path, clip = target.path, target.clip
    _check_chunking(target, chunk, gop)
    shared = check_shared_dir(shared_dir) if shared_dir is not None else None
    topic = f"wgpu-lattice-{uuid.uuid4().hex[:12]}"
    field = field_file_of(scene)  # read here, checked: the workers have no copy of the client's files
    job = Job(scene, tuple(size), path.name, gop, topic, shared and str(shared / topic), check_crf(crf), field, stats)
    existed = path.exists()
    try:
        try:
            with _connect(workers, address) if client is None else contextlib.nullcontext(client) as client:
                return _run(client, job, path, clip, chunk, retries, progress, task, begin)
        except Exception:
            signals.check()  # a failure after a signal is the signal's (a Ctrl-C reaches workers and ffmpeg)
            raise
    except signals.Interrupted as err:
        err.outcome = "cancelled the chunks on Dask, nothing written" + (
            f"; the earlier {path.name} is kept" if existed else ""
        )
        raise
