"""The picture before and after: FLIP, sparkles and flicker per anti-aliasing mode, with ms. Table and JSON.

    python benchmarks/image_quality.py --before /tmp/before     # a checkout of an older commit

For the default scene and `lattice-ggx` at 640x360 (--size), at T = 2 and 30 s (--times), each row
renders the scene and is held against the `reference` preset of the same code:

    FLIP       mean FLIP against the reference (image_error.errors), averaged over the times
    sparkle    share of isolated bright pixels: luminance more than 0.35 above the median of
               its 5x5 neighbourhood (sRGB values in 0..1), with the reference's share beside it
    flicker    mean |change| of a frame over 1/60 s, in 8-bit levels, with the reference's
    ms         the profiler's time per frame (the sum of the passes' medians) and the post pass's

The rows of the code under test and of `--before` run in subprocesses one after another in one
run, each importing its own wgpu_lattice (PYTHONPATH), so they see the same machine.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from wgpu_lattice.measure import image_error

try:  # python -m benchmarks.image_quality, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/image_quality.py from anywhere: its folder is on sys.path
    import common

ROOT = Path(__file__).resolve().parents[1]
SCENES = ("lattice", "lattice-ggx")
TIMES = (2.0, 30.0)
SIZE = (640, 360)
AFTER = {
    "off": {"antialias": "off"},
    "adaptive 4": {"antialias": "adaptive", "samples": 4},
    "full 4": {"antialias": "full", "samples": 4},
}

# Run inside a subprocess with the code under test on PYTHONPATH: renders each row at each time
# and 1/60 s later, profiles it, and saves the frames and times.
WORKER = r"""
import json, sys
import numpy as np
import wgpu_lattice
from wgpu_lattice.measure.profile import run_profile

rows, size, times, out = json.loads(sys.argv[1]), tuple(json.loads(sys.argv[2])), json.loads(sys.argv[3]), sys.argv[4]
frames, report = {}, {}
for key, (scene_name, preset, knobs) in rows.items():
    scene = wgpu_lattice.load_scene(scene_name).with_quality(preset)
    if knobs:
        scene = scene.with_knobs(**knobs)
    prof = run_profile(scene, size, frames=3, warmup=1, start_time=times[0], progress=False, isolated_frames=2)
    data = prof.to_json()
    r = prof.renderer
    for k, t in enumerate(times):
        for j, dt in enumerate((0.0, 1.0 / 60.0)):
            r.render(t + dt)
            frames[f"{key}|{k}|{j}"] = r.read()[..., :3]
    report[key] = {"ms": sum(p["median_ms"] for p in data["passes"].values()),
                   "post_ms": data["passes"].get("post", {}).get("median_ms"), "timing": data["timing"]}
np.savez_compressed(out + ".npz", **frames)
open(out + ".json", "w").write(json.dumps(report))
"""


def luminance(rgb: np.ndarray) -> np.ndarray:
    return (rgb.astype(np.float64) / 255.0) @ np.array([0.2126, 0.7152, 0.0722])


def sparkle_share(rgb: np.ndarray) -> float:
    """Pixels more than 0.35 brighter than the median of their 5x5 neighbourhood."""
    lum = luminance(rgb)
    padded = np.pad(lum, 2, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, (5, 5))
    median = np.median(windows.reshape(*lum.shape, 25), axis=-1)
    return float(np.mean(lum - median > 0.35))


def flicker(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a.astype(np.int16) - b.astype(np.int16)).mean())


def render(code: Path, rows: dict, tmp: Path, tag: str, size, times):
    out = str(tmp / tag)
    env = {**os.environ, "PYTHONPATH": str(code)}
    args = [json.dumps(rows), json.dumps(list(size)), json.dumps(list(times)), out]
    subprocess.run([sys.executable, "-c", WORKER, *args], check=True, env=env, cwd=tmp)
    frames = np.load(out + ".npz")
    return {k: frames[k] for k in frames.files}, json.loads(Path(out + ".json").read_text())


def summarise(frames: dict, report: dict, key: str, ref_key: str, times) -> dict:
    errs, sparkles, flickers = [], [], []
    for k in range(len(times)):
        image, ref = frames[f"{key}|{k}|0"], frames[f"{ref_key}|{k}|0"]
        errs.append(image_error.errors(ref, image))
        sparkles.append(sparkle_share(image))
        flickers.append(flicker(image, frames[f"{key}|{k}|1"]))
    return {
        "flip": image_error.mean_errors(errs)["flip"],
        "sparkle": float(np.mean(sparkles)),
        "flicker": float(np.mean(flickers)),
        **report[key],
    }


def main(argv=None) -> int:
    p = common.parser(__doc__, "image_quality.json")
    p.add_argument("--before", type=Path, help="a checkout of the code to compare with (its repository root)")
    common.add_size(p, SIZE)
    common.add_times(p, TIMES)
    args = p.parse_args(argv)
    versions = [("after", ROOT, {"reference": ("reference", {}), **{k: ("medium", v) for k, v in AFTER.items()}})]
    if args.before:
        versions.insert(
            0, ("before", args.before.resolve(), {"reference": ("reference", {}), "medium": ("medium", {})})
        )
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for version, code, rows in versions:
            for scene in SCENES:
                keyed = {f"{scene}/{name}": (scene, preset, knobs) for name, (preset, knobs) in rows.items()}
                common.note(f"rendering {version}: {scene}")
                frames, report = render(code, keyed, Path(tmp), f"{version}-{scene}", args.size, args.times)
                ref = summarise(frames, report, f"{scene}/reference", f"{scene}/reference", args.times)
                for name in rows:
                    if name == "reference":
                        continue
                    row = summarise(frames, report, f"{scene}/{name}", f"{scene}/reference", args.times)
                    results.append({"version": version, "scene": scene, "row": name, **row,
                                    "reference_sparkle": ref["sparkle"], "reference_flicker": ref["flicker"],
                                    "reference_ms": ref["ms"]})  # fmt: skip
    a = common.adapter()
    print(f"{common.adapter_line(a)}; {common.size_text(args.size)}, T = {tuple(args.times)}")
    columns = [("version", "<8"), ("scene", "<13"), ("row", "<12"), ("FLIP", "8.4f"), ("sparkle", "9.2%"),
               ("(ref)", "8.2%"), ("flicker", "9.2f"), ("(ref)", "7.2f"), ("ms", "8.1f"),
               ("post ms", "9.1f")]  # fmt: skip
    cells = [(r["version"], r["scene"], r["row"], r["flip"], r["sparkle"], r["reference_sparkle"], r["flicker"],
              r["reference_flicker"], r["ms"], r["post_ms"]) for r in results]  # fmt: skip
    print(common.table(columns, cells))
    common.write_json(args.out, common.report(a, size=list(args.size), times=list(args.times), rows=results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
