"""Export throughput: the exporter (next frame in flight while one is read back, encoding on a
thread) against a plain loop that renders, reads and encodes one frame at a time, and against
rendering the same frames alone (each waited for, nothing read back or encoded), the three taking
turns for --rounds rounds; a row's figure is its median over the rounds (benchmarks/common.py). The
exporter's time over the render-only time is what writing the MP4 costs. A table and JSON.

    python benchmarks/export_overlap.py [--size 640x360] [--frames 120] [--rounds 2]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from wgpu_lattice import Renderer
from wgpu_lattice.output.export import export, mp4_writer

try:  # python -m benchmarks.export_overlap, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/export_overlap.py from anywhere: its folder is on sys.path
    import common


def plain_loop(renderer: Renderer, out: Path, frames: int, fps: float) -> None:
    writer = mp4_writer(out, fps)
    for k in range(frames):
        renderer.render(k / fps)
        writer.append_data(renderer.read()[:, :, :3])
    writer.close()


def render_only(renderer: Renderer, frames: int, fps: float) -> None:
    for k in range(frames):
        renderer.render(k / fps, readback=False)
        renderer.wait()


def seconds(fn, out: Path) -> float:
    t0 = time.perf_counter()
    fn(out)
    return time.perf_counter() - t0


def main(argv=None) -> int:
    p = common.parser(__doc__, "export_overlap.json")
    common.add_size(p, (640, 360))
    common.add_frames(p, 120)
    common.add_rounds(p, 2, "rounds, the rows taking turns; the median counts")
    args = p.parse_args(argv)
    renderer = Renderer("lattice", args.size)
    renderer.render(0.0)
    renderer.read()  # compile and warm up
    with tempfile.TemporaryDirectory() as tmp:
        rows = {
            "render only": lambda _out: render_only(renderer, args.frames, 30.0),
            "plain loop": lambda out: plain_loop(renderer, out, args.frames, 30.0),
            "exporter": lambda out: export(renderer, out, frames=args.frames, fps=30.0, progress=False),
        }
        turns = {name: (lambda fn=fn, name=name: seconds(fn, Path(tmp) / f"{name.replace(' ', '_')}.mp4"))
                 for name, fn in rows.items()}  # fmt: skip
        results = {name: args.frames / s for name, s in common.timed_in_turns(turns, args.rounds).items()}
    a = common.adapter()
    print(f"{common.adapter_line(a)}; lattice {common.size_text(args.size)}, {args.frames} frames to MP4")
    print(common.table([("", "<12"), ("frames/s", "8.2f"), ("x render-only time", "20.2f")],
                       [(name, fps, results["render only"] / fps) for name, fps in results.items()]))  # fmt: skip
    ratio = results["render only"] / results["exporter"]
    report = common.report(a, scene="lattice", quality=renderer.scene.quality["preset"], size=list(args.size),
                           frames=args.frames, rounds=args.rounds, frames_per_s=results,
                           exporter_over_render_only=ratio)  # fmt: skip
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
