"""Presets timed side by side against `seed`, taking turns in one process, with their still FLIP.

    python -m benchmarks.side_by_side --sizes 160x90 640x360 --scenes lattice lattice-ggx
    python -m benchmarks.side_by_side --variant old=medium:epsilon=0.1,normal_epsilon=0.1,specular_aa=1,min_height=1

For each size and scene every row renders whole frames (render, then wait) in turn, `--reps`
rounds, alternating the times 2 and 30 s; a row's figure is the median of its frames. Below
640x360 there are more rounds, as many more as keep the pixels timed the same (16 times as many at
160x90, where a frame takes 15 ms and one scheduling hiccup moved a median of 5 by 10%). Two clocks
are kept: the wall clock, and the process's CPU time. On a software adapter (lavapipe renders on
this process's own threads) the CPU time is the work a frame took, and it hardly moves when other
programs load the machine, where the wall clock does; on a GPU only the wall clock means anything.
FLIP is the mean over the two times against the `reference` preset (image_error.flip_error).
`--variant NAME=BASE:knob=v,...` adds a row as benchmarks/clip_table.py does. Writes
benchmarks/results/side_by_side.json (or --out).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from wgpu_lattice import Renderer
from wgpu_lattice.measure import image_error
from wgpu_lattice.measure.accuracy import parse_variant
from wgpu_lattice.scene.model import load

try:  # python -m benchmarks.side_by_side, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/side_by_side.py from anywhere: its folder is on sys.path
    import common

TIMES = (2.0, 30.0)
SIZES = ("160x90", "320x180", "640x360", "1280x720", "1920x1080")


def rows_for(scene, presets, extra) -> dict:
    rows = {name: scene.with_quality(name) for name in presets}
    rows.update({name: scene.with_quality(base).with_knobs(**knobs) for name, base, knobs in extra})
    return rows


def still(scene, size, t) -> np.ndarray:
    r = Renderer(scene, size)
    r.render(t)
    return r.read()[..., :3]


def rounds(size, reps: int) -> int:
    """`reps` rounds at 640x360 and above, more below: the same pixels timed, up to 16 times as many."""
    return reps * min(16, max(1, round(640 * 360 / (size[0] * size[1]))))


def measure(scene, size, rows: dict, reps: int) -> dict:
    """Each row's FLIP against the reference and its median wall and CPU ms, the rows taking turns."""
    reference = [still(scene.with_quality("reference"), size, t) for t in TIMES]
    renderers = {name: Renderer(s, size) for name, s in rows.items()}
    out = {}
    for name, r in renderers.items():
        images = []
        for t in TIMES:
            r.render(t)
            images.append(r.read()[..., :3])
        flips = [image_error.flip_error(a, b) for a, b in zip(reference, images, strict=True)]
        out[name] = {"flip": float(np.mean(flips))}
        r.render(TIMES[0], readback=False)  # warm
        r.wait()
    wall = {name: [] for name in renderers}
    cpu = {name: [] for name in renderers}
    for k, name in common.turn_order(renderers, reps):  # one frame a round: its time is the least
        w0, c0 = time.perf_counter(), time.process_time()
        renderers[name].render(TIMES[k % 2] + 0.01 * k, readback=False)
        renderers[name].wait()
        wall[name].append(time.perf_counter() - w0)
        cpu[name].append(time.process_time() - c0)
    for name in renderers:
        out[name]["wall_ms"] = 1000.0 * common.median_of_least(wall[name])
        out[name]["cpu_ms"] = 1000.0 * common.median_of_least(cpu[name])
    return out


def main(argv=None) -> int:
    p = common.parser(__doc__, "side_by_side.json")
    p.add_argument("--sizes", nargs="+", default=list(SIZES), help="WxH ... (default: 160x90 to 1920x1080)")
    p.add_argument("--scenes", nargs="+", default=["lattice", "lattice-ggx"])
    p.add_argument("--presets", nargs="+", default=["seed", "low", "medium", "high"])
    p.add_argument("--variant", action="append", default=[], metavar="NAME=BASE:knob=v,...")
    p.add_argument(
        "--reps", type=int, default=7, help="rounds of frames at 640x360 and up, the rows taking turns (default 7)"
    )
    args = p.parse_args(argv)
    try:
        extra = [parse_variant(v) for v in args.variant]
        sizes = [common.parse_size(s) for s in args.sizes]
    except (ValueError, argparse.ArgumentTypeError) as err:
        print(f"side_by_side: {err}", file=sys.stderr)
        return 2
    if "seed" not in args.presets:
        args.presets.insert(0, "seed")
    adapter = common.adapter()
    print(f"{common.adapter_line(adapter)}; {args.reps} rounds (more below 640x360), rows taking turns")
    columns = [("size", "<11"), ("scene", "<13"), ("row", "<14"), ("cpu ms", "9.1f"), ("wall ms", "9.1f"),
               ("x seed", "8.2f"), ("FLIP", "9.4f"), ("/ seed", "8.2f")]  # fmt: skip
    print(common.heading(columns))
    results = []
    for size in sizes:
        for name in args.scenes:
            scene = load(name)
            got = measure(scene, size, rows_for(scene, args.presets, extra), rounds(size, args.reps))
            seed = got["seed"]
            for row, m in got.items():
                line = {"size": list(size), "scene": name, "row": row, **m, "rounds": rounds(size, args.reps),
                        "faster_than_seed": seed["cpu_ms"] / m["cpu_ms"],
                        "flip_over_seed": m["flip"] / seed["flip"]}  # fmt: skip
                results.append(line)
                cells = (common.size_text(size), name, row, m["cpu_ms"], m["wall_ms"], line["faster_than_seed"],
                         m["flip"], line["flip_over_seed"])  # fmt: skip
                print(common.line(columns, cells), flush=True)
    report = common.report(adapter, reps=args.reps, times=list(TIMES), rows=results,
                           variants={n: {"base": b, "knobs": k} for n, b, k in extra})  # fmt: skip
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
