"""The home-made flicker held against ColorVideoVDP once: do they rank the presets alike? Table and JSON.

    pip install 'wgpu-lattice[video]'     # cvvdp and PyTorch; never needed by the tests
    python -m benchmarks.video_metric --size 160x90 --frames 12

For each scene, the `reference` preset and each of seed / low / medium / high render a clip of
`--frames` frames at `--fps` from each of `--times` (accuracy.measure, the tool's own loop, with the
flows of accuracy.Clip). Each row gets:

    flicker   motion-compensated flicker (measure/motion.py), 8-bit luma levels; excess: less the reference's
    clip FLIP mean per-frame FLIP against the reference's frames
    JOD       ColorVideoVDP's quality of the row's clip against the reference's (10: identical; higher is
              better), on cvvdp's `standard_fhd` display, mean over the times

and the presets are ranked by each (the least flicker excess, the least clip FLIP, the highest JOD
first). ColorVideoVDP judges the whole difference, still and temporal, so its order is compared with
both. Writes benchmarks/results/video_metric.json (or --out).
"""

from __future__ import annotations

import sys

import numpy as np

from wgpu_lattice.measure.accuracy import Clip, Variant, measure
from wgpu_lattice.scene.model import load

try:  # python -m benchmarks.video_metric, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/video_metric.py from anywhere: its folder is on sys.path
    import common

PRESETS = ("seed", "low", "medium", "high")


def cvvdp_metric(display: str):
    try:
        import pycvvdp
        import torch
    except ImportError:
        sys.exit("video_metric: ColorVideoVDP needs the video extra: pip install 'wgpu-lattice[video]'")
    torch.set_num_threads(2)
    return pycvvdp.cvvdp(display_name=display, quiet=True), torch.__version__


def jod(metric, test: list, reference: list, fps: float) -> float:
    """ColorVideoVDP's JOD of a clip of (H, W, 4) uint8 sRGB frames against another."""
    t = np.stack([f[..., :3] for f in test])
    r = np.stack([f[..., :3] for f in reference])
    q, _ = metric.predict(t, r, dim_order="FHWC", frames_per_second=fps)
    return float(q)


def spearman(a: list[float], b: list[float]) -> float:
    ra, rb = np.argsort(np.argsort(a)), np.argsort(np.argsort(b))
    return float(np.corrcoef(ra, rb)[0, 1])


def main(argv=None) -> int:
    p = common.parser(__doc__, "video_metric.json")
    common.add_size(p, (160, 90))
    p.add_argument("--scenes", nargs="+", default=["lattice", "lattice-ggx"])
    common.add_frames(p, 12)
    p.add_argument("--fps", type=float, default=30.0)
    common.add_times(p)
    p.add_argument("--display", default="standard_fhd", help="cvvdp's display model (default standard_fhd)")
    args = p.parse_args(argv)
    metric, torch_version = cvvdp_metric(args.display)
    size, times = args.size, tuple(args.times)
    report = common.report(common.adapter(), size=list(size), frames=args.frames, fps=args.fps, times=list(times),
                           display=args.display, torch=torch_version, scenes={})  # fmt: skip
    for scene_name in args.scenes:
        scene = load(scene_name)
        clip = Clip.of(scene, size, times, args.frames, args.fps, progress=False)
        ref_row, ref = measure(Variant("reference", scene.with_quality("reference"), True), size, times, None,
                               frames=1, warmup=0, clip=clip)  # fmt: skip
        rows = []
        for name in PRESETS:
            row, clips = measure(Variant(name, scene.with_quality(name), True), size, times, ref,
                                 frames=1, warmup=0, clip=clip)  # fmt: skip
            rows.append({
                "name": name, "flicker": row["flicker"], "flicker_excess": row["flicker"] - ref_row["flicker"],
                "clip_flip": row["clip_flip"],
                "jod": float(np.mean([jod(metric, c, r, args.fps) for c, r in zip(clips, ref, strict=True)])),
            })  # fmt: skip
        by = {
            "flicker": [r["name"] for r in sorted(rows, key=lambda r: r["flicker_excess"])],
            "clip_flip": [r["name"] for r in sorted(rows, key=lambda r: r["clip_flip"])],
            "cvvdp": [r["name"] for r in sorted(rows, key=lambda r: -r["jod"])],
        }
        rho_flicker = spearman([r["flicker_excess"] for r in rows], [-r["jod"] for r in rows])
        rho_flip = spearman([r["clip_flip"] for r in rows], [-r["jod"] for r in rows])
        report["scenes"][scene_name] = {
            "reference_flicker": ref_row["flicker"], "mask_share": clip.mask_share, "rows": rows, "ranking": by,
            "spearman_flicker_cvvdp": rho_flicker, "spearman_clip_flip_cvvdp": rho_flip,
            "flicker_ranks_like_cvvdp": by["flicker"] == by["cvvdp"],
        }  # fmt: skip
        w, h = size
        print(f"{scene_name} at {w}x{h}, {args.frames} frames at {args.fps:g} fps from "
              f"{', '.join(f'{t:g}' for t in times)} s; reference flicker {ref_row['flicker']:.2f}, "
              f"warp sees {clip.mask_share:.0%}")  # fmt: skip
        columns = [("", "<2"), ("preset", "<8"), ("flicker", "9.2f"), ("excess", "+8.2f"), ("clip FLIP", "11.4f"),
                   ("JOD", "8.3f")]  # fmt: skip
        cells = [("", r["name"], r["flicker"], r["flicker_excess"], r["clip_flip"], r["jod"]) for r in rows]
        print(common.table(columns, cells))
        alike = "alike" if by["flicker"] == by["cvvdp"] else "differently"
        print(f"  ranked by flicker excess: {' < '.join(by['flicker'])}")
        print(f"  ranked by clip FLIP:      {' < '.join(by['clip_flip'])}")
        print(f"  ranked by cvvdp (JOD):    {' < '.join(by['cvvdp'])}")
        print(
            f"  flicker and cvvdp rank them {alike} (Spearman {rho_flicker:+.2f}; clip FLIP and cvvdp {rho_flip:+.2f})"
        )
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
