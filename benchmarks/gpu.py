"""The GPU benchmark (benchmarks/gpu.sh runs it from the installed wheel): each preset of the
default scene at 1080p and 4K, per-pass GPU ms and frames per second with frames in flight, and
the machine it ran on, in one table and one JSON.

    python benchmarks/gpu.py                                   # refuses a software adapter
    python benchmarks/gpu.py --allow-software --sizes 32x18 --presets seed medium   # a dry run

It refuses a software adapter (Mesa's lavapipe or llvmpipe, SwiftShader: whatever Vulkan finds
when the GPU's driver does not load) with one line saying what it saw and the likely causes, and
exits 3, unless --allow-software is given.

Per row (a preset at a size; after the default preset, the same with the cone march off):

- frames per second with frames in flight: `--batch-s` seconds of frames submitted back to back
  (render(readback=False), nothing waited for in between, the statistics compiled out:
  Renderer(stats=False)) and one wait at the end, `--rounds`
  times after at least `--warmup-s` seconds and WARMUP_FRAMES frames of the same; the median
  round's ms a frame, and the CPU's ms a frame to encode and submit them (when the two are
  close, the figure is the CPU's, not the GPU's);
- per-pass ms: the profiler's (measure/profile.py), each frame waited for, from timestamps where
  wgpu_lattice.render.timing.trusted accepts them, else each pass alone on the wall clock; the
  row says which;
- steps and map evaluations per traced pixel and, with flip-evaluator installed, FLIP against the
  `reference` preset (bench.py's figures), averaged over `--times`.

A row whose frames would take longer than `--row-budget-s` (one frame timed first, times the
frames a row waits for) is skipped with a note: `reference` at 4K on a slow GPU.

It records the adapter (wgpu's adapter info), the versions of wgpu, wgpu-native, Python and the
project, the package's path (the wheel's, when gpu.sh runs it), the commit (`--commit`: the bench
runs outside the checkout), the timestamp period, the CPU and its load, what `nvidia-smi` says of
the GPU, and per row (gpu_machine.py) its clocks and clock-limit reasons sampled during the
frames in flight and the profiler's, the machine's load over them, the submissions a frame and
the bands per pass. FIGURES says what each figure includes. The JSON is written as the run
starts and after each row (`complete` false until the last), so a run stopped keeps its rows.
"""

from __future__ import annotations

import datetime
import importlib
import importlib.metadata
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import wgpu

import wgpu_lattice
from wgpu_lattice.errors import LatticeError
from wgpu_lattice.measure.profile import run_profile
from wgpu_lattice.render import gpu
from wgpu_lattice.scene.quality import DEFAULT

try:  # python -m benchmarks.gpu, or the checkout on sys.path
    from benchmarks import common
    from benchmarks import gpu_machine as machine
    from benchmarks.bench import frames_at, image_figures
except ImportError:  # python benchmarks/gpu.py from anywhere (gpu.sh): its folder is on sys.path
    import common
    import gpu_machine as machine
    from bench import frames_at, image_figures

HERE = Path(__file__).resolve().parent
PRESETS = ("seed", "low", "medium", "high", "reference")
SIZES = ((1920, 1080), (3840, 2160))
REFUSED = 3  # exit status for a software adapter without --allow-software
WARMUP_FRAMES = 10  # at least, in flight, before a row's frames per second
PROFILE_WARMUP = 10  # frames, each waited for, before the profiler's
ISOLATED_FRAMES = 3  # frames timed pass by pass for the wall-clock check
MIN_BATCH = 10  # frames a round at least
# Frames a row waits for whatever their time (the profiler's, its warm-up and isolated passes, the
# images, the least of the in-flight rounds): what --row-budget-s is held against.
WAITED_FRAMES = 160

SOFTWARE_NAMES = ("llvmpipe", "lavapipe", "softpipe", "swiftshader", "microsoft basic render")


def timestamp_period() -> dict:
    """Nanoseconds a timestamp tick as the queue reports it, and how it was asked."""
    fn = getattr(gpu, "timestamp_period", None)
    try:
        if fn is not None:
            return {"ns": float(fn()), "source": "wgpu_lattice.render.gpu.timestamp_period()"}
        from wgpu.backends.wgpu_native import _api

        period = _api.libf.wgpuQueueGetTimestampPeriod(gpu.device().queue._internal)
        return {"ns": float(period), "source": "wgpuQueueGetTimestampPeriod"}
    except Exception as e:  # an older or newer wgpu-py without the same internals
        return {"ns": None, "source": f"not read: {type(e).__name__}: {e}"}


