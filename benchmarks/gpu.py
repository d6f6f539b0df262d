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
  (render(readback=False), nothing waited for in between) and one wait at the end, `--rounds`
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
runs outside the checkout), the timestamp period, and what `nvidia-smi` says of the GPU (its
clocks also sampled during each row's frames) where it exists.
"""

from __future__ import annotations

import csv
import ctypes
import datetime
import glob
import importlib
import importlib.metadata
import math
import os
import platform
import shutil
import statistics
import subprocess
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
    from benchmarks.bench import frames_at, image_figures
except ImportError:  # python benchmarks/gpu.py from anywhere (gpu.sh): its folder is on sys.path
    import common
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
ICD_DIRS = ("/etc/vulkan/icd.d", "/usr/share/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")
# Where NVIDIA's container toolkit puts the driver's files when it mounts them elsewhere.
NVIDIA_ICD_ELSEWHERE = ("/usr/local/nvidia/share/vulkan/icd.d", "/usr/local/nvidia/icd.d")
GPU_FIELDS = (
    "index", "name", "driver_version", "memory.total", "memory.used", "pstate", "clocks.sm", "clocks.mem",
    "clocks.max.sm", "clocks.max.mem", "power.draw", "power.limit", "temperature.gpu", "mig.mode.current",
    "compute_cap", "pci.bus_id",
)  # fmt: skip
SAMPLED_FIELDS = ("index", "clocks.sm", "clocks.mem", "utilization.gpu", "power.draw", "temperature.gpu")


# --- the machine --------------------------------------------------------------------------


def nvidia_smi(*args: str) -> tuple[bool, str]:
    """(whether it answered, its output or why not)."""
    exe = shutil.which("nvidia-smi")
    if exe is None:
        return False, "not found"
    try:
        proc = subprocess.run([exe, *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as e:
        return False, f"failed ({e})"
    if proc.returncode != 0:
        said = (proc.stdout + proc.stderr).strip().splitlines()
        return False, f"exit status {proc.returncode}" + (f": {said[0]}" if said else "")
    return True, proc.stdout.strip()


def smi_value(text: str) -> str | None:
    text = text.strip()
    return None if text in ("", "[N/A]", "N/A", "[Not Supported]", "Not Supported") else text


def query_gpus(fields=GPU_FIELDS) -> list[dict] | None:
    """nvidia-smi's figures of each GPU, None without nvidia-smi; a field the driver does not know
    is None (each is asked alone when the whole query fails)."""
    ok, out = nvidia_smi(f"--query-gpu={','.join(fields)}", "--format=csv,noheader,nounits")
    if ok:
        return [dict(zip(fields, map(smi_value, row), strict=False)) for row in csv.reader(out.splitlines())]
    if out == "not found":
        return None
    columns = {}
    for field in fields:
        ok, out = nvidia_smi(f"--query-gpu={field}", "--format=csv,noheader,nounits")
        columns[field] = [smi_value(line) for line in out.splitlines()] if ok else []
    count = max(map(len, columns.values()), default=0)
    return [{f: (v[i] if i < len(v) else None) for f, v in columns.items()} for i in range(count)]


class ClockSampler:
    """nvidia-smi's clocks, load and power every 100 ms while the block runs (nothing without it)."""

    def __enter__(self):
        exe = shutil.which("nvidia-smi")
        self.proc = None
        if exe is not None:
            cmd = [exe, f"--query-gpu={','.join(SAMPLED_FIELDS)}", "--format=csv,noheader,nounits", "-lms", "100"]
            self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        return self

    def __exit__(self, *exc):
        self.samples = None
        if self.proc is None:
            return
        self.proc.terminate()
        try:
            out, _ = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, _ = self.proc.communicate()
        self.samples = [
            dict(zip(SAMPLED_FIELDS, map(smi_value, row), strict=False)) for row in csv.reader(out.splitlines())
        ]

    def summary(self) -> dict | None:
        """Per GPU index: the number of samples and, per field, the median and the largest."""
        if self.samples is None:
            return None
        out: dict[str, dict] = {}
        for s in self.samples:
            out.setdefault(s.get("index") or "0", []).append(s)
        result = {}
        for index, rows in out.items():
            fields = {}
            for f in SAMPLED_FIELDS[1:]:
                values = [float(r[f]) for r in rows if r.get(f) is not None and _is_number(r[f])]
                fields[f] = {"median": statistics.median(values), "max": max(values)} if values else None
            result[index] = {"samples": len(rows), **fields}
        return result


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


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


# --- why no GPU ---------------------------------------------------------------------------


def nvidia_icds() -> list[str]:
    dirs = list(ICD_DIRS)
    for base in os.environ.get("XDG_DATA_DIRS", "").split(":"):
        if base:
            dirs.append(os.path.join(base, "vulkan", "icd.d"))
    files = [f for d in dirs for f in glob.glob(os.path.join(d, "*nvidia*.json"))]
    for var in ("VK_DRIVER_FILES", "VK_ICD_FILENAMES"):
        files += [f for f in os.environ.get(var, "").split(":") if "nvidia" in f.lower() and os.path.exists(f)]
    return sorted(set(files))


def vulkan_loader() -> bool:
    try:
        ctypes.CDLL("libvulkan.so.1")
    except OSError:
        return False
    return True


def likely_causes(gpus: list[dict] | None) -> str:
    """The usual reasons Vulkan sees no NVIDIA GPU, each with what was seen of it here."""
    causes = []
    loader = vulkan_loader()
    causes.append("no libvulkan1, the Vulkan loader" + ("" if loader else " (libvulkan.so.1 does not load here)"))
    icds = nvidia_icds()
    if icds:
        icd = f" (found: {', '.join(icds)})"
    else:
        elsewhere = [f for d in NVIDIA_ICD_ELSEWHERE for f in glob.glob(os.path.join(d, "*nvidia*.json"))]
        icd = f" (none in {', '.join(ICD_DIRS)}" + (
            f"; one is at {elsewhere[0]}: VK_DRIVER_FILES={elsewhere[0]})" if elsewhere else ")"
        )
    causes.append("no NVIDIA Vulkan ICD json (nvidia_icd.json)" + icd)
    caps = os.environ.get("NVIDIA_DRIVER_CAPABILITIES")
    seen = f" (NVIDIA_DRIVER_CAPABILITIES={caps} here)" if caps is not None else ""
    causes.append("a container started without the graphics driver capability (it needs graphics or all)" + seen)
    mig = [g.get("mig.mode.current") for g in gpus or []]
    causes.append(
        "a MIG slice, on which Vulkan does not run" + (f" (MIG mode {', '.join(map(str, mig))})" if mig else "")
    )
    return "; ".join(causes)


def why_no_gpu(adapters: list[str]) -> str:
    """What was seen of the GPU and its driver, and the likely causes, in one line."""
    ok, listed = nvidia_smi("-L")
    listed = "; ".join(listed.splitlines()) if ok else listed
    return (
        f"Vulkan found no GPU. nvidia-smi -L: {listed}. wgpu's adapters: {'; '.join(adapters) or 'none'}. "
        f"Likely causes: {likely_causes(query_gpus() if ok else None)}."
    )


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


def in_flight(renderer, start: float, warmup_s: float, batch_s: float, rounds: int) -> dict:
    """Frames per second with frames in flight (see the module docstring)."""
    count, spent, warm = 2, 0.0, 0
    while spent < warmup_s or warm < WARMUP_FRAMES:
        elapsed, _ = batch(renderer, count, start)
        spent, warm = spent + elapsed, warm + count
        per_frame = elapsed / count
        count = max(1, min(count * 2, math.ceil((warmup_s - spent) / per_frame) if spent < warmup_s else count))
    frames = max(MIN_BATCH, math.ceil(batch_s / per_frame))
    with ClockSampler() as clocks:
        got = [batch(renderer, frames, start) for _ in range(rounds)]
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
        "clocks_during": clocks.summary(),
    }


