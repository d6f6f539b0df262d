"""SIGINT and SIGTERM end a command cleanly: exit status 130 or 143, one line saying what was kept,
the earlier file as it was (or a series' finished frames, whole), no temporary file; a command that
finished first exits 0 with a whole output. The tries (harness/soak.py, which the full soak in
benchmarks/soak.py repeats 20 times and more per format) send the signal at a random point:
SIGINT to the process group, as a terminal's Ctrl-C does, SIGTERM to the process, as `kill` does.
"""

from __future__ import annotations

import os
import random
import signal
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from harness import soak
from wgpu_lattice import Renderer, signals
from wgpu_lattice.cli import main
from wgpu_lattice.output.export import export

KINDS = ("mp4", "gif", "series")
WRITING_S = 0.5  # at 64x36 the 240 frames take about 0.5 to 1 s to write on lavapipe (2 cores)


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    """An earlier, whole output for each kind to keep (any whole file will do: a short one)."""
    base = tmp_path_factory.mktemp("tries")
    renderer = Renderer("lattice", (64, 36))
    out = {}
    for kind in KINDS:
        _, target = soak.TRIES[kind]
        earlier = None
        if target is not None:
            export(renderer, base / target, time=9.0, frames=6, progress=False)
            earlier = (base / target).read_bytes()
        out[kind] = soak.Prepared(kind, base / kind, earlier)
    return out


def report(results):
    return "\n".join(f"{r['kind']} {r['signal']} +{r['delay_s']:.2f}s rc {r['rc']}: {r['why']}" for r in results)


@pytest.mark.soak
def test_a_signal_while_exporting(prepared, tmp_path):
    """Two tries per format, SIGINT and SIGTERM, each at a random point of the writing (from the
    first temporary file or frame on); they run two at a time."""
    rng = random.Random()
    plan = [
        (prepared[kind], sig, rng.uniform(0.0, WRITING_S), tmp_path / f"{kind}-{sig.name}")
        for kind in KINDS
        for sig in (signal.SIGINT, signal.SIGTERM)
    ]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda p: soak.signal_try(*p[:3], after="writing", folder=p[3]), plan))
    assert all(r["verdict"] in ("interrupted", "finished") for r in results), report(results)
    # the tries must mostly interrupt, or they test nothing
    assert sum(r["verdict"] == "interrupted" for r in results) >= len(results) // 2, report(results)


def test_a_signal_during_the_imports_is_one_line(prepared, tmp_path):
    """In the first 0.3 s after the handlers are in place (the imports of numpy and wgpu, the
    adapter): exit 130 or 143 and 'nothing written', never a traceback."""
    plan = [
        (prepared["mp4"], sig, delay, tmp_path / sig.name)
        for sig, delay in zip((signal.SIGINT, signal.SIGTERM), soak.random_delays(2, 0.3), strict=True)
    ]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda p: soak.signal_try(*p[:3], folder=p[3]), plan))
    for r in results:
        assert r["verdict"] == "interrupted", report(results)
        assert r["stderr"].startswith(f"wgpu-lattice: interrupted by {r['signal']}: nothing written"), r["stderr"]
    assert max(r["ready_s"] for r in results) < 5.0  # the handlers come first, before the imports


def test_a_signal_is_noted_and_raised_at_the_next_check():
    """The handler itself never raises (it may run inside a finaliser, where an exception is
    lost): the next check() does, with the exit status the command line returns."""
    caught = []
    with signals.handled():
        thread = threading.Thread(target=lambda: os.kill(os.getpid(), signal.SIGTERM))
        thread.start()
        thread.join()
        for _ in range(1000):  # let the main thread run the handler
            if signals.pending():
                break
        assert signals.pending() == signal.SIGTERM
        with pytest.raises(signals.Interrupted) as err:
            signals.check()
        caught.append(err.value)
    assert caught[0].exit_status == 143 and caught[0].name == "SIGTERM"
    assert signals.pending() is None  # and handled() put everything back
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL


def test_an_interrupt_in_a_finaliser_is_not_lost():
    """A SIGINT that lands while a finaliser runs (as in wgpu's GPUObjectBase.__del__) is acted
    on at the next check, not printed as 'Exception ignored' and dropped."""

    class Finalised:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(100):  # the handler runs here, inside __del__
                pass

    with signals.handled(), pytest.raises(signals.Interrupted) as err:
        Finalised()  # made and dropped at once
        signals.check()
    assert err.value.signum == signal.SIGINT


def test_a_ctrl_c_that_kills_the_frame_count_is_an_interrupt(tmp_path, monkeypatch):
    """The MP4's frames are counted back by an ffmpeg in this process group, which a terminal's
    Ctrl-C kills too: the export is interrupted (the earlier file kept), not 'does not read back'."""
    import imageio_ffmpeg

    target = tmp_path / "clip.mp4"
    target.write_bytes(b"earlier")

    def killed_count(path):
        os.kill(os.getpid(), signal.SIGINT)  # the group's Ctrl-C, as the counting ffmpeg dies of it
        for _ in range(1000):
            if signals.pending():
                break
        raise RuntimeError("ffmpeg: killed by SIGINT")

    monkeypatch.setattr(imageio_ffmpeg, "count_frames_and_secs", killed_count)
    with signals.handled(), pytest.raises(signals.Interrupted) as err:
        export(Renderer("lattice", (32, 18)), target, frames=2, progress=False)
    assert err.value.signum == signal.SIGINT and "the earlier clip.mp4 is kept" in err.value.outcome
    assert target.read_bytes() == b"earlier"


def test_handlers_are_restored_after_a_command(capsys):
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    assert main(["scenes"]) == 0
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    capsys.readouterr()
