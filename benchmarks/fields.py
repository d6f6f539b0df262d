"""Each example field (examples/*.toml): its frame time, its accuracy front and its check.

    python -m benchmarks.fields                      # every example
    python -m benchmarks.fields --scenes examples/gyroid.toml --size 640x360 --reps 5

For each scene three tables:
- frame time at --size (640x360) for the `seed` preset (plain sphere tracing: 100 steps, an
  epsilon of 0.001) and the scene's own quality, taking turns (side_by_side.measure: the median of
  least CPU and wall ms, and the still FLIP against the `reference` preset);
- the accuracy front at --accuracy-size (320x180): every preset's time and FLIP against the
  reference at the scene times --times, * on the Pareto front (measure/accuracy.py);
- the field check (measure/field_check.py): bound, overshoot, precision, NaN, step limit.
Writes benchmarks/results/fields.json (or --out).
"""

from __future__ import annotations

import sys
from pathlib import Path

from wgpu_lattice.measure import accuracy, accuracy_report, field_check
from wgpu_lattice.scene.model import load

try:  # python -m benchmarks.fields, or the checkout on sys.path
    from benchmarks import common, side_by_side
except ImportError:  # python benchmarks/fields.py from anywhere: its folder is on sys.path
    import common
    import side_by_side

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def frame_times(scene, size, reps: int) -> dict:
    own = scene.quality["preset"]
    rows = {"seed": scene.with_quality("seed"), own: scene}
    return side_by_side.measure(scene, size, rows, reps)


def main(argv=None) -> int:
    p = common.parser(__doc__, "fields.json")
    p.add_argument("--scenes", nargs="+", default=sorted(str(f) for f in EXAMPLES.glob("*.toml")))
    common.add_size(p, (640, 360))
    p.add_argument("--accuracy-size", type=common.parse_size, default=(320, 180), help="WxH of the accuracy front")
    common.add_times(p, (2.0, 10.0), help="scene times of the accuracy front (default 2 10)")
    p.add_argument("--reps", type=int, default=7, help="rounds of frames, the two rows taking turns (default 7)")
    args = p.parse_args(argv)
    adapter = common.adapter()
    print(f"{common.adapter_line(adapter)}; frame times at {common.size_text(args.size)}, {args.reps} rounds")
    results = []
    for name in args.scenes:
        scene = load(name)
        print(f"\n== {scene.name} ({name})")
        times = frame_times(scene, args.size, args.reps)
        seed = times["seed"]
        for row, m in times.items():
            print(f"  {row:<8} {m['cpu_ms']:8.1f} cpu ms {m['wall_ms']:8.1f} wall ms  "
                  f"x seed {seed['cpu_ms'] / m['cpu_ms']:5.2f}  FLIP {m['flip']:.4f}")  # fmt: skip
        report = accuracy.run_accuracy(
            scene, args.accuracy_size, tuple(args.times), base=scene.quality["preset"], sweeps={}, progress=False
        )
        print(accuracy_report.format_table(report))
        check = field_check.run_check(scene, progress=False)
        print(field_check.format_table(check))
        results.append({"scene": name, "frame_times": times, "accuracy": report, "check": check.as_dict()})
    common.write_json(args.out, common.report(adapter, size=list(args.size), reps=args.reps, scenes=results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
