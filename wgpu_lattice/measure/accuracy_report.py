"""The accuracy tool's report as a table, as JSON and as a plot (accuracy.py measures it).

The table's head says how the rows were timed (the rounds, why they stopped, the machine's load);
each row's ms is its median over the rounds and the interval of that median; `*` marks the
front (image_error.interval_front); the notes name the rows on the front that are level with
closer ones (their intervals overlap), and warn where the load moved the figures (load.py), where
a row's times drifted over the rounds and where an interval is still wider than asked for.
"""

from __future__ import annotations

import json

from ..output import atomic
from ..plural import counted
from ..scene.quality import PRESETS
from . import image_error, load


def format_table(report: dict) -> str:
    a = report["adapter"]
    w, h = report["size"]
    clip = report.get("clip")
    lines = [
        f"adapter  {a['name']} ({a['backend']}, {a['type']})",
        f"scene    {report['scene']} at {w}x{h}, times {', '.join(f'{t:g}' for t in report['times'])} s; "
        f"sweeps around {report['base']}; error against the reference preset",
        *_timing_head(report["timing"]),
    ]
    if clip:
        lines.append(
            f"clip     {clip['frames']} frames at {clip['fps']:g} fps from each time; "
            f"the warp sees {clip['mask_share']:.0%} of the pixels"
        )
    head = f"{'':2}{'row':<26}{'ms':>9}{'interval':>16}{'steps':>8}{'FLIP':>9}{'PSNR dB':>9}{'p99':>6}{'>2 lv':>8}"
    if clip:
        head += f"{'clip FLIP':>11}{'p95':>8}{'flicker':>9}{'excess':>8}{'temporal':>10}"
    lines += ["", head]
    for r in report["rows"]:
        psnr = "inf" if r["psnr_db"] is None or r["psnr_db"] == float("inf") else f"{r['psnr_db']:.1f}"
        name = r["name"] if not r.get("same_as") else f"{r['name']} (= {r['same_as']})"
        ms = r["ms"]
        line = (
            f"{'*' if r['pareto'] else '':2}{name:<26}{ms['median']:9.1f}{_interval_text(ms):>16}"
            f"{r['mean_steps']:8.1f}{r['flip']:9.4f}{psnr:>9}{r['p99_error']:6.0f}{r['share_over_2']:8.1%}"
        )
        if clip:
            line += f"{r['clip_flip']:11.4f}{r['clip_flip_p95']:8.4f}{r['flicker']:9.2f}{r['flicker_excess']:+8.2f}"
            line += f"{r['temporal_error']:10.2f}"
        lines.append(line)
    lines += ["", *_notes(report)]
    return "\n".join(lines)


def _interval_text(ms: dict) -> str:
    return f"{ms['low']:.1f}-{ms['high']:.1f}"


def _coverage_text(timing: dict, rows: list[dict]) -> str:
    """What the intervals are: the median's at the confidence asked for, or, where the rounds
    stopped too soon for that, the range of the times, with the coverage it has."""
    coverage = min(r["ms"]["coverage"] for r in rows)
    if coverage >= timing["confidence"]:
        return f"the median's {timing['confidence']:.0%} confidence interval (order statistics)"
    return (
        f"the range of the times, too few rounds for a {timing['confidence']:.0%} interval of the median "
        f"(it holds the median with probability {coverage:.0%})"
    )


def _timing_head(timing: dict) -> list[str]:
    """The rounds and the load, as the table's head gives them."""
    frames = "" if timing["frames"] == 1 else f", the least of {timing['frames']} frames at each time"
    lines = [
        f"timing   {counted(timing['rounds'], 'round')} in {timing['seconds']:.0f} s, every row once a round in "
        f"a shuffled order{frames}; stopped: {timing['stop']}"
    ]
    said = load.summary_line(timing["load"])
    if said:
        lines.append(f"load     {said}")
    return lines


