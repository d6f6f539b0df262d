"""The CPU's part of reading frames back: the exporter's loop with a readback ring of 2 against
one of 3 (Renderer(ring=...)), and Renderer.read() of a frame the GPU has finished.

The export part: `wgpu-lattice render`'s path (export() to an MP4, Renderer.frames() keeping
ring - 1 frames rendered ahead of the one read, encoding on a thread) at each --export-sizes, the
rings taking turns for --rounds rounds; per frame, the wall ms and the CPU ms of the calling
thread (encoding, submitting, waiting and copying the image out: on lavapipe the GPU's work runs
on threads of its own, and ffmpeg in a process of its own), and of the wall ms, those spent in
Renderer.render() (where a submission waits for the frame before it) and in read(), and the share
of reads whose frame was not back yet (Renderer.ready() false just before the read); the median
over the rounds.

The read part: read() and stats() of a frame waited for (its map already resolved), so what is
timed is the copying and the parsing of the image, the march statistics and the pass times; wall
and CPU ms, the median over --frames frames at each --sizes.

    python benchmarks/readback.py --export-sizes 640x360 1920x1080 --rounds 5 --sizes 1920x1080 3840x2160

The `low` preset keeps the frames quick: the figures depend on the image's bytes, not on what the
frame shows. WGPU_LATTICE_ADAPTER=opengl measures the other adapter.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

import wgpu_lattice
from wgpu_lattice.output.export import export

try:  # python -m benchmarks.readback, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/readback.py from anywhere
    import common


def scene():
    return wgpu_lattice.load_scene("lattice").with_quality("low")


def measure(size, frames: int) -> dict:
    renderer = wgpu_lattice.Renderer(scene(), size)
    wall, cpu = [], []
    for k in range(frames + 1):  # the first frame compiles and allocates
        n = renderer.render(2.0 + k)
        renderer.wait()  # the frame done and its map resolved: read() copies and parses only
        t0, c0 = time.perf_counter(), time.process_time()
        renderer.read(n)
        renderer.stats(n)
        wall.append(1000 * (time.perf_counter() - t0))
        cpu.append(1000 * (time.process_time() - c0))
    return {"size": list(size), "wall_ms": statistics.median(wall[1:]), "cpu_ms": statistics.median(cpu[1:]),
            "package": wgpu_lattice.__file__}  # fmt: skip


EXPORT_FIGURES = ("wall_ms", "cpu_ms", "render_ms", "read_ms", "not_back")  # export_once's, in its order


def timed(method, spent: list):
    """`method`, its wall seconds added to spent[0] at each call."""

    def call(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return method(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - t0

    return call


def export_once(renderer, out: Path, frames: int) -> tuple[float, ...]:
    """One export of `frames` frames to `out`: the wall ms, the calling thread's CPU ms, and the
    wall ms in render() and in read(), a frame; the share of reads that found their frame not back."""
    in_render, in_read, waited = [0.0], [0.0], []
    read = timed(renderer.read, in_read)

    def read_noting(frame):
        waited.append(not renderer.ready(frame))
        return read(frame)

    renderer.render, renderer.read = timed(renderer.render, in_render), read_noting
    try:
        t0, c0 = time.perf_counter(), time.thread_time()
        export(renderer, out, frames=frames, time=2.0, fps=30.0, progress=False)
        wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    finally:
        del renderer.render, renderer.read  # the class's own methods again
    return (*(1000 * s / frames for s in (wall, cpu, in_render[0], in_read[0])), sum(waited) / len(waited))


def measure_export(size, rings, frames: int, rounds: int, folder: Path) -> list[dict]:
    """Each ring's export loop at `size`, the rings taking turns (common.turn_order)."""
    renderers = {ring: wgpu_lattice.Renderer(scene(), size, ring=ring) for ring in rings}
    for ring, renderer in renderers.items():  # compiled, allocated and the export path loaded, untimed
        export(renderer, folder / f"warm{ring}.mp4", frames=2, fps=30.0, progress=False)
    got = {ring: [] for ring in rings}
    for k, ring in common.turn_order(rings, rounds):
        common.note(f"{common.size_text(size)} ring {ring}, round {k + 1} of {rounds}")
        got[ring].append(export_once(renderers[ring], folder / f"ring{ring}.mp4", frames))
    rows = []
    for ring, tries in got.items():
        row = {"size": list(size), "ring": ring}
        for name, values in zip(EXPORT_FIGURES, zip(*tries, strict=True), strict=True):
            row[name], row[f"{name}_rounds"] = common.median_of_least(values), list(values)
        rows.append(row)
    return rows


def main(argv=None) -> int:
    p = common.parser(__doc__, "readback.json")
    common.add_sizes(p, ((1920, 1080), (3840, 2160)), "WxH ... of the read part")
    p.add_argument("--export-sizes", nargs="*", type=common.parse_size, default=[(640, 360), (1920, 1080)],
                   help="WxH ... of the export part (none: no export part)")  # fmt: skip
    p.add_argument("--rings", nargs="+", type=int, default=[2, 3], help="readback rings the export part compares")
    common.add_frames(p, 5, "frames read at each size of the read part; the median counts")
    p.add_argument("--export-frames", type=int, default=24, help="frames an export renders")
    common.add_rounds(p, 3, "rounds of the export part, the rings taking turns; the median counts")
    args = p.parse_args(argv)
    adapter = common.adapter()
    load_before = list(os.getloadavg())
    with tempfile.TemporaryDirectory() as tmp:
        exports = [row for size in args.export_sizes
                   for row in measure_export(size, args.rings, args.export_frames, args.rounds, Path(tmp))]  # fmt: skip
    rows = [measure(size, args.frames) for size in args.sizes]
    print(common.adapter_line(adapter))
    print(f"the export loop, {args.export_frames} frames to MP4, median of {args.rounds} rounds in turns:")
    columns = [("size", "<11"), ("ring", ">5"), ("wall ms/frame", "14.2f"), ("cpu ms/frame", "13.2f"),
               ("in render()", "12.2f"), ("in read()", "10.2f"), ("reads not back", "15.2f")]  # fmt: skip
    cells = [(common.size_text(r["size"]), r["ring"], r["wall_ms"], r["cpu_ms"], r["render_ms"], r["read_ms"],
              r["not_back"]) for r in exports]  # fmt: skip
    print(common.table(columns, cells))
    print("read() and stats() of a finished frame:")
    print(f"{'size':<11}{'wall ms':>9}{'cpu ms':>9}  package")
    for r in rows:
        print(f"{r['size'][0]}x{r['size'][1]:<6}{r['wall_ms']:9.2f}{r['cpu_ms']:9.2f}  {r['package']}")
    print(f"load average before {load_before[0]:.2f}, after {os.getloadavg()[0]:.2f}")
    report = common.report(adapter, load_before=load_before, export_frames=args.export_frames, rounds=args.rounds,
                           export_rows=exports, frames=args.frames, rows=rows)  # fmt: skip
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
