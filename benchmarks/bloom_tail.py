"""The post pass with the bloom pyramid's coarsest levels in one dispatch against a dispatch a level.

    python benchmarks/bloom_tail.py                                 # 1920x1080 and 3840x2160
    python benchmarks/bloom_tail.py --sizes 640x360 --rounds 9

The post pass alone (bloom_tail.wgsl's tail against the chain's down and up dispatches for each of
those levels) over one HDR image, each submitted alone and timed on the wall clock to its end, the
two taking turns, and the tail's one dispatch alone against the dispatches it stands for; also
how far apart the two outputs are, in 8-bit levels.
"""

from __future__ import annotations

import time

import numpy as np
import wgpu

try:  # python -m benchmarks.bloom_tail, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/bloom_tail.py from anywhere: its folder is on sys.path
    import common


def post_passes(size):
    """The post pass of the lattice's effects over a bright-striped HDR image of `size`, with the
    tail and without (limits.bloom_tail held to each while it is made), and the output."""
    from wgpu_lattice.render import bloom, gpu, limits
    from wgpu_lattice.render.post_pass import GROUP, PostPass
    from wgpu_lattice.scene.model import load

    device, (w, h) = gpu.device(), size
    usage = wgpu.TextureUsage
    source = device.create_texture(size=(w, h, 1), format="rgba16float", usage=usage.TEXTURE_BINDING | usage.COPY_DST)
    y, x = np.mgrid[:h, :w] / h
    hdr = np.where((np.sin(9 * x + 4 * y) > 0.95) | (np.hypot(x - 0.9, y - 0.5) < 0.05), 3.0, 0.05)
    rgba = np.ones((h, w, 4), dtype=np.float16)
    rgba[..., :3] = hdr[..., None]
    device.queue.write_texture(
        {"texture": source}, rgba.tobytes(), {"bytes_per_row": w * 8, "rows_per_image": h}, (w, h, 1)
    )
    output = device.create_texture(size=(w, h, 1), format="rgba8unorm", usage=usage.STORAGE_BINDING | usage.COPY_SRC)
    sampler = device.create_sampler(mag_filter="linear", min_filter="linear")
    scene = load("lattice")
    posts, chosen = {}, limits.bloom_tail
    try:
        for name in ("tail", "chain"):
            limits.bloom_tail = lambda _info, on=name == "tail": on
            posts[name] = PostPass(device, scene, source, output, sampler, scaled=False)
    finally:
        limits.bloom_tail = chosen
    levels = bloom.level_sizes(size)
    small = sum(-(-a // GROUP) * -(-b // GROUP) < bloom.TAIL_GROUPS for a, b in levels)
    return posts, output, len(levels), small


def run(device, post, fence) -> float:
    """One submission of the post pass alone, to its end (a map of `fence`, cleared after it, the
    way readback.py waits): wall ms."""
    t0 = time.perf_counter()
    encoder = device.create_command_encoder()
    cpass = encoder.begin_compute_pass()
    post.encode(cpass)
    cpass.end()
    encoder.clear_buffer(fence)
    device.queue.submit([encoder.finish()])
    fence.map_sync(wgpu.MapMode.READ)
    fence.unmap()
    return 1e3 * (time.perf_counter() - t0)


class Dispatches:
    """Some of a post pass's dispatches, to encode alone."""

    def __init__(self, dispatches):
        self.dispatches = dispatches

    def encode(self, cpass):
        for pipeline, group, workgroups in self.dispatches:
            cpass.set_pipeline(pipeline)
            cpass.set_bind_group(0, group)
            cpass.dispatch_workgroups(*workgroups, 1)


def tail_alone(posts) -> dict:
    """The tail's dispatch alone, and the chain's dispatches in its place (the same places on)."""
    tail, chain = posts["tail"].dispatches, posts["chain"].dispatches
    at = next(i for i, (_, _, workgroups) in enumerate(tail) if workgroups == (1, 1))
    return {
        "tail alone": Dispatches(tail[at : at + 1]),
        "levels alone": Dispatches(chain[at : at + 1 + len(chain) - len(tail)]),
    }


def picture(device, post, output, fence) -> np.ndarray:
    from wgpu_lattice.render.readback import row_bytes

    run(device, post, fence)
    w, h = output.size[:2]
    data = device.queue.read_texture(
        {"texture": output}, {"bytes_per_row": row_bytes(w), "rows_per_image": h}, (w, h, 1)
    )
    return np.frombuffer(data, dtype=np.uint8).reshape(h, -1)[:, : 4 * w].reshape(h, w, 4)[..., :3].astype(int)


def measure(size, rounds: int, tries: int) -> dict:
    from wgpu_lattice.render import gpu

    device = gpu.device()
    posts, output, levels, small = post_passes(size)
    fence = device.create_buffer(size=8, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
    parts = {**posts, **(tail_alone(posts) if posts["tail"].tail is not None else {})}
    for post in parts.values():  # compiled and warm
        run(device, post, fence)
    variants = {name: (lambda p=p: run(device, p, fence)) for name, p in parts.items()}
    times = common.timed_in_turns(variants, rounds, tries)
    d = np.abs(picture(device, posts["tail"], output, fence) - picture(device, posts["chain"], output, fence))
    return {"size": list(size), "levels": levels, "levels_under_tail_groups": small,
            "tail_from_level": None if posts["tail"].tail is None else posts["tail"].tail + 1,
            "dispatches": {n: len(p.dispatches) for n, p in posts.items()},
            "tail_ms": times["tail"], "chain_ms": times["chain"],
            "tail_alone_ms": times.get("tail alone"), "levels_alone_ms": times.get("levels alone"),
            "max_levels": int(d.max()), "mean_levels": float(d.mean())}  # fmt: skip


COLUMNS = [("size", "<11"), ("levels", ">7d"), ("tail from", ">10"), ("dispatches", ">11"), ("tail ms", ">9.2f"),
           ("chain ms", ">9.2f"), ("ratio", ">7.3f"), ("tail alone", ">11.2f"), ("its levels", ">11.2f"),
           ("max", ">5d"), ("mean", ">8.4f")]  # fmt: skip


def main(argv=None) -> int:
    p = common.parser(__doc__, "bloom_tail.json")
    common.add_sizes(p, [(1920, 1080), (3840, 2160)])
    common.add_rounds(p, 7)
    p.add_argument("--tries", type=int, default=2, help="submissions a variant a round, the least counted")
    args = p.parse_args(argv)
    rows = [measure(size, args.rounds, args.tries) for size in args.sizes]
    print(common.adapter_line(common.adapter()))
    print(
        common.table(
            COLUMNS,
            [
                (
                    common.size_text(r["size"]),
                    r["levels"],
                    str(r["tail_from_level"] or "-"),
                    f"{r['dispatches']['tail']} / {r['dispatches']['chain']}",
                    r["tail_ms"],
                    r["chain_ms"],
                    r["tail_ms"] / r["chain_ms"],
                    r["tail_alone_ms"],
                    r["levels_alone_ms"],
                    r["max_levels"],
                    r["mean_levels"],
                )
                for r in rows
            ],
        )
    )
    common.write_json(args.out, common.report(common.adapter(), rounds=args.rounds, tries=args.tries, rows=rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