def versions() -> dict:
    import wgpu.backends.wgpu_native as native

    def installed(name: str) -> str | None:
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return None

    return {
        "python": platform.python_version(),
        "python_executable": sys.executable,
        "platform": platform.platform(),
        "machine": platform.machine(),
        "wgpu": wgpu.__version__,
        "wgpu_native": native.__version__,
        "wgpu_native_lib": ".".join(map(str, native.lib_version_info)),
        "wgpu_lattice": wgpu_lattice.__version__,
        "wgpu_lattice_path": str(Path(wgpu_lattice.__file__).resolve().parent),
        "numpy": np.__version__,
        "flip_evaluator": installed("flip-evaluator"),
    }


def flip_missing() -> str | None:
    """Why FLIP cannot be computed here, or None."""
    try:
        importlib.import_module("flip_evaluator")
    except ImportError:
        return "flip-evaluator is not installed (pip has no wheel of it for this platform, e.g. aarch64 Linux)"
    return None


def is_software(info) -> bool:
    text = " ".join(str(info.get(k, "")) for k in ("device", "description", "vendor")).lower()
    return info.get("adapter_type") == "CPU" or any(name in text for name in SOFTWARE_NAMES)


def adapter_record(a) -> dict:
    """gpu.describe() and every field of wgpu's adapter info."""
    info = dict(a.info)
    return {**gpu.describe(), "software": is_software(info), "summary": a.summary, "info": info}


# --- one row ------------------------------------------------------------------------------


def batch(renderer, count: int, start: float) -> tuple[float, float]:
    """`count` frames submitted back to back from an idle GPU and waited for once: (seconds
    from the first submit to the last frame's end, seconds of the submitting alone)."""
    renderer.wait()
    t0 = time.perf_counter()
    for k in range(count):
        renderer.render(start + k / 60.0, readback=False)
    t1 = time.perf_counter()
    renderer.wait()
    t2 = time.perf_counter()
    return t2 - t0, t1 - t0


def in_flight(renderer, start: float, args, reason: str | None) -> dict:
    """Frames per second with frames in flight (see the module docstring), with the clocks, the
    CPU's load and the submissions a frame while the rounds ran."""
    count, spent, warm = 2, 0.0, 0
    while spent < args.warmup_s or warm < WARMUP_FRAMES:
        elapsed, _ = batch(renderer, count, start)
        spent, warm = spent + elapsed, warm + count
        per_frame = elapsed / count
        left = math.ceil((args.warmup_s - spent) / per_frame) if spent < args.warmup_s else count
        count = max(1, min(count * 2, left))
    frames = max(MIN_BATCH, math.ceil(args.batch_s / per_frame))
    submits = renderer.submits
    with machine.ClockSampler(reason) as clocks:
        got = [batch(renderer, frames, start) for _ in range(args.rounds)]
    ms = [1000 * elapsed / frames for elapsed, _ in got]
    submit = [1000 * submitted / frames for _, submitted in got]
    median = common.median_of_least(ms)
    return {
        "fps": 1000.0 / median,
        "ms_per_frame": median,
        "rounds_ms_per_frame": ms,
        "cpu_submit_ms": statistics.median(submit),
        "frames_per_round": frames,
        "warmup_frames": warm,
        "warmup_s": spent,
        "submits_per_frame": (renderer.submits - submits) / (frames * args.rounds),
        "bands": {p.name: p.bands for p in renderer.own_frames.select()},
        "clocks_during": clocks.summary(),
        "cpu_during": clocks.cpu_during,
    }


def one_frame_ms(renderer, t: float) -> float:
    """The second frame's wall ms, each waited for (the first compiles and allocates)."""
    for _ in range(2):
        t0 = time.perf_counter()
        renderer.render(t, readback=False)
        renderer.wait()
        ms = 1000 * (time.perf_counter() - t0)
    return ms


