"""Wall milliseconds of whole frames of the default scene at its default quality, through only
the part of the Renderer API every version of wgpu-lattice has had: Renderer("lattice", size),
render(t, readback=False) and wait(). So the same script times this checkout and an older one
(bench.py --baseline runs it on both, alternately, each in a process of its own).

    python benchmarks/frame_time.py 640x360 [--frames 20]

prints one line of JSON: the wgpu_lattice it imported, and the median and least frame time
(--out also writes it to a file). It imports benchmarks/common.py from beside itself, not from the
checkout timed, which may be older than the helper.
"""

from __future__ import annotations

import json
import statistics
import time

import wgpu_lattice

try:  # python -m benchmarks.frame_time, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/frame_time.py from anywhere, or an older checkout's benchmarks/ first
    import common


def main(argv=None) -> int:
    p = common.parser(__doc__, out_help="also write the JSON line to this file")
    p.add_argument("size", help="WxH")
    common.add_frames(p, 20, "frames timed, at T = 2 and 30 s in turn")
    args = p.parse_args(argv)
    size = tuple(int(n) for n in args.size.lower().split("x"))
    renderer = wgpu_lattice.Renderer("lattice", size)
    ms = []
    for k in range(args.frames + 2):  # two frames first: compiling, first dispatches
        t0 = time.perf_counter()
        renderer.render(2.0 if k % 2 else 30.0, readback=False)
        renderer.wait()
        ms.append(1000 * (time.perf_counter() - t0))
    ms = ms[2:]
    result = {"package": wgpu_lattice.__file__, "median_ms": statistics.median(ms), "min_ms": min(ms)}
    print(json.dumps(result))
    if args.out:
        common.write_json(args.out, result, say=False)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