def one_frame_ms(renderer, t: float) -> float:
    """The second frame's wall ms, each waited for (the first compiles and allocates)."""
    for _ in range(2):
        t0 = time.perf_counter()
        renderer.render(t, readback=False)
        renderer.wait()
        ms = 1000 * (time.perf_counter() - t0)
    return ms


def measure_row(scene, size, args, reference) -> dict:
    renderer = wgpu_lattice.Renderer(scene, size)
    first_ms = one_frame_ms(renderer, args.times[0])
    planned_s = first_ms / 1000 * WAITED_FRAMES
    if planned_s > args.row_budget_s:
        return {
            "skipped": f"a frame took {first_ms:.0f} ms: the row would take about {planned_s:.0f} s, "
            f"over --row-budget-s {args.row_budget_s:g}"
        }
    row = {"first_frame_ms": first_ms, **in_flight(renderer, args.times[0], args.warmup_s, args.batch_s, args.rounds)}
    del renderer
    prof = run_profile(
        scene, size, frames=args.profile_frames, warmup=PROFILE_WARMUP, start_time=args.times[0],
        progress=False, isolated_frames=ISOLATED_FRAMES,
    )  # fmt: skip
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


def table(report: dict) -> str:
    a, v, smi = report["adapter"], report["versions"], report["nvidia_smi"]
    period = report["timestamp_period"]
    lines = [
        f"adapter   {a['name']} ({a['backend']}, {a['type']}); driver: {a['info'].get('description') or '-'}"
        + ("; a software adapter" if a["software"] else ""),
        f"versions  wgpu {v['wgpu']}, wgpu-native {v['wgpu_native']} (library {v['wgpu_native_lib']}), "
        f"Python {v['python']}, wgpu-lattice {v['wgpu_lattice']} from {v['wgpu_lattice_path']}",
        f"commit    {report['commit'] or 'unknown'}{' (uncommitted changes)' if report['dirty'] else ''}",
        f"timestamp period {period['ns']} ns a tick ({period['source']})",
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
        f"{'steps':>6}{'evals/px':>9}{'FLIP':>8}  passes (ms)"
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
            f"{r['gpu_ms']:9.3f}  {r['timing']:<20}{r['steps']:6.1f}{evals:9.1f}{flip}  {passes}"
        )
    lines.append(
        "(fps and ms/frame: frames in flight, back to back; submit: the CPU's ms a frame to encode and submit them; "
        "GPU ms: the passes' sum, from the timing column's source)"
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


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    started = time.perf_counter()
    try:
        chosen = gpu.adapter()
    except LatticeError as e:
        print(f"gpu.py: {e}. {why_no_gpu([])}", file=sys.stderr)
        return REFUSED
    adapter = adapter_record(chosen)
    if adapter["software"] and not args.allow_software:
        listed = [x.summary for x in wgpu.gpu.enumerate_adapters_sync()]
        print(
            f"gpu.py: refusing to benchmark {adapter['summary']}, a software adapter: {why_no_gpu(listed)} "
            "Give --allow-software to measure it anyway.",
            file=sys.stderr,
        )
        return REFUSED
    gpus = query_gpus()
    ok, listed = nvidia_smi("-L")
    flip_note = "--no-flip was given" if args.no_flip else flip_missing()
    report = {
        "started": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "adapter": adapter,
        "adapters": [x.summary for x in wgpu.gpu.enumerate_adapters_sync()],
        "machine": common.machine(),
        "software": adapter["software"],
        "allow_software": args.allow_software,
        # a GPU through OpenGL (EGL) where Vulkan found none
        "why_not_vulkan": f"likely causes: {likely_causes(gpus)}" if adapter["backend"] == "OpenGL" else None,
        "versions": versions(),
        "commit": args.commit,
        "dirty": None if args.dirty is None else args.dirty == "yes",
        "timestamp_period": timestamp_period(),
        "nvidia_smi": {"gpus": gpus, "list": listed if ok else None, "note": None if ok else listed},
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
        "rows": [],
    }
    print(f"adapter: {adapter['summary']}; scene {args.scene}, T = {args.times}", file=sys.stderr)
    base = wgpu_lattice.load_scene(args.scene)
    for size in args.sizes:
        reference = None
        if flip_note is None:
            reference = frames_at(base.with_quality("reference"), size, args.times)
        rows = []
        for label, preset, knobs, scene in configs(base, args.presets):
            print(f"  {size[0]}x{size[1]} {label}", file=sys.stderr)
            row = {"size": list(size), "label": label, "preset": preset, "knobs": knobs}
            row.update(measure_row(scene, size, args, None if preset == "reference" else reference))
            if "skipped" not in row:
                row.setdefault("flip", None)
            rows.append(row)
        seed = next((r for r in rows if r["label"] == "seed" and "skipped" not in r), None)
        for r in rows:
            if "skipped" not in r:
                r["vs_seed"] = seed["ms_per_frame"] / r["ms_per_frame"] if seed else None
        report["rows"] += rows
    report["cone"] = cone_rows(report["rows"])
    report["elapsed_s"] = time.perf_counter() - started
    print(table(report))
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
