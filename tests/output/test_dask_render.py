"""Rendering on Dask: a local cluster (--workers), a real `dask scheduler` with `dask worker`
processes on 127.0.0.1 (--cluster), retries, a worker killed mid-run, and the user's mistakes.
Each output is held against the same frames rendered in one process. The scheduler and its
workers are started once for the module and serve every test that needs no cluster of its own."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import imageio.v3 as iio
import pytest

from tests.video import same_frames
from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.errors import ExportError
from wgpu_lattice.output import dask_client, dask_worker
from wgpu_lattice.output.export import export
from wgpu_lattice.scene.clip import Clip

pytestmark = pytest.mark.cluster

distributed = pytest.importorskip("distributed")

SIZE = (64, 36)
TIME, FPS, GOP = 0.5, 30.0, 4
DASK = [sys.executable, "-m", "dask"]  # the `dask` command of this environment


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """24 frames rendered in this process: an MP4 (GOPs of 4) and the PNGs."""
    tmp = tmp_path_factory.mktemp("reference")
    renderer = Renderer("lattice", SIZE)
    export(renderer, tmp / "whole.mp4", time=TIME, frames=24, fps=FPS, gop=GOP, progress=False)
    pngs = export(renderer, tmp / "f_%03d.png", time=TIME, frames=24, fps=FPS, progress=False)
    return {"mp4": iio.imread(tmp / "whole.mp4"), "png": {p.name: p.read_bytes() for p in pngs}}


def render_args(out, *more):
    return ["render", "--size", "64x36", "--time", str(TIME), "--fps", str(FPS), "--gop", str(GOP), "-q",
            "-o", str(out), *more]  # fmt: skip


# --- a local cluster of worker processes (--workers) --------------------------------------


def test_workers_render_the_one_process_file(reference, tmp_path, capsys):
    out = tmp_path / "w.mp4"
    args = [a for a in render_args(out, "--frames", "24", "--chunk", "4", "--workers", "2") if a != "-q"]
    assert main([*args, "--stats"]) == 0  # the statistics say how the chunks went
    stdout = capsys.readouterr().out
    same_frames(iio.imread(out), reference["mp4"])
    # 6 chunks over 2 processes, but one Renderer per process: no pipeline built per chunk
    assert "on 2 Dask workers: 6 chunks of up to 4 frames" in stdout
    built = int(stdout.split(" Renderers built")[0].rsplit(" ", 1)[1])
    assert 1 <= built <= 2, stdout


# --- a real scheduler and workers (--cluster) -------------------------------------------


def connected(address, tries: int = 3):
    """A Client of the scheduler at `address`. distributed's own connect sometimes fails its
    `assert len(msg) == 1` when the scheduler is busy with a worker joining at that moment (seen
    once in CI's run, in test_a_worker_killed_mid_run_is_survived): a race in the library, not in
    the program, so the connect is tried again."""
    for attempt in range(tries):
        try:
            return distributed.Client(address, timeout=30)
        except AssertionError:
            if attempt == tries - 1:
                raise
            time.sleep(0.5)


def start_worker(scheduler_file, *more):
    return subprocess.Popen(
        [*DASK, "worker", "--scheduler-file", scheduler_file, "--host", "127.0.0.1", "--nthreads", "1",
         "--no-nanny", "--no-dashboard", *more],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """`dask scheduler` and two `dask worker` processes on 127.0.0.1; yields (address, file)."""
    tmp = tmp_path_factory.mktemp("dask")
    scheduler_file = str(tmp / "scheduler.json")
    command = [*DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
               "--dashboard-address", "127.0.0.1:0", "--scheduler-file", scheduler_file]  # fmt: skip
    procs = [subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(scheduler_file) or not Path(scheduler_file).read_text():
            assert time.monotonic() < deadline and procs[0].poll() is None, "dask scheduler did not start"
            time.sleep(0.1)
        procs += [start_worker(scheduler_file) for _ in range(2)]
        address = json.loads(Path(scheduler_file).read_text())["address"]
        with connected(address) as client:
            client.wait_for_workers(2, timeout=60)
        yield address, scheduler_file
    finally:
        for p in reversed(procs):  # the workers first, while the scheduler can still see them go
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)


def test_a_scheduler_and_workers_render_the_one_process_file(scheduler, reference, tmp_path):
    """Chunks written to a shared folder (only their paths travel), joined by the client."""
    address, _ = scheduler
    out, shared = tmp_path / "c.mp4", tmp_path / "shared"
    shared.mkdir()
    args = render_args(out, "--frames", "24", "--chunk", "8", "--cluster", address, "--shared-dir", str(shared))
    assert main(args) == 0
    same_frames(iio.imread(out), reference["mp4"])
    assert list(shared.iterdir()) == []  # the render's folder there is gone


@pytest.mark.parametrize("shared", [False, True], ids=["bytes", "shared-dir"])
def test_pngs_split_the_same_way(scheduler, reference, tmp_path, shared):
    """Each worker writes its frames' numbered files: the same bytes as in one process."""
    address, _ = scheduler
    out = tmp_path / "out"
    out.mkdir()
    args = render_args(out / "f_%03d.png", "--frames", "10", "--first", "7", "--chunk", "3", "--cluster", address)
    if shared:
        (tmp_path / "shared").mkdir()
        args += ["--shared-dir", str(tmp_path / "shared")]
    assert main(args) == 0
    written = {p.name: p.read_bytes() for p in out.iterdir()}
    assert written == {f"f_{k:03d}.png": reference["png"][f"f_{k:03d}.png"] for k in range(7, 17)}
    assert not shared or list((tmp_path / "shared").iterdir()) == []


@pytest.fixture(scope="module")
def client(scheduler):
    """A Dask client of the scheduler, for the tests that call dask_client.render themselves."""
    with connected(scheduler[0]) as client:
        yield client


def flaky(fail_tries, log: Path):
    """A task that runs render_chunk but fails the first `fail_tries` tries of the chunk starting
    at frame 4. Dask runs a copy of it on a worker process: each try of that chunk is a line in
    `log`, which the test reads back."""

    def task(job, chunk):
        if chunk.first == 4:
            with open(log, "a") as f:
                f.write("try\n")
            if len(log.read_text().splitlines()) <= fail_tries:
                raise RuntimeError("device lost")
        return dask_worker.render_chunk(job, chunk)

    return task


def tries(log: Path) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


def test_a_failed_task_is_retried(client, reference, tmp_path, capsys):
    log, folder = tmp_path / "tries.log", tmp_path / "out"
    folder.mkdir()
    result = dask_client.render(
        "lattice", SIZE, folder / "out.mp4", Clip(TIME, FPS, 0, 12), client=client, gop=GOP, chunk=4,
        progress=True, task=flaky(1, log),
    )  # fmt: skip
    assert tries(log) == 2 and result.chunks == 3
    same_frames(iio.imread(folder / "out.mp4"), reference["mp4"][:12])
    assert "12/12" in capsys.readouterr().err  # the progress bar counted every frame
    assert sorted(p.name for p in folder.iterdir()) == ["out.mp4"]  # no chunks left behind


def test_an_exr_series_splits_the_same_way(client, tmp_path):
    """Any image format's series is chunked (formats.py: chunkable): the EXRs the chunks wrote,
    moved into place, hold what one process writes; the workers build a Renderer of linear pixels."""
    import OpenEXR

    clip = Clip(TIME, FPS, 2, 4)
    here = export(Renderer("lattice", SIZE, pixels="linear"), tmp_path / "here_%02d.exr", clip, progress=False)
    result = dask_client.render("lattice", SIZE, tmp_path / "f_%02d.exr", clip, client=client, chunk=2)
    assert result.chunks == 2 and [f.name for f in result.files] == [f"f_{k:02d}.exr" for k in range(2, 6)]
    for a, b in zip(here, result.files, strict=True):
        pixels = [OpenEXR.File(str(f)).channels()["RGB"].pixels for f in (a, b)]
        assert pixels[0].max() > 1.0 and (pixels[0] == pixels[1]).all()


def test_a_chunk_that_fails_for_good_names_itself_and_leaves_nothing(client, tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    for k, out in enumerate((folder / "out.mp4", folder / "f_%03d.png")):
        log = tmp_path / f"tries-{k}.log"
        with pytest.raises(dask_client.ClusterError) as error:
            dask_client.render("lattice", SIZE, out, client=client, frames=12, gop=GOP, chunk=4, retries=2,
                           task=flaky(99, log))  # fmt: skip
        assert str(error.value) == "chunk 2 of 3 (frames 4..7) failed after 3 tries: RuntimeError: device lost"
        assert tries(log) == 3
        assert list(folder.iterdir()) == []  # no output, no PNGs of the chunks that worked


def test_a_worker_killed_mid_run_is_survived(scheduler, reference, tmp_path):
    """A third worker joins; once it holds a chunk it is killed (SIGKILL): the chunk runs again
    on the others and the file is complete."""
    address, scheduler_file = scheduler
    doomed = start_worker(scheduler_file)
    out, render = tmp_path / "k.mp4", None
    try:
        with connected(address) as client:
            client.wait_for_workers(3, timeout=60)
            doomed_address = next(a for a, pid in client.run(os.getpid).items() if pid == doomed.pid)
            render = subprocess.Popen(
                [sys.executable, "-m", "wgpu_lattice", *render_args(out, "--frames", "24", "--chunk", "4",
                                                                    "--cluster", address)],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            )  # fmt: skip
            deadline = time.monotonic() + 120
            while not (held := [k for k in client.processing([doomed_address])[doomed_address] if "wgpu" in str(k)]):
                assert render.poll() is None, "the render ended before the worker held a chunk"
                assert time.monotonic() < deadline, "the third worker was never given a chunk"
                time.sleep(0.005)
            os.kill(doomed.pid, signal.SIGKILL)
            stdout, stderr = render.communicate(timeout=120)
            # the scheduler's record of that chunk: sent to the killed worker, then to another
            story = [row[3] for row in client.story(held[0]) if row[0] == "scheduler"]
        assert render.returncode == 0, stderr
        assert story.count("processing") >= 2 and story[-2:] == ["memory", "forgotten"], story
        assert doomed.wait(timeout=10) == -signal.SIGKILL
        same_frames(iio.imread(out), reference["mp4"])
    finally:
        for p in (render, doomed):
            if p is not None and p.poll() is None:
                p.kill()
            if p is not None:
                p.wait(timeout=10)


# --- the user's mistakes: one line, exit status 2 ---------------------------------------

UNREACHABLE = "tcp://127.0.0.1:9"  # the discard port: nothing listens there
ERRORS = {
    "workers-zero": (["--workers", "0"], "argument --workers: must be at least 1, got 0", True),
    "first-negative": (["--workers", "1", "--first", "-3"], "argument --first: must be at least 0", True),
    "cluster-not-an-address": (["--cluster", "somewhere"], "must look like tcp://HOST:PORT", True),
    "workers-and-cluster": (["--workers", "1", "--cluster", UNREACHABLE], "not allowed with", True),
    "cluster-unreachable": (["--cluster", UNREACHABLE], f"cannot reach a Dask scheduler at {UNREACHABLE}", False),
    "shared-dir-missing": (["--workers", "1", "--shared-dir", "{tmp}/no"], "shared folder {tmp}/no does not", False),
    "shared-dir-unwritable": (["--workers", "1", "--shared-dir", "/proc"], "folder /proc is not writable", False),
    "shared-dir-alone": (["--shared-dir", "{tmp}"], "shared_dir is for a render on Dask: give workers or", False),
    "chunk-not-whole-gops": (["--workers", "1", "--chunk", "6"], "chunks of 6 frames are not whole GOPs of 4", False),
    "gif": (["--workers", "1", "-o", "{tmp}/x.gif"], "a GIF cannot be rendered in chunks", False),
}  # fmt: skip


@pytest.mark.parametrize("args, message, by_argparse", ERRORS.values(), ids=ERRORS.keys())
def test_mistakes_are_one_line_and_exit_2(tmp_path, capsys, monkeypatch, args, message, by_argparse):
    monkeypatch.setattr(dask_client, "CONNECT_TIMEOUT", 0.25)
    argv = render_args(tmp_path / "x.mp4", "--frames", "8") + [a.format(tmp=tmp_path) for a in args]
    if by_argparse:
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        code = exit_.value.code
    else:
        code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    assert message.format(tmp=tmp_path) in err and "Traceback" not in err
    if not by_argparse:
        assert err.count("\n") == 1 and err.startswith("wgpu-lattice: error: "), err
    assert list(tmp_path.iterdir()) == []


def test_without_dask_the_line_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed raises ImportError
    assert main(render_args(tmp_path / "x.mp4", "--frames", "8", "--workers", "2")) == 2
    assert "pip install 'wgpu-lattice[cluster]'" in capsys.readouterr().err


# --- SIGINT and SIGTERM ---------------------------------------------------------------------


def interrupt_after_the_first_chunk(monkeypatch, signum):
    """The client signals itself once the first chunk's result is in (as `kill` would mid-job):
    returns the list that gets the time it did."""
    sent = []
    finished_chunk = dask_client._Progress.finished_chunk

    def and_signal(self, chunk):
        finished_chunk(self, chunk)
        if not sent:
            sent.append(time.monotonic())
            os.kill(os.getpid(), signum)

    monkeypatch.setattr(dask_client._Progress, "finished_chunk", and_signal)
    return sent


@pytest.mark.parametrize("where", ["workers", "cluster"])
def test_a_signal_cancels_the_job_at_the_next_chunk(scheduler, tmp_path, capsys, monkeypatch, where):
    """SIGTERM once the first of 60 chunks is in: the other chunks are cancelled (a local
    cluster's workers stopped), exit status 143 within seconds, one line, and the earlier file
    as it was, with nothing beside it."""
    out = tmp_path / "x.mp4"
    out.write_bytes(b"earlier")
    sent = interrupt_after_the_first_chunk(monkeypatch, signal.SIGTERM)
    on = ["--workers", "2"] if where == "workers" else ["--cluster", scheduler[0]]
    code = main(render_args(out, "--frames", "480", "--chunk", "8", *on))
    took = time.monotonic() - sent[0]
    err = capsys.readouterr().err
    assert code == 143, err
    line = "interrupted by SIGTERM: cancelled the chunks on Dask, nothing written; the earlier x.mp4 is kept"
    assert err == f"wgpu-lattice: {line}\n"
    assert took < 3.0, f"{took:.1f} s from the signal to the exit"
    assert out.read_bytes() == b"earlier" and list(tmp_path.iterdir()) == [out]
    if where == "cluster":  # the scheduler holds no task of the job any more
        with connected(scheduler[0]) as client:
            deadline = time.monotonic() + 10
            while any("wgpu-lattice" in str(k) for k in client.processing().values() for k in k):
                assert time.monotonic() < deadline, client.processing()
                time.sleep(0.1)


def test_a_png_series_on_dask_writes_through_a_link_and_keeps_a_mode(tmp_path):
    """Issue 23, defect 1, on Dask: the frames go into place by the outputs' one policy, as in one
    process: a frame name that is a link is written through it, an existing frame keeps its mode."""
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    target = elsewhere / "real.png"
    target.write_bytes(b"old")
    (tmp_path / "f_0001.png").symlink_to(target)
    kept = tmp_path / "f_0002.png"
    kept.write_bytes(b"old")
    kept.chmod(0o600)
    out = tmp_path / "f_%04d.png"
    assert main(render_args(out, "--frames", "4", "--chunk", "2", "--workers", "1")) == 0
    assert (tmp_path / "f_0001.png").is_symlink() and target.read_bytes()[:4] == b"\x89PNG"
    assert kept.read_bytes()[:4] == b"\x89PNG" and (kept.stat().st_mode & 0o777) == 0o600
    assert sorted(p.name for p in tmp_path.glob("f_*.png")) == [f"f_{k:04d}.png" for k in range(4)]


def test_a_series_on_dask_that_cannot_place_a_frame_keeps_the_earlier_one(client, tmp_path):
    """Issue 35, defect 1: an earlier series, a folder made where its f_05 was; the series on Dask
    is refused at f_05 and every earlier frame is as it was (none replaced, none removed)."""
    series = export(Renderer("lattice", SIZE), tmp_path / "f_%02d.png", Clip(5.0, FPS, 0, 8), progress=False)
    series[5].unlink()
    series[5].mkdir()
    before = {p.name: p.read_bytes() for p in series if p.is_file()}
    with pytest.raises(ExportError, match=r"f_05.png is a folder$"):
        dask_client.render("lattice", SIZE, tmp_path / "f_%02d.png", Clip(TIME, FPS, 0, 8), client=client, chunk=4)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"f_{k:02d}.png" for k in range(8)]  # no staging left
