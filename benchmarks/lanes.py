"""Lane efficiency: how busy SIMD groups of 32 and 64 lanes (and lavapipe's 8) are kept by each pass
of a frame, from each invocation's own map() evaluations (render/lanes.py), with tracing in one
loop against tracing in phases (the `phases` knob, render/phases.py); and the frame's time on this
adapter, the variants taking turns.

    python benchmarks/lanes.py                                 # lattice, 640x360 and 1920x1080
    python benchmarks/lanes.py --scenes lattice lattice-ggx --sizes 3840x2160 --phases 0 8
    python benchmarks/lanes.py --as-gpu --sizes 320x180 --phases 8 --knob edge_samples=1

A pass's efficiency is the lanes' work over what their groups spent (each loop as long as its
longest lane); the frame's is over every pass together. The time is the frame's wall-clock ms
(render and wait, no readback), the median over rounds of each round's least of `--tries`.
Prints a table; writes benchmarks/results/lanes.json.
"""

from __future__ import annotations

import numpy as np

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.measure.accuracy import parse_variant
from wgpu_lattice.render import lanes, limits
from wgpu_lattice.scene.rules import SceneError

try:  # python -m benchmarks.lanes, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/lanes.py from anywhere
    import common

WIDTHS = (8, 32, 64)


def frame_efficiency(counts: dict[str, np.ndarray], width: int) -> float:
    """Every pass's lanes together: their work over what their groups spent."""
    work = spent = 0.0
    for c in counts.values():
        if len(c):
            e = lanes.efficiency(c, width)
            w = float(c.sum())
            work, spent = work + w, spent + (w / e if w else 0.0)
    return work / spent if spent else 1.0


def measure(scene, size, time_s: float) -> dict:
    """The lane counts of one frame at `time_s`: efficiency per pass and for the frame, per width."""
    with lanes.counting():
        renderer = Renderer(scene, size)
    renderer.render(time_s)
    renderer.read()
    counts = lanes.read(renderer)
    passes = {name: {str(w): lanes.efficiency(c, w) for w in WIDTHS} for name, c in counts.items() if len(c)}
    evals = {name: int(c.sum()) for name, c in counts.items()}
    return {
        "frame": {str(w): frame_efficiency(counts, w) for w in WIDTHS},
        "passes": passes,
        "evals": evals,
        "invocations": {name: len(c) for name, c in counts.items()},
    }


def main(argv=None) -> int:
    p = common.parser(__doc__, out="lanes.json")
    p.add_argument("--scenes", nargs="+", default=["lattice"])
    p.add_argument("--quality", default="medium")
    p.add_argument("--phases", nargs="+", type=int, default=[0, 8], help="the phases knob's values compared")
    common.add_sizes(p, [(640, 360), (1920, 1080)])
    common.add_times(p, (2.0, 30.0))
    common.add_rounds(p, 5)
    p.add_argument("--tries", type=int, default=2)
    p.add_argument("--knob", action="append", default=[], metavar="NAME=VALUE", help="a quality knob over the preset's")
    p.add_argument(
        "--as-gpu",
        action="store_true",
        help="trace in phases on this adapter as on a GPU's wide SIMD groups (limits.wide_simd)",
    )
    args = p.parse_args(argv)
    if args.as_gpu:
        limits.wide_simd = lambda _info: True
    try:
        knobs = parse_variant(f"lanes={args.quality}:{','.join(args.knob)}")[2]  # as clip_table's --variant
    except (ValueError, SceneError) as err:
        p.error(str(err))
    rows, results = [], []
    for name in args.scenes:
        base = load_scene(name).with_quality(args.quality).with_knobs(**knobs)
        for size in args.sizes:
            variants = {k: base.with_knobs(phases=k) for k in args.phases}
            renderers = {k: Renderer(s, size) for k, s in variants.items()}
            for r in renderers.values():  # the driver's own compile, at the first dispatch, untimed
                common.frame_ms(r, args.times)
            turns = {k: (lambda r=r: common.frame_ms(r, args.times)) for k, r in renderers.items()}
            ms = common.timed_in_turns(turns, args.rounds, args.tries)
            for k, scene in variants.items():
                at = [measure(scene, size, t) for t in args.times]
                frame = {w: float(np.mean([a["frame"][str(w)] for a in at])) for w in WIDTHS}
                names = [n for n in at[-1]["passes"] if all(n in a["passes"] for a in at)]
                passes = {n: {w: float(np.mean([a["passes"][n][str(w)] for a in at])) for w in WIDTHS} for n in names}
                results.append({"scene": name, "size": list(size), "phases": k, "ms": ms[k], "frame": frame,
                                "passes": passes, "per_time": at})  # fmt: skip
                shown = "  " + ", ".join(f"{n} {v[32]:.2f}" for n, v in passes.items())
                rows.append([name, common.size_text(size), k, ms[k], ms[k] / ms[args.phases[0]],
                             frame[8], frame[32], frame[64], shown])  # fmt: skip
    columns = [("scene", "<16"), ("size", "<11"), ("phases", ">6"), ("ms", "10.1f"), ("x first", "9.3f"),
               ("8 wide", "8.2f"), ("32 wide", "9.2f"), ("64 wide", "9.2f"), ("  passes, 32 wide", "<")]  # fmt: skip
    print(common.table(columns, rows))
    fields = {"as_gpu": args.as_gpu, "knobs": knobs, "times": list(args.times), "rounds": args.rounds, "rows": results}
    common.write_json(args.out, common.report(common.adapter(), **fields))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
