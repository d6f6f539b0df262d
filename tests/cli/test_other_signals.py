"""SIGHUP (a closed terminal or ssh session), SIGQUIT (Ctrl-\\), the other signals whose default
ends a process (SIGUSR1, SIGALRM, SIGXCPU: the issue's own battery) and a second signal during
the clean-up end a command as SIGINT and SIGTERM do: one line, exit status 128 + the signal's
number, no temporary file left, the earlier file kept (issue 35, defect 6); Ctrl-Z and `fg`
pause a command and let it finish."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from wgpu_lattice import signals

EARLIER = b"the earlier clip"


def started(folder, *args):
    """`render` of 240 frames to clip.mp4 in a process group of its own, once it has begun writing
    (its temporary file is there)."""
    (folder / "clip.mp4").write_bytes(EARLIER)
    command = [sys.executable, "-m", "wgpu_lattice", "render", "--size", "64x36", "--frames", "240", "-q", *args]
    proc = subprocess.Popen(
        [*command, "-o", "clip.mp4"], cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
    )  # fmt: skip
    while proc.poll() is None and not any(f.name.endswith(".part.mp4") for f in folder.iterdir()):
        time.sleep(0.005)
    assert proc.poll() is None, proc.communicate()
    return proc


def ended(proc, folder):
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err, sorted(f.name for f in folder.iterdir())


@pytest.mark.parametrize(
    ("sig", "to_group", "status"),
    [
        (signal.SIGHUP, True, 129),
        (signal.SIGQUIT, True, 131),
        (signal.SIGHUP, False, 129),
        (signal.SIGUSR1, False, 138),
        (signal.SIGALRM, False, 142),
        (signal.SIGXCPU, False, 152),
    ],
)
def test_a_hangup_or_quit_while_writing_is_one_line_and_leaves_nothing(tmp_path, sig, to_group, status):
    proc = started(tmp_path)
    (os.killpg if to_group else os.kill)(proc.pid, sig)
    rc, err, left = ended(proc, tmp_path)
    assert rc == status, err
    assert err.startswith(f"wgpu-lattice: interrupted by {sig.name}: "), err
    assert err.endswith("the earlier clip.mp4 is kept\n") and err.count("\n") == 1, err
    assert left == ["clip.mp4"] and (tmp_path / "clip.mp4").read_bytes() == EARLIER


def test_a_stopped_and_continued_command_finishes_whole(tmp_path):
    proc = started(tmp_path, "--frames", "24")
    os.killpg(proc.pid, signal.SIGTSTP)  # Ctrl-Z
    time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGCONT)  # fg
    rc, err, left = ended(proc, tmp_path)
    assert rc == 0, err
    assert left == ["clip.mp4"] and (tmp_path / "clip.mp4").read_bytes() != EARLIER


@pytest.mark.parametrize("second", [signal.SIGTERM, signal.SIGHUP])
def test_a_second_signal_during_the_clean_up_leaves_nothing(tmp_path, second):
    proc = started(tmp_path)
    os.kill(proc.pid, signal.SIGTERM)
    time.sleep(0.02)  # the scenario: a second `kill` (or the terminal's hangup) 20 ms after the first
    os.kill(proc.pid, second)
    rc, err, left = ended(proc, tmp_path)
    assert rc == 143, err
    assert err.startswith("wgpu-lattice: interrupted by SIGTERM: ") and err.count("\n") == 1, err
    assert left == ["clip.mp4"] and (tmp_path / "clip.mp4").read_bytes() == EARLIER


def wait_for(sig: int) -> None:
    thread = threading.Thread(target=lambda: os.kill(os.getpid(), sig))
    thread.start()
    thread.join()
    for _ in range(1000):  # let the main thread run the handler
        if signals.pending():
            break


def test_once_raised_a_further_signal_does_not_cut_the_clean_up_short():
    cleaned = []
    with signals.handled():
        wait_for(signal.SIGTERM)
        with pytest.raises(signals.Interrupted) as err:
            try:
                signals.check()
            finally:
                os.kill(os.getpid(), signal.SIGTERM)  # lands in the clean-up
                for _ in range(1000):
                    pass
                cleaned.append(True)
    assert cleaned == [True] and err.value.signum == signal.SIGTERM


def test_a_second_signal_soon_after_the_first_is_only_noted():
    with signals.handled():
        wait_for(signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(1000):
            pass
        assert signals.pending() == signal.SIGTERM


def test_a_second_signal_to_a_stuck_command_raises_at_once(monkeypatch):
    monkeypatch.setattr(signals, "STUCK_S", 0.0)  # the first came long enough ago
    with signals.handled(), pytest.raises(signals.Interrupted) as err:
        wait_for(signal.SIGHUP)
        os.kill(os.getpid(), signal.SIGQUIT)
        for _ in range(1000):
            pass
    assert err.value.signum == signal.SIGQUIT and err.value.exit_status == 131
    assert signal.getsignal(signal.SIGHUP) == signal.SIG_DFL
