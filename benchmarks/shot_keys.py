"""How soon a window answers a key while S saves a shot at --shot-size, against the same window
with no shot saving: a real window under Xvfb, keys sent with xdotool, the answer read from its
title (Right steps a paused window's time by 1/60 s, and the title's T changes).

    python benchmarks/shot_keys.py --size 480x270 --shot-size 640x360 --keys 8

Needs Xvfb and xdotool (CI's set-up installs them). Prints a table (the median and the largest
seconds from a key to its answer, with and without a shot saving, and the seconds the shot took)
and writes JSON.
"""

from __future__ import annotations

import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:  # python -m benchmarks.shot_keys, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/shot_keys.py from anywhere
    import common

T_IN_TITLE = re.compile(r"paused at T = (-?[\d.]+) s")


def xdotool(display: str, *args: str) -> str:
    done = subprocess.run(["xdotool", *args], env={**os.environ, "DISPLAY": display}, capture_output=True, text=True)
    return done.stdout.strip()


def wait_for(what, seconds: float, interval: float = 0.02):
    """what() until it gives something other than None, or None after `seconds`."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        found = what()
        if found is not None:
            return found
        time.sleep(interval)
    return None


class Window:
    """`wgpu-lattice run` on its own Xvfb display, paused."""

    def __init__(self, size: str, shot: str, folder: Path, display: str = ":93"):
        self.display = display
        self.xvfb = subprocess.Popen(["Xvfb", display, "-screen", "0", "1280x800x24"], stderr=subprocess.DEVNULL)
        time.sleep(1.0)
        env = {**os.environ, "DISPLAY": display}
        cmd = [sys.executable, "-m", "wgpu_lattice", "run", "--size", size, "--shot-size", shot]
        self.proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        self.wid = wait_for(lambda: xdotool(display, "search", "--name", "^wgpu-lattice") or None, 60)
        if self.wid is None:
            self.close()
            raise SystemExit("shot_keys.py: no window appeared within 60 s")
        self.wid = self.wid.splitlines()[0]
        for _ in range(30):  # Space until the title says paused (the first may come before the window listens)
            self.key("space")
            if wait_for(self.time, 2) is not None:
                break
        else:
            self.close()
            raise SystemExit(f"shot_keys.py: the window did not pause: {self.title()}")

    def title(self) -> str:
        return xdotool(self.display, "getwindowname", self.wid)

    def time(self) -> float | None:
        found = T_IN_TITLE.search(self.title())
        return float(found.group(1)) if found else None

    def key(self, name: str) -> None:
        xdotool(self.display, "windowfocus", "--sync", self.wid, "key", name)

    def answer(self, timeout: float = 60.0) -> float | None:
        """Seconds from Right to the title's new time (None: no answer within `timeout`)."""
        before = self.time()
        t0 = time.monotonic()
        self.key("Right")
        changed = wait_for(lambda: True if self.time() not in (None, before) else None, timeout)
        return time.monotonic() - t0 if changed else None

    def close(self) -> None:
        for p in (getattr(self, "proc", None), self.xvfb):
            if p is not None and p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()


def converged(w: Window) -> None:
    if wait_for(lambda: True if re.search(r"\b64 samples", w.title()) else None, 300) is None:
        raise SystemExit(f"shot_keys.py: the window did not converge: {w.title()}")


def measure(args) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        w = Window(args.size, args.shot_size, Path(folder))
        try:
            converged(w)
            started = time.monotonic()
            w.key("s")  # the converged view: a shot of 64 samples
            saving = [w.answer() for _ in range(args.keys)]
            saved = wait_for(lambda: next(Path(folder).glob("*.toml"), None), 600, 0.2)  # written after the PNG
            shot_s = time.monotonic() - started if saved else None
            found = re.search(r"^accumulate = (\d+)", saved.read_text(), re.M) if saved else None
            converged(w)
            alone = [w.answer() for _ in range(args.keys)]
        finally:
            w.close()
    return {"alone_s": alone, "saving_s": saving, "shot_s": shot_s, "shot_samples": found and int(found.group(1))}


def summary(values) -> str:
    got = [v for v in values if v is not None]
    missing = len(values) - len(got)
    text = f"median {statistics.median(got):.2f} s, largest {max(got):.2f} s" if got else "no answer"
    return text + (f" ({missing} unanswered)" if missing else "")


def main(argv=None) -> int:
    p = common.parser(__doc__, "shot-keys.json")
    p.add_argument("--size", default="480x270", help="the window's size")
    p.add_argument("--shot-size", default="640x360", help="S's size")
    p.add_argument("--keys", type=int, default=8, help="keys sent with and without a shot saving")
    args = p.parse_args(argv)
    missing = [tool for tool in ("Xvfb", "xdotool") if shutil.which(tool) is None]
    if missing:
        print(f"shot_keys.py: needs {' and '.join(missing)} (CI's set-up installs them)", file=sys.stderr)
        return 2
    result = measure(args)
    print(common.adapter_line(common.adapter()))
    print(f"window {args.size}, S at {args.shot_size}, {args.keys} keys each; load {os.getloadavg()[0]:.2f}")
    print(f"a key, nothing saving:   {summary(result['alone_s'])}")
    print(f"a key, while S saves:    {summary(result['saving_s'])}")
    shot = f"the shot ({result['shot_samples']} samples) saved after {result['shot_s']:.1f} s"
    print(shot if result["shot_s"] else "the shot was not saved")
    common.write_json(args.out, common.report(common.adapter(), settings=vars(args) | {"out": None}, **result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
