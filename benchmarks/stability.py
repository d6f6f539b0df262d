"""Frames far along z and late in time against frames near the origin: mean steps, mean
luminance, NaN/Inf pixels, and how much a frame changes in 1/60 s. A table and JSON.

    python -m benchmarks.stability [--out FILE]

Uses the hard cases that tests/render/test_numerics.py asserts on, from harness/hard_cases.py (96x54
frames at T = 0, 1, 2.5, 4 s; far cases at the same twist and colour phases, so only the hashed
frame sizes differ).
"""

from __future__ import annotations

import sys

import numpy as np

try:  # python -m benchmarks.stability, or the checkout on sys.path
    from benchmarks import common
except ImportError:  # python benchmarks/stability.py from anywhere: its folder is on sys.path
    import common

try:  # harness/ is the checkout's, beside benchmarks/: run from the checkout root as a module
    from harness import hard_cases
except ModuleNotFoundError:
    raise SystemExit("run this from the checkout root: python -m benchmarks.stability") from None


def statistics(renderer, t0: float) -> dict:
    steps, lum, bad = [], [], 0
    for t in hard_cases.TIMES:
        img, st = hard_cases.frame(renderer, t0 + t)
        steps.append(st.mean)
        lum.append(hard_cases.luminance(img))
        bad += st.non_finite
    return {"mean_steps": float(np.mean(steps)), "mean_luminance": float(np.mean(lum)), "non_finite": bad}


def change_in(renderer, t: float) -> float:
    a, _ = hard_cases.frame(renderer, t)
    b, _ = hard_cases.frame(renderer, t + 1 / 60)
    return float(np.abs(a.astype(int) - b.astype(int)).mean())


def main(argv=None) -> int:
    args = common.parser(__doc__, "stability.json").parse_args(argv)
    near = hard_cases.renderer(z=0.0)
    z6, z7 = hard_cases.same_phase_z(1e6), hard_cases.same_phase_z(1e7)
    rows = [
        {"case": "z = 0, T = 0..4", **statistics(near, 0.0)},
        {"case": f"z = {z6:.0f}", **statistics(hard_cases.renderer(z=z6), 0.0)},
        {"case": f"z = {z7:.0f}", **statistics(hard_cases.renderer(z=z7), 0.0)},
        {"case": f"T + {hard_cases.LATE:.0f} s", **statistics(near, hard_cases.LATE)},
    ]
    changes = {
        "T = 10": change_in(near, 10.0),
        f"T = {10 + hard_cases.LATE:.0f}": change_in(near, 10.0 + hard_cases.LATE),
        "T = 1e6": change_in(near, 1e6),
    }
    a = common.adapter()
    print(f"{common.adapter_line(a)}; {common.size_text(hard_cases.SIZE)} frames")
    columns = [("case", "<22"), ("mean steps", ">11.2f"), ("luminance", ">11.2f"), ("NaN/Inf px", ">12")]
    print(common.table(columns, [(r["case"], r["mean_steps"], r["mean_luminance"], r["non_finite"]) for r in rows]))
    print(
        "mean |change| of a frame over 1/60 s (8-bit levels): " + ", ".join(f"{k}: {v:.2f}" for k, v in changes.items())
    )
    report = common.report(a, size=list(hard_cases.SIZE), rows=rows, change_in_1_60_s=changes)
    common.write_json(args.out, report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