def _notes(report: dict) -> list[str]:
    """The table's notes: what * and the columns mean, the rows level on the front, and warnings
    (the machine's load, rows whose times drifted, intervals wider than asked for, NaN)."""
    timing, rows = report["timing"], report["rows"]
    lines = [
        "* on the front: no row as close or closer has a time interval wholly below this row's; rows whose "
        "intervals overlap are level, not ordered",
        f"ms: the median over the rounds of whole frames' wall times (the mean over the times); interval: "
        f"{_coverage_text(timing, rows)}; (= X): the same picture as X in the same steps, placed on the front "
        "by one interval",
    ]
    if report.get("clip"):
        lines.append(
            "clip FLIP: mean and p95 over the clips' frames; flicker: mean |luma change| after the known "
            "motion, 8-bit levels; excess: less the reference's; temporal: mean |change less the reference's "
            "change|, levels (a crawl the reference holds still)"
        )
    twins = {r["name"] for r in rows if r.get("same_as")}  # their first stands for them
    for r in rows:
        level = [n for n in r["level_with"] if n not in twins]
        if r["pareto"] and level and not r.get("same_as"):
            lines.append(f"level    {r['name']}: with the closer {', '.join(level)} (their intervals overlap)")
    warning = load.loaded_line(timing["load"])
    if warning:
        lines.append(warning)
    drifted = [r for r in rows if r["drifted"]]
    if drifted:
        moved = ", ".join(f"{r['name']} {r['drift']:+.0%}" for r in drifted)
        lines.append(
            f"warning: the times of {counted(len(drifted), 'row')} drifted over the rounds ({moved}, second half "
            "against the first): the machine's load moved while they were timed"
        )
    wide = [r["name"] for r in rows if r["ms"]["width"] > timing["width"]]
    if wide:
        lines.append(
            f"note: at the stop the interval is wider than {timing['width']:.0%} of the median in "
            f"{counted(len(wide), 'row')}: "
            f"{', '.join(wide)}"
        )
    bad = [r["name"] for r in rows if r["non_finite"]]
    if bad:
        lines.append(f"warning: NaN or infinite pixels in {', '.join(bad)}")
    return lines


def write_json(report: dict, path) -> None:
    """The report as JSON, written whole or not at all (atomic.py)."""
    atomic.write_text(path, json.dumps(image_error.json_ready(report), indent=2))


def front_ms(row: dict) -> float:
    """The time the front places a row by: its group's (pool_twins), or its own in older reports
    (which have no interval: the plot draws them without a bar)."""
    return row.get("front_ms", row["ms"]["median"])


def _plot_label(rows: list[dict]):
    """Each row's label on the plot: its name, and its twins' (drawn at the same point); None for a twin."""
    twins: dict[str, list[str]] = {}
    for r in rows:
        if r.get("same_as"):
            twins.setdefault(r["same_as"], []).append(r["name"])

    def label(row: dict) -> str | None:
        if row.get("same_as"):
            return None
        names = [row["name"], *twins.get(row["name"], [])]
        more = f" (+{len(names) - 3})" if len(names) > 3 else ""
        return " = ".join(names[:3]) + more

    return label


def plot(report: dict, path) -> None:
    """FLIP against time (front_ms, with its interval as an error bar: twins drawn at one time),
    every row labelled, the front drawn where the intervals are apart; with a clip, a second
    panel of flicker against time."""
    a = report["adapter"]
    w, h = report["size"]
    title = f"{report['scene']} at {w}x{h} on {a['name']} ({a['backend']})"
    panels = [("flip", "mean FLIP error (stills)")]
    if report.get("clip"):
        clip = report["clip"]
        panels.append(("flicker", f"flicker, 8-bit luma levels ({clip['frames']} frames at {clip['fps']:g} fps)"))
    else:
        title += ": FLIP against time"
    rows = report["rows"]
    with atomic.replacing(path) as tmp:
        image_error.plot(
            rows, tmp, title, cost=front_ms, cost_low=lambda r: r.get("front_low"),
            cost_high=lambda r: r.get("front_high"), front="pareto",
            name=_plot_label(rows), presets=PRESETS, panels=panels, label_all=True,
        )  # fmt: skip
