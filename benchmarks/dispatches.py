"""Where the default frame's time goes against `seed`'s: each of its dispatches alone (the march
pass's cone, main and fill dispatches, then the refine pass), beside the two whole frames, each
shaded built-in scene, on this machine's adapter.

    python benchmarks/dispatches.py                          # 640x360, every shaded built-in scene
    python benchmarks/dispatches.py --sizes 1280x720 --scenes lattice-lambert lambert-sphere

A dispatch is timed in a frame of its own that carries only it (MarchPass.dispatching, or the
refine pass alone), after an untimed whole frame at the same time, so that it reads what that
frame left (the cone stops, the traced pixels, the refine list) as it would in a frame; `empty`
is a frame with no pass, what every frame costs. Where the adapter traces in phases (a GPU),
`main` carries the phases, thickness and shading dispatches of the march pass's rays too, and the
refine pass is not timed alone: its phases' lists start where the march pass's prepare leaves them,
which a frame of the refine pass alone skips. Each row gives the wall clock and the process's
CPU time (lavapipe and llvmpipe spend it on this process's own threads, so it is steadier under
load), the statistics compiled out as `render` runs them; the rows take turns, each figure the
median over rounds of each round's least of `--tries`. Prints a table; writes
benchmarks/results/dispatches.json.
"""

from __future__ import annotations

import time

from wgpu_lattice import Renderer, load_scene

try:  # python -m benchmarks.dispatches, or the checkout on sys.path
    from benchmarks import common
    from benchmarks.floor import scene_parser, shaded_scenes
except ImportError:  # python benchmarks/dispatches.py from anywhere
    import common
    from floor import scene_parser, shaded_scenes


def frame_timer(renderer: Renderer, times, passes=None, dispatches=None, primed: bool = False):
    """A measure of (wall ms, CPU ms) a frame: the renderer's frames at `times`, each limited to
    `passes` and the march pass to `dispatches`, each after an untimed whole frame where `primed`."""

    def run() -> tuple[float, float]:
        wall = cpu = 0.0
        for t in times:
            if primed:
                renderer.march.dispatching(None)
                renderer.render(t, readback=False)
                renderer.wait()
            renderer.march.dispatching(dispatches)
            w0, c0 = time.perf_counter(), time.process_time()
            renderer.render(t, readback=False, passes=passes)
            renderer.wait()
            wall, cpu = wall + time.perf_counter() - w0, cpu + time.process_time() - c0
        renderer.march.dispatching(None)
        return 1000 * wall / len(times), 1000 * cpu / len(times)

    return run


def rows_of(medium: Renderer, seed: Renderer, times) -> dict:
    """The rows of one scene and size: name -> measure."""
    rows = {"seed frame": frame_timer(seed, times), "medium frame": frame_timer(medium, times)}
    for name in medium.march.present():
        rows[f"medium {name}"] = frame_timer(medium, times, ["march"], (name,), primed=True)
    if "refine" in medium.passes and medium.march.phases is None:  # a GPU's: see the docstring
        rows["medium refine"] = frame_timer(medium, times, ["refine"], primed=True)
    for name in medium.passes[medium.passes.index("march") + 1 :]:
        if name != "refine":
            rows[f"medium {name}"] = frame_timer(medium, times, [name], primed=True)
    rows["empty"] = frame_timer(medium, times, [])
    return rows


def in_turns(rows: dict, rounds: int, tries: int) -> dict[str, tuple[float, float]]:
    """Each row's median over the rounds of its least wall and least CPU time of `tries`."""
    got = {name: ([], []) for name in rows}
    for _, name in common.turn_order(rows, rounds):
        tried = [rows[name]() for _ in range(tries)]
        for k in (0, 1):
            got[name][k].append(min(t[k] for t in tried))
    return {name: (common.median_of_least(w), common.median_of_least(c)) for name, (w, c) in got.items()}


def main(argv=None) -> int:
    args = scene_parser(__doc__, "dispatches.json").parse_args(argv)
    table, results = [], []
    for name in args.scenes or shaded_scenes():
        scene = load_scene(name)
        for size in args.sizes:
            medium, seed = (Renderer(scene.with_quality(q), size, stats=False) for q in ("medium", "seed"))
            ms = in_turns(rows_of(medium, seed, args.times), args.rounds, args.tries)
            whole = ms["medium frame"]
            for row, (wall, cpu) in ms.items():
                share = cpu / whole[1] if row.startswith("medium ") and row != "medium frame" else None
                results.append({"scene": name, "size": list(size), "row": row, "wall_ms": wall, "cpu_ms": cpu,
                                "share_of_medium_cpu": share})  # fmt: skip
                table.append([name, common.size_text(size), row, wall, cpu, "" if share is None else f"{share:.2f}"])
            common.note(f"  measured {name} {common.size_text(size)}")
    columns = [("scene", "<18"), ("size", "<10"), ("row", "<16"), ("wall ms", "9.1f"), ("CPU ms", "8.1f"),
               ("of medium's CPU", ">16")]  # fmt: skip
    print(common.table(columns, table))
    fields = {"times": list(args.times), "rounds": args.rounds, "tries": args.tries, "rows": results}
    common.write_json(args.out, common.report(common.adapter(), **fields))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
