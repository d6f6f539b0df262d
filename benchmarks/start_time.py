"""Where the wall time of a cold `wgpu-lattice render --size 64x36 -o a.png` goes: each run a fresh
process, timed from outside (its wall clock, and when its first line of output came) and inside
(perf_counter around the parts: importing wgpu, the instance and adapter, the device, each shader
module and pipeline compiled, the Renderer's set-up, the first frame, the PNG written; the rest is
Python's own start, the other imports and the command's own work).

    python -m benchmarks.start_time                         # 5 runs of this checkout
    python -m benchmarks.start_time --compare /tmp/old      # and another checkout's, alternately
    python -m benchmarks.start_time --runs 9 --size 160x90 -- --scene gallery

Each checkout is imported through PYTHONPATH (so an older one needs no copy of this script); the
child process is this file itself (--child), which wraps wgpu's and the package's functions
without changing them. Times of parts called within other parts are counted once, in the
innermost (a pipeline compiled inside the first frame is the pipeline's). Prints a table of the
medians (and, with --compare, the ratio new / old of each part) and writes JSON to
benchmarks/results/start_time.json.
"""

from __future__ import annotations

import importlib.abc
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# --- the child: one render, its parts timed ---------------------------------------------------

_totals: dict[str, float] = {}
_stack: list[list] = []  # [name, start, time of the parts inside it]


def _timed(name_of, fn):
    """fn, timed into _totals[name_of(kwargs)], less the timed calls nested inside it."""

    def wrapper(*args, **kwargs):
        name = name_of(kwargs)
        frame = [name, time.perf_counter(), 0.0]
        _stack.append(frame)
        try:
            return fn(*args, **kwargs)
        finally:
            _stack.pop()
            spent = time.perf_counter() - frame[1]
            _totals[name] = _totals.get(name, 0.0) + spent - frame[2]
            if _stack:
                _stack[-1][2] += spent

    return wrapper


def _wrap(owner, attribute: str, name_of):
    if isinstance(name_of, str):
        label = name_of
        name_of = lambda _kwargs: label  # noqa: E731
    setattr(owner, attribute, _timed(name_of, getattr(owner, attribute)))


def _first_then(first: str, later: str):
    seen = []

    def name_of(_kwargs):
        if seen:
            return later
        seen.append(True)
        return first

    return name_of


def _labelled(kind: str):
    return lambda kwargs: f"{kind} {kwargs.get('label', '?')}"


class _AfterImport(importlib.abc.MetaPathFinder):
    """For the modules named in `hooks` (name -> (label, hook)): their import timed under `label`
    (where not None), and hook(module) called once it has been executed (where not None)."""

    def __init__(self, hooks):
        self.hooks = hooks

    def find_spec(self, fullname, _path, _target=None):
        if fullname not in self.hooks:
            return None
        sys.meta_path.remove(self)
        try:
            spec = importlib.util.find_spec(fullname)
        finally:
            sys.meta_path.insert(0, self)
        if spec is None or spec.loader is None:
            return None
        run, (label, hook) = spec.loader.exec_module, self.hooks[fullname]
        if label is not None:
            run = _timed(lambda _kwargs: label, run)

        def exec_module(module):
            run(module)
            if hook is not None:
                hook(module)

        spec.loader.exec_module = exec_module
        return spec


def _hook_renderer(module) -> None:
    _wrap(module.Renderer, "__init__", "renderer set-up (buffers, bind groups)")
    _wrap(module.Renderer, "render", _first_then("first frame", "later frames"))
    _wrap(module.Renderer, "read", _first_then("first frame", "later frames"))


def _hook_png(module) -> None:
    _wrap(module, "write_png", "PNG write")


def _hook_export(module) -> None:
    if hasattr(module, "write_png"):  # a checkout from before output/png.py
        _wrap(module, "write_png", "PNG write")


def _hook_ffi_types(module) -> None:
    _wrap(module, "warm", "cffi types (one parse)")


def _hook_extras(module) -> None:
    _wrap(module, "set_instance_extras", "instance")


def _hook_api(_api) -> None:
    _wrap(_api, "get_wgpu_instance", "instance")
    for name in ("enumerate_adapters_sync", "request_adapter_sync"):
        _wrap(_api.GPU, name, "adapter")
    _wrap(_api.GPUAdapter, "request_device_sync", "device")
    _wrap(_api.GPUDevice, "create_shader_module", _labelled("shader module"))
    for name in ("create_compute_pipeline", "create_compute_pipeline_async", "create_render_pipeline"):
        _wrap(_api.GPUDevice, name, _labelled("pipeline"))


def child(out: str, size: str, extra: list[str]) -> None:
    start = time.perf_counter()
    hooks = {
        "wgpu": ("import wgpu", None),  # the package, then its backend (cffi reads wgpu-native's header)
        "wgpu.backends.wgpu_native": ("import wgpu", None),
        "wgpu.backends.wgpu_native._api": (None, _hook_api),
        "wgpu.backends.wgpu_native.extras": (None, _hook_extras),
        "wgpu_lattice.render.ffi_types": (None, _hook_ffi_types),  # where the checkout has it
        "wgpu_lattice.render.renderer": (None, _hook_renderer),
        "wgpu_lattice.output.png": (None, _hook_png),
        "wgpu_lattice.output.export": (None, _hook_export),
    }
    sys.meta_path.insert(0, _AfterImport(hooks))
    from wgpu_lattice import cli

    status = cli.main(["render", "--size", size, "-o", out, *extra])
    sys.stdout.flush()
    total = time.perf_counter() - start
    report = {"package": cli.__file__, "status": status, "total": total, "parts": _totals}
    Path(out).with_suffix(".json").write_text(json.dumps(report))


# --- the parent: fresh processes, taking turns --------------------------------------------------