def measure_row(scene, size, args, reference, reason: str | None) -> dict:
    renderer = wgpu_lattice.Renderer(scene, size, stats=False)  # the timed frames count nothing
    first_ms = one_frame_ms(renderer, args.times[0])
    planned_s = first_ms / 1000 * WAITED_FRAMES
    if planned_s > args.row_budget_s:
        return {
            "skipped": f"a frame took {first_ms:.0f} ms: the row would take about {planned_s:.0f} s, "
            f"over --row-budget-s {args.row_budget_s:g}"
        }
    row = {"first_frame_ms": first_ms, **in_flight(renderer, args.times[0], args, reason)}
    del renderer
    with machine.ClockSampler(reason) as clocks:
        prof = run_profile(
            scene, size, frames=args.profile_frames, warmup=PROFILE_WARMUP, start_time=args.times[0],
            progress=False, isolated_frames=ISOLATED_FRAMES,
        )  # fmt: skip
    row.update(clocks_during_profile=clocks.summary(), cpu_during_profile=clocks.cpu_during)
    data = prof.to_json()
    passes = {name: s["median_ms"] for name, s in data["passes"].items()}
    row.update(
        passes_ms=passes,
        gpu_ms=sum(passes.values()),
        timing=data["timing"],
        timestamp_passes_ms={name: s["median_ms"] for name, s in data["timestamp_passes"].items()},
        isolated_wall_ms={name: s["median_ms"] for name, s in data["isolated_wall_ms"].items()},
        timestamps_trustworthy=data["timestamps_trustworthy"],
        profile_frames=data["frames"],
        profile_warmup=data["warmup"],
        steps=data["mean_steps"],
    )
    row.update(image_figures(prof.renderer, args.times, reference))
    return row


# --- the report ---------------------------------------------------------------------------


def configs(base, presets):
    """(label, preset, knobs, scene) of each row at a size: the presets, and after the default
    the default with the cone march off."""
    for preset in presets:
        yield preset, preset, {}, base.with_quality(preset)
        if preset == DEFAULT:
            yield f"{preset} cone off", preset, {"cone": False}, base.with_quality(preset).with_knobs(cone=False)


def cone_rows(rows) -> list[dict]:
    out = []
    for r in rows:
        if r["knobs"] == {"cone": False} and "skipped" not in r:
            on = next(
                (o for o in rows if o["size"] == r["size"] and o["label"] == r["preset"] and "skipped" not in o), None
            )
            if on is not None:
                out.append({
                    "size": r["size"], "preset": r["preset"], "on_ms_per_frame": on["ms_per_frame"],
                    "off_ms_per_frame": r["ms_per_frame"], "on_gpu_ms": on["gpu_ms"], "off_gpu_ms": r["gpu_ms"],
                    "off_over_on": r["ms_per_frame"] / on["ms_per_frame"],
                })  # fmt: skip
    return out


def row_notes(rows) -> list[str]:
    """A line for each row measured below full clocks, or while the machine was busy."""
    lines = []
    for r in rows:
        if "skipped" in r:
            continue
        where = f"{r['size'][0]}x{r['size'][1]} {r['label']}"
        slow = sorted(set(machine.slowed(r["clocks_during"])) | set(machine.slowed(r["clocks_during_profile"])))
        if slow:
            lines.append(f"note: {where} was measured while the GPU's clocks were held down: {', '.join(slow)}")
        cpu = r["cpu_during"]
        if cpu["load_1min_after"] > (m := os.cpu_count() or 1) * 0.75:
            lines.append(f"note: {where}: the machine's load reached {cpu['load_1min_after']:.2f} on {m} CPUs")
    return lines


