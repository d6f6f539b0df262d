"""A standard output or error that is closed, full or gone: the command does its work, says in one
line (where one can be written) that its report was cut short, and exits 141 for a reader gone
(as `yes | head` does), 2 for any other stdout that cannot be written; no traceback, nothing left
but the finished output (issue 35, defect 8)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from wgpu_lattice import streams

RENDER = ["render", "--size", "64x36", "-o", "a.png"]  # not -q: it prints lines
LOST = "the rest of the report is lost"


def run(args, cwd, shell_redirect: str = "", stdout=subprocess.PIPE):
    """The command, with a shell's redirection (`2>&-`, `>/dev/full`) where given."""
    command = " ".join([f"'{sys.executable}'", "-m", "wgpu_lattice", *args]) + " " + shell_redirect
    return subprocess.run(["sh", "-c", f"exec {command}"], cwd=cwd, stdout=stdout, stderr=subprocess.PIPE, timeout=120)


def gone_reader():
    """The write end of a pipe whose reader has gone, as after `| head -c 10`."""
    read, write = os.pipe()
    os.close(read)
    return write


def test_a_reader_gone_from_stdout_is_141_and_one_line(tmp_path):
    write = gone_reader()
    try:
        out = run(RENDER, tmp_path, stdout=write)
    finally:
        os.close(write)
    assert out.returncode == 141, out.stderr
    assert out.stderr.decode() == f"wgpu-lattice: error: cannot write to standard output (Broken pipe): {LOST}\n"
    assert sorted(os.listdir(tmp_path)) == ["a.png"]  # the render's work is done, whole


def test_profile_to_a_gone_reader_still_writes_its_json(tmp_path):
    write = gone_reader()
    try:
        out = run(["profile", "--size", "32x18", "--frames", "2", "--warmup", "0", "-q", "--json", "p.json"], tmp_path,
                  stdout=write)  # fmt: skip
    finally:
        os.close(write)
    assert out.returncode == 141, out.stderr
    assert out.stderr.decode().count("\n") == 1 and LOST in out.stderr.decode()
    assert sorted(os.listdir(tmp_path)) == ["p.json"]


def test_a_full_stdout_is_2_and_one_line(tmp_path):
    out = run(RENDER, tmp_path, ">/dev/full")
    assert out.returncode == 2, out.stderr
    assert (
        out.stderr.decode()
        == f"wgpu-lattice: error: cannot write to standard output (No space left on device): {LOST}\n"
    )
    assert sorted(os.listdir(tmp_path)) == ["a.png"]


@pytest.mark.parametrize("redirect", ["2>&-", "2>/dev/full", ">&- 2>&-"])
def test_no_stderr_is_no_traceback_and_the_work_done(tmp_path, redirect):
    out = run(["render", "--size", "32x18", "--frames", "3", "-o", "a.gif"], tmp_path, redirect)  # a progress bar
    assert out.returncode == 0
    assert sorted(os.listdir(tmp_path)) == ["a.gif"]


@pytest.mark.parametrize("redirect", ["2>&-", "2>/dev/full"])
def test_an_error_with_no_stderr_keeps_its_status(tmp_path, redirect):
    out = run(["render", "--scene", "no-such-scene", "-o", "a.png"], tmp_path, redirect)
    assert out.returncode == 2
    assert os.listdir(tmp_path) == []


def test_a_failed_write_is_noted_and_the_rest_goes_nowhere(tmp_path, monkeypatch):
    full = open("/dev/full", "w")  # noqa: SIM115 - closed below
    try:
        monkeypatch.setattr(sys, "stdout", full)
        with streams.guarded():
            print("first line", flush=True)
            print("second line", flush=True)
        name, err = streams.failure()
    finally:
        full.close()
    assert name == "standard output" and streams.exit_status(err) == 2


def test_help_to_a_full_stdout_is_the_same_one_line(tmp_path):
    """argparse's --help ends with SystemExit(0), past the command's own error paths."""
    out = run(["render", "--help"], tmp_path, ">/dev/full")
    assert out.returncode == 2
    assert (
        out.stderr.decode()
        == f"wgpu-lattice: error: cannot write to standard output (No space left on device): {LOST}\n"
    )


CHILD_STDERR = """
import os, subprocess
from wgpu_lattice import streams
streams.reopen_closed()
print(subprocess.run(["readlink", "/proc/self/fd/2"], stdout=subprocess.PIPE, text=True).stdout)
"""


def test_a_stderr_opened_again_reaches_child_processes(tmp_path):
    """A child (pyGLFW's probe of its library, ffmpeg) gets the /dev/null a closed stderr is opened
    on, not a closed descriptor 2: `run 2>&-` said 'glfw is not installed'."""
    command = f"exec '{sys.executable}' -c '{CHILD_STDERR}' 2>&-"
    out = subprocess.run(["sh", "-c", command], capture_output=True, text=True)
    assert out.stdout.strip() == "/dev/null", out
