"""`render --workers N` and what a terminal sends: Ctrl-C, a hangup or Ctrl-\\ to the process
group, at the cluster's start or once it renders, is one line from the client and its status,
no worker's traceback, no leaked-semaphore warning, no staging folder left; a working folder
deleted under the shell is one line (issue 35, defects 6 and 19)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

COMMAND = ["render", "--size", "64x36", "-q", "--frames", "240", "--workers", "2", "-o", "a.mp4"]

GONE_FOLDER = """
import os, sys, tempfile
from wgpu_lattice.cli import main
folder = tempfile.mkdtemp()
os.chdir(folder)
os.rmdir(folder)
sys.exit(main(sys.argv[1:]))
"""


def children(pid: int) -> list[int]:
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        found += [int(c) for c in (task / "children").read_text().split()]
    return found


def started(folder: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "wgpu_lattice", *COMMAND], cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, start_new_session=True,
    )  # fmt: skip


def wait_until(proc, test) -> None:
    while proc.poll() is None and not test():
        time.sleep(0.01)
    assert proc.poll() is None, proc.communicate()


def staging(folder: Path) -> bool:
    return any(f.name.startswith(".wgpu-lattice-chunks-") for f in folder.iterdir())


@pytest.mark.cluster
@pytest.mark.parametrize(
    ("sig", "when"),
    [
        (signal.SIGINT, "starting"),  # the workers are spawned and importing Dask
        (signal.SIGINT, "rendering"),
        (signal.SIGHUP, "rendering"),
        (signal.SIGQUIT, "rendering"),
        (signal.SIGTERM, "rendering"),  # to the client alone, as `kill` sends it; so the next
        (signal.SIGUSR1, "rendering"),
    ],
)
def test_a_terminal_signal_is_the_clients_one_line(tmp_path, sig, when):
    proc = started(tmp_path)
    if when == "starting":
        wait_until(proc, lambda: len(children(proc.pid)) >= 2)  # the resource tracker and a worker
    else:
        wait_until(proc, lambda: staging(tmp_path))
    (os.kill if sig in (signal.SIGTERM, signal.SIGUSR1) else os.killpg)(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    assert err == f"wgpu-lattice: interrupted by {sig.name}: cancelled the chunks on Dask, nothing written\n"
    assert os.listdir(tmp_path) == []


def test_a_deleted_working_folder_is_one_line(tmp_path):
    out = subprocess.run(
        [sys.executable, "-c", GONE_FOLDER, *COMMAND[:-1], str(tmp_path / "a.mp4")], capture_output=True, text=True,
        timeout=120,
    )  # fmt: skip
    assert out.returncode == 2, out.stderr
    assert out.stderr == (
        "wgpu-lattice: error: the working folder no longer exists (was it deleted?): a local Dask cluster cannot "
        "start its workers in it; cd to a folder that exists\n"
    )
    assert os.listdir(tmp_path) == []
