"""How far a rendered image is from a reference: error figures, their average, the Pareto front, a plot.

No GPU here: everything works on (H, W, 3 or 4) uint8 sRGB arrays as read back from the renderer.
Alpha is ignored. FLIP (NVIDIA's perceptual difference, package flip-evaluator) and matplotlib are
optional and imported only when needed, with an ImportError naming the extra to install.

Figures per image pair, from ``errors``:

- ``flip``: mean LDR-FLIP error, 0 (identical) to 1, at FLIP's default 67 pixels per degree.
- ``psnr_db``: PSNR over R, G and B in dB, on 8-bit levels (peak 255); ``inf`` for identical images.
- ``p99_error``: 99% of pixels have a max-over-channels absolute error of at most this many 8-bit levels.
- ``share_over_2``: the fraction (0..1) of pixels whose max-over-channels error exceeds 2 levels.

FLIP is the slow one: about 2 s for a 1280x720 pair on 2 CPU cores (flip-evaluator 1.7, OpenMP),
30 ms at 64x64; the other three take milliseconds.

JSON cannot carry ``inf``: pass results through ``json_ready``, which writes any non-finite
float as ``null`` (None). A null ``psnr_db`` means the images were identical.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissingExtra

PEAK = 255.0
OVER_LEVELS = 2

Key = str | Callable[[dict], Any]


def _flip_module():
    try:
        import flip_evaluator
    except ImportError as error:
        raise MissingExtra(
            "the FLIP error needs the flip-evaluator package: pip install 'wgpu-lattice[accuracy]'"
        ) from error
    return flip_evaluator


def _check_pair(reference: np.ndarray, test: np.ndarray) -> None:
    reference, test = np.asarray(reference), np.asarray(test)
    if reference.shape != test.shape:
        raise ValueError(f"images differ in shape: reference {reference.shape}, test {test.shape}")
    if reference.ndim != 3 or reference.shape[2] not in (3, 4) or reference.shape[0] * reference.shape[1] == 0:
        raise ValueError(f"images must be (H, W, 3) or (H, W, 4), got {reference.shape}")
    for name, image in (("reference", reference), ("test", test)):
        if image.dtype != np.uint8:
            raise ValueError(f"{name} image must be uint8 sRGB, got {image.dtype}")


def flip_error(reference: np.ndarray, test: np.ndarray) -> float:
    """Mean LDR-FLIP error of two uint8 sRGB images of one shape (alpha ignored)."""
    _check_pair(reference, test)
    flip = _flip_module()
    # evaluate() wants float32 (H, W, 3) in 0..1: uint8 would be cast without scaling, and a
    # fourth channel would be used, both silently. applyMagma=False: the raw (H, W, 1) map.
    ref = np.ascontiguousarray(reference[..., :3], dtype=np.float32) / np.float32(PEAK)
    tst = np.ascontiguousarray(test[..., :3], dtype=np.float32) / np.float32(PEAK)
    _, mean, _ = flip.evaluate(ref, tst, "LDR", applyMagma=False, parameters={})
    return float(mean)


def errors(reference: np.ndarray, test: np.ndarray) -> dict[str, float]:
    """The error figures of ``test`` against ``reference``: keys flip, psnr_db, p99_error, share_over_2.

    Both are (H, W, 3 or 4) uint8 sRGB arrays of the same shape; alpha is ignored. A shape
    mismatch, another layout or another dtype is a ValueError. See the module docstring for
    what each figure means.
    """
    _check_pair(reference, test)
    ref = np.asarray(reference)[..., :3].astype(np.int16)
    tst = np.asarray(test)[..., :3].astype(np.int16)
    diff = np.abs(ref - tst)
    mse = float(np.mean(diff.astype(np.float64) ** 2))
    worst = diff.max(axis=2).ravel()
    return {
        "flip": flip_error(reference, test),
        "psnr_db": psnr_from_mse(mse),
        # inverted_cdf: an observed level, the least one that 99% of pixels do not exceed
        "p99_error": float(np.percentile(worst, 99, method="inverted_cdf")),
        "share_over_2": float(np.count_nonzero(worst > OVER_LEVELS) / worst.size),
    }


def psnr_from_mse(mse: float) -> float:
    """PSNR in dB of a mean squared error in 8-bit levels; inf for 0."""
    return math.inf if mse <= 0 else 10.0 * math.log10(PEAK * PEAK / mse)


def mse_from_psnr(psnr_db: float) -> float:
    """The mean squared error in 8-bit levels behind a PSNR in dB; 0 for inf."""
    return 0.0 if psnr_db == math.inf else PEAK * PEAK / 10.0 ** (psnr_db / 10.0)


def mean_errors(results: Sequence[dict[str, float]]) -> dict[str, float]:
    """The average of several ``errors`` results (e.g. the same setting at several animation times).

    Every key is the arithmetic mean, except psnr_db: each PSNR is turned back into its mean
    squared error, those are averaged, and the average is turned into a PSNR. So it is the PSNR of
    all the frames pooled; an identical frame (inf) among others adds a zero error, and only if
    all are identical is the mean inf. p99_error is the mean of the per-frame percentiles, not a
    percentile of the pooled pixels. All results must have the same keys; an empty list is a ValueError.
    """
    if not results:
        raise ValueError("no results to average")
    keys = list(results[0])
    for result in results[1:]:
        if set(result) != set(keys):
            raise ValueError(f"results have different keys: {sorted(keys)} and {sorted(result)}")
    mean = {}
    for key in keys:
        if key == "psnr_db":
            mean[key] = psnr_from_mse(sum(mse_from_psnr(r[key]) for r in results) / len(results))
        else:
            mean[key] = float(sum(r[key] for r in results) / len(results))
    return mean


def json_ready(value: Any) -> Any:
    """A copy of nested dicts, lists and tuples with every non-finite float (inf, nan) as None."""
    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(item) for item in value]
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def _getter(key: Key) -> Callable[[dict], Any]:
    return key if callable(key) else (lambda row: row[key])


def _number(value: Any) -> float | None:
    """A finite float, or None for a missing or non-finite value."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _beats(oc: float, oe: float, c: float, e: float, cost_tol: float, error_tol: float) -> bool:
    """Whether (oc, oe) dominates (c, e): no worse on either beyond its tolerance, and better on
    one by more than its tolerance (relative; zero tolerances give the strict definition)."""
    no_worse = oc <= c * (1.0 + cost_tol) and oe <= e * (1.0 + error_tol)
    better = oc < c * (1.0 - cost_tol) or oe < e * (1.0 - error_tol)
    return no_worse and better


