"""Long runs and signal tries, shared by benchmarks/soak.py (the full soak, once, with a report) and
tests/project/test_soak.py and tests/cli/test_signals.py (short versions in CI), so both check the same things.

Memory is the process's resident set (VmRSS, /proc), sampled as a run goes. A run's growth is its
last sample less the one taken after a warm-up (the first frames compile pipelines and fill
allocator pools); it must stay under a fixed bound, GROWTH_BOUND_MB.

A signal try starts `wgpu-lattice` in a process group of its own, waits until its handlers are in
place (SIGTERM caught, in /proc/PID/status), sends SIGINT to the group (as a terminal's Ctrl-C
does) or SIGTERM to the process (as `kill` does) after a random delay, and checks what it left:
exit status 130 or 143, one line saying what was kept, the earlier file as it was or the finished
frames of a series whole, and no temporary file; or, where the command finished first, exit 0 and
a whole output.
"""

from __future__ import annotations

import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

GROWTH_BOUND_MB = 32.0  # resident memory a run may gain after its warm-up, whatever its length
WARMUP_SHARE = 0.1  # the share of a run (frames, resizes) before its baseline sample


def rss_mb(pid: int | str = "self") -> float:
    """Resident memory of a process, MiB (Linux)."""
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc status")  # pragma: no cover


def summary(samples: list[tuple[float, float]], warm_at: float) -> dict:
    """Baseline (first sample at or after warm_at), peak, last and growth of (x, MiB) samples."""
    base = next((mb for x, mb in samples if x >= warm_at), samples[-1][1])
    peak, last = max(mb for _, mb in samples), samples[-1][1]
    return {
        "start_mb": samples[0][1],
        "baseline_mb": base,
        "peak_mb": peak,
        "end_mb": last,
        "growth_mb": max(peak, last) - base,
        "within_bound": max(peak, last) - base <= GROWTH_BOUND_MB,
        "samples": samples,
    }


def renderer_run(frames: int = 10_000, size=(32, 18), every: int = 100) -> dict:
    """Render and read back `frames` frames through one Renderer."""
    from wgpu_lattice.render.renderer import Renderer

    renderer = Renderer("lattice", size)
    samples = [(0, rss_mb())]
    start = time.perf_counter()
    for k in range(frames):
        renderer.render(k / 60.0)
        renderer.read()
        renderer.stats()
        if (k + 1) % every == 0:
            samples.append((k + 1, rss_mb()))
    elapsed = time.perf_counter() - start
    return {"frames": frames, "size": list(size), "seconds": elapsed, **summary(samples, WARMUP_SHARE * frames)}


class _Sampler(threading.Thread):
    """RSS of this process every `every` seconds while a block runs."""

    def __init__(self, every: float = 0.05):
        super().__init__(daemon=True)
        self.every, self.samples, self.done = every, [], threading.Event()
        self.t0 = time.perf_counter()

    def run(self) -> None:
        while not self.done.is_set():
            self.samples.append((time.perf_counter() - self.t0, rss_mb()))
            self.done.wait(self.every)

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.done.set()
        self.join()
        self.samples.append((time.perf_counter() - self.t0, rss_mb()))


def export_run(suffix: str, frames: int = 2000, size=(160, 90), folder: str | Path = ".") -> dict:
    """Export `frames` frames to one MP4 or GIF while sampling memory."""
    from wgpu_lattice.output.export import export
    from wgpu_lattice.render.renderer import Renderer

    renderer = Renderer("lattice", size)
    renderer.render(0.0)
    renderer.read()
    out = Path(folder) / f"soak{suffix}"
    with _Sampler() as sampler:
        export(renderer, out, frames=frames, fps=30.0, progress=False)
    seconds = sampler.samples[-1][0]
    result = summary(sampler.samples, WARMUP_SHARE * seconds)
    size_bytes = out.stat().st_size
    return {"format": suffix, "frames": frames, "size": list(size), "seconds": seconds, "bytes": size_bytes, **result}


WINDOW_SIZES = ((96, 54), (160, 90), (64, 36), (128, 72), (80, 45))


def window_resizes(resizes: int = 500) -> dict:
    """Open the window (needs a display: Xvfb) and resize it `resizes` times, a frame drawn at
    each size. Run it in a process of its own: it owns the window system for its lifetime."""
    from rendercanvas.auto import RenderCanvas, loop

    from wgpu_lattice.window.window import LatticeWindow, choose_backend

    choose_backend()
    canvas = RenderCanvas(size=WINDOW_SIZES[0], title="soak", update_mode="continuous", max_fps=1000)
    window = LatticeWindow("lattice", WINDOW_SIZES[0], canvas=canvas)
    state = {"resizes": 0, "drawn": None, "sizes": set()}
    samples = [(0, rss_mb())]
    draw = window.loop.draw

    def draw_and_resize() -> None:
        draw()
        if window.renderer is None:  # the first frame only says "compiling"
            return
        size = window.renderer.size
        if size != state["drawn"]:  # a frame at the new size: on to the next
            state["drawn"] = size
            state["sizes"].add(size)
            state["resizes"] += 1
            if state["resizes"] % 10 == 0:
                samples.append((state["resizes"], rss_mb()))
            if state["resizes"] > resizes:
                canvas.close()
                return
            canvas.set_logical_size(*WINDOW_SIZES[state["resizes"] % len(WINDOW_SIZES)])

    canvas.request_draw(draw_and_resize)
    start = time.perf_counter()
    loop.run()
    done = state["resizes"] - 1
    return {
        "resizes": done,
        "sizes": sorted(state["sizes"]),
        "seconds": time.perf_counter() - start,
        **summary(samples, WARMUP_SHARE * done),
    }


