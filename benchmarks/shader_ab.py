"""Time WGSL variants against each other in one process, taking turns: a copy of wgsl/ you edited
against the original, say. Each variant is a folder of WGSL sources (as WGPU_LATTICE_SHADERS
takes), optionally with a preset after a colon; "-" is the installed sources.

    python benchmarks/shader_ab.py - /tmp/my-wgsl                     # the march pass, medium
    python benchmarks/shader_ab.py - /tmp/my-wgsl -:seed /tmp/my-wgsl:seed --passes march,post

Per round, each variant renders each time `--tries` times and counts its least (a busy machine
only ever adds); the median over rounds is reported, with the ratio to the first variant and the
mean march steps (a change that moves them changes the picture too: check it with
`wgpu-lattice accuracy`). Prints a table; --json writes it.
"""

from __future__ import annotations

import os
import statistics
import sys
import time

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.render import shaders

try:  # python -m benchmarks.shader_ab, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/shader_ab.py from anywhere: its folder is on sys.path
    import common


def renderer_for(variant: str, scene: str, quality: str, size) -> Renderer:
    folder, _, preset = variant.partition(":")
    if folder == "-":
        os.environ.pop(shaders.SHADERS_ENV, None)
    else:
        os.environ[shaders.SHADERS_ENV] = folder
    shaders.clear()  # the sources and modules are cached: read this variant's
    return Renderer(load_scene(scene).with_quality(preset or quality), size)


def main(argv=None) -> int:
    p = common.parser(__doc__, flags=("--json", "--out"), out_help="JSON file (default: none written)")
    p.add_argument("variants", nargs="+", help="FOLDER[:PRESET], '-' for the installed sources")
    p.add_argument("--scene", default="lattice")
    p.add_argument("--quality", default="medium", help="the preset of variants that name none")
    common.add_size(p, (640, 360))
    common.add_times(p)
    p.add_argument("--passes", default="march", help="comma-separated passes timed (default: march)")
    common.add_rounds(p, 6)
    p.add_argument("--tries", type=int, default=3, help="frames at each time a round; the least counts")
    args = p.parse_args(argv)
    renderers = {v: renderer_for(v, args.scene, args.quality, args.size) for v in args.variants}
    wanted = args.passes.split(",")

    def once(r: Renderer, t: float) -> float:
        t0 = time.perf_counter()
        r.render(t, readback=False, passes=[n for n in r.passes if n in wanted])
        r.wait()
        return 1000 * (time.perf_counter() - t0)

    def a_round(r: Renderer) -> float:
        once(r, args.times[0])
        return statistics.mean(common.least(lambda t=t: once(r, t), args.tries) for t in args.times)

    got = common.timed_in_turns({v: (lambda r=r: a_round(r)) for v, r in renderers.items()}, args.rounds)
    a = common.adapter()
    print(f"{common.adapter_line(a)}; {args.scene} at {common.size_text(args.size)}, passes {args.passes}, "
          f"T = {args.times}")  # fmt: skip
    first = got[args.variants[0]]
    rows = []
    for v, r in renderers.items():
        r.render(args.times[0])
        rows.append({"variant": v, "ms": got[v], "ratio": got[v] / first, "mean_steps": r.stats().mean})
    print(common.table([("variant", "<32"), ("ms", "9.2f"), ("x first", "9.3f"), ("steps", "8.2f")],
                       [(r["variant"], r["ms"], r["ratio"], r["mean_steps"]) for r in rows]))  # fmt: skip
    if args.out:
        common.write_json(args.out, common.report(a, size=list(args.size), passes=wanted, rows=rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
