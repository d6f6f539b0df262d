"""A frame against its floor, and against `seed`: on this adapter, how far the default frame is from
the time its own map() evaluations take when every lane of a SIMD group runs alike (the adapter's
coherent rate), and how much faster it is than the seed's choices, each shaded built-in scene.

    python benchmarks/floor.py                          # 640x360, every shaded built-in scene
    python benchmarks/floor.py --sizes 640x360 1280x720 --scenes lattice lattice-lambert

The coherent rate is measured in the same run: the probes' tracer (wgpu_lattice.march) over N
identical rays down the tunnel, so every lane takes the same steps, at two N; the rate is the
extra steps over the extra time (the upload and readback cancel). A frame's floor is its map()
evaluations (the statistics', counted by a Renderer of their own) at that rate; the frames timed
compile the statistics out, as `render` and the exporter do. The frames (render and wait, no readback) and the
probes take turns; each figure is the median over rounds of each round's least of `--tries`.
Prints a table; writes benchmarks/results/floor.json.
"""

from __future__ import annotations

import time

import numpy as np

from wgpu_lattice import Renderer, load_scene, march
from wgpu_lattice.scene.model import builtin_names

try:  # python -m benchmarks.floor, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/floor.py from anywhere
    import common

RAYS = (1 << 16, 1 << 18)  # the two batches of identical rays


def shaded_scenes() -> list[str]:
    return [n for n in builtin_names() if load_scene(n).view["mode"] == "shaded"]


def coherent_rate(scene, t: float, rounds: int, tries: int) -> tuple[float, int]:
    """The map() evaluations a second of identical rays (the slope between the two batches), and
    the steps one such ray takes."""
    origin, direction = np.array([0.05, 0.03, 0.0]), np.array([0.02, 0.01, 1.0]) / np.sqrt(1.0005)
    batches = {n: (np.tile(origin, (n, 1)), np.tile(direction, (n, 1))) for n in RAYS}
    steps = int(march(*batches[RAYS[0]], time=t, scene=scene).steps[0])

    def timed(n: int) -> float:
        t0 = time.perf_counter()
        march(*batches[n], time=t, scene=scene)
        return time.perf_counter() - t0

    seconds = common.timed_in_turns({n: (lambda n=n: timed(n)) for n in RAYS}, rounds, tries)
    return steps * (RAYS[1] - RAYS[0]) / (seconds[RAYS[1]] - seconds[RAYS[0]]), steps


def scene_parser(doc: str, out: str):
    """The arguments of a script timing the shaded scenes' frames: --scenes, --sizes, --times,
    --rounds and --tries."""
    p = common.parser(doc, out=out)
    p.add_argument("--scenes", nargs="+", default=None, help="default: every shaded built-in scene")
    common.add_sizes(p, [(640, 360)])
    common.add_times(p, (2.0, 30.0))
    common.add_rounds(p, 5)
    p.add_argument("--tries", type=int, default=2)
    return p


def main(argv=None) -> int:
    args = scene_parser(__doc__, "floor.json").parse_args(argv)
    rows, results = [], []
    for name in args.scenes or shaded_scenes():
        scene = load_scene(name)
        rate, steps = coherent_rate(scene, args.times[0], args.rounds, args.tries)
        for size in args.sizes:
            # timed as `render` and the exporter run them, the statistics compiled out; counted apart
            renderers = {q: Renderer(scene.with_quality(q), size, stats=False) for q in ("medium", "seed")}
            counting = Renderer(scene.with_quality("medium"), size)
            ms = common.timed_in_turns(
                {q: (lambda r=r: common.frame_ms(r, args.times)) for q, r in renderers.items()}, args.rounds, args.tries
            )
            evals = []
            for t in args.times:
                counting.render(t)
                evals.append(sum(counting.stats().evals.values()))
            floor_ms = 1000 * float(np.mean(evals)) / rate
            row = {"scene": name, "size": list(size), "medium_ms": ms["medium"], "seed_ms": ms["seed"],
                   "x_seed": ms["seed"] / ms["medium"], "evals": float(np.mean(evals)), "rate": rate,
                   "ray_steps": steps, "floor_ms": floor_ms, "x_floor": ms["medium"] / floor_ms}  # fmt: skip
            results.append(row)
            rows.append([name, common.size_text(size), ms["medium"], ms["seed"], row["x_seed"], row["evals"] / 1e6,
                         rate / 1e6, floor_ms, row["x_floor"]])  # fmt: skip
    columns = [("scene", "<18"), ("size", "<10"), ("medium ms", "11.1f"), ("seed ms", "9.1f"), ("x seed", "8.2f"),
               ("M evals", "9.2f"), ("M evals/s", "11.1f"), ("floor ms", "10.1f"), ("x floor", "9.2f")]  # fmt: skip
    print(common.table(columns, rows))
    fields = {"times": list(args.times), "rounds": args.rounds, "rays": list(RAYS), "rows": results}
    common.write_json(args.out, common.report(common.adapter(), **fields))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
