"""The CPU's part of reading a frame back: Renderer.read() of a frame the GPU has finished (its
map already resolved), so what is timed is the copying and the parsing of the image, the march
statistics and the pass times; wall and CPU ms, the median over frames.

    python benchmarks/readback.py --sizes 1920x1080 3840x2160 --frames 5

Run it on two checkouts (PYTHONPATH=the other one) to compare them: the figures depend on the
image's bytes alone, not on what the frame shows (the `low` preset keeps the frames quick).
"""

from __future__ import annotations

import statistics
import time

import wgpu_lattice

try:  # python -m benchmarks.readback, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/readback.py from anywhere
    import common


def measure(size, frames: int) -> dict:
    renderer = wgpu_lattice.Renderer(wgpu_lattice.load_scene("lattice").with_quality("low"), size)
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


def main(argv=None) -> int:
    p = common.parser(__doc__, "readback.json")
    common.add_sizes(p, ((1920, 1080), (3840, 2160)))
    common.add_frames(p, 5, "frames read at each size; the median counts")
    args = p.parse_args(argv)
    adapter = common.adapter()
    rows = [measure(size, args.frames) for size in args.sizes]
    print(common.adapter_line(adapter))
    print(f"{'size':<11}{'wall ms':>9}{'cpu ms':>9}  package")
    for r in rows:
        print(f"{r['size'][0]}x{r['size'][1]:<6}{r['wall_ms']:9.2f}{r['cpu_ms']:9.2f}  {r['package']}")
    common.write_json(args.out, common.report(adapter, frames=args.frames, rows=rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
