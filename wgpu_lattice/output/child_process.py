"""A child process (ffmpeg) run to its end, or ended with the command on a signal.

subprocess.run() waits without looking up: a SIGINT or SIGTERM sent to the command's PID is noted
(signals.py) and acted on only once the child is done, so `join` ran to its end, status 0. And a
child in the terminal's process group takes the terminal's Ctrl-C itself, dies of it, and its
failure was blamed on its input ("c038.mp4 does not open as a video"). Here the child runs in a
session of its own, out of the terminal's reach, and is waited on WAIT_S at a time with
signals.check() between: an interrupt kills it and is raised, for the caller's clean-up.
"""

from __future__ import annotations

import signal
import subprocess

from .. import signals

WAIT_S = 0.05  # how often a wait looks for a signal


def exit_text(returncode: int) -> str:
    """How a child that said nothing ended: its exit status, or the signal that killed it, named
    (subprocess's -25 is SIGXFSZ: the file size limit)."""
    if returncode >= 0:
        return f"it stopped with exit status {returncode}"
    try:
        name = signal.Signals(-returncode).name
    except ValueError:
        return f"it was killed by signal {-returncode}"
    if name == "SIGXFSZ":
        return "it was killed by SIGXFSZ: the file reached this process's file size limit (ulimit -f)"
    return f"it was killed by {name}"


def run(command: list[str]) -> subprocess.CompletedProcess:
    """`command` with its output and errors captured as text and no input, as subprocess.run()
    with capture_output=True and text=True; signals.Interrupted once one is noted. What is not
    UTF-8 in them (another program's tags, a file name) is read as replacement characters."""
    proc = subprocess.Popen(
        command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, encoding="utf-8",
        errors="replace", start_new_session=True,
    )  # fmt: skip
    try:
        while True:
            try:
                out, err = proc.communicate(timeout=WAIT_S)
                break
            except subprocess.TimeoutExpired:
                signals.check()
    except BaseException:
        proc.kill()
        proc.communicate()
        raise
    signals.check()  # one that came as it ended: the child may have been cut short by it
    return subprocess.CompletedProcess(command, proc.returncode, out, err)
