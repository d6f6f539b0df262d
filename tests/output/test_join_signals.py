"""SIGINT and SIGTERM stop `join` at once, its ffmpeg with it: one line, 130 or 143, nothing
written and the earlier output kept; a terminal's Ctrl-C does not reach ffmpeg, so no chunk is
blamed for it (issue 35, defect 5)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import imageio_ffmpeg
import pytest

from wgpu_lattice import Renderer, signals
from wgpu_lattice.output import child_process
from wgpu_lattice.output.export import export

EARLIER = b"the earlier join"
# an ffmpeg that answers -version as the real one does, and otherwise says it has started (its PID
# in $MARK) and then takes as long as a large join
SLOW_FFMPEG = """#!/bin/sh
if [ "$1" = "-version" ]; then exec "$REAL_FFMPEG" "$@"; fi
echo $$ > "$MARK.tmp" && mv "$MARK.tmp" "$MARK"
exec sleep 60
"""


@pytest.fixture(scope="module")
def chunks(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("chunks")
    renderer = Renderer("lattice", (32, 18))
    for first in (0, 4):
        export(renderer, tmp / f"c{first}.mp4", first=first, frames=4, gop=4, progress=False)
    return [tmp / "c0.mp4", tmp / "c4.mp4"]


def gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.mark.parametrize(("sig", "to_group", "status"), [(signal.SIGTERM, False, 143), (signal.SIGINT, True, 130)])
def test_a_signal_stops_join_and_its_ffmpeg(tmp_path, chunks, sig, to_group, status):
    slow = tmp_path / "ffmpeg"
    slow.write_text(SLOW_FFMPEG)
    slow.chmod(0o755)
    mark, out = tmp_path / "started", tmp_path / "joined.mp4"
    out.write_bytes(EARLIER)
    real = imageio_ffmpeg.get_ffmpeg_exe()
    env = {**os.environ, "IMAGEIO_FFMPEG_EXE": str(slow), "MARK": str(mark), "REAL_FFMPEG": real}
    proc = subprocess.Popen(
        [sys.executable, "-m", "wgpu_lattice", "join", *map(str, chunks), "-o", str(out)], env=env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    while not mark.exists() and proc.poll() is None:
        time.sleep(0.005)
    ffmpeg = int(mark.read_text())
    (os.killpg if to_group else os.kill)(proc.pid, sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert err == f"wgpu-lattice: interrupted by {sig.name}: nothing written; the earlier joined.mp4 is kept\n"
    assert out.read_bytes() == EARLIER and sorted(f.name for f in tmp_path.iterdir()) == [
        "ffmpeg", "joined.mp4", "started",
    ]  # fmt: skip
    assert gone(ffmpeg)


def test_a_child_runs_out_of_the_terminals_reach_and_to_its_end():
    done = child_process.run([sys.executable, "-c", "import os, sys; print(os.getsid(0) == os.getpid())"])
    assert done.returncode == 0 and done.stdout == "True\n"


def test_a_noted_signal_kills_the_child_and_is_raised():
    with signals.handled(), pytest.raises(signals.Interrupted) as err:
        os.kill(os.getpid(), signal.SIGTERM)
        child_process.run(["sleep", "60"])
    assert err.value.signum == signal.SIGTERM
