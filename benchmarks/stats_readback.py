"""What reading a frame's march statistics back costs: the workgroups' records copied to the CPU
and summed there (every frame did this before stats_total.py), against their totals summed on the
GPU and the few bytes of them copied (what a frame does on a GPU now: limits.totals_on_gpu), taking turns.

    python benchmarks/stats_readback.py --sizes 1920x1080 3840x2160

Each variant, after one frame of the default scene filled the records: the copy into a mapped
buffer, the submission, the map, and the MarchStats made of what it holds; wall ms and this
process's CPU ms, the bytes copied, and that both give the same MarchStats.
"""

from __future__ import annotations

import time

import numpy as np
import wgpu

import wgpu_lattice
from wgpu_lattice.render.stats import MarchStats
from wgpu_lattice.render.stats_total import TOTALS_BYTES, StatsTotal, totals

try:  # python -m benchmarks.stats_readback, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/stats_readback.py from anywhere
    import common


def read_back(renderer, source, encode_first=None) -> np.ndarray:
    """`source` (a storage buffer) copied into a mapped buffer and read, after `encode_first`."""
    device = renderer.device
    target = device.create_buffer(size=source.size, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
    encoder = device.create_command_encoder()
    if encode_first is not None:
        encode_first(encoder)
    encoder.copy_buffer_to_buffer(source, 0, target, 0, source.size)
    device.queue.submit([encoder.finish()])
    target.map_sync(wgpu.MapMode.READ)
    data = np.frombuffer(target.read_mapped(), dtype=np.uint8).copy()
    target.unmap()
    return data


def variants(renderer) -> dict:
    """name -> a function reading the statistics back that way, returning the MarchStats."""
    march, pixels = renderer.march, renderer.stats().pixels
    total = march.total or StatsTotal(renderer.device, march.stats)  # a CPU adapter reads the records
    return {
        "records": lambda: MarchStats.from_workgroups(read_back(renderer, march.stats), pixels),
        "totals": lambda: MarchStats.from_totals(totals(read_back(renderer, total.buffer, total.encode)), pixels),
    }


def timed(fn, clock) -> float:
    t0 = clock()
    fn()
    return 1000 * (clock() - t0)


def measure(size, rounds: int) -> list[dict]:
    renderer = wgpu_lattice.Renderer("lattice", size)
    renderer.render(2.0)
    ways = variants(renderer)
    same = ways["records"]() == ways["totals"]() == renderer.stats()
    wall = common.timed_in_turns({n: (lambda f=f: timed(f, time.perf_counter)) for n, f in ways.items()}, rounds, 3)
    cpu = common.timed_in_turns({n: (lambda f=f: timed(f, time.process_time)) for n, f in ways.items()}, rounds, 3)
    copied = {"records": renderer.march.stats.size, "totals": TOTALS_BYTES}
    return [
        {"size": list(size), "variant": n, "wall_ms": wall[n], "cpu_ms": cpu[n], "bytes": copied[n], "same_stats": same}
        for n in ways
    ]


def main(argv=None) -> int:
    p = common.parser(__doc__, "stats-readback.json")
    common.add_sizes(p, ((1920, 1080), (3840, 2160)))
    common.add_rounds(p, 5)
    args = p.parse_args(argv)
    adapter = common.adapter()
    rows = [row for size in args.sizes for row in measure(size, args.rounds)]
    print(common.adapter_line(adapter))
    print(f"{'size':<11}{'variant':<9}{'wall ms':>9}{'cpu ms':>9}{'bytes':>11}  same stats")
    for r in rows:
        size = f"{r['size'][0]}x{r['size'][1]}"
        print(f"{size:<11}{r['variant']:<9}{r['wall_ms']:9.3f}{r['cpu_ms']:9.3f}{r['bytes']:11,}  {r['same_stats']}")
    common.write_json(args.out, common.report(adapter, rounds=args.rounds, rows=rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
