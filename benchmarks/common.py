"""What every benchmark script shares: its arguments, rounds that take turns, the figure a timing
reports, the JSON it writes and the table it prints.

A script imports it so that it runs both as `python -m benchmarks.NAME` (or with the checkout on
sys.path) and as `python benchmarks/NAME.py` from anywhere (that puts this folder on sys.path; gpu.sh
runs gpu.py so, against an installed wheel):

    try:
        from benchmarks import common
    except ImportError:
        import common

Timings take turns: each round measures every variant once, one after the other (a busy machine
slows whichever runs while it is busy; taking turns spreads that over all of them). A round counts
a variant's least time of its tries (load only ever adds), and a variant's figure is the median of
those least times over the rounds. Nothing here imports wgpu until the adapter is asked for, so a
script that only starts other processes (start_time.py) stays light.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"


# --- arguments ---------------------------------------------------------------------------------


def parser(
    doc: str, out: str | None = None, out_help: str | None = None, flags: Sequence[str] = ("--out",)
) -> argparse.ArgumentParser:
    """An argument parser described by the first line of the script's docstring, with --out (or
    `flags`): the JSON file, by default benchmarks/results/`out` (with no `out`, None: the script
    picks the name, or writes none)."""
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    default = RESULTS / out if out else None
    where = f"benchmarks/results/{out}" if out else "benchmarks/results/<name>.json"
    p.add_argument(*flags, dest="out", type=Path, default=default, help=out_help or f"JSON file (default {where})")
    return p


def parse_size(text: str) -> tuple[int, int]:
    """WxH as argparse's type (the library's parse_size, imported when first needed)."""
    from wgpu_lattice.scene.limits import parse_size as library_parse_size

    return library_parse_size(text)


def add_sizes(p: argparse.ArgumentParser, default: Sequence, help: str | None = None) -> None:
    """--sizes WxH ...: several sizes."""
    sizes = [parse_size(s) if isinstance(s, str) else tuple(s) for s in default]
    p.add_argument("--sizes", nargs="+", type=parse_size, default=sizes, help=help or "WxH ...")


def add_size(p: argparse.ArgumentParser, default: tuple[int, int], help: str | None = None) -> None:
    """--size WxH: one size."""
    p.add_argument("--size", type=parse_size, default=default, help=help or f"WxH (default {default[0]}x{default[1]})")


def add_times(p: argparse.ArgumentParser, default: Sequence[float] = (2.0, 30.0), help: str | None = None) -> None:
    """--times T ...: the scene times measured, in seconds."""
    p.add_argument("--times", nargs="+", type=float, default=list(default), help=help)


def add_rounds(p: argparse.ArgumentParser, default: int, help: str | None = None) -> None:
    """--rounds N: rounds in which the variants take turns."""
    p.add_argument("--rounds", type=int, default=default, help=help or "rounds, the variants taking turns")


def add_frames(p: argparse.ArgumentParser, default: int, help: str | None = None) -> None:
    """--frames N."""
    p.add_argument("--frames", type=int, default=default, help=help)


def add_quiet(p: argparse.ArgumentParser) -> None:
    """-q/--quiet: no progress bars."""
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bars")


def note(text: str) -> None:
    """A progress line, on stderr (stdout holds the table)."""
    print(text, file=sys.stderr, flush=True)


# --- rounds ------------------------------------------------------------------------------------


def turn_order(names: Iterable[str], rounds: int) -> list[tuple[int, str]]:
    """(round, variant) in the order they run: each round every variant once, in the order given."""
    names = list(names)
    return [(k, name) for k in range(rounds) for name in names]


def least(measure: Callable[[], float], tries: int) -> float:
    """The least of `tries` measurements."""
    return min(measure() for _ in range(tries))


def take_turns(variants: Mapping[str, Callable[[], float]], rounds: int, tries: int = 1) -> dict[str, list[float]]:
    """Each variant's least time of `tries` in each round, the variants taking turns within it."""
    got = {name: [] for name in variants}
    for _, name in turn_order(variants, rounds):
        got[name].append(least(variants[name], tries))
    return got


def median_of_least(per_round: Sequence[float]) -> float:
    """A variant's figure: the median over the rounds of each round's least time."""
    return float(statistics.median(per_round))


def frame_ms(renderer, times) -> float:
    """Wall ms a frame of `renderer` (a Renderer) over `times`: every frame rendered without a
    readback, then one wait for the last (the GPU's queue keeps them in order)."""
    import time

    t0 = time.perf_counter()
    for t in times:
        renderer.render(t, readback=False)
    renderer.wait()
    return 1000 * (time.perf_counter() - t0) / len(times)


