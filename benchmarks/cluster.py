"""Distributed rendering: one process against a local Dask cluster, and where the cluster's time
goes (starting it, rendering, moving chunks to the client, joining them). A table and JSON.

    python benchmarks/cluster.py [--size 640x360] [--frames 240] [--workers 2]

Rows: `one process` is `wgpu-lattice render` (a Renderer, then the exporter); `workers N` is
`render --workers N` (chunk bytes travel to the client); `workers N, shared dir` is the same with
`--shared-dir` (only paths travel). Every row writes the same MP4 (GOPs of 60 frames). The load
average before the run and after each row shows whether other work shared the machine; the CPU
time per frame (the renderer's threads and the encoder's) does not depend on it.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from wgpu_lattice import Renderer
from wgpu_lattice.output import dask_client as cluster
from wgpu_lattice.output.export import export

try:  # python -m benchmarks.cluster, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/cluster.py from anywhere: its folder is on sys.path
    import common


def one_process(size, frames: int, out: Path) -> dict:
    t0, cpu = time.perf_counter(), cluster.cpu_seconds()  # the Renderer's build counted, as on a worker
    renderer = Renderer("lattice", size)
    built = time.perf_counter()
    export(renderer, out, frames=frames, fps=30.0, progress=False)
    end = time.perf_counter()
    return {"wall_s": end - t0, "start_s": built - t0, "collect_s": 0.0, "join_s": 0.0, "task_s": end - built,
            "cpu_s": cluster.cpu_seconds() - cpu}  # fmt: skip


def on_workers(size, frames: int, workers: int, out: Path, shared: Path | None) -> dict:
    t0 = time.perf_counter()
    result = cluster.render("lattice", size, out, workers=workers, frames=frames, fps=30.0, shared_dir=shared,
                            progress=False)  # fmt: skip
    s = result.seconds
    return {
        "wall_s": time.perf_counter() - t0,  # with the cluster's shutdown
        "start_s": s["connect"],
        "collect_s": s["collect"],
        "join_s": s["join"],
        "task_s": s["render"],  # summed over the tasks, on the workers
        "cpu_s": s["render_cpu"],  # CPU time of the tasks, the encoders' included
        "chunks": result.chunks,
        "chunk": result.chunk,
    }


def main(argv=None) -> int:
    p = common.parser(__doc__, "cluster.json")
    common.add_size(p, (640, 360))
    common.add_frames(p, 240)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    load = os.getloadavg()
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "shared").mkdir()
        n = args.workers
        for name, run in (
            ("one process", lambda: one_process(args.size, args.frames, tmp / "one.mp4")),
            (f"workers {n}", lambda: on_workers(args.size, args.frames, n, tmp / "w.mp4", None)),
            (f"workers {n}, shared dir", lambda: on_workers(args.size, args.frames, n, tmp / "s.mp4", tmp / "shared")),
        ):
            rows[name] = run()
            rows[name]["load_after"] = os.getloadavg()[0]  # other work on the machine shows here
    a = common.adapter()
    print(f"{common.adapter_line(a)}; {os.cpu_count()} CPU cores, load {load[0]:.1f} before; "
          f"lattice {common.size_text(args.size)}, {args.frames} frames to MP4")  # fmt: skip
    columns = [("", "<22"), ("wall s", "8.1f"), ("frames/s", "10.2f"), ("start s", "9.1f"), ("tasks s", "9.1f"),
               ("CPU ms/frame", "14.0f"), ("collect s", "11.2f"), ("join s", "8.2f"), ("collect+join", "13.1f"),
               ("", "<1"), ("load", "6.1f")]  # fmt: skip
    cells = []
    for name, r in rows.items():
        r["frames_per_s"] = args.frames / r["wall_s"]
        r["frames_per_s_after_start"] = args.frames / (r["wall_s"] - r["start_s"])
        r["collect_join_share"] = (r["collect_s"] + r["join_s"]) / r["wall_s"]
        cells.append((name, r["wall_s"], r["frames_per_s"], r["start_s"], r["task_s"], 1000 * r["cpu_s"] / args.frames,
                      r["collect_s"], r["join_s"], 100 * r["collect_join_share"], "%", r["load_after"]))  # fmt: skip
    print(common.table(columns, cells))
    report = common.report(a, cpu_count=os.cpu_count(), load_before=load[0], size=list(args.size),
                           frames=args.frames, workers=args.workers, rows=rows)  # fmt: skip
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
