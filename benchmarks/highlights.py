"""Glints kept and fireflies: thin-highlight recall, firefly counts and the error against 4x. Table and JSON.

    python benchmarks/highlights.py --variant widened=medium:specular_footprint=1

For each shaded scene that draws the lattice (--scenes: built-in ones, or this script's own VARIANTS)
at each size (--sizes), at each time
(--times), each row (the presets --presets, then each --variant NAME=BASE:knob=value,...) is
rendered at the size and at 4x the size each way, box-filtered back in linear light
(measure/highlights.py):

    recall     the share of the `reference` preset's thin highlights (pixels 0.1 over their 5x5
               median, in lines of 5 pixels or more) the row keeps (0.05 over, within a pixel)
    fireflies  pixels 0.35 over their 5x5 median (luma in 0..1), and those of the row's own 4x render
    x 4x       their ratio (issue 33's goal: 1.5 at most)
    error      the mean |difference| from the row's own 4x render, 8-bit levels (goal: GGX <= 1.0
               at 640x360)
    flip       mean FLIP against the `reference` preset at the size (with --flip; needs the
               accuracy extra)

Figures at several times are summed (fireflies) or averaged (the rest). No timings: the errors do
not depend on the load.
"""

from __future__ import annotations

import numpy as np

from wgpu_lattice.measure import highlights

try:  # python -m benchmarks.highlights, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/highlights.py from anywhere: its folder is on sys.path
    import common

SCENES = ("lattice", "lattice-ggx", "lattice-lambert", "lattice-ggx-sss")
SIZES = ("320x180", "640x360")
PRESETS = ("seed", "medium", "high", "reference")
FINE = 4  # the fine render's scale each way
# Scenes of this script's own, by name: lattice-ggx's shading on bars half as thick, twisted 1.5
# times as far, through a wider view (--scenes thin-bars).
VARIANTS = {
    "thin-bars": {
        "geometry": {"kind": "lattice", "twist": 1.5, "outer_thickness": 0.014, "inner_thickness": 0.008},
        "camera": {"fov": 75.0},
        "effects": {"lambert": False, "ggx": True, "translucency": False, "colour": False, "fog": True,
                    "bloom": False, "vignette": False},
    },
}  # fmt: skip

COLUMNS = [("scene", "<16"), ("size", "<9"), ("row", "<14"), ("recall", "8.3f"), ("fireflies", "10d"),
           ("4x", "6d"), ("x 4x", "7.2f"), ("error", "7.2f"), ("flip", "8.4f")]  # fmt: skip


def render(scene, size, times) -> list[np.ndarray]:
    """The scene's frames at `times`, (H, W, 3) uint8."""
    from wgpu_lattice import Renderer

    r = Renderer(scene, size=size)
    return [r.read(r.render(t))[..., :3].copy() for t in times]


def row_scene(base: str, knobs: dict, scene_name: str):
    from wgpu_lattice import Scene, load_scene

    if scene_name in VARIANTS:
        scene = Scene.from_dict(VARIANTS[scene_name], scene_name).with_quality(base)
    else:
        scene = load_scene(scene_name).with_quality(base)
    return scene.with_knobs(**knobs) if knobs else scene


def measure(scene_name: str, size, times, rows: dict, flip: bool) -> dict:
    """Each row's figures on one scene at one size (rows: name -> (base, knobs))."""
    from wgpu_lattice.measure import image_error

    reference = render(row_scene("reference", {}, scene_name), size, times)
    fine_size = (size[0] * FINE, size[1] * FINE)
    out = {}
    for name, (base, knobs) in rows.items():
        scene = row_scene(base, knobs, scene_name)
        images = reference if (base, knobs) == ("reference", {}) else render(scene, size, times)
        fine = [highlights.downsample(f, FINE) for f in render(scene, fine_size, times)]
        each = [highlights.figures(i, r, f) for i, r, f in zip(images, reference, fine, strict=True)]
        recalls = [e["recall"] for e in each if e["recall"] is not None]
        count, fine_count = sum(e["fireflies"] for e in each), sum(e["fine_fireflies"] for e in each)
        out[name] = {
            "recall": float(np.mean(recalls)) if recalls else None,
            "fireflies": count,
            "fine_fireflies": fine_count,
            "firefly_ratio": count / fine_count if fine_count else None,
            "mean_error": float(np.mean([e["mean_error"] for e in each])),
            "flip": float(np.mean([image_error.flip_error(r, i) for r, i in zip(reference, images, strict=True)]))
            if flip
            else None,
        }
        common.note(f"{scene_name} {common.size_text(size)} {name}: {out[name]}")
    return out


def main(argv=None) -> int:
    from wgpu_lattice.measure.accuracy import parse_variant

    p = common.parser(__doc__, "highlights.json")
    p.add_argument("--scenes", nargs="+", default=list(SCENES))
    common.add_sizes(p, SIZES)
    common.add_times(p, (2.0, 30.0))
    p.add_argument("--presets", nargs="+", default=list(PRESETS))
    p.add_argument("--variant", action="append", default=[], metavar="NAME=BASE:knob=v,...")
    p.add_argument("--flip", action="store_true", help="FLIP against the reference too (the accuracy extra)")
    args = p.parse_args(argv)
    try:
        extra = [parse_variant(v) for v in args.variant]
    except ValueError as error:
        p.error(str(error))
    rows = {name: (name, {}) for name in args.presets} | {name: (base, knobs) for name, base, knobs in extra}
    adapter = common.adapter()
    print(common.adapter_line(adapter))
    print(common.heading(COLUMNS))
    results = []
    for scene_name in args.scenes:
        for size in args.sizes:
            for name, got in measure(scene_name, size, args.times, rows, args.flip).items():
                results.append({"scene": scene_name, "size": list(size), "row": name, **got})
                cells = [scene_name, common.size_text(size), name, got["recall"], got["fireflies"],
                         got["fine_fireflies"], got["firefly_ratio"], got["mean_error"], got["flip"]]  # fmt: skip
                print(common.line(COLUMNS, cells), flush=True)
    variants = {name: {"base": base, "knobs": knobs} for name, base, knobs in extra}
    report = common.report(adapter, times=args.times, fine=FINE, variants=variants, rows=results)
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
