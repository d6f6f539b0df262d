"""The window under Xvfb: Ctrl-C (SIGINT to the process group) and SIGTERM close it with exit status
130 and 143 and one line, at any point of its life; a one-frame run's title does not show
timestamps that fail the wall-clock check as if they were right."""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import time

import pytest

from harness import soak


@pytest.fixture(scope="module")
def display():
    pytest.importorskip("glfw")
    try:
        server = soak.Xvfb()
    except RuntimeError as err:
        pytest.skip(str(err))
    with server:
        yield server.display


def window(display, *args):
    env = {**os.environ, "DISPLAY": display, "RENDERCANVAS_BACKEND": "glfw"}
    env.pop("WAYLAND_DISPLAY", None)
    return subprocess.Popen(
        [sys.executable, "-m", "wgpu_lattice", "run", "--size", "96x54", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_a_signal_closes_the_window_with_its_status(display, sig):
    """A random point from the handlers' installation to 2.5 s on: the imports, the window being
    made, or the frames (which start about 1 s in on lavapipe)."""
    proc = window(display)
    start = time.perf_counter()
    while not soak.handlers_installed(proc.pid) and proc.poll() is None and time.perf_counter() - start < 20:
        time.sleep(0.001)
    time.sleep(random.uniform(0.0, 2.5))
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)
    else:
        os.kill(proc.pid, sig)
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail("the window did not close on the signal")
    assert proc.returncode == 128 + sig, err[-2000:]
    # "nothing written" where it came before the window was there (the imports)
    assert re.fullmatch(f"wgpu-lattice: interrupted by {sig.name}: (closed the window|nothing written)\n", err), err
    assert re.fullmatch(r"(wgpu-lattice: opened lattice at \S+ on .*: H for help\n)?", out), out  # the start line only


def test_a_one_frame_title_says_where_its_pass_times_come_from(display):
    """--frames 1 gets the wall-clock check a longer run gets: where this adapter's timestamps fail
    it (lavapipe; the profiler's verdict, timing.trusted, at the same size) the title says its
    times are wall times, where before it showed the timestamps as they came."""
    from wgpu_lattice import load_scene
    from wgpu_lattice.measure.profile import run_profile

    # the high preset: at the default's render scale a 96x54 march pass takes well under a
    # millisecond, where the check's verdict turns on the wall clock's noise
    proc = window(display, "--frames", "1", "--quality", "high")
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err[-2000:]
    title = out.strip().splitlines()[-1]
    high = load_scene("lattice").with_quality("high")
    verdict = run_profile(high, (96, 54), frames=3, warmup=1, progress=False, isolated_frames=1).timing_source()
    wall = "(wall, at start: timestamps fail the check)" in title
    assert wall == (verdict == "isolated-wall-clock"), (title, verdict)
