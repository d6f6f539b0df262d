"""Per-pass frame times of scenes at sizes, on this machine's adapter: a table and JSON.

    python benchmarks/passes.py                          # issue figures: lattice at 640x360, 1280x720
    python benchmarks/passes.py --effects                # what each effect costs, plus marcher cost
    python benchmarks/passes.py --qualities              # what accuracy costs: low, medium, high
    python benchmarks/passes.py --scene lattice-ggx --size 640x360 --frames 20

Uses the profiler (wgpu_lattice.measure.profile): timestamp queries where the adapter has them, and each
pass also submitted alone and timed on the wall clock, since lavapipe's timestamps cannot be
trusted for a pass that follows another (the profiler checks and says so).
"""

from __future__ import annotations

from wgpu_lattice.measure.profile import run_profile
from wgpu_lattice.scene.model import load
from wgpu_lattice.scene.quality import PRESETS

try:  # python -m benchmarks.passes, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/passes.py from anywhere: its folder is on sys.path
    import common

EFFECT_SCENES = ["lattice-lambert", "lattice-ggx", "lattice-ggx-sss", "lattice"]
COST_SCENES = ["raymarch-cost", "sphere-trace-cost"]


def measure(scene: str, size, frames: int, warmup: int, quality: str | None = None) -> dict:
    s = load(scene) if quality is None else load(scene).with_quality(quality)
    prof = run_profile(s, size, frames=frames, warmup=warmup, progress=False, isolated_frames=frames)
    data = prof.to_json()
    return {
        "scene": scene,
        "size": list(size),
        "quality": data["quality"],
        "march_wall_ms": data["isolated_wall_ms"]["march"]["median_ms"],
        "post_wall_ms": data["isolated_wall_ms"].get("post", {}).get("median_ms"),
        "march_gpu_ms": data["timestamp_passes"].get("march", {}).get("median_ms"),
        "post_gpu_ms": data["timestamp_passes"].get("post", {}).get("median_ms"),
        "frame_wall_ms": data["frame_wall_ms"]["median_ms"],
        "mean_steps": data["mean_steps"],
        "max_steps": data["max_steps"],
        "timestamps_trustworthy": data["timestamps_trustworthy"],
    }


def main(argv=None) -> int:
    p = common.parser(__doc__)
    p.add_argument("--scene", action="append", help="scene(s) to measure")
    p.add_argument("--size", action="append", type=common.parse_size, help="WxH size(s)")
    p.add_argument("--effects", action="store_true", help="the effect scenes and the cost scenes at 640x360")
    p.add_argument("--qualities", action="store_true", help="the lattice at each quality preset, 640x360")
    common.add_frames(p, 10)
    p.add_argument("--warmup", type=int, default=2)
    args = p.parse_args(argv)

    qualities = [None]
    if args.effects:
        scenes, sizes, name = EFFECT_SCENES + COST_SCENES, [(640, 360)], "effects"
    elif args.qualities:
        scenes, sizes, name, qualities = args.scene or ["lattice"], [(640, 360)], "qualities", list(PRESETS)
    else:
        scenes = args.scene or ["lattice"]
        sizes = args.size or [(640, 360), (1280, 720)]
        name = "passes"
    rows = []
    for scene in scenes:
        for size in sizes:
            for quality in qualities:
                rows.append(measure(scene, size, args.frames, args.warmup, quality))
                common.note(f"  measured {scene} {common.size_text(size)} {rows[-1]['quality']}")
    adapter = common.adapter()
    print(f"{common.adapter_line(adapter)}; {args.frames} frames after {args.warmup} warm-up; medians in ms")
    columns = [("scene", "<18"), ("quality", "<8"), ("size", ">10"), ("march wall", "12.2f"), ("post wall", "11.2f"),
               ("march GPU", "11.2f"), ("post GPU", "10.2f"), ("frame", "9.2f"), ("steps/px", "10.1f"),
               ("max", ">6")]  # fmt: skip
    keys = ("march_wall_ms", "post_wall_ms", "march_gpu_ms", "post_gpu_ms", "frame_wall_ms", "mean_steps", "max_steps")
    cells = [(r["scene"], r["quality"], common.size_text(r["size"]), *(r[k] for k in keys)) for r in rows]
    print(common.table(columns, cells))
    if not all(r["timestamps_trustworthy"] for r in rows):
        print(
            "note: the GPU columns come from timestamps the profiler found untrustworthy on this "
            "adapter; the wall columns time each pass alone"
        )
    out = args.out or common.RESULTS / f"{name}.json"
    common.write_json(out, common.report(adapter, frames=args.frames, rows=rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