def window_resizes_in_subprocess(resizes: int, display: str, timeout: float = 600) -> dict:
    env = {**os.environ, "DISPLAY": display, "RENDERCANVAS_BACKEND": "glfw"}
    env.pop("WAYLAND_DISPLAY", None)
    code = f"import json; from harness.soak import window_resizes; print(json.dumps(window_resizes({resizes})))"
    checkout = Path(__file__).resolve().parent.parent  # where `import harness` finds this folder
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=timeout, cwd=checkout
    )
    if proc.returncode != 0:
        raise RuntimeError(f"window soak failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


class Xvfb:
    """A private X server for the window runs, on a display number of its own."""

    def __init__(self):
        if shutil.which("Xvfb") is None:
            raise RuntimeError("Xvfb is not installed")
        self.display = f":{100 + os.getpid() % 400}"
        self.proc = subprocess.Popen(
            ["Xvfb", self.display, "-screen", "0", "640x480x24", "-nolisten", "tcp"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(1.0)
        if self.proc.poll() is not None:
            raise RuntimeError("Xvfb did not start")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.proc.terminate()
        self.proc.wait(timeout=10)


# --- signal tries ---------------------------------------------------------------------------

# kind -> (command after `wgpu-lattice`, {out} its folder; the file an earlier run leaves there, or
# None for a series)
TRIES = {
    "mp4": ("render --size 64x36 --frames 240 -q -o {out}/clip.mp4", "clip.mp4"),
    "gif": ("render --size 64x36 --frames 240 -q -o {out}/loop.gif", "loop.gif"),
    "png": ("render --size 640x360 --quality high -q -o {out}/still.png", "still.png"),
    "series": ("render --size 64x36 --frames 240 -q -o {out}/f_%03d.png", None),
    "profile": ("profile --size 64x36 --frames 30 --warmup 1 -q --json {out}/p.json --trace {out}/t.json", "p.json"),
}
SERIES_FRAMES = 240  # the series try's --frames
LINE = re.compile(r"^wgpu-lattice: interrupted by (SIGINT|SIGTERM): (.+)$")


def handlers_installed(pid: int) -> bool:
    """Whether a process catches SIGTERM (our handlers are in place: Python alone does not)."""
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    except FileNotFoundError:
        return False
    return False


def _whole(path: Path) -> bool:
    """Whether an output reads back completely."""
    import imageio.v3 as iio
    import imageio_ffmpeg

    try:
        if path.suffix == ".mp4":
            return imageio_ffmpeg.count_frames_and_secs(str(path))[0] > 0
        if path.suffix == ".json":
            json.loads(path.read_text())
            return True
        return iio.imread(path, index=None if path.suffix == ".gif" else 0).size > 0
    except Exception:
        return False


def _start(kind: str, folder: Path) -> subprocess.Popen:
    command, _ = TRIES[kind]
    return subprocess.Popen(
        [sys.executable, "-m", "wgpu_lattice", *command.format(out=folder).split()],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, for a Ctrl-C sent to the group
    )


def _wait(proc: subprocess.Popen, until, limit: float = 30.0) -> float:
    """Poll until `until()` (or the process ends); the seconds it took."""
    start = time.perf_counter()
    while not until() and proc.poll() is None and time.perf_counter() - start < limit:
        time.sleep(0.001)
    return time.perf_counter() - start


def _writing(folder: Path, target: str | None):
    """A test for 'the command has begun writing': a temporary file or a frame of a series."""
    return lambda: any(f.name != target for f in folder.iterdir())


@dataclass
class Prepared:
    kind: str
    folder: Path
    earlier: bytes | None  # the whole output an earlier run left, which the tries must not spoil
    seconds: float | None = None  # the command's run, from its start (measured runs only)
    writing_at: float | None = None  # when it began writing, from its start
    ready_at: float | None = None  # when its handlers were in place, from its start


def prepare(kind: str, folder: Path, measure: bool = True) -> Prepared:
    """Run `kind` once, uninterrupted, in an empty `folder`: the earlier output the tries must keep
    (none for a series, whose frames are removed again), and, measured in a process of its own,
    when each phase began; or (measure=False) quicker, in this process, without the timings."""
    folder.mkdir(parents=True, exist_ok=True)
    for f in folder.iterdir():
        f.unlink()
    command, target = TRIES[kind]
    if not measure:
        from wgpu_lattice.cli import main

        if main(command.format(out=folder).split()) != 0:
            raise RuntimeError(f"{kind}: the first run failed")
        for f in folder.iterdir():
            if f.name != target:
                f.unlink()
        return Prepared(kind, folder, None if target is None else (folder / target).read_bytes())
    start = time.perf_counter()
    proc = _start(kind, folder)
    ready = _wait(proc, lambda: handlers_installed(proc.pid))
    writing = ready + _wait(proc, _writing(folder, None))
    _, err = proc.communicate(timeout=600)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{kind}: the first run failed: {err[-1000:]}")
    earlier = None if target is None else (folder / target).read_bytes()
    if target is None:
        for f in folder.iterdir():
            f.unlink()
    return Prepared(kind, folder, earlier, seconds, writing, ready)


def signal_try(prep: Prepared, sig: int, delay: float, after: str = "ready", folder: Path | None = None) -> dict:
    """One try: run the command in `folder` (default the prepared one; tries that run at once
    need one each), send `sig` `delay` s after its handlers are in place (after = "ready") or
    after it began writing (after = "writing"), and say what happened: "interrupted" or "finished"
    when everything left is as it should be, else "bad" with the reason."""
    kind = prep.kind
    folder = prep.folder if folder is None else folder
    folder.mkdir(parents=True, exist_ok=True)
    _, target = TRIES[kind]
    for f in folder.iterdir():
        f.unlink()
    if prep.earlier is not None:
        (folder / target).write_bytes(prep.earlier)
    proc = _start(kind, folder)
    ready = _wait(proc, lambda: handlers_installed(proc.pid))
    if after == "writing":
        _wait(proc, _writing(folder, target))
    time.sleep(delay)
    try:
        if sig == signal.SIGINT:
            os.killpg(proc.pid, sig)  # as a terminal's Ctrl-C
        else:
            os.kill(proc.pid, sig)  # as `kill`
    except ProcessLookupError:
        pass
    out, err = proc.communicate(timeout=600)
    verdict, why = _verdict(prep, folder, sig, proc.returncode, out, err)
    return {
        "kind": kind,
        "signal": signal.Signals(sig).name,
        "after": after,
        "ready_s": ready,
        "delay_s": delay,
        "rc": proc.returncode,
        "stderr": err,
        "verdict": verdict,
        "why": why,
    }


def _verdict(prep: Prepared, folder: Path, sig: int, rc: int, out: str, err: str) -> tuple[str, str]:
    earlier = prep.earlier
    _, target = TRIES[prep.kind]
    files = sorted(f.name for f in folder.iterdir())
    temporary = [f for f in files if ".part" in f]
    if temporary:
        return "bad", f"temporary files left: {temporary}"
    if rc in (0, -sig):  # finished first; -sig: the signal came as the interpreter was exiting
        if "wrote" not in out and prep.kind != "profile":
            return "bad", f"exit status {rc} without saying what it wrote: {err.strip()[-800:]!r}"
        if target is None and len(files) != SERIES_FRAMES:
            return "bad", f"exit status {rc} but {len(files)} of {SERIES_FRAMES} frames"
        broken = [f for f in files if not _whole(folder / f)]
        if broken:
            return "bad", f"exit status {rc} but {broken} not whole"
        return "finished", "finished before the signal was acted on" + (" (then killed by it)" if rc else "")
    if rc != 128 + sig:
        return "bad", f"exit status {rc}, not {128 + sig}: {err.strip()[-800:]!r}"
    lines = err.strip().splitlines()
    if len(lines) != 1 or not (m := LINE.match(lines[0])) or m.group(1) != signal.Signals(sig).name:
        return "bad", f"not one line naming the signal: {err.strip()[-800:]!r}"
    said = m.group(2)
    if target is None:  # a series: the frames it says it kept, each whole, and no others
        kept = re.match(r"kept (no|\d+) frames?", said)
        count = 0 if kept is None or kept.group(1) == "no" else int(kept.group(1))
        if kept is None and said != "nothing written":
            return "bad", f"says {said!r}"
        if count != len(files):
            return "bad", f"says {said!r}, but {len(files)} files are there"
        broken = [f for f in files if not _whole(folder / f)]
        return ("bad", f"cut frames: {broken}") if broken else ("interrupted", said)
    if prep.kind == "profile":  # the JSON, then the trace: what it says it kept is whole, the rest as it was
        for name in ("p.json", "t.json"):
            path = folder / name
            if f"{folder}/{name}" in said:
                if not _whole(path):
                    return "bad", f"says it kept {name}, which is not whole"
            elif name == "p.json" and path.read_bytes() != earlier:
                return "bad", "p.json changed though it was not kept"
            elif name == "t.json" and path.exists():
                return "bad", "t.json was written though it was not kept"
        return "interrupted", said
    if (folder / target).read_bytes() != earlier:
        return "bad", f"the earlier {target} changed"
    if said != "nothing written" and f"the earlier {target} is kept" not in said:
        return "bad", f"does not say the earlier {target} is kept: {said!r}"
    return "interrupted", said


def random_delays(n: int, span: float, seed: int | None = None) -> list[float]:
    rng = random.Random(seed)
    return [rng.uniform(0.0, span) for _ in range(n)]
