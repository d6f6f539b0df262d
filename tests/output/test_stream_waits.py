"""A FIFO with no reader: the finished file waits for one, and the first SIGTERM or SIGINT ends the
wait (exit status 143 or 130) with one line that says nothing reached the FIFO, which stays a FIFO;
no temporary file is left. The signal is sent to this process the moment the wait begins (the
first time it waits, atomic._wait), through the command line's own handlers."""

from __future__ import annotations

import os
import signal
import stat
import tempfile
from pathlib import Path

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.output import atomic

PROFILE = ["profile", "--size", "32x18", "--frames", "1", "--warmup", "0", "-q"]


@pytest.fixture
def signal_at_the_wait(monkeypatch):
    """Send `signum` to this process when a stream first waits for its reader."""
    sent = []

    def use(signum: int) -> list:
        def wait():
            if not sent:
                sent.append(signum)
                os.kill(os.getpid(), signum)

        monkeypatch.setattr(atomic, "_wait", wait)  # the stream's own wait, not time.sleep for all
        return sent

    return use


def streams_left() -> list[str]:
    return [p for p in os.listdir(tempfile.gettempdir()) if p.startswith("wgpu-lattice-stream-")]


RENDER = ["render", "--size", "32x18", "-q", "-o"]


@pytest.mark.parametrize(
    "signum, argv, name, outcome",
    [
        (signal.SIGTERM, RENDER, "out.png", "nothing written to {fifo} (1 of 1 frames rendered)"),
        (
            signal.SIGINT,
            [*RENDER[:-1], "--frames", "2", "-o"],
            "out.mp4",
            "nothing written to {fifo} (2 of 2 frames rendered)",
        ),
        (signal.SIGTERM, [*PROFILE, "--json"], "out.json", "nothing written"),
    ],
    ids=["png-sigterm", "mp4-sigint", "profile-sigterm"],
)
def test_the_first_signal_ends_the_wait_for_a_reader(tmp_path, capsys, signal_at_the_wait, signum, argv, name, outcome):
    fifo = tmp_path / name
    os.mkfifo(fifo)
    before = streams_left()
    sent = signal_at_the_wait(signum)
    assert main([*argv, str(fifo)]) == 128 + signum
    assert sent == [signum]
    said = f"wgpu-lattice: interrupted by {signal.Signals(signum).name}: {outcome.format(fifo=fifo)}\n"
    assert capsys.readouterr().err == said
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert [p.name for p in tmp_path.iterdir()] == [name]
    assert streams_left() == before


def test_a_slow_reader_is_written_to_in_full(tmp_path):
    """The copy waits while the pipe is full: 1 MiB through a 64 KiB pipe, read in small pieces."""
    import threading

    fifo = tmp_path / "big.bin"
    os.mkfifo(fifo)
    data = os.urandom(1 << 20)
    got = bytearray()

    def read():
        with open(fifo, "rb") as f:
            while piece := f.read(4096):
                got.extend(piece)

    reader = threading.Thread(target=read)
    reader.start()
    with atomic.replacing(fifo) as tmp:
        Path(tmp).write_bytes(data)
    reader.join(30)
    assert bytes(got) == data
