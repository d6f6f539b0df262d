"""Stills and motion by size x scene x preset: ms, still FLIP, per-frame FLIP p95, flicker. Table and JSON.

    python -m benchmarks.clip_table --sizes 160x90 320x180 --frames 30
    python -m benchmarks.clip_table --variant candidate=medium:specular_aa=0,epsilon=0.03,normal_epsilon=0.015

For each size and scene the flows of the known motion are traced once (accuracy.Clip), then the
`reference` preset and each row render `--frames` frames at `--fps` from each of `--times`, measured
by the accuracy tool's own loop (accuracy.measure_rows):

    ms          the median of whole frames' wall times, the rows timed in rounds that take turns
                (accuracy.measure_rows, rounds.py), and its interval (ms_low, ms_high in the JSON)
    FLIP        still FLIP against the reference, mean over the times
    p95         the 95th percentile of per-frame FLIP over the clips' frames
    flicker     motion-compensated flicker (measure/motion.py), 8-bit luma levels, and the reference's
    temporal    the temporal error: the mean |frame-to-frame change less the reference's| (motion.py),
                a crawl the reference holds still

A scene is a built-in scene's name or a scene file's path (benchmarks/scenes/ holds lattice variants
nobody tuned on). `--variant NAME=BASE:knob=value,...` adds a row: the preset BASE with those knobs (as `accuracy
--knob` parses them), so candidate defaults sit beside the presets. Writes
benchmarks/results/clip_table.json (or --out).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wgpu_lattice.errors import LatticeError
from wgpu_lattice.measure.accuracy import Clip, Variant, measure_rows, parse_variant
from wgpu_lattice.measure.rounds import MAX_ROUNDS, Settings
from wgpu_lattice.scene.model import load
from wgpu_lattice.scene.quality import PRESETS

try:  # python -m benchmarks.clip_table, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/clip_table.py from anywhere: its folder is on sys.path
    import common

SIZES = ("160x90", "320x180", "640x360", "1280x720", "1920x1080")
SCENES = ("lattice", "lattice-ggx")
PRESET_ROWS = ("seed", "low", "medium", "high")


def rows_for(scene, presets, extra) -> list[Variant]:
    todo = [Variant("reference", scene.with_quality("reference"), True)]
    todo += [Variant(p, scene.with_quality(p), True) for p in presets if p != "reference"]
    todo += [Variant(name, scene.with_quality(base).with_knobs(**knobs), False) for name, base, knobs in extra]
    return todo


def main(argv=None) -> int:
    p = common.parser(__doc__, "clip_table.json")
    p.add_argument("--sizes", nargs="+", default=list(SIZES), help="WxH ... (default: 160x90 to 1920x1080)")
    p.add_argument("--scenes", nargs="+", default=list(SCENES))
    p.add_argument("--presets", nargs="+", default=list(PRESET_ROWS), choices=list(PRESETS))
    p.add_argument("--variant", action="append", default=[], metavar="NAME=BASE:knob=v,...")
    common.add_frames(p, 30, "frames per clip (default 30)")
    p.add_argument("--fps", type=float, default=30.0)
    common.add_times(p, help="clip starts (default 2 30)")
    p.add_argument(
        "--rounds", type=int, default=MAX_ROUNDS, help=f"at most this many rounds of times (default {MAX_ROUNDS})"
    )
    common.add_quiet(p)
    args = p.parse_args(argv)
    try:
        extra = [parse_variant(v) for v in args.variant]
        sizes = [common.parse_size(s) for s in args.sizes]
    except (ValueError, argparse.ArgumentTypeError) as err:
        print(f"clip_table: {err}", file=sys.stderr)
        return 2
    progress = False if args.quiet else None
    adapter = common.adapter()
    results, skipped = [], []
    columns = [("size", "<11"), ("scene", "<19"), ("row", "<10"), ("ms", "9.1f"), ("FLIP", "9.4f"), ("p95", "9.4f"),
               ("flicker", "9.2f"), ("ref", "7.2f"), ("temporal", "9.2f"), ("ref ms", "9.1f")]  # fmt: skip
    print(f"{common.adapter_line(adapter)}; {args.frames} frames at {args.fps:g} fps from "
          f"{', '.join(f'{t:g}' for t in args.times)} s")  # fmt: skip
    print(common.heading(columns))
    for size in sizes:
        for scene_name in args.scenes:
            scene = load(scene_name)
            try:
                clip = Clip.of(scene, size, tuple(args.times), args.frames, args.fps, progress)
            except LatticeError as err:  # the motion sees no pixel there (a small size): a line, not the end
                print(f"{common.size_text(size):<11}{Path(scene_name).stem:<19}skipped: {err}", flush=True)
                skipped.append({"size": list(size), "scene": scene_name, "why": str(err)})
                continue
            rows, _ = measure_rows(
                rows_for(scene, args.presets, extra), size, args.times,
                settings=Settings(max_rounds=args.rounds), clip=clip, progress=progress,
            )  # fmt: skip
            ref = rows[0]
            for r in rows:
                line = {
                    "size": list(size), "scene": scene_name, "row": r["name"], "settings": r["settings"],
                    "ms": r["ms"]["median"], "ms_low": r["ms"]["low"], "ms_high": r["ms"]["high"],
                    "flip": r["flip"], "clip_flip": r["clip_flip"],
                    "clip_flip_p95": r["clip_flip_p95"], "flicker": r["flicker"], "flicker_excess": r["flicker_excess"],
                    "reference_flicker": ref["flicker"], "temporal_error": r["temporal_error"],
                    "reference_ms": ref["ms"]["median"], "timing": r["timing"],
                }  # fmt: skip
                results.append(line)
                cells = (common.size_text(size), Path(scene_name).stem, r["name"], line["ms"], r["flip"],
                         r["clip_flip_p95"], r["flicker"], ref["flicker"], r["temporal_error"],
                         line["reference_ms"])  # fmt: skip
                print(common.line(columns, cells), flush=True)
    variants = {name: {"base": base, "knobs": knobs} for name, base, knobs in extra}
    report = common.report(
        adapter, frames=args.frames, fps=args.fps, times=args.times, variants=variants, rows=results, skipped=skipped
    )
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