def pareto_front(
    rows: Sequence[dict], cost: Key, error: Key, cost_tolerance: float = 0.0, error_tolerance: float = 0.0
) -> list[bool]:
    """For each row, whether it is on the Pareto front of (cost, error), both lower-is-better.

    ``cost`` and ``error`` are each a key of the row dicts or a callable taking a row (for nested
    values, e.g. ``lambda r: r["errors"]["flip"]``). A row is off the front when another row has
    lower-or-equal cost and lower-or-equal error, one of them strictly lower. So rows that tie on
    both (duplicates) are all on the front, or all off it. A row whose cost or error is None, inf or
    nan is off the front and pushes no other row off.

    ``cost_tolerance`` and ``error_tolerance`` are relative: values closer than that share count
    as equal (a measured time's noise; error differences too small to matter), so a row is only
    beaten by one that is better by more than that on one axis and no worse beyond it on the other.
    """
    get_cost, get_error = _getter(cost), _getter(error)
    points = [(_number(get_cost(row)), _number(get_error(row))) for row in rows]
    front = []
    for c, e in points:
        if c is None or e is None:
            front.append(False)
            continue
        dominated = any(
            oc is not None and oe is not None and _beats(oc, oe, c, e, cost_tolerance, error_tolerance)
            for oc, oe in points
        )
        front.append(not dominated)
    return front


def interval_front(rows: Sequence[dict], low: Key, high: Key, error: Key, error_tolerance: float = 0.0) -> list[bool]:
    """For each row, whether no other row beats it clearly, where each row's cost is an interval
    (``low`` to ``high``, e.g. a median's confidence interval) rather than one figure.

    A row is beaten only by one whose cost interval lies wholly below its own (its ``high`` below
    the row's ``low``) and whose error is no worse (within ``error_tolerance``, relative). Rows
    whose intervals overlap are level: neither is ordered before the other, whatever their errors,
    since which is faster is not known. A row with a missing or non-finite bound or error is off
    the front and pushes no other row off.
    """
    get_low, get_high, get_error = _getter(low), _getter(high), _getter(error)
    points = [(_number(get_low(r)), _number(get_high(r)), _number(get_error(r))) for r in rows]
    front = []
    for lo, hi, e in points:
        if None in (lo, hi, e):
            front.append(False)
            continue
        beaten = any(
            None not in (olo, ohi, oe) and ohi < lo and oe <= e * (1.0 + error_tolerance) for olo, ohi, oe in points
        )
        front.append(not beaten)
    return front


