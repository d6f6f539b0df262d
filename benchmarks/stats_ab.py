"""The march statistics' cost: frames with them counted or compiled out (Renderer(stats=...)),
their counts and the refine list summed per invocation or over subgroups (WGPU_LATTICE_SUBGROUPS),
taking turns in one process.

    python benchmarks/stats_ab.py                              # the default scene at 640x360
    python benchmarks/stats_ab.py --scenes lattice lattice-lambert --quality high

Variants: counted and compiled out, each with each invocation's own atomics ("plain") and,
where the device has subgroup operations, one lane's a subgroup ("subgroups"). Per round each
renders each time `--tries` times, each frame waited for: `frame ms` is render() and read() of
the image (and stats() where counted: the readback, and on a CPU adapter numpy's sum of the
records), `gpu ms` the frame's passes alone (readback=False), and `cpu ms` the process's CPU time
over those (on a CPU adapter, the passes' work on all its threads, which a busy machine slows far
less than the wall clock). The median over rounds of the least is reported with the ratio to the
first variant; every variant's image is checked against the first's, bit for bit. Prints a table
and writes the JSON (--out, default benchmarks/results/stats-ab.json).
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.render import gpu

try:  # python -m benchmarks.stats_ab, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/stats_ab.py from anywhere: its folder is on sys.path
    import common


def variants() -> list[tuple[str, bool, bool]]:
    """(name, counted, subgroups) of each variant this device can run."""
    lanes = [False, True] if gpu.has_feature("subgroup") else [False]
    return [
        (f"{'counted' if counted else 'compiled out'}, {'subgroups' if sub else 'plain'}", counted, sub)
        for sub in lanes
        for counted in (True, False)
    ]


def renderer_for(scene, size, counted: bool, subgroups: bool) -> Renderer:
    os.environ[gpu.SUBGROUPS_ENV] = "on" if subgroups else "off"  # read as the Renderer is made
    try:
        return Renderer(scene, size, stats=counted)
    finally:
        os.environ.pop(gpu.SUBGROUPS_ENV)


CLOCKS = {"frame": time.perf_counter, "gpu": time.perf_counter, "cpu": time.process_time}  # what each mode times


def frame_ms(r: Renderer, t: float, mode: str) -> float:
    clock = CLOCKS[mode]
    t0 = clock()
    n = r.render(t, readback=mode == "frame")
    if mode == "frame":
        r.read(n)
        if r.plan.stats:
            r.stats(n)
    else:
        r.wait()
    return 1000 * (clock() - t0)


def measure(scene, size, args) -> list[dict]:
    made = {name: (renderer_for(scene, size, c, s), c, s) for name, c, s in variants()}

    def a_round(r: Renderer, mode: str) -> float:
        frame_ms(r, args.times[0], mode)
        return statistics.mean(common.least(lambda t=t: frame_ms(r, t, mode), args.tries) for t in args.times)

    timed = {(name, mode): (lambda r=r, m=mode: a_round(r, m)) for name, (r, _, _) in made.items() for mode in CLOCKS}
    got = common.timed_in_turns(timed, args.rounds)
    first = next(iter(made))
    images = {}
    for name, (r, _, _) in made.items():
        r.render(args.times[0])
        images[name] = r.read()
    rows = []
    for name, (_, counted, sub) in made.items():
        row = {"scene": scene.name, "variant": name, "counted": counted, "subgroups": sub}
        for mode in CLOCKS:
            row[f"{mode}_ms"] = got[(name, mode)]
            row[f"{mode}_ratio"] = got[(name, mode)] / got[(first, mode)]
        rows.append({**row, "same_pixels": bool(np.array_equal(images[name], images[first]))})
    return rows


def main(argv=None) -> int:
    p = common.parser(__doc__, "stats-ab.json")
    p.add_argument("--scenes", nargs="+", default=["lattice"])
    p.add_argument("--quality", default=None, help="a preset for every scene (default: each scene's own)")
    common.add_size(p, (640, 360))
    common.add_times(p)
    common.add_rounds(p, 6)
    p.add_argument("--tries", type=int, default=2, help="frames at each time a round; the least counts")
    args = p.parse_args(argv)
    rows = []
    for name in args.scenes:
        scene = load_scene(name)
        rows += measure(scene.with_quality(args.quality) if args.quality else scene, args.size, args)
    a = common.adapter()
    load = os.getloadavg()
    print(f"{common.adapter_line(a)}; {common.size_text(args.size)}, T = {args.times}, "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")  # fmt: skip
    columns = [("scene", "<16"), ("variant", "<24")]
    for mode in CLOCKS:
        columns += [(f"{mode} ms", "9.2f"), ("x first", "8.3f")]
    figures = [f"{m}_{k}" for m in CLOCKS for k in ("ms", "ratio")]
    cells = [(r["scene"], r["variant"], *(r[f] for f in figures), str(r["same_pixels"])) for r in rows]
    print(common.table([*columns, ("same pixels", ">12")], cells))
    report = common.report(a, size=list(args.size), times=args.times, rounds=args.rounds, tries=args.tries, rows=rows)
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
