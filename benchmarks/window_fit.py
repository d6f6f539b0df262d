"""What the window's governor chooses on this machine: the settings and frame times of an adaptive
window (no --quality) at each size, a few seconds each. Table and JSON.

    xvfb-run -a python -m benchmarks.window_fit [--sizes 320x180,960x540] [--seconds 8] [--out FILE]

Each size opens a real glfw window (a display is needed: xvfb-run gives one, at FALLBACK_HZ since
Xvfb names no refresh rate) on the default scene and records, frame by frame, the governor's rung
and the wall time between draws; it prints the rungs it went through, the one it ended on, the
median frame time at that rung, what it said, and the time a move took (the Renderer rebuilt).
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np

from wgpu_lattice.render import gpu
from wgpu_lattice.window.backend import choose_backend
from wgpu_lattice.window.window import LatticeWindow

HERE = Path(__file__).resolve().parent


def size_arg(text: str) -> tuple[int, int]:
    width, height = text.lower().split("x")
    return int(width), int(height)


def fit(size, seconds: float) -> dict:
    module = choose_backend("glfw")
    said = []
    window = LatticeWindow("lattice", size, backend=module, report=lambda line, _error=False: said.append(line))
    frames, moves, start = [], [], time.perf_counter()
    draw, rebuild = window.loop.draw, window.rebuild

    def timed_draw():
        draw()
        now = time.perf_counter()
        frames.append((now - start, window.governor.rung, window.governor.setting.label()))
        if now - start > seconds:
            window.canvas.close()

    def timed_rebuild(*args, **kwargs):
        t0 = time.perf_counter()
        ok = rebuild(*args, **kwargs)
        moves.append(
            {"at_s": t0 - start, "to": window.governor.setting.label(), "ms": (time.perf_counter() - t0) * 1e3}
        )
        return ok

    window.rebuild = timed_rebuild
    window.canvas.request_draw(timed_draw)
    try:
        module.loop.run()
    finally:
        window.finish()
    final = frames[-1][1]
    at_final = [b[0] - a[0] for a, b in itertools.pairwise(frames) if a[1] == b[1] == final]
    return {
        "size": list(size),
        "budget_fps": window.governor.budget_fps,
        "frames": len(frames),
        "rungs": [label for i, (_, _, label) in enumerate(frames) if i == 0 or frames[i - 1][2] != label],
        "final": frames[-1][2],
        "final_frame_ms": float(np.median(at_final) * 1000) if at_final else None,
        "moves": moves,
        "said": said,
        "title": window.title.text,
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", default="320x180,960x540")
    p.add_argument("--seconds", type=float, default=8.0)
    p.add_argument("--out", type=Path, default=HERE / "results" / "window_fit.json")
    args = p.parse_args(argv)
    rows = [fit(size_arg(s), args.seconds) for s in args.sizes.split(",")]
    info = gpu.adapter().info
    adapter = f"{info.get('device', '')} ({info.get('backend_type', '')})"
    print(f"the adaptive window on {adapter}, {args.seconds:g} s a size")
    print("| size | budget | frames | rungs taken | ended at | frame ms there | a move's rebuild ms | said |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        ms = "-" if r["final_frame_ms"] is None else f"{r['final_frame_ms']:.1f}"
        rebuild = "/".join(f"{m['ms']:.0f}" for m in r["moves"]) or "-"
        print(
            f"| {r['size'][0]}x{r['size'][1]} | {r['budget_fps']:g} fps | {r['frames']} | {' > '.join(r['rungs'])} "
            f"| {r['final']} | {ms} | {rebuild} | {'; '.join(r['said']) or '-'} |"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"adapter": adapter, "seconds": args.seconds, "rows": rows}, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
