"""Each preset of the default scene at a few sizes: per-pass ms, map evaluations and steps per
pixel, FLIP against the reference, and the frame time as a ratio to the seed preset's, from the
same run; with --baseline, the default quality against an older checkout's, side by side.

    python benchmarks/bench.py                                  # 640x360, 1280x720, 1920x1080
    python benchmarks/bench.py --baseline 92c2d47               # and against that commit's default
    python benchmarks/bench.py --sizes 3840x2160 --frames 60    # e.g. on a GPU (benchmarks/gpu.sh)
    python benchmarks/bench.py --no-flip                        # times only

Per-pass times are the profiler's (timestamps where they pass its wall-clock check, else each
pass alone on the wall clock). The frame times behind the ratios are whole frames on the wall
clock, the presets taking turns for --rounds rounds (a busy machine slows whichever runs while it
is busy; taking turns spreads that over all of them); each round counts its least frame time,
and the median over the rounds is reported. The baseline runs benchmarks/frame_time.py in a
process of its own on a `git archive` of the commit, alternately with the same script on this
checkout. FLIP is averaged over the times at which the frames are compared. The table goes to
stdout and the figures to benchmarks/results/bench.json (or --out).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import wgpu_lattice
from wgpu_lattice.measure.profile import run_profile

try:  # python -m benchmarks.bench, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/bench.py from anywhere: its folder is on sys.path
    import common

HERE = Path(__file__).resolve().parent
PRESETS = ("seed", "low", "medium", "high")


def frames_at(scene, size, times):
    r = wgpu_lattice.Renderer(scene, size)
    out = []
    for t in times:
        r.render(t)
        out.append(r.read())
    return out


def measure(scene, size, times, frames: int, reference) -> tuple[dict, wgpu_lattice.Renderer]:
    """One preset's row (per-pass ms, steps, evaluations, FLIP) and its Renderer."""
    prof = run_profile(scene, size, frames=frames, warmup=2, start_time=times[0], progress=False, isolated_frames=3)
    data = prof.to_json()
    row = {
        "passes_ms": {name: s["median_ms"] for name, s in data["passes"].items()},
        "timing": data["timing"],
        "steps": data["mean_steps"],
        **image_figures(prof.renderer, times, reference),
    }
    return row, prof.renderer


def image_figures(r, times, reference) -> dict:
    """A Renderer's map evaluations per traced pixel, averaged over the times, and with the
    reference's frames at those times, its mean FLIP against them (gpu.py's rows too)."""
    images, evals = [], []
    for t in times:
        r.render(t)
        images.append(r.read())
        evals.append(r.stats().evals_per_pixel())
    row = {"evals_per_pixel": {k: float(np.mean([e[k] for e in evals])) for k in evals[0]}}
    if reference is not None:
        from wgpu_lattice.measure import image_error

        errs = [image_error.errors(ref, im) for ref, im in zip(reference, images, strict=True)]
        row["flip"] = image_error.mean_errors(errs)["flip"]
    return row


def frame_ms(renderers: dict, times, rounds: int, tries: int = 2) -> dict[str, float]:
    """Whole-frame wall ms of each renderer, taking turns: per round the least of `tries` frames
    at each time (averaged over the times), then the median over rounds."""

    def one(r, t) -> float:
        t0 = time.perf_counter()
        r.render(t, readback=False)
        r.wait()
        return 1000 * (time.perf_counter() - t0)

    def a_round(r) -> float:
        return float(np.mean([common.least(lambda t=t: one(r, t), tries) for t in times]))

    turns = {name: (lambda r=r: a_round(r)) for name, r in renderers.items()}
    return common.timed_in_turns(turns, rounds)


