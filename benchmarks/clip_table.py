"""Stills and motion by size x scene x preset: ms, still FLIP, per-frame FLIP p95, flicker. Table and JSON.

    python -m benchmarks.clip_table --sizes 160x90 320x180 --frames 30
    python -m benchmarks.clip_table --variant candidate=medium:specular_aa=0,epsilon=0.03,normal_epsilon=0.015

For each size and scene the flows of the known motion are traced once (accuracy.Clip), then the
`reference` preset and each row render `--frames` frames at `--fps` from each of `--times`, measured
by the accuracy tool's own loop (accuracy.measure_rows):

    ms          the profiler's time per frame (the sum of the passes' medians)
    FLIP        still FLIP against the reference, mean over the times
    p95         the 95th percentile of per-frame FLIP over the clips' frames
    flicker     motion-compensated flicker (measure/motion.py), 8-bit luma levels, and the reference's

`--variant NAME=BASE:knob=value,...` adds a row: the preset BASE with those knobs (as `accuracy
--knob` parses them), so candidate defaults sit beside the presets. Writes
benchmarks/results/clip_table.json (or --out).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from wgpu_lattice.cli import parse_size
from wgpu_lattice.measure import image_error
from wgpu_lattice.measure.accuracy import Clip, Variant, measure_rows, parse_variant
from wgpu_lattice.render import gpu
from wgpu_lattice.scene.model import load
from wgpu_lattice.scene.quality import PRESETS

HERE = Path(__file__).resolve().parent
SIZES = ("160x90", "320x180", "640x360", "1280x720", "1920x1080")
SCENES = ("lattice", "lattice-ggx")
PRESET_ROWS = ("seed", "low", "medium", "high")


def rows_for(scene, presets, extra) -> list[Variant]:
    todo = [Variant("reference", scene.with_quality("reference"), True)]
    todo += [Variant(p, scene.with_quality(p), True) for p in presets if p != "reference"]
    todo += [Variant(name, scene.with_quality(base).with_knobs(**knobs), False) for name, base, knobs in extra]
    return todo


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", nargs="+", default=list(SIZES), help="WxH ... (default: 160x90 to 1920x1080)")
    p.add_argument("--scenes", nargs="+", default=list(SCENES))
    p.add_argument("--presets", nargs="+", default=list(PRESET_ROWS), choices=list(PRESETS))
    p.add_argument("--variant", action="append", default=[], metavar="NAME=BASE:knob=v,...")
    p.add_argument("--frames", type=int, default=30, help="frames per clip (default 30)")
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--times", type=float, nargs="+", default=[2.0, 30.0], help="clip starts (default 2 30)")
    p.add_argument("--profile-frames", type=int, default=3, help="frames timed per row (default 3)")
    p.add_argument("--out", type=Path, default=HERE / "results" / "clip_table.json")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    args = p.parse_args(argv)
    try:
        extra = [parse_variant(v) for v in args.variant]
        sizes = [parse_size(s) for s in args.sizes]
    except (ValueError, argparse.ArgumentTypeError) as err:
        print(f"clip_table: {err}", file=sys.stderr)
        return 2
    progress = False if args.quiet else None
    adapter = gpu.describe()
    results = []
    head = f"{'size':>10} {'scene':<12} {'row':<18}{'ms':>9}{'FLIP':>9}{'p95':>9}{'flicker':>9}{'ref':>7}{'ref ms':>9}"
    print(f"adapter {adapter['name']} ({adapter['backend']}, {adapter['type']}); {args.frames} frames at "
          f"{args.fps:g} fps from {', '.join(f'{t:g}' for t in args.times)} s")  # fmt: skip
    print(head)
    for size in sizes:
        for scene_name in args.scenes:
            scene = load(scene_name)
            clip = Clip.of(scene, size, tuple(args.times), args.frames, args.fps, progress)
            rows = measure_rows(
                rows_for(scene, args.presets, extra), size, args.times,
                frames=args.profile_frames, warmup=1, clip=clip, progress=progress,
            )  # fmt: skip
            ref = rows[0]
            for r in rows:
                line = {
                    "size": list(size), "scene": scene_name, "row": r["name"], "settings": r["settings"],
                    "ms": r["ms"]["median"], "flip": r["flip"], "clip_flip": r["clip_flip"],
                    "clip_flip_p95": r["clip_flip_p95"], "flicker": r["flicker"], "flicker_excess": r["flicker_excess"],
                    "reference_flicker": ref["flicker"], "reference_ms": ref["ms"]["median"], "timing": r["timing"],
                }  # fmt: skip
                results.append(line)
                print(
                    f"{size[0]:>5}x{size[1]:<4} {scene_name:<12} {r['name']:<18}{line['ms']:9.1f}{r['flip']:9.4f}"
                    f"{r['clip_flip_p95']:9.4f}{r['flicker']:9.2f}{ref['flicker']:7.2f}{line['reference_ms']:9.1f}",
                    flush=True,
                )
    report = {
        "adapter": adapter,
        "frames": args.frames,
        "fps": args.fps,
        "times": args.times,
        "variants": {name: {"base": base, "knobs": knobs} for name, base, knobs in extra},
        "rows": results,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(image_error.json_ready(report), indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