def one_run(checkout: Path, size: str, extra: list[str], folder: Path, k: int) -> dict:
    out = folder / f"run{k}.png"
    env = {**os.environ, "PYTHONPATH": str(checkout)}
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, __file__, "--child", str(out), size, *extra],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    first = proc.stdout.read(1)
    first_at = time.perf_counter() - t0 if first else None
    rest = proc.stdout.read()
    proc.wait()
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{checkout}: exit {proc.returncode}: {(first + rest).decode(errors='replace')[-2000:]}")
    report = json.loads(out.with_suffix(".json").read_text())
    parts = dict(report["parts"])
    parts["python start and exit"] = wall - report["total"]
    parts["other imports and the command"] = report["total"] - sum(report["parts"].values())
    return {"wall": wall, "first_output": first_at, "parts": parts, "package": report["package"]}


def groups(parts: dict[str, float]) -> dict[str, float]:
    """The parts with every shader module and every pipeline also summed."""
    out = dict(parts)
    for kind in ("shader module", "pipeline"):
        out[f"all {kind}s"] = sum(v for k, v in parts.items() if k.startswith(kind + " "))
    return out


def summarise(runs: list[dict]) -> dict:
    names = sorted({n for r in runs for n in groups(r["parts"])})
    medians = {n: statistics.median(groups(r["parts"]).get(n, 0.0) for r in runs) for n in names}
    firsts = [r["first_output"] for r in runs if r["first_output"] is not None]
    return {
        "wall_median_s": statistics.median(r["wall"] for r in runs),
        "wall_min_s": min(r["wall"] for r in runs),
        "first_output_median_s": statistics.median(firsts) if firsts else None,
        "parts_median_s": medians,
        "runs": runs,
    }


def table(results: dict[str, dict]) -> str:
    who = list(results)
    names = sorted({n for r in results.values() for n in r["parts_median_s"]}, key=_order)
    rows = [["part (median s)", *who] + (["new / old"] if len(who) == 2 else [])]  # the heading, then the rows

    def row(label, values):
        cells = [label] + [f"{v:.3f}" if v is not None else "-" for v in values]
        if len(values) == 2:
            old, new = values[1], values[0]
            cells.append(f"{new / old:.2f}" if old and new is not None else "-")
        return cells

    for n in names:
        rows.append(row(n, [results[w]["parts_median_s"].get(n, 0.0) for w in who]))
    rows.append(row("first output line at", [results[w]["first_output_median_s"] for w in who]))
    rows.append(row("wall (median)", [results[w]["wall_median_s"] for w in who]))
    rows.append(row("wall (least)", [results[w]["wall_min_s"] for w in who]))
    width = max(len(r[0]) for r in rows) + 2
    columns = [(rows[0][0], f"<{width}")] + [(h, ">11") for h in rows[0][1:]]
    return _common().table(columns, rows[1:])


def _order(name: str) -> tuple:
    first = ["import wgpu", "cffi types (one parse)", "instance", "adapter", "device"]
    last = ["renderer set-up (buffers, bind groups)", "first frame", "later frames", "PNG write"]
    if name in first:
        return (0, first.index(name), name)
    if name in last:
        return (3, last.index(name), name)
    if name.startswith("all "):
        return (2, 0, name)
    if name.startswith(("python", "other")):
        return (4, name.startswith("other"), name)
    return (1, 0, name)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        child(argv[1], argv[2], argv[3:])
        return 0
    common = _common()
    p = common.parser(__doc__, "start_time.json")
    p.add_argument("--runs", type=int, default=5, help="fresh processes per checkout (default 5)")
    p.add_argument("--size", default="64x36", help="WxH (default 64x36)")
    p.add_argument("--compare", type=Path, help="another checkout, run alternately with this one")
    p.add_argument("extra", nargs="*", help="more arguments for `render` (after --)")
    args = p.parse_args(argv)
    checkouts = {"this": ROOT}
    if args.compare is not None:
        if not (args.compare / "wgpu_lattice").is_dir():
            raise SystemExit(f"--compare {args.compare}: not a checkout (no wgpu_lattice/ in it)")
        checkouts["other"] = args.compare.resolve()
    runs = {who: [] for who in checkouts}
    with tempfile.TemporaryDirectory() as tmp:
        for k, who in common.turn_order(checkouts, args.runs):
            path = checkouts[who]
            run = one_run(path, args.size, args.extra, Path(tmp), k)
            if not run["package"].startswith(str(path)):
                raise SystemExit(f"{who}: imported {run['package']}, not the checkout at {path}")
            runs[who].append(run)
    results = {who: summarise(r) for who, r in runs.items()}
    print(f"render --size {args.size} {' '.join(args.extra)}: {args.runs} fresh processes each, taking turns")
    print(table(results))
    adapter = _adapter_name()
    report = {
        "command": ["render", "--size", args.size, *args.extra],
        "adapter": adapter,
        "load_average": os.getloadavg(),
        "cpus": os.cpu_count(),
        "machine": common.machine(),
        "checkouts": {who: str(path) for who, path in checkouts.items()},
        "results": results,
    }
    common.write_json(args.out, report, indent=1, say=False)
    print(f"adapter {adapter}; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; wrote {args.out}")
    return 0


def _common():
    """benchmarks/common.py, imported by the parent only: the child's start is what is timed."""
    try:  # python -m benchmarks.start_time, or the checkout on sys.path
        from benchmarks import common
    except ImportError:  # python benchmarks/start_time.py from anywhere: its folder is on sys.path
        import common
    return common


def _adapter_name() -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    code = "from wgpu_lattice.render import gpu; print(gpu.describe()['name'])"
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    return proc.stdout.strip() or "unknown"


if __name__ == "__main__":
    raise SystemExit(main())