def baseline_rows(rev: str, sizes, rounds: int, frames: int) -> list[dict]:
    """The default scene at its default quality: this checkout against commit `rev`, each size
    timed by benchmarks/frame_time.py in a process of its own, the two taking turns."""
    script = HERE / "frame_time.py"
    repo = HERE.parent
    archive = subprocess.run(["git", "-C", str(repo), "archive", rev], capture_output=True, check=True).stdout
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        env_here = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        env_then = {**env_here, "PYTHONPATH": tmp}

        def least_ms(who: str, env: dict, size) -> float:
            cmd = [sys.executable, str(script), common.size_text(size), "--frames", str(frames)]
            out = subprocess.run(cmd, env=env, cwd=tmp, capture_output=True, text=True, check=True).stdout
            result = json.loads(out.strip().splitlines()[-1])
            assert result["package"].startswith(tmp) == (who == "baseline"), f"{who}: {result['package']}"
            return result["min_ms"]

        for size in sizes:
            turns = {who: (lambda who=who, env=env, size=size: least_ms(who, env, size))
                     for who, env in (("this", env_here), ("baseline", env_then))}  # fmt: skip
            got = common.timed_in_turns(turns, rounds)
            this, then = got["this"], got["baseline"]
            rows.append({"size": list(size), "this_ms": this, "baseline_ms": then, "speedup": then / this})
            print(f"  baseline {size[0]}x{size[1]}: {then:.1f} ms against {this:.1f} ms", file=sys.stderr)
    return rows


def main(argv=None) -> int:
    p = common.parser(__doc__, "bench.json")
    p.add_argument("--scene", default="lattice")
    common.add_sizes(p, [(640, 360), (1280, 720), (1920, 1080)])
    p.add_argument("--presets", nargs="+", default=list(PRESETS))
    common.add_times(p)
    common.add_frames(p, 10, "frames the profiler times per row")
    common.add_rounds(p, 5, "rounds of whole frames, the presets taking turns")
    p.add_argument("--baseline", metavar="REV", help="also time the default quality against this commit's")
    p.add_argument("--no-flip", action="store_true", help="skip the reference renders and FLIP")
    args = p.parse_args(argv)
    base = wgpu_lattice.load_scene(args.scene)
    a = common.adapter()
    print(f"{common.adapter_line(a)}; scene {args.scene}, T = {args.times}")
    rows = []
    for size in args.sizes:
        reference = None if args.no_flip else frames_at(base.with_quality("reference"), size, args.times)
        measured, renderers = {}, {}
        for preset in args.presets:
            common.note(f"  {common.size_text(size)} {preset}")
            measured[preset], renderers[preset] = measure(
                base.with_quality(preset), size, args.times, args.frames, reference
            )
        whole = frame_ms(renderers, args.times, args.rounds)
        for preset, row in measured.items():
            seed = whole.get("seed")
            row.update(
                size=list(size), preset=preset, frame_ms=whole[preset], vs_seed=seed / whole[preset] if seed else None
            )
            rows.append(row)
        del renderers
    print(table(rows))
    report = common.report(a, scene=args.scene, times=args.times, rounds=args.rounds, rows=rows)
    if args.baseline:
        report["baseline"] = {"rev": args.baseline, "rows": baseline_rows(args.baseline, args.sizes, args.rounds, 10)}
        print(f"\nthe default quality against {args.baseline}'s (whole frames, least of 10 a run, median of runs):")
        for r in report["baseline"]["rows"]:
            print(f"{common.size_text(r['size']):<11}{r['this_ms']:9.2f} ms against {r['baseline_ms']:9.2f} ms: "
                  f"{r['speedup']:.2f}x faster")  # fmt: skip
    common.write_json(args.out, report)
    return 0


def table(rows: list[dict]) -> str:
    columns = [("size", "<11"), ("preset", "<9"), ("frame ms", "9.2f"), ("x seed", "7.2f"), ("", "<1"),
               ("steps", "7.1f"), ("evals/px", "10.1f"), ("", "<2"), ("trace/normal/thick/aa", "<22"),
               ("FLIP", "8.4f"), ("", "<2"), ("passes (ms)", "<1")]  # fmt: skip
    cells = []
    for r in rows:
        e = r["evals_per_pixel"]
        split = "/".join(f"{e[k]:.1f}" for k in ("trace", "normal", "thickness", "antialias"))
        passes = ", ".join(f"{n} {ms:.2f}" for n, ms in r["passes_ms"].items())
        ratio = r["vs_seed"]
        cells.append((common.size_text(r["size"]), r["preset"], r["frame_ms"], ratio, "x" if ratio else "",
                      r["steps"], e["total"], "", split, r.get("flip"), "", passes))  # fmt: skip
    return common.table(columns, cells)


if __name__ == "__main__":
    sys.exit(main())
