"""The soak: long runs with their resident memory sampled, and signals at random points. A table and
JSON.

    python -m benchmarks.soak                   # the full soak (about 8 minutes on 2 cores)
    python -m benchmarks.soak --tries 5 --frames 2000 --export-frames 300 --resizes 50

- one Renderer for 10,000 frames at 32x18 (render, read back, step counts);
- an MP4 and a GIF export of 2,000 frames at 160x90;
- 500 window resizes under Xvfb (one frame drawn at each size);
- signal tries, at least 20 per format (MP4, GIF, single PNG, PNG series, profile JSON and trace)
  at a random point of the whole run, 20 more in the first 0.3 s after the handlers are in place
  (the imports), and 20 of the window; SIGINT and SIGTERM in turn.

Each long run must gain no more than soak.GROWTH_BOUND_MB of resident memory after its warm-up
(the first tenth); every signal try must end interrupted or finished, never "bad". The shared code
is harness/soak.py, which tests/project/test_soak.py and tests/cli/test_signals.py run briefly in CI.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:  # python -m benchmarks.soak, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/soak.py from anywhere: its folder is on sys.path
    import common

try:  # harness/ is the checkout's, beside benchmarks/: run from the checkout root as a module
    from harness import soak
except ModuleNotFoundError:
    raise SystemExit("run this from the checkout root: python -m benchmarks.soak") from None

SIGNALS = (signal.SIGINT, signal.SIGTERM)
KEPT_SAMPLES = 100  # memory samples per run in the JSON (evenly spaced, the last always)


def thinned(samples: list) -> list:
    step = max(len(samples) // KEPT_SAMPLES, 1)
    return samples[::step] if (len(samples) - 1) % step == 0 else [*samples[::step], samples[-1]]


def window_try(display: str, sig: int, delay: float) -> dict:
    env = {**os.environ, "DISPLAY": display, "RENDERCANVAS_BACKEND": "glfw"}
    env.pop("WAYLAND_DISPLAY", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "wgpu_lattice", "run", "--size", "96x54"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    start = time.perf_counter()
    while not soak.handlers_installed(proc.pid) and proc.poll() is None and time.perf_counter() - start < 20:
        time.sleep(0.001)
    time.sleep(delay)
    (os.killpg if sig == signal.SIGINT else os.kill)(proc.pid, sig)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        return {"kind": "window", "signal": signal.Signals(sig).name, "delay_s": delay, "rc": None,
                "verdict": "bad", "why": "did not close"}  # fmt: skip
    name = signal.Signals(sig).name
    good = proc.returncode == 128 + sig and err in (
        f"wgpu-lattice: interrupted by {name}: closed the window\n",
        f"wgpu-lattice: interrupted by {name}: nothing written\n",
    )
    return {
        "kind": "window",
        "signal": name,
        "delay_s": delay,
        "rc": proc.returncode,
        "verdict": "interrupted" if good else "bad",
        "why": err.strip()[-300:],
    }


def main(argv=None) -> int:
    p = common.parser(__doc__, "soak.json")
    common.add_frames(p, 10_000, "frames through one Renderer")
    p.add_argument("--export-frames", type=int, default=2000, help="frames of each export")
    p.add_argument("--resizes", type=int, default=500, help="window resizes")
    p.add_argument("--tries", type=int, default=20, help="signal tries per format (and for imports, window)")
    args = p.parse_args(argv)
    rng = random.Random()
    runs = {}

    common.note("  renderer ...")
    runs["renderer"] = soak.renderer_run(args.frames, (32, 18), every=max(args.frames // 100, 1))
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".mp4", ".gif"):
            common.note(f"  {suffix} export ...")
            runs[suffix[1:]] = soak.export_run(suffix, args.export_frames, (160, 90), tmp)
    tries = []
    with soak.Xvfb() as server:
        common.note("  window resizes ...")
        runs["window"] = soak.window_resizes_in_subprocess(args.resizes, server.display)
        common.note("  window signals ...")
        for k in range(args.tries):
            tries.append(window_try(server.display, SIGNALS[k % 2], rng.uniform(0.0, 3.0)))
    with tempfile.TemporaryDirectory() as tmp:
        for kind in soak.TRIES:
            common.note(f"  {kind} signals ...")
            prep = soak.prepare(kind, Path(tmp) / kind)
            for k in range(args.tries):
                tries.append(soak.signal_try(prep, SIGNALS[k % 2], rng.uniform(0.0, prep.seconds)))
            if kind == "mp4":
                for k in range(args.tries):
                    result = soak.signal_try(prep, SIGNALS[k % 2], rng.uniform(0.0, 0.3))
                    result["kind"] = "imports"
                    if result["verdict"] == "finished":  # it cannot finish in 0.3 s
                        result["verdict"] = "bad"
                    tries.append(result)

    adapter = common.adapter()
    print(f"{common.adapter_line(adapter)}; resident memory, MiB")
    print(tables(runs, tries, args))
    for t in tries:
        t.pop("stderr", None)
    for r in runs.values():
        r["samples"] = thinned(r["samples"])
    common.write_json(args.out, common.report(adapter, bound_mb=soak.GROWTH_BOUND_MB, runs=runs, tries=tries))
    ok = all(r["within_bound"] for r in runs.values()) and not any(t["verdict"] == "bad" for t in tries)
    return 0 if ok else 1


def tables(runs: dict, tries: list[dict], args) -> str:
    """The runs' memory, the signal tries' verdicts, and what went bad."""
    lines = [f"bound: at most {soak.GROWTH_BOUND_MB:g} MiB gained after the first tenth of each run"]
    lengths = {
        "renderer": f"{args.frames} frames",
        "mp4": f"{args.export_frames} frames",
        "gif": f"{args.export_frames} frames",
        "window": f"{runs['window']['resizes']} resizes",
    }
    columns = [("run", "<10"), ("length", ">16"), ("s", "8.1f"), ("start", "8.1f"), ("baseline", "10.1f"),
               ("peak", "8.1f"), ("end", "8.1f"), ("growth", "8.1f"), ("", "<2"), ("ok", "<3")]  # fmt: skip
    cells = [(name, lengths[name], r["seconds"], r["start_mb"], r["baseline_mb"], r["peak_mb"], r["end_mb"],
              r["growth_mb"], "", "yes" if r["within_bound"] else "NO") for name, r in runs.items()]  # fmt: skip
    lines += [common.table(columns, cells), ""]
    columns = [("signal tries", "<12"), ("tries", ">7"), ("interrupted", ">13"), ("finished", ">10"), ("bad", ">6")]
    cells = []
    for kind in ["window", *soak.TRIES, "imports"]:
        mine = [t for t in tries if t["kind"] == kind]
        cells.append(
            (kind, len(mine), *(sum(t["verdict"] == v for t in mine) for v in ("interrupted", "finished", "bad")))
        )
    lines.append(common.table(columns, cells))
    for t in tries:
        if t["verdict"] == "bad":
            lines.append(f"bad: {t['kind']} {t['signal']} after {t['delay_s']:.2f} s, exit {t['rc']}: {t['why']}")
    ready = [t["ready_s"] for t in tries if "ready_s" in t]
    if ready:
        lines.append(
            f"handlers in place {min(ready) * 1000:.0f} to {max(ready) * 1000:.0f} ms after the process started"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
