"""A real `wgpu-lattice run` window under Xvfb, driven as a person would drive it: keys and drags
through xdotool, screenshots through ImageMagick's `import`, the title and the terminal read back.

Xvfb picks a free display itself (-displayfd), so test runs side by side do not collide.
"""

from __future__ import annotations

import ctypes
import io
import os
import re
import shutil
import subprocess
import sys
import threading
import time

import imageio.v3 as iio
import numpy as np
import pytest

TOOLS = ("Xvfb", "xdotool", "import")  # .ci/run installs xvfb, xdotool and imagemagick


def start_xvfb():
    """(process, ":N") of a fresh Xvfb with a 640x480 screen; skips where the tools are missing."""
    missing = [tool for tool in TOOLS if shutil.which(tool) is None]
    if missing:
        pytest.skip(f"{', '.join(missing)} not installed (.ci/run installs them)")
    pytest.importorskip("glfw")
    read, write = os.pipe()
    proc = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write), "-screen", "0", "640x480x24", "-nolisten", "tcp"],
        pass_fds=(write,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    os.close(write)
    with os.fdopen(read) as chosen:
        number = chosen.readline().strip()
    if not number or proc.poll() is not None:
        pytest.fail("Xvfb did not start")
    return proc, f":{number}"


def stop(proc) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


class Window:
    """One `python -m wgpu_lattice run ...` process and its window; without `overlay`, run with
    --no-overlay, so that its screenshots are the picture alone; without `adapt`, at the quality its
    args name or else medium, pinned, so that its screenshots are that quality's renders."""

    def __init__(self, display: str, *args: str, cwd=None, env=None, timeout: float = 60.0, overlay=False, adapt=False):
        if not adapt and "--quality" not in args:
            args = (*args, "--quality", "medium")
        self.display = display
        self.env = {**os.environ, "DISPLAY": display, **(env or {})}
        self.env.pop("WAYLAND_DISPLAY", None)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "wgpu_lattice", "run", *args, *([] if overlay else ["--no-overlay"])],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=cwd,
            env=self.env,
        )
        self.out: list[str] = []
        self.err: list[str] = []
        self.cursor = {"out": 0, "err": 0}  # lines wait_line has looked past
        for stream, lines in ((self.proc.stdout, self.out), (self.proc.stderr, self.err)):
            threading.Thread(target=self._read, args=(stream, lines), daemon=True).start()
        self.wid = None
        try:
            self.wait(lambda: self._find(), timeout, "a window")
            self.wait_title(r"\| T = ", timeout)  # drawing
        except BaseException:
            self.close()
            raise

    @staticmethod
    def _read(stream, lines) -> None:
        for line in stream:
            lines.append(line.rstrip("\n"))

    def _x(self, *args: str) -> str:
        proc = subprocess.run(["xdotool", *args], capture_output=True, text=True, env=self.env, timeout=30)
        return proc.stdout.strip()

    def _find(self):
        found = self._x("search", "--all", "--pid", str(self.proc.pid), "--name", "^wgpu-lattice")
        self.wid = found.split()[0] if found else None
        return self.wid

    def wait(self, ready, timeout: float, what: str):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            value = ready()
            if value:
                return value
            if self.proc.poll() is not None:
                pytest.fail(f"the window exited ({self.proc.returncode}) while waiting: {what}\n" + self.log())
            time.sleep(0.05)
        pytest.fail(f"timed out after {timeout} s: {what}; title {self.title()!r}\n" + self.log())

    def log(self) -> str:
        return "stdout:\n" + "\n".join(self.out[-20:]) + "\nstderr:\n" + "\n".join(self.err[-20:])

    # --- what a person sees ---------------------------------------------------------------

    def title(self) -> str:
        return self._x("getwindowname", self.wid) if self.wid else ""

    def wait_title(self, pattern: str, timeout: float = 30.0) -> re.Match:
        return self.wait(lambda: re.search(pattern, self.title()), timeout, f"a title matching {pattern!r}")

    def wait_line(self, pattern: str, timeout: float = 30.0, stream: str = "out") -> re.Match:
        """The next line on stdout (or stderr) matching `pattern`, after the lines matched so far."""
        lines = self.out if stream == "out" else self.err

        def found():
            for i in range(self.cursor[stream], len(lines)):
                match = re.search(pattern, lines[i])
                if match:
                    self.cursor[stream] = i + 1
                    return match
            return None

        return self.wait(found, timeout, f"a line matching {pattern!r} on std{stream}")

    def shot(self) -> np.ndarray:
        """The window's pixels, (H, W, 3) uint8."""
        png = subprocess.run(
            ["import", "-window", self.wid, "png:-"], capture_output=True, env=self.env, timeout=30, check=True
        ).stdout
        return iio.imread(io.BytesIO(png))[..., :3]

    def still(self, timeout: float = 40.0) -> np.ndarray:
        """The picture once two screenshots 0.2 s apart agree (a paused window's last frame is
        on screen), for a baseline. A paused window converges over 64 frames first: at 320x180 on
        lavapipe, past 10 s on a busy 2-core machine (the bound is how long to wait, not a timing
        the test holds the window to)."""
        last = [self.shot()]

        def settled():
            time.sleep(0.2)
            now, last[0] = self.shot(), last[0]
            same = np.array_equal(now, last[0])
            last[0] = now
            return same

        self.wait(settled, timeout, "the picture to settle")
        return last[0]

    def geometry(self) -> tuple[int, int]:
        text = self._x("getwindowgeometry", self.wid)
        w, h = re.search(r"Geometry: (\d+)x(\d+)", text).groups()
        return int(w), int(h)

    def cpu_seconds(self) -> float:
        """CPU time the process has used so far, all threads (lavapipe renders on them)."""
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def cpu_share(self, seconds: float) -> float:
        """Cores busy on average over the next `seconds`."""
        start = self.cpu_seconds()
        time.sleep(seconds)
        return (self.cpu_seconds() - start) / seconds

    # --- what a person does ---------------------------------------------------------------

    def key(self, *keys: str) -> None:
        self._x("windowfocus", "--sync", self.wid, "key", "--delay", "30", *keys)

    def toggle(self, key: str, pattern: str, tries: int = 3) -> re.Match:
        """Press a key until the title matches `pattern` (a key sent while a busy X server is
        still mapping the window can be lost; a toggle pressed twice would undo itself, so each
        retry first looks whether the last press arrived late)."""
        for _ in range(tries - 1):
            if not (found := re.search(pattern, self.title())):
                self.key(key)
                try:
                    return self.wait(lambda: re.search(pattern, self.title()), 5.0, "")
                except pytest.fail.Exception:
                    continue
            return found
        return self.wait_title(pattern)

    def drag(self, start: tuple[int, int], end: tuple[int, int]) -> None:
        self._x("mousemove", "--window", self.wid, *map(str, start), "mousedown", "1")
        self._x("mousemove", "--window", self.wid, *map(str, end), "sleep", "0.2", "mouseup", "1")

    def iconify(self, iconic: bool) -> None:
        """Minimise or restore, as a window manager would tell the client: its WM_STATE property
        (Xvfb runs no window manager, so xdotool's windowminimize would have no one to ask)."""
        x11 = ctypes.CDLL("libX11.so.6")
        x11.XOpenDisplay.restype = ctypes.c_void_p
        x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        x11.XInternAtom.restype = ctypes.c_ulong
        x11.XInternAtom.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
        x11.XChangeProperty.argtypes = [
            ctypes.c_void_p, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
            ctypes.c_int, ctypes.c_int, ctypes.c_void_p, ctypes.c_int,
        ]  # fmt: skip
        x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        dpy = x11.XOpenDisplay(self.display.encode())
        atom = x11.XInternAtom(dpy, b"WM_STATE", 0)
        state = (ctypes.c_long * 2)(3 if iconic else 1, 0)  # IconicState or NormalState, no icon
        x11.XChangeProperty(dpy, int(self.wid), atom, atom, 32, 0, state, 2)  # PropModeReplace
        x11.XCloseDisplay(dpy)  # flushes

    def close(self) -> int:
        """Esc, then the exit status (killed after 10 s: a window that ignores Esc fails)."""
        if self.proc.poll() is None and self.wid:
            self.key("Escape")
        try:
            return self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            return -9