def level_rows(rows: Sequence[dict], low: Key, high: Key, error: Key, error_tolerance: float = 0.0) -> list[list[int]]:
    """For each row, the rows closer than it (error lower by more than ``error_tolerance``) whose
    cost intervals overlap its own: those that would beat it were their times told apart."""
    get_low, get_high, get_error = _getter(low), _getter(high), _getter(error)
    points = [(_number(get_low(r)), _number(get_high(r)), _number(get_error(r))) for r in rows]
    level = []
    for lo, hi, e in points:
        if None in (lo, hi, e):
            level.append([])
            continue
        level.append(
            [
                j
                for j, (olo, ohi, oe) in enumerate(points)
                if None not in (olo, ohi, oe) and oe < e * (1.0 - error_tolerance) and olo <= hi and lo <= ohi
            ]
        )
    return level


def plot(
    rows: Sequence[dict],
    path: str | Path,
    title: str,
    *,
    cost: Key = "ms",
    error: Key = "flip",
    name: Key = "name",
    presets: Iterable[str] = (),
    xlabel: str = "time per frame (ms)",
    ylabel: str = "mean FLIP error",
    panels: Sequence[tuple[Key, str]] | None = None,
    cost_low: Key | None = None,
    cost_high: Key | None = None,
    front: Key | None = None,
    label_all: bool = False,
) -> Path:
    """Draw error against cost per row and write it as a PNG at ``path``; returns the path.

    x is ``cost`` (default key "ms") on a log axis, y is ``error`` (default key "flip", the mean
    FLIP). y is logarithmic when any error is above 0: rows with zero error (the reference
    against itself) are then drawn at a floor, half the smallest positive error, as hollow
    triangles, and the legend says so. If no error is above 0, y is linear. Rows with a missing,
    non-finite or non-positive cost, or a missing error, are left out. Rows with ``"preset": True``,
    or whose name is in ``presets``, are circled and labelled with their name (``name``: a key or a
    callable); with ``label_all`` every other row is labelled too, smaller. ``title`` is the
    caller's (adapter, size). ``panels``, a list of (error, ylabel), draws one such panel beside
    the other per error, on the same cost axis (default: the one of ``error`` and ``ylabel``).

    ``cost_low`` and ``cost_high`` (keys or callables), where given, are each row's cost interval,
    drawn as horizontal error bars. The front is a step line through the rows on it: by default
    the Pareto front of the rows drawn; with ``front`` (a key or callable giving each row's own
    verdict, as ``interval_front`` reaches it) those rows, the line solid between two of them whose
    cost intervals are apart and dotted where they overlap (level: neither is known to be faster).
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingExtra("plotting needs matplotlib: pip install 'wgpu-lattice[plot]'") from exc

    panels = list(panels) if panels else [(error, ylabel)]
    bounds = (_getter(cost_low), _getter(cost_high)) if cost_low is not None and cost_high is not None else None
    verdict = _getter(front) if front is not None else None
    # The Agg canvas directly, not pyplot: no global backend is switched, nothing opens a window.
    figure = Figure(figsize=(8 if len(panels) == 1 else 6.5 * len(panels), 5), dpi=120)
    FigureCanvasAgg(figure)
    for i, (panel_error, panel_ylabel) in enumerate(panels):
        axes = figure.add_subplot(1, len(panels), i + 1)
        drawn = _points(rows, _getter(cost), _getter(panel_error), name, set(presets), bounds, verdict)
        positive = [p["e"] for p in drawn if p["e"] > 0]
        log_y = bool(positive)
        floor = min(positive) / 2 if log_y else 0.0
        _draw(axes, drawn, floor if log_y else None, label_all)
        axes.set_xscale("log")
        if log_y:
            axes.set_yscale("log")
        axes.set_xlabel(xlabel)
        axes.set_ylabel(panel_ylabel)
        axes.grid(True, which="both", alpha=0.3)
        if drawn:
            axes.legend(loc="best", fontsize=8)
    if len(panels) == 1:
        axes.set_title(title)
    else:
        figure.suptitle(title)
    figure.tight_layout()
    path = Path(path)
    figure.savefig(path, format="png")
    return path


def _points(rows, get_cost, get_error, name: Key, presets: set, bounds, verdict) -> list[dict]:
    """The rows that can be drawn (a positive finite cost and an error), each as c (cost), e
    (error), lo and hi (its cost interval, c and c without `bounds`), label, preset (whether one)
    and front (the row's own verdict, None without `verdict`)."""
    drawn = []
    for row in rows:
        c, e = _number(get_cost(row)), _number(get_error(row))
        if c is None or c <= 0 or e is None:
            continue
        lo, hi = (_number(b(row)) for b in bounds) if bounds else (c, c)
        label = name(row) if callable(name) else row.get(name)
        is_preset = row.get("preset") is True or (label is not None and label in presets)
        on = bool(verdict(row)) if verdict is not None else None
        drawn.append({"c": c, "e": e, "lo": lo if lo else c, "hi": hi if hi else c, "label": label,
                      "preset": is_preset, "front": on})  # fmt: skip
    return drawn


def _draw(axes, drawn, floor: float | None, label_all: bool = False) -> None:
    """The points (with their cost intervals), the rows of zero error at `floor` (None: a linear y
    axis, drawn as they are), the front as a step line and the presets circled and named (and
    every row named, with `label_all`)."""

    def shown(e: float) -> float:
        return e if e > 0 or floor is None else floor

    for p in drawn:
        p["y"] = shown(p["e"])
    plain = [p for p in drawn if p["e"] > 0 or floor is None]
    zero = [p for p in drawn if p["e"] <= 0 and floor is not None]
    if any(p["hi"] > p["lo"] for p in drawn):
        xs, ys = [p["c"] for p in drawn], [p["y"] for p in drawn]
        err = [[p["c"] - p["lo"] for p in drawn], [p["hi"] - p["c"] for p in drawn]]
        axes.errorbar(xs, ys, xerr=err, fmt="none", ecolor="tab:gray", elinewidth=1, capsize=2, label="time interval")
    if plain:
        axes.scatter([p["c"] for p in plain], [p["y"] for p in plain], s=18, color="tab:blue", alpha=0.7,
                     label="settings")  # fmt: skip
    if zero:
        axes.scatter([p["c"] for p in zero], [p["y"] for p in zero], s=40, marker="v", facecolors="none",
                     edgecolors="tab:green", label=f"zero error, drawn at {floor:.3g}")  # fmt: skip
    _draw_front(axes, drawn)
    labelled = [p for p in drawn if p["preset"]]
    if labelled:
        axes.scatter([p["c"] for p in labelled], [p["y"] for p in labelled], s=70, facecolors="none",
                     edgecolors="black", zorder=3, label="presets")  # fmt: skip
    named = [p for p in drawn if p["label"] is not None and (p["preset"] or label_all)]
    for p, below in zip(named, _stacked(named), strict=True):
        size = 8 if p["preset"] else 6
        axes.annotate(str(p["label"]), (p["c"], p["y"]), xytext=(5, 4 - 9 * below), textcoords="offset points",
                      fontsize=size)  # fmt: skip


def _stacked(points) -> list[int]:
    """For each labelled point, how many labels of points near it (within 35% in cost and 10% in
    error, both axes being logarithmic) come before it: its label goes that many lines lower."""
    below = []
    for i, p in enumerate(points):
        near = [q for q in points[:i] if abs(math.log(q["c"] / p["c"])) < 0.3 and _near_y(q["y"], p["y"])]
        below.append(len(near))
    return below


def _near_y(a: float, b: float) -> bool:
    return a == b or (a > 0 and b > 0 and abs(math.log(a / b)) < 0.1)


def _draw_front(axes, drawn) -> None:
    """The front: its rows circled in red (the Pareto front of the points, or the rows' own
    verdicts where they carry one), and a step line down through those of them each closer than
    every faster one, solid between two whose cost intervals are apart, dotted where they overlap."""
    if drawn and drawn[0]["front"] is not None:
        on = [p for p in drawn if p["front"]]
    else:
        flags = pareto_front([{"c": p["c"], "e": p["e"]} for p in drawn], "c", "e")
        on = [p for p, f in zip(drawn, flags, strict=True) if f]
    if not on:
        return
    on.sort(key=lambda p: (p["c"], p["e"]))
    chain = [on[0]]
    for p in on[1:]:
        if p["e"] < chain[-1]["e"]:
            chain.append(p)
    labels = {False: "front (intervals apart)", True: "front, level (intervals overlap)"}
    shown = set()
    for a, b in zip(chain, chain[1:], strict=False):
        level = a["hi"] >= b["lo"]
        axes.plot([a["c"], b["c"], b["c"]], [a["y"], a["y"], b["y"]], linestyle=":" if level else "-",
                  color="tab:red", linewidth=1.5, label=None if level in shown else labels[level])  # fmt: skip
        shown.add(level)
    axes.scatter([p["c"] for p in on], [p["y"] for p in on], s=36, facecolors="none", edgecolors="tab:red",
                 linewidths=1.2, zorder=2, label="on the front")  # fmt: skip
