"""What the window's governor chooses on this machine: the settings and frame times of an adaptive
window (no --quality) at each size, a few seconds each. Table and JSON.

    xvfb-run -a python -m benchmarks.window_fit [--sizes 320x180,960x540] [--seconds 8] [--out FILE]

Each size opens a real glfw window (a display is needed: xvfb-run gives one, at FALLBACK_HZ since
Xvfb names no refresh rate) on the default scene and records, frame by frame, the governor's rung
and the wall time between draws; it prints the rungs it went through, the one it ended on, the
median frame time at that rung, what it said, and the time a move took (the Renderer rebuilt).
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from wgpu_lattice.window.backend import choose_backend
from wgpu_lattice.window.window import LatticeWindow

try:  # python -m benchmarks.window_fit, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/window_fit.py from anywhere: its folder is on sys.path
    import common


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
    p = common.parser(__doc__, "window_fit.json")
    p.add_argument("--sizes", default="320x180,960x540", help="WxH,... (default 320x180,960x540)")
    p.add_argument("--seconds", type=float, default=8.0)
    args = p.parse_args(argv)
    rows = [fit(common.parse_size(s), args.seconds) for s in args.sizes.split(",")]
    a = common.adapter()
    print(f"the adaptive window on {a['name']} ({a['backend']}), {args.seconds:g} s a size")
    heads = ["size", "budget", "frames", "rungs taken", "ended at", "frame ms there", "a move's rebuild ms", "said"]
    cells = []
    for r in rows:
        ms = "-" if r["final_frame_ms"] is None else f"{r['final_frame_ms']:.1f}"
        rebuild = "/".join(f"{m['ms']:.0f}" for m in r["moves"]) or "-"
        cells.append([common.size_text(r["size"]), f"{r['budget_fps']:g} fps", str(r["frames"]),
                      " > ".join(r["rungs"]), r["final"], ms, rebuild, "; ".join(r["said"]) or "-"])  # fmt: skip
    print(common.markdown(heads, cells))
    common.write_json(args.out, common.report(a, seconds=args.seconds, rows=rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
