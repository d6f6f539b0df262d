"""Would temporal anti-aliasing pay in motion? TAA done in numpy on rendered frames, measured as clip_table measures.

    python -m benchmarks.taa --sizes 160x90 320x180 --frames 12
    python -m benchmarks.taa --sizes 160x90 --scenes lattice-ggx --strip /tmp/taa-strip.png

For each size and scene the flows of the known motion are traced once (motion.depth and
motion.flow_between, as accuracy.Clip traces them) over `--warmup` frames before each clip start and
the clip's `--frames` frames at `--fps`; the `reference` preset renders the clip. Each preset then
renders the clip twice, plain (no jitter, as today) and with a per-frame sub-pixel jitter (Halton 2,3,
a cycle of 16, or R2, over an output pixel), and the jittered frames, warm-up included, go through
TAA in numpy:

    history   the previous TAA frame warped onto this one by the known motion (motion.warp, the
              flow of pixel centres), restarting from the current frame where the flow's mask is False
    clamp     to the current frame's 3x3 neighbourhood min/max (per channel)
    blend     alpha * current + (1 - alpha) * clamped history, for each `--alphas`

done in linear light (the 8-bit sRGB output decoded, blended, encoded again). The jitter: frame k's
rays pass through pixel centre + j_k, so the jittered frame is the plain picture sampled at p + j_k,
and over the cycle the offsets average to zero: the history, a running mean of such samples, is
taken as pixel-centred and warped by the centres' flow unchanged, while the current frame enters at
its own pixel, its offset being where in the pixel it sampled (standard TAA: the jitter is the
anti-aliasing's sampling position). `--unjitter resample` instead resamples the current frame
bilinearly at p - j_k first (an un-jittered current, blurred by the bilinear tap). The jitter is
over an output pixel whatever the render scale (Renderer.render's jitter is in traced pixels: it is
scaled by traced/output size).

Two histories: `flicker flows` are the flicker measure's own flows (the mask drops depth edges, so
silhouettes restart every frame), `edges kept` keeps history through depth edges (flows with
edges=False) and holds the background in place where a ray missed (it is a constant colour and the
vignette is fixed to the screen). Every row is measured by accuracy.clip_errors against the
reference over the clip's frames (not the warm-up): per-frame FLIP mean and p95, and flicker with
the same flows as every other row. Prints a table and writes benchmarks/results/taa.json (or --out).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from wgpu_lattice import Renderer
from wgpu_lattice.measure import motion
from wgpu_lattice.measure.accuracy import Clip, clip_errors, clip_times
from wgpu_lattice.render.accumulate import R2
from wgpu_lattice.scene.model import load

try:  # python -m benchmarks.taa, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/taa.py from anywhere: its folder is on sys.path
    import common

SIZES = ("160x90", "320x180")
SCENES = ("lattice", "lattice-ggx")
PRESETS = ("medium", "low")
ALPHAS = (0.1, 0.2)
HALTON_CYCLE = 16


def halton(index: int, base: int) -> float:
    """The radical inverse of `index` (>= 1) in `base`: 1/2, 1/4, 3/4, ... for base 2."""
    f, r = 1.0, 0.0
    while index > 0:
        f /= base
        r += f * (index % base)
        index //= base
    return r


def jitter(k: int, sequence: str = "halton") -> tuple[float, float]:
    """Frame k's offset over an output pixel (x right, y down, -0.5..0.5): Halton (2, 3) in a cycle
    of 16 as real-time TAA uses, or R2 (accumulate.py's)."""
    if sequence == "r2":
        return (0.5 + k / R2) % 1.0 - 0.5, (0.5 + k / R2**2) % 1.0 - 0.5
    i = k % HALTON_CYCLE + 1
    return halton(i, 2) - 0.5, halton(i, 3) - 0.5


def to_linear(srgb: np.ndarray) -> np.ndarray:
    """(H, W, 3+) uint8 sRGB -> (H, W, 3) float64 linear 0..1."""
    c = srgb[..., :3].astype(np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def to_srgb(linear: np.ndarray) -> np.ndarray:
    """(H, W, 3) float64 linear -> uint8 sRGB, rounded."""
    c = np.clip(linear, 0.0, 1.0)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1.0 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


def neighbourhood(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-channel min and max over each pixel's 3x3 neighbourhood (edges repeated)."""
    h, w = image.shape[:2]
    pad = np.pad(image, ((1, 1), (1, 1), (0, 0)), mode="edge")
    taps = [pad[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w] for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
    return np.min(taps, axis=0), np.max(taps, axis=0)


def shift(image: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """`image` resampled bilinearly at every pixel centre + (dx, dy) (edges clamped)."""
    h, w = image.shape[:2]
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    source = np.stack([np.clip(x + dx, 0, w - 1), np.clip(y + dy, 0, h - 1)], axis=-1)
    return motion.warp(image, motion.Flow(0.0, 0.0, source, np.ones((h, w), dtype=bool)))


def catmull_rom(t: np.ndarray) -> list[np.ndarray]:
    """The four Catmull-Rom weights of taps -1, 0, 1, 2 at fraction t (they sum to 1)."""
    t2, t3 = t * t, t * t * t
    return [0.5 * (-t3 + 2 * t2 - t), 0.5 * (3 * t3 - 5 * t2 + 2), 0.5 * (-3 * t3 + 4 * t2 + t), 0.5 * (t3 - t2)]


def warp_sharp(image: np.ndarray, flow: motion.Flow) -> np.ndarray:
    """motion.warp with a 4x4 Catmull-Rom tap instead of bilinear (edges clamped; NaN off the mask):
    resampling the history every frame bilinearly blurs it by about (1 - a) / a times a tap's
    variance (a sigma near 1.2 px at a = 0.1), which real TAA avoids by a bicubic history tap."""
    h, w = image.shape[:2]
    x = np.where(flow.mask, flow.source[..., 0], 0.0)
    y = np.where(flow.mask, flow.source[..., 1], 0.0)
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    wx, wy = catmull_rom(x - x0), catmull_rom(y - y0)
    out = np.zeros((h, w, image.shape[2]))
    for j in range(4):
        rows = np.clip(y0 + j - 1, 0, h - 1)
        for i in range(4):
            cols = np.clip(x0 + i - 1, 0, w - 1)
            out += (wy[j] * wx[i])[..., None] * image[rows, cols]
    return np.where(flow.mask[..., None], out, np.nan)


def taa(frames, offsets, flows, alpha: float, unjitter: str = "none", tap: str = "catmull-rom") -> list[np.ndarray]:
    """The TAA frames (uint8 sRGB) of jittered `frames` whose samples were at pixel centre +
    offsets[k]; flows[k] maps frame k + 1 onto frame k (module docstring)."""
    out, history = [], None
    for k, frame in enumerate(frames):
        current = to_linear(frame)
        if unjitter == "resample":  # the jittered frame is the picture at p + j: sample it at p - j
            current = shift(current, -offsets[k][0], -offsets[k][1])
        if history is None:
            history = current
        else:
            flow = flows[k - 1]
            warped = warp_sharp(history, flow) if tap == "catmull-rom" else motion.warp(history, flow)
            low, high = neighbourhood(current)
            clamped = np.clip(warped, low, high)
            history = np.where(flow.mask[..., None], alpha * current + (1.0 - alpha) * clamped, current)
        out.append(to_srgb(history))
    return out


def hold_misses(flow: motion.Flow, after: motion.Depth) -> motion.Flow:
    """The flow with rays that missed (the constant background) taken from the same pixel."""
    h, w = after.t.shape
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    miss = ~np.isfinite(after.t)
    source = np.where(miss[..., None], np.stack([x, y], axis=-1), flow.source)
    return motion.Flow(flow.t0, flow.t1, source, flow.mask | miss)


def traced_flows(scene, size, times) -> tuple[list, list]:
    """(the flicker's flows, the `edges kept` flows) between consecutive `times`, each frame traced once."""
    measured, kept, before = [], [], None
    for t in times:
        after = motion.depth(scene, size, t)
        if before is not None:
            measured.append(motion.flow_between(scene, before, after))
            kept.append(hold_misses(motion.flow_between(scene, before, after, edges=False), after))
        before = after
    return measured, kept


def render_clip(renderer: Renderer, times, offsets=None) -> list[np.ndarray]:
    """Frames at `times`, each moved by offsets[k] of an output pixel (None: no jitter)."""
    (tw, th), (w, h) = renderer.march_size, renderer.size
    images = []
    for k, t in enumerate(times):
        j = None if offsets is None else (offsets[k][0] * tw / w, offsets[k][1] * th / h)
        renderer.render(t, jitter=j, stats=False)
        images.append(renderer.read()[..., :3])
    return images


def measure(scene_name, size, args) -> tuple[list[dict], dict]:
    """The rows of one size and scene, and the frames of the first start for a strip."""
    scene = load(scene_name)
    warm = args.warmup
    starts = tuple(args.times)
    flows, kept, long_times = [], [], []
    for start in starts:
        times = clip_times(start - warm / args.fps, warm + args.frames, args.fps)
        f, k = traced_flows(scene, size, times)
        flows.append(f)
        kept.append(k)
        long_times.append(times)
    clip = Clip(args.frames, float(args.fps), starts, tuple(tuple(f[warm:]) for f in flows))
    for start, measured in zip(starts, clip.flows, strict=True):
        if not any(f.mask.any() for f in measured):
            w, h = size
            raise ValueError(f"at {w}x{h} the known motion sees no pixel of the clip from {start:g} s: a larger size")
    ref_renderer = Renderer(scene.with_quality("reference"), size)
    reference = [render_clip(ref_renderer, times[warm:]) for times in long_times]
    ref_flicker = clip_errors(reference, reference, clip)["flicker"]
    offsets = [jitter(k, args.jitter) for k in range(warm + args.frames)]
    results, shown = [], {"reference": reference[0]}
    for preset in args.presets:
        renderer = Renderer(scene.with_quality(preset), size)
        rows = {"plain": [render_clip(renderer, times[warm:]) for times in long_times]}
        jittered = [render_clip(renderer, times, offsets) for times in long_times]
        rows["jittered"] = [j[warm:] for j in jittered]
        for alpha in args.alphas:
            for history, fl in (("flicker flows", flows), ("edges kept", kept)):
                name = f"taa a={alpha:g}" + (" edges" if history == "edges kept" else "")
                clips = [
                    taa(j, offsets, f, alpha, args.unjitter, args.history_tap)[warm:]
                    for j, f in zip(jittered, fl, strict=True)
                ]
                rows[name] = clips
        for name, clips in rows.items():
            per_start = [
                clip_errors([c], [r], Clip(args.frames, float(args.fps), (s,), (f,)))
                for c, r, s, f in zip(clips, reference, starts, clip.flows, strict=True)
            ]
            whole = clip_errors(clips, reference, clip)
            results.append({
                "size": list(size), "scene": scene_name, "preset": preset, "row": name,
                **whole, "flicker_excess": whole["flicker"] - ref_flicker, "reference_flicker": ref_flicker,
                "per_start": [{"start": s, **e} for s, e in zip(starts, per_start, strict=True)],
            })  # fmt: skip
        if preset == args.presets[0]:
            first = f"taa a={args.alphas[0]:g}"
            shown.update({f"{preset} {n}": rows[n][0] for n in ("plain", "jittered", first, f"{first} edges")})
    history = {
        "mask_share": clip.mask_share,
        "edges_kept_share": float(np.mean([f.share for k in kept for f in k[warm:]])),
    }
    return results, {"frames": shown, **history}


def main(argv=None) -> int:
    p = common.parser(__doc__, "taa.json")
    p.add_argument("--sizes", nargs="+", default=list(SIZES), help="WxH ... (default: 160x90 320x180)")
    p.add_argument("--scenes", nargs="+", default=list(SCENES))
    p.add_argument("--presets", nargs="+", default=list(PRESETS))
    common.add_frames(p, 12, "frames measured per clip (default 12)")
    p.add_argument("--warmup", type=int, default=8, help="TAA frames before each clip start (default 8)")
    p.add_argument("--fps", type=float, default=30.0)
    common.add_times(p, help="clip starts (default 2 30)")
    p.add_argument("--alphas", type=float, nargs="+", default=list(ALPHAS))
    p.add_argument("--jitter", choices=("halton", "r2"), default="halton")
    p.add_argument("--unjitter", choices=("none", "resample"), default="none")
    p.add_argument("--history-tap", choices=("catmull-rom", "bilinear"), default="catmull-rom")
    p.add_argument("--strip", type=Path, help="a PNG: 4 frames of the first size and scene, enlarged 4x")
    args = p.parse_args(argv)
    try:
        sizes = [common.parse_size(s) for s in args.sizes]
        if args.frames < 2 or args.warmup < 0 or not all(0 < a <= 1 for a in args.alphas):
            raise ValueError("--frames must be 2 or more, --warmup 0 or more, --alphas in (0, 1]")
        for s in args.scenes:
            load(s)
    except (ValueError, argparse.ArgumentTypeError) as err:
        print(f"taa: {err}", file=sys.stderr)
        return 2
    adapter = common.adapter()
    print(f"{common.adapter_line(adapter)}; {args.frames} frames at "
          f"{args.fps:g} fps from {', '.join(f'{t:g}' for t in args.times)} s after {args.warmup} warm-up frames; "
          f"jitter {args.jitter}, unjitter {args.unjitter}, history tap {args.history_tap}")  # fmt: skip
    columns = [("size", "<11"), ("scene", "<13"), ("preset", "<8"), ("row", "<16"), ("FLIP", "8.4f"), ("p95", "8.4f"),
               ("flicker", "9.2f"), ("ref", "7.2f")]  # fmt: skip
    columns += [c for t in args.times for c in ((f"FLIP@{t:g}", "10.4f"), (f"flk@{t:g}", "9.2f"))]
    print(common.heading(columns))
    results, kept, strip_rows = [], [], []
    for size in sizes:
        for scene_name in args.scenes:
            try:
                rows, extra = measure(scene_name, size, args)
            except ValueError as err:
                print(f"taa: {err}", file=sys.stderr)
                return 2
            kept.append({"size": list(size), "scene": scene_name, **{k: v for k, v in extra.items() if k != "frames"}})
            if args.strip is not None and not results:
                from PIL import Image

                args.strip.parent.mkdir(parents=True, exist_ok=True)
                Image.fromarray(common.strip(extra["frames"], first=0)).save(args.strip)
                strip_rows = list(extra["frames"])
            for r in rows:
                cells = [common.size_text(size), scene_name, r["preset"], r["row"], r["clip_flip"], r["clip_flip_p95"],
                         r["flicker"], r["reference_flicker"]]  # fmt: skip
                cells += [v for e in r["per_start"] for v in (e["clip_flip"], e["flicker"])]
                print(common.line(columns, cells), flush=True)
            results += rows
    report = common.report(adapter, frames=args.frames, warmup=args.warmup, fps=args.fps, times=args.times,
                           alphas=args.alphas, jitter=args.jitter, unjitter=args.unjitter,
                           history_tap=args.history_tap, history=kept, rows=results)  # fmt: skip
    common.write_json(args.out, report, say=False)
    if args.strip is not None:
        print(f"wrote {args.strip}: rows {', '.join(strip_rows)}; 4 frames from the first start")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