def table(report: dict) -> str:
    a, v, smi, m = report["adapter"], report["versions"], report["nvidia_smi"], report["machine"]
    period = report["timestamp_period"]
    lines = [
        f"adapter   {a['name']} ({a['backend']}, {a['type']}); driver: {a['info'].get('description') or '-'}"
        + ("; a software adapter" if a["software"] else ""),
        f"versions  wgpu {v['wgpu']}, wgpu-native {v['wgpu_native']} (library {v['wgpu_native_lib']}), "
        f"Python {v['python']}, wgpu-lattice {v['wgpu_lattice']} from {v['wgpu_lattice_path']}",
        f"commit    {report['commit'] or 'unknown'}{' (uncommitted changes)' if report['dirty'] else ''}",
        f"timestamp period {period['ns']} ns a tick ({period['source']})",
        f"cpu       {m.get('cpu_model', '-')}, {m['cpus']} CPUs, load "
        + ", ".join(f"{x:.2f}" for x in m["load_average"])
        + " at the start",
    ]
    if smi["gpus"]:
        for g in smi["gpus"]:
            lines.append(
                f"nvidia-smi GPU {g.get('index')}: {g.get('name')}, driver {g.get('driver_version')}, "
                f"{g.get('memory.total')} MiB, SM {g.get('clocks.sm')}/{g.get('clocks.max.sm')} MHz, "
                f"memory {g.get('clocks.mem')}/{g.get('clocks.max.mem')} MHz, {g.get('pstate')}, "
                f"MIG {g.get('mig.mode.current')}"
            )
    else:
        lines.append(f"nvidia-smi {smi['note']}")
    lines.append("")
    lines.append(
        f"{'size':<11}{'row':<18}{'fps':>9}{'ms/frame':>10}{'submit':>8}{'x seed':>8}{'GPU ms':>9}  {'timing':<20}"
        f"{'steps':>6}{'evals/px':>9}{'FLIP':>8}{'submits':>8}  passes (ms)"
    )
    for r in report["rows"]:
        size = f"{r['size'][0]}x{r['size'][1]}"
        if "skipped" in r:
            lines.append(f"{size:<11}{r['label']:<18}skipped: {r['skipped']}")
            continue
        ratio = f"{r['vs_seed']:7.2f}x" if r.get("vs_seed") else f"{'-':>8}"
        flip = f"{r['flip']:8.4f}" if r.get("flip") is not None else f"{'-':>8}"
        passes = ", ".join(f"{n} {ms:.3f}" for n, ms in r["passes_ms"].items())
        evals = r["evals_per_pixel"]["total"]
        lines.append(
            f"{size:<11}{r['label']:<18}{r['fps']:9.1f}{r['ms_per_frame']:10.3f}{r['cpu_submit_ms']:8.3f}{ratio}"
            f"{r['gpu_ms']:9.3f}  {r['timing']:<20}{r['steps']:6.1f}{evals:9.1f}{flip}"
            f"{r['submits_per_frame']:8.2f}  {passes}"
        )
    lines += row_notes(report["rows"])
    lines.append(
        "(fps and ms/frame: frames in flight, back to back, without readback; submit: the CPU's ms a frame to encode "
        "and submit them; GPU ms: the passes' sum, from the timing column's source, each frame waited for; submits: "
        "queue submissions a frame; the JSON's `figures` says what each includes)"
    )
    for c in report["cone"]:
        lines.append(
            f"cone at {c['size'][0]}x{c['size'][1]} ({c['preset']}): {c['on_ms_per_frame']:.3f} ms a frame with it, "
            f"{c['off_ms_per_frame']:.3f} without ({c['off_over_on']:.2f}x); GPU {c['on_gpu_ms']:.3f} against "
            f"{c['off_gpu_ms']:.3f} ms"
        )
    if report["flip"]["note"]:
        lines.append(f"FLIP skipped: {report['flip']['note']}")
    if a["software"]:
        lines.append("warning: a software adapter, measured because --allow-software was given: these are CPU figures")
    elif report["why_not_vulkan"]:
        lines.append(f"warning: the OpenGL backend, not Vulkan: {report['why_not_vulkan']}")
    lines.append(f"{report['elapsed_s']:.0f} s")
    return "\n".join(lines)


def parser():
    """The arguments (--help lists them)."""
    p = common.parser(__doc__, "bench-gpu.json")
    p.add_argument("--scene", default="lattice")
    common.add_sizes(p, SIZES)
    p.add_argument("--presets", nargs="+", default=list(PRESETS))
    common.add_times(p, help="scene times of the images")
    p.add_argument("--warmup-s", type=float, default=1.0, help="seconds of frames in flight before a row's")
    p.add_argument("--batch-s", type=float, default=0.5, help="seconds of frames a round, back to back")
    common.add_rounds(p, 3, "batches of frames in flight a row; the median counts")
    p.add_argument("--profile-frames", type=int, default=30, help="frames the profiler times per row")
    p.add_argument("--row-budget-s", type=float, default=30.0, help="skip a row that would take longer")
    p.add_argument("--no-flip", action="store_true", help="skip the reference renders and FLIP")
    p.add_argument("--allow-software", action="store_true", help="measure a software adapter too")
    p.add_argument("--commit", default=None, help="the checkout's commit (gpu.sh passes it)")
    p.add_argument("--dirty", choices=("yes", "no"), help="whether the checkout had uncommitted changes")
    return p


# What each figure of a row includes (the JSON's "figures", the table's last lines).
FIGURES = {
    "ms_per_frame": "frames in flight: from the first submit of a round to the end of its last frame, over its "
    "frames; the passes and their submissions, no readback (render(readback=False)), nothing waited for between, "
    "the statistics compiled out (Renderer(stats=False))",
    "cpu_submit_ms": "the CPU's time a frame to encode and submit those frames (close to ms_per_frame: CPU-bound)",
    "passes_ms": "the profiler's median a pass, each frame waited for, from the row's `timing` source; "
    "no readback, no submit overhead between frames",
    "gpu_ms": "the sum of passes_ms",
    "first_frame_ms": "the second frame's wall time, waited for (the first compiles and allocates)",
    "submits_per_frame": "queue submissions a frame: one, and one more a band but the last (`bands`, per pass)",
    "clocks_during": "nvidia-smi every 100 ms during the in-flight rounds (clocks_during_profile: the profiler's "
    "frames); clock_reasons counts the samples that had each clock-limit reason",
    "cpu_during": "the machine's 1-minute load before and after, and this process's CPU seconds over the wall's",
}


