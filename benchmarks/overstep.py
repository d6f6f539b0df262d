"""Oversteps under the twist, with and without the safe step: what accuracy costs. Table and JSON.

    python -m benchmarks.overstep                  # lattice scene, medium quality
    python -m benchmarks.overstep --quality high

On a grid of rays from points off the twist's axis (radius 2..8, harness/seed_reference.py
ray_grid), the scene's own tracer (wgpu_lattice.march) is run with quality.safe_step false (before)
and true (after), and held against the float64 reference (harness/seed_reference.py: the seed's
map() and a conservative tracer, half of the twist-bounded step, 4000 steps):

    bad hits      reported hits where |reference map| at the hit point exceeds 10 hit epsilons
    false misses  reported misses the reference tracer hits, as a share of the misses and of all
                  rays; "out of steps" is the share of those that ran out of max_steps
    t off > 1%    rays both hit where the distances differ by more than 1%
    steps         mean march steps per ray (what accuracy costs)
"""

from __future__ import annotations

import wgpu_lattice
from wgpu_lattice.render.probes import PROBE_HEIGHT
from wgpu_lattice.scene.model import from_dict

try:  # python -m benchmarks.overstep, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/overstep.py from anywhere: its folder is on sys.path
    import common

try:  # harness/ is the checkout's, beside benchmarks/: run from the checkout root as a module
    from harness import seed_reference as ref
except ModuleNotFoundError:
    raise SystemExit("run this from the checkout root: python -m benchmarks.overstep") from None

# (z0, T): near the origin; far along z; late in time. Phases differ, and with them how fast
# the twist turns where the rays are.
PLACES = [(0.0, 0.0), (0.0, 0.7), (1e6, 0.0), (1e7, 0.3), (0.0, 1e6)]


def scene(safe: bool, quality: str):
    return from_dict({"quality": {"preset": quality, "safe_step": safe}}, "safe" if safe else "unsafe")


def measure(quality: str) -> list[dict]:
    rows = []
    q = scene(True, quality).quality
    tracing = scene(True, quality).tracing(PROBE_HEIGHT)  # as the probes trace
    precision, floor = tracing["epsilon_slope"], tracing["epsilon_floor"]
    for z0, T in PLACES:
        o, d = ref.ray_grid(z0, T)
        ref_t, _ = ref.trace(o, d, T, max_dist=q["max_dist"], precision=precision, floor=floor)
        for safe in (False, True):
            sc = scene(safe, quality)
            r = wgpu_lattice.march(o, d, T, scene=sc)
            rep = ref.tracer_report(
                r.t, r.steps, o, d, T, ref_t, max_steps=sc.quality["max_steps"], precision=precision, floor=floor
            )
            rows.append({"z0": z0, "T": T, "safe_step": safe, "quality": quality, **rep})
            common.note(f"  measured z0={z0:g} T={T:g} safe_step={safe}")
    return rows


def total(rows: list[dict], safe: bool) -> dict:
    """Pooled over the places, weighted by rays / hits / misses as each share is defined."""
    sel = [r for r in rows if r["safe_step"] == safe]
    rays = sum(r["rays"] for r in sel)
    hits = sum(r["hits"] for r in sel)
    misses = rays - hits
    false_misses = sum(r["false_misses_of_rays"] * r["rays"] for r in sel)
    return {
        "rays": rays,
        "hits": hits,
        "bad_hits": sum(r["bad_hits"] * r["hits"] for r in sel) / max(hits, 1),
        "false_misses_of_misses": false_misses / misses if misses else 0.0,
        "false_misses_of_rays": false_misses / rays,
        "out_of_steps": (
            sum(r["out_of_steps"] * r["false_misses_of_rays"] * r["rays"] for r in sel) / false_misses
            if false_misses
            else 0.0
        ),
        "t_mismatch": sum(r["t_mismatch"] * r["hits"] for r in sel) / max(hits, 1),
        "mean_steps": sum(r["mean_steps"] * r["rays"] for r in sel) / rays,
    }


def pct(v: float) -> str:
    return f"{100 * v:.2f}%"


def main(argv=None) -> int:
    p = common.parser(__doc__, out_help="JSON file (default benchmarks/results/overstep-QUALITY.json)")
    p.add_argument("--quality", choices=("low", "medium", "high"), default="medium")
    args = p.parse_args(argv)

    rows = measure(args.quality)
    totals = {"before": total(rows, False), "after": total(rows, True)}
    adapter = common.adapter()
    print(f"{common.adapter_line(adapter)}; lattice scene, quality {args.quality}; rays from r = 2..8 against the "
          "float64 reference")  # fmt: skip
    columns = [("z0", ">8g"), ("T", ">8g"), ("", "<2"), ("safe_step", "<10"), ("rays", ">6"), ("bad hits", ">10"),
               ("false miss", ">12"), ("of rays", ">9"), ("no steps", ">10"), ("t off>1%", ">10"),
               ("steps", ">8.1f")]  # fmt: skip
    cells = []
    for r in rows + [{"z0": "", "T": "all", "safe_step": k == "after", **v} for k, v in totals.items()]:
        shares = [pct(r[k]) for k in ("bad_hits", "false_misses_of_misses", "false_misses_of_rays", "out_of_steps",
                                      "t_mismatch")]  # fmt: skip
        cells.append((r["z0"], r["T"], "", str(r["safe_step"]).lower(), r["rays"], *shares, r["mean_steps"]))
    print(common.table(columns, cells))
    out = args.out or common.RESULTS / f"overstep-{args.quality}.json"
    common.write_json(out, common.report(adapter, quality=args.quality, rows=rows, totals=totals))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
