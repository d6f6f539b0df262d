"""A paused window's converging picture: FLIP against `reference` after 1, 4, 16 and 64 accumulated
frames, beside `high`'s and the default's own single frame. Table and JSON.

    python -m benchmarks.accumulation [--size 320x180] [--frames 1,4,16,64] [--out FILE]

For `lattice` and `lattice-ggx` at T = 2 the default quality accumulates jittered frames
(Renderer.render(accumulate=k): every pixel traced, the reference's 4x4 rotated grid for the
first 16 frames, then R2) and each count's picture is held against the `reference` preset of the
same code (image_error.flip_error). The ms column is the wall time of one accumulating frame
(the median over the run, the GPU waited for), and the default's and high's one frame each.
"""

from __future__ import annotations

import time

import numpy as np

from wgpu_lattice import Renderer
from wgpu_lattice.measure.image_error import flip_error
from wgpu_lattice.scene.model import load

try:  # python -m benchmarks.accumulation, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/accumulation.py from anywhere: its folder is on sys.path
    import common

SCENES = ("lattice", "lattice-ggx")
T = 2.0


def timed_frame(renderer: Renderer, **render) -> tuple[np.ndarray, float]:
    """One frame's image and its wall time in ms (the GPU waited for)."""
    start = time.perf_counter()
    renderer.render(T, **render)
    renderer.wait()
    ms = (time.perf_counter() - start) * 1000.0
    return renderer.read()[..., :3], ms


def measure(scene_name: str, size, counts: list[int]) -> dict:
    scene = load(scene_name)
    reference, reference_ms = timed_frame(Renderer(scene.with_quality("reference"), size))
    row = {"scene": scene_name, "default": scene.quality["preset"], "reference_ms": reference_ms}
    for preset in ("high", scene.quality["preset"]):
        renderer = Renderer(scene.with_quality(preset), size)
        timed_frame(renderer)  # compiled and warm
        image, ms = timed_frame(renderer)
        row[preset] = {"flip": flip_error(reference, image), "ms": ms}
    renderer, frame_ms, row["accumulated"] = Renderer(scene, size), [], {}
    for k in range(max(counts)):
        image, ms = timed_frame(renderer, accumulate=k)
        frame_ms.append(ms)
        if k + 1 in counts:
            row["accumulated"][k + 1] = flip_error(reference, image)
    row["accumulating_frame_ms"] = float(np.median(frame_ms[1:] or frame_ms))
    return row


def table(rows: list[dict], counts: list[int]) -> str:
    head = ["scene", *(f"{n} frames" for n in counts), "high", "default", "ms/frame acc", "high ms", "default ms"]
    lines = []
    for row in rows:
        default = row[row["default"]]
        cells = [row["scene"], *(f"{row['accumulated'][n]:.4f}" for n in counts)]
        cells += [f"{row['high']['flip']:.4f}", f"{default['flip']:.4f} ({row['default']})"]
        cells += [f"{row['accumulating_frame_ms']:.0f}", f"{row['high']['ms']:.0f}", f"{default['ms']:.0f}"]
        lines.append(cells)
    return common.markdown(head, lines)


def main(argv=None) -> int:
    p = common.parser(__doc__, "accumulation.json")
    common.add_size(p, (320, 180))
    p.add_argument("--frames", default="1,4,16,64", help="the accumulated counts to measure FLIP at")
    p.add_argument("--scenes", default=",".join(SCENES))
    args = p.parse_args(argv)
    counts = sorted({int(n) for n in args.frames.split(",")})
    rows = [measure(name, args.size, counts) for name in args.scenes.split(",")]
    a = common.adapter()
    report = common.report(a, size=list(args.size), time=T, counts=counts, rows=rows)
    print(f"FLIP against reference, {common.size_text(args.size)}, T = {T:g}, {a['name']} ({a['backend']})")
    print(table(rows, counts))
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