def header(args, adapter: dict) -> dict:
    """The report before its rows: the adapter, the machine, the versions, the settings."""
    gpus = machine.query_gpus()
    ok, listed = machine.nvidia_smi("-L")
    flip_note = "--no-flip was given" if args.no_flip else flip_missing()
    reason = machine.reason_field() if gpus else None
    return {
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "complete": False,  # until the last row is in: a run stopped by gpu.sh's TIMEOUT keeps its rows
        "adapter": adapter,
        "adapters": [x.summary for x in wgpu.gpu.enumerate_adapters_sync()],
        "machine": {**common.machine(), "cpu_model": machine.cpu_model()},
        "software": adapter["software"],
        "allow_software": args.allow_software,
        # a GPU through OpenGL (EGL) where Vulkan found none
        "why_not_vulkan": f"causes seen: {machine.likely_causes(gpus)}" if adapter["backend"] == "OpenGL" else None,
        "versions": versions(),
        "commit": args.commit,
        "dirty": None if args.dirty is None else args.dirty == "yes",
        "timestamp_period": timestamp_period(),
        "nvidia_smi": {
            "gpus": gpus,
            "list": listed if ok else None,
            "note": None if ok else listed,
            "clock_reasons_field": reason,
        },  # fmt: skip
        "flip": {"available": flip_note is None, "note": flip_note},
        "scene": args.scene,
        "settings": {
            "sizes": [list(s) for s in args.sizes],
            "presets": args.presets,
            "times": args.times,
            "warmup_s": args.warmup_s,
            "warmup_frames_least": WARMUP_FRAMES,
            "batch_s": args.batch_s,
            "rounds": args.rounds,
            "profile_frames": args.profile_frames,
            "profile_warmup": PROFILE_WARMUP,
            "row_budget_s": args.row_budget_s,
        },  # fmt: skip
        "figures": FIGURES,
        "rows": [],
    }


def refusal(args) -> str | None:
    """Why this adapter is not benchmarked (none found, or software without --allow-software)."""
    try:
        chosen = gpu.adapter()
    except LatticeError as e:
        return f"gpu.py: {e}. {machine.why_no_gpu([])}"
    if is_software(dict(chosen.info)) and not args.allow_software:
        listed = [x.summary for x in wgpu.gpu.enumerate_adapters_sync()]
        return (
            f"gpu.py: refusing to benchmark {chosen.summary}, a software adapter: {machine.why_no_gpu(listed)} "
            "Give --allow-software to measure it anyway."
        )
    return None


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    started = time.perf_counter()
    refused = refusal(args)
    if refused:
        print(refused, file=sys.stderr)
        return REFUSED
    report = header(args, adapter_record(gpu.adapter()))
    reason = report["nvidia_smi"]["clock_reasons_field"]
    common.write_json(args.out, report, say=False)  # the header at once, the rows as they come
    print(f"adapter: {report['adapter']['summary']}; scene {args.scene}, T = {args.times}", file=sys.stderr)
    base = wgpu_lattice.load_scene(args.scene)
    for size in args.sizes:
        reference = None
        if report["flip"]["available"]:
            reference = frames_at(base.with_quality("reference"), size, args.times)
        rows = []
        for label, preset, knobs, scene in configs(base, args.presets):
            print(f"  {size[0]}x{size[1]} {label}", file=sys.stderr)
            row = {"size": list(size), "label": label, "preset": preset, "knobs": knobs}
            row.update(measure_row(scene, size, args, None if preset == "reference" else reference, reason))
            if "skipped" not in row:
                row.setdefault("flip", None)
            rows.append(row)
            report["rows"].append(row)
            common.write_json(args.out, report, say=False)  # each row kept as it is measured
        seed = next((r for r in rows if r["label"] == "seed" and "skipped" not in r), None)
        for r in rows:
            if "skipped" not in r:
                r["vs_seed"] = seed["ms_per_frame"] / r["ms_per_frame"] if seed else None
    report["cone"] = cone_rows(report["rows"])
    report["elapsed_s"] = time.perf_counter() - started
    report["complete"] = True
    print(table(report))
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
