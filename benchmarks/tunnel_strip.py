"""The far tunnel in motion: a strip of consecutive frames of each row, its middle enlarged, and
each row's temporal error over those frames. A PNG, a table and JSON.

    python -m benchmarks.tunnel_strip --scene lattice-lambert --size 320x180 \\
        --variant edge4=medium:edge_samples=4 --strip benchmarks/results/crops/tunnel-strip.png

Each row (the `reference` preset first, then `--presets`, then each `--variant`, as
benchmarks/clip_table.py takes them) renders `--frames` consecutive frames at 30 fps from `--time`.
The strip's lines are the rows, in that order, each `--frames` frames of the middle `--crop` of the
image (the tunnel's vanishing point, where the far lattice is), enlarged `--zoom`x nearest. The
table gives each row's temporal error against the reference's frames (motion.temporal_error, over
the flows with the depth edges kept, as the accuracy tool takes it) and its frames' mean FLIP.
Writes benchmarks/results/tunnel_strip.json (or --out).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

from wgpu_lattice import Renderer
from wgpu_lattice.measure import image_error, motion
from wgpu_lattice.measure.accuracy import parse_variant
from wgpu_lattice.scene.model import load
from wgpu_lattice.scene.quality import PRESETS

try:  # python -m benchmarks.tunnel_strip, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/tunnel_strip.py from anywhere: its folder is on sys.path
    import common


def frames(scene, size, times) -> list[np.ndarray]:
    r = Renderer(scene, size, stats=False)
    out = []
    for t in times:
        r.render(t)
        out.append(r.read()[..., :3])
    return out


def middle(image: np.ndarray, crop: tuple[int, int]) -> np.ndarray:
    """The crop of `image` about its centre."""
    h, w = image.shape[:2]
    cw, ch = min(crop[0], w), min(crop[1], h)
    x, y = (w - cw) // 2, (h - ch) // 2
    return image[y : y + ch, x : x + cw]


def main(argv=None) -> int:
    p = common.parser(__doc__, "tunnel_strip.json")
    p.add_argument("--scene", default="lattice-lambert", help="a built-in scene or a scene file")
    common.add_size(p, (320, 180))
    p.add_argument("--presets", nargs="+", default=["seed", "medium", "high"], choices=list(PRESETS))
    p.add_argument("--variant", action="append", default=[], metavar="NAME=BASE:knob=v,...")
    p.add_argument("--time", type=float, default=2.0, help="the first frame's time (default 2)")
    common.add_frames(p, 4, "consecutive frames (default 4)")
    p.add_argument("--crop", type=common.parse_size, default=(80, 60), help="the middle's size (default 80x60)")
    p.add_argument("--zoom", type=int, default=4)
    p.add_argument("--strip", type=Path, help="the PNG (default: crops/ beside --out, named for the scene and size)")
    args = p.parse_args(argv)
    try:
        extra = [parse_variant(v) for v in args.variant]
    except ValueError as err:
        print(f"tunnel_strip: {err}", file=sys.stderr)
        return 2
    scene, size = load(args.scene), tuple(args.size)
    times = [args.time + k / 30.0 for k in range(args.frames)]
    rows = {"reference": scene.with_quality("reference")}
    rows |= {name: scene.with_quality(name) for name in args.presets if name != "reference"}
    rows |= {name: scene.with_quality(base).with_knobs(**knobs) for name, base, knobs in extra}
    flows = motion.clip_flows(scene, size, times, edges=False)
    clips = {name: frames(s, size, times) for name, s in rows.items()}
    reference = clips["reference"]
    results = []
    columns = [("row", "<12"), ("temporal", "9.2f"), ("FLIP", "9.4f")]
    print(f"{common.adapter_line(common.adapter())}; {Path(args.scene).stem} at {common.size_text(size)}, "
          f"{args.frames} frames from {args.time:g} s; strip lines top to bottom: {', '.join(rows)}")  # fmt: skip
    print(common.heading(columns))
    for name, clip in clips.items():
        temporal = motion.temporal_error(clip, reference, flows)
        flip = float(np.mean([image_error.flip_error(r, f) for r, f in zip(reference, clip, strict=True)]))
        results.append({"row": name, "temporal_error": temporal, "flip": flip})
        print(common.line(columns, (name, temporal, flip)), flush=True)
    name = f"tunnel-strip-{Path(args.scene).stem}-{common.size_text(size)}.png"
    out = args.strip or args.out.parent / "crops" / name
    out.parent.mkdir(parents=True, exist_ok=True)
    crops = {name: [middle(f, args.crop) for f in clip] for name, clip in clips.items()}
    Image.fromarray(common.strip(crops, first=0, count=args.frames, zoom=args.zoom)).save(out)
    print(f"strip: {out}")
    report = common.report(common.adapter(), scene=args.scene, size=list(size), times=times, rows=results,
                           strip=str(out), lines=list(rows))  # fmt: skip
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