def timed_in_turns(variants: Mapping[str, Callable[[], float]], rounds: int, tries: int = 1) -> dict[str, float]:
    """take_turns, then each variant's median of least times."""
    return {name: median_of_least(v) for name, v in take_turns(variants, rounds, tries).items()}


# --- the JSON and the table --------------------------------------------------------------------


def adapter() -> dict:
    """The adapter the library picks, as gpu.describe() gives it (the JSON's first key)."""
    from wgpu_lattice.render import gpu

    return gpu.describe()


def adapter_line(a: dict) -> str:
    """The adapter as a table's first line names it."""
    return f"adapter: {a['name']} ({a['backend']}, {a['type']})"


def machine() -> dict:
    """The machine the figures come from: its CPUs and load (timings on a busy one are slower)."""
    return {"cpus": os.cpu_count(), "load_average": list(os.getloadavg()), "platform": platform.platform(),
            "python": platform.python_version()}  # fmt: skip


def report(adapter: dict | str, **fields) -> dict:
    """A results JSON: the adapter first, then the machine, then the script's own fields."""
    return {"adapter": adapter, "machine": machine(), **fields}


def json_ready(value):
    """`value` with numpy scalars and arrays as plain numbers and lists, and NaN as null."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if hasattr(value, "tolist"):
        return json_ready(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: Path, data: dict, indent: int = 2, say: bool = True) -> Path:
    """Write `data` (report()'s) to `path`, its folder made; print where, unless `say` is False."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(json_ready(data), indent=indent))
    if say:
        print(f"wrote {path}")
    return path


def size_text(size: Sequence[int]) -> str:
    return f"{size[0]}x{size[1]}"


def _align(spec: str) -> str:
    if spec[:1] in "<>^":
        return spec[0]
    return ">" if spec[-1:] in "dfegx%" else "<"


def _width(spec: str) -> str:
    digits = spec.lstrip("<>^").split(".")[0]
    return "".join(c for c in digits if c.isdigit())


def cell(value, spec: str) -> str:
    """One cell: a number by `spec` (a format spec: '9.2f', '<12'), text and None ('-') aligned
    as the number would be, in its width."""
    if value is None or isinstance(value, str):
        return format("-" if value is None else value, f"{_align(spec)}{_width(spec)}")
    return format(value, spec)


def heading(columns: Sequence[tuple[str, str]]) -> str:
    """A table's heading line: `columns` as (heading, format spec)."""
    return "".join(format(h, f"{_align(s)}{_width(s)}") for h, s in columns).rstrip()


def line(columns: Sequence[tuple[str, str]], cells: Sequence) -> str:
    """One row of a table, its cells in the columns' order (for a table printed as it is measured)."""
    return "".join(cell(v, s) for (_, s), v in zip(columns, cells, strict=True)).rstrip()


def table(columns: Sequence[tuple[str, str]], rows: Iterable[Sequence]) -> str:
    """A plain-text table: `columns` as (heading, format spec), each row its cells in that order."""
    return "\n".join([heading(columns), *(line(columns, cells) for cells in rows)])


def markdown(headings: Sequence[str], rows: Iterable[Sequence[str]]) -> str:
    """A Markdown table (for a script whose table goes into BENCHMARKS.md as it is), cells as text."""
    lines = ["| " + " | ".join(headings) + " |", "|" + "---|" * len(headings)]
    lines += ["| " + " | ".join(cells) + " |" for cells in rows]
    return "\n".join(lines)


def strip(rows: dict, first: int, count: int = 4, zoom: int = 4):
    """Rows of `count` consecutive frames from `first`, each enlarged `zoom`x nearest, 2 px apart."""
    import numpy as np  # here: the scripts that only start processes stay light

    lines = []
    for frames in rows.values():
        cells = [np.kron(f[..., :3], np.ones((zoom, zoom, 1), dtype=np.uint8)) for f in frames[first : first + count]]
        gap = np.full((cells[0].shape[0], 2, 3), 255, dtype=np.uint8)
        lines.append(np.concatenate([c for cell in cells for c in (cell, gap)][:-1], axis=1))
    gap = np.full((2, lines[0].shape[1], 3), 255, dtype=np.uint8)
    return np.concatenate([x for line in lines for x in (line, gap)][:-1], axis=0)
