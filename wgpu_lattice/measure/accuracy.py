"""`wgpu-lattice accuracy`: what accuracy costs in time, measured as image error.

A converged reference (the `reference` preset) is rendered for a scene at the times asked for;
then every quality preset, and a sweep of each knob around a base preset, is rendered at the same
times and held against the reference:

    flip          mean FLIP (NVIDIA's perceptual difference, LDR), averaged over the times
    psnr_db       PSNR over RGB (the times' squared errors pooled; None in JSON where identical)
    p99_error     99th percentile of the per-pixel error, in 8-bit levels
    share_over_2  share of pixels off by more than 2 levels

Then the rows are timed together, in interleaved rounds (every row once a round, in a shuffled
order) until the interval of each row's median is narrow enough or a cap of rounds or seconds is
reached (rounds.py, row_times.py: whole frames on the wall clock, the machine's load sampled with
them, load.py). A row's `ms` is that median with its interval. A row is on the front unless a row
as close or closer (FLIP within 1% counts as equal) has a time interval wholly below its own: rows
whose intervals overlap are level, neither ordered before the other (`level_with` names the closer
ones). Rows that render the same picture, bit for bit, in the same mean steps (`low` and
`render_scale=0.5` at 640x360, `high` and `samples=4`, knobs a setting ignores) are the same work
timed again: each is marked `same_as` the first of them, and the front places them all by one
interval (`front_ms`, `front_low`, `front_high`: of the mean of their times in each round), so
that timing noise cannot put one on the front and its twin off it.

With a clip (`clip=Clip.of(...)`, the command's `--clip N --fps F`) every row, the reference's too,
also renders N consecutive frames from each time (frame k at t + k / F; frame 0 is the still), and
adds:

    clip_flip       mean FLIP of every frame of the clips against the reference's same frame
    clip_flip_p95   its 95th percentile over those frames
    flicker         the motion-compensated flicker (motion.py), mean over the times, 8-bit luma levels
    flicker_excess  flicker less the reference's: what the row adds to the motion the scene has
    temporal_error  the mean |frame-to-frame change less the reference's| (motion.temporal_error):
                    a crawl the reference holds still, which no still error and no excess shows;
                    over the flows with the depth edges kept (Clip.kept), since the far lattice,
                    where the crawl is, is all depth edges: the warp's own error there is the
                    reference's too, and its change is taken away

The flows of the known motion depend on the scene, size and times only: they are traced once per
clip (Clip.of) and serve every row.
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np

from .. import signals
from ..errors import LatticeError
from ..progress import bar as progress_bar
from ..render import gpu
from ..render.renderer import Renderer
from ..scene import effects
from ..scene.limits import check_time
from ..scene.model import Scene
from ..scene.quality import KNOBS, PRESETS, check_knob_name, check_preset, parse_knob_value
from . import image_error, motion, rounds, row_times
from .profile import check_times, run_profile
from .row_times import pool_twins

# The values each knob is swept through, around the base preset (the base's own value is its row).
SWEEPS = {
    "max_steps": (25, 50, 100, 400),
    "max_dist": (10.0, 20.0, 80.0),
    "epsilon_mode": ("absolute",),  # with the seed's epsilon of 0.001 world units
    "epsilon": (0.05, 0.3, 1.0, 3.0),
    "epsilon_near": (0.0, 1.0, 4.0),
    "safe_step": (False, True),
    "relax": (1.0, 1.5),
    "cone": (False, True),
    "phases": (0, 8),  # the same picture: the sweep shows its time (on a GPU; off on the CPU)
    "normals": ("tetrahedral", "central", "analytic"),
    "normal_epsilon": (0.1, 0.25, 1.0, 2.0),
    "specular_aa": (0.0, 0.5, 2.0, 4.0),
    "antialias": ("off", "adaptive", "full"),
    "samples": (1, 4, 9),
    "render_scale": (0.5, 0.75, 1.0),
    "min_height": (1, 360),
    "fill": (False, True),
    "fill_contrast": (0.02, 0.05, 0.2),
    "fill_seams": (False, True),
    "fill_grazes": (False, True),
    "edge_samples": (1, 4),
    "edge_below": (0, 360),
    "edge_contrast": (0.02, 0.07),
    "edge_all_below": (0, 720),
    **effects.sweeps(),  # the effects' knobs, swept where the scene has the effect on (effects.py)
}
# Knob values that only make sense together.
COMPANIONS = {
    ("epsilon_mode", "absolute"): {"epsilon": 0.001, "normal_epsilon": 0.0005},
    ("antialias", "adaptive"): {"samples": 4},
    ("antialias", "full"): {"samples": 4},
    ("samples", 4): {"antialias": "full"},
    ("samples", 9): {"antialias": "full"},
    **{("specular_aa", v): {"normals": "central"} for v in SWEEPS["specular_aa"] if v > 0.0},  # needs curvature
    ("normals", "analytic"): {"specular_aa": 0.0},
    # the edge grid at whatever size is measured (medium's runs below 360 rows only)
    **{(knob, v): {"edge_below": 0} for knob in ("edge_samples", "edge_contrast") for v in SWEEPS[knob] if v != 1},
    ("edge_all_below", 720): {"edge_below": 0},
}
TIMES = (2.0, 30.0)
FLIP_NOISE = 0.01  # mean FLIP within 1%: a difference no one can see
CLIP_FPS = 30.0


def parse_sweep(text: str) -> tuple[str, tuple]:
    """'max_steps' (its default values) or 'max_steps=50,100' -> (knob, values), checked."""
    name, _, values = text.partition("=")
    name = check_knob_name(name.strip())
    if not values:
        return name, SWEEPS[name]
    return name, tuple(parse_knob_value(name, v.strip()) for v in values.split(","))


def parse_variant(text: str) -> tuple[str, str, dict]:
    """'name=base:knob=v,knob=v' -> (name, base, knobs), each knob value checked: a candidate row of
    the benchmarks (clip_table, side_by_side), a preset with some knobs set."""
    name, sep, rest = text.partition("=")
    base, _, knobs = rest.partition(":")
    if not sep or not name or not base:
        raise ValueError(f"--variant {text!r}: expected NAME=BASE:knob=value,...")
    values = {}
    for item in filter(None, knobs.split(",")):
        knob, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"--variant {text!r}: {item!r} is not knob=value")
        values[knob.strip()] = parse_knob_value(knob.strip(), value.strip())
    return name, check_preset(base), values


@dataclasses.dataclass(frozen=True)
class Variant:
    """One row to measure: a name (a preset, or knob=value) and the scene at that quality."""

    name: str
    scene: Scene
    preset: bool


def _text(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    return f"{value:g}" if isinstance(value, float) else str(value)


def variants(scene: Scene, base: str = "medium", sweeps: dict[str, tuple] | None = None) -> list[Variant]:
    """Every preset, then each knob's sweep around the base preset (values equal to the base's
    own are its preset row already, and are left out, as are the knobs of an effect the scene
    has off: they change nothing)."""
    rows = [Variant(name, scene.with_quality(name), True) for name in PRESETS]
    based = scene.with_quality(base)
    for knob, values in (SWEEPS if sweeps is None else sweeps).items():
        owner = effects.owner(knob)
        if owner is not None and owner not in based.march_effects + based.post_effects:
            continue
        for value in values:
            if based.quality[knob] == value:
                continue
            settings = {knob: value, **COMPANIONS.get((knob, value), {})}
            label = f"{knob}={_text(value)}"
            rows.append(Variant(label, based.with_knobs(**settings), False))
    return rows


@dataclasses.dataclass(frozen=True)
class Clip:
    """`frames` consecutive frames at `fps` from each start time, and the flows between them:
    flows[i][k] maps frame k + 1 of the clip from starts[i] onto frame k (motion.clip_flows)."""

    frames: int
    fps: float
    starts: tuple
    flows: tuple
    kept: tuple = ()  # the same flows with the depth edges kept (the temporal error's), where traced

    @staticmethod
    def check(starts, frames: int, fps: float = CLIP_FPS) -> None:
        """A TimeError unless every frame of the clips is at a time the renderer takes."""
        for t in starts:
            check_times(t, frames, fps, what="of each clip")

    @classmethod
    def of(cls, scene: Scene, size, starts, frames: int, fps: float = CLIP_FPS, progress: bool | None = None):
        """Trace the flows of the clips of `frames` frames from each start (a progress bar of frames)."""
        if frames < 2:
            raise ValueError(f"a clip has two frames or more, got {frames}")
        cls.check(starts, frames, fps)
        bar = progress_bar(len(starts) * frames, "motion", "frame", progress)
        flows, kept = [], []
        for start in starts:
            signals.check()
            masked, with_edges = motion.clip_flow_sets(scene, size, clip_times(start, frames, fps), bar=bar)
            flows.append(tuple(masked))
            kept.append(tuple(with_edges))
        bar.close()
        clip = cls(frames, float(fps), tuple(starts), tuple(flows), tuple(kept))
        for start, clip_flows in zip(starts, flows, strict=True):
            if not any(f.mask.any() for f in clip_flows):
                w, h = size
                raise LatticeError(
                    f"at {w}x{h} the known motion sees no pixel of the clip from {start:g} s "
                    "(all misses or depth edges): take a larger --size"
                )
        return clip

    def times(self, start: float) -> list[float]:
        return clip_times(start, self.frames, self.fps)

    @property
    def mask_share(self) -> float:
        """The mean share of pixels the warps see."""
        return float(np.mean([f.share for flows in self.flows for f in flows]))

    def describe(self) -> dict:
        return {"frames": self.frames, "fps": self.fps, "mask_share": self.mask_share}


def clip_times(start: float, frames: int, fps: float) -> list[float]:
    """Frame k of a clip is at start + k / fps, as an export's."""
    return [start + k / fps for k in range(frames)]


def _render(renderer, times) -> tuple[list, float, int]:
    """The images at `times`, with the first frame's mean steps and NaN count."""
    images, steps, non_finite = [], 0.0, 0
    for k, t in enumerate(times):
        signals.check()
        renderer.render(t)
        images.append(renderer.read())
        if k == 0:
            stats = renderer.stats()
            steps, non_finite = stats.mean, stats.non_finite
    return images, steps, non_finite


def measure(
    variant: Variant, size, times, reference, *, frames: int, warmup: int, clip: Clip | None = None
) -> tuple[dict, list]:
    """Time one variant with the profiler, render it at `times`, and compare with `reference`
    (None for the reference itself). Returns the row and its images: without a clip a list of
    images, one a time; with one, a list of clips (each a list of images, the still first), and
    `reference` is of the same kind. A row with a clip has clip_flip, clip_flip_p95 and flicker.
    Its ms is the profile's (the sum of the passes' medians): one row alone, not in rounds
    (measure_rows times rows in rounds)."""
    prof = run_profile(
        variant.scene, size, frames=frames, warmup=warmup, start_time=times[0], progress=False, isolated_frames=2
    )
    report = prof.to_json()
    row, images = render_row(variant, prof.renderer, times, reference, clip)
    row["ms"] = {
        "median": sum(p["median_ms"] for p in report["passes"].values()),
        "p95": sum(p["p95_ms"] for p in report["passes"].values()),
    }
    row["timing"] = report["timing"]
    return row, images


def render_row(variant: Variant, renderer, times, reference, clip: Clip | None = None) -> tuple[dict, list]:
    """Render one variant at `times` with `renderer` and compare with `reference` (None for the
    reference itself): the row without its time, and its images (as measure returns them)."""
    runs = [_render(renderer, clip.times(t) if clip else [t]) for t in times]
    images = [run[0] if clip else run[0][0] for run in runs]
    if reference is None:
        reference = images
    stills, ref_stills = ([c[0] for c in x] for x in (images, reference)) if clip else (images, reference)
    per_time = [image_error.errors(r, im) for r, im in zip(ref_stills, stills, strict=True)]
    row = {
        "name": variant.name,
        "preset": variant.preset,
        "settings": {k: variant.scene.quality[k] for k in ("preset", *KNOBS)},
        "mean_steps": float(np.mean([run[1] for run in runs])),
        "non_finite": sum(run[2] for run in runs),
        "picture": picture_digest(images),
        **image_error.mean_errors(per_time),
    }
    if clip is not None:
        row.update(clip_errors(images, reference, clip, [e["flip"] for e in per_time]))
    return row, images


def picture_digest(images) -> str:
    """A digest of a row's pixels, every image (or clip frame) in order: equal only where the
    pictures are the same, bit for bit."""
    h = hashlib.sha256()
    for im in images:
        for frame in im if isinstance(im, list) else [im]:
            h.update(np.ascontiguousarray(frame).tobytes())
    return h.hexdigest()[:16]


def clip_errors(clips, reference, clip: Clip, still_flips=None) -> dict:
    """clip_flip, clip_flip_p95 and flicker of `clips` (one a start time) against the reference's;
    `still_flips`: the FLIP of each clip's first frame, where it is known already."""
    flips = []
    for i, (frames, ref) in enumerate(zip(clips, reference, strict=True)):
        first = [still_flips[i]] if still_flips is not None else []
        rest = zip(ref[len(first) :], frames[len(first) :], strict=True)
        flips += first + [image_error.flip_error(r, f) for r, f in rest]
    flicker = [motion.flicker(frames, flows) for frames, flows in zip(clips, clip.flows, strict=True)]
    kept = clip.kept or clip.flows
    temporal = [
        motion.temporal_error(frames, ref, flows) for frames, ref, flows in zip(clips, reference, kept, strict=True)
    ]
    return {
        "clip_flip": float(np.mean(flips)),
        "clip_flip_p95": float(np.percentile(flips, 95)),
        "flicker": float(np.mean(flicker)),
        "temporal_error": float(np.mean(temporal)),
    }


def measure_rows(
    todo: list[Variant],
    size,
    times,
    *,
    settings: rounds.Settings = rounds.DEFAULT,
    frames: int = 1,
    clip: Clip | None = None,
    progress: bool | None = None,
) -> tuple[list[dict], dict]:
    """Measure every variant in `todo`, the one named "reference" first (the others are held against
    it; it must be among them), in the order given otherwise: each rendered and held against the
    reference, then all timed together in rounds (row_times.py), their twins pooled. Rows with a
    clip get flicker_excess. Returns the rows and the rounds' description (with the load)."""
    todo = sorted(todo, key=lambda v: v.name != "reference")
    if not todo or todo[0].name != "reference":
        raise ValueError("the rows to measure must include the reference")
    bar = progress_bar(len(todo), "accuracy", "row", progress)
    rows, renderers, reference = [], [], None
    for variant in todo:
        bar.set_postfix_str(variant.name)
        signals.check()
        renderer = Renderer(variant.scene, size)
        row, images = render_row(variant, renderer, tuple(times), reference, clip)
        if reference is None:
            reference = images
        rows.append(row)
        renderers.append(renderer)
        bar.update()
    bar.close()
    if clip is not None:
        for row in rows:
            row["flicker_excess"] = row["flicker"] - rows[0]["flicker"]
    timing = row_times.time_rows(rows, renderers, tuple(times), settings, frames=frames, progress=progress)
    pool_twins(rows, settings.confidence)
    return rows, timing


def run_accuracy(
    scene: Scene,
    size=(640, 360),
    times=TIMES,
    *,
    base: str = "medium",
    sweeps: dict[str, tuple] | None = None,
    settings: rounds.Settings = rounds.DEFAULT,
    frames: int = 1,
    clip: int | None = None,
    fps: float = CLIP_FPS,
    progress: bool | None = None,
) -> dict:
    """Measure every variant of `scene` against its reference, timed in rounds until `settings`
    stops them (rounds.py; `frames`: row_times.frame_ms); the report as `to_json` gives it. With
    `clip` (frames, at least 2) each row also renders that many frames at `fps` from each time
    (module docstring). A time the renderer cannot take, among `times` or a clip's frames, is a
    TimeError before anything is rendered."""
    for t in times:
        check_time(t)
    if clip is not None:
        Clip.check(times, clip, fps)
    todo = variants(scene, base, sweeps)
    motion_clip = None if clip is None else Clip.of(scene, size, tuple(times), clip, fps, progress)
    rows, timing = measure_rows(
        todo, size, times, settings=settings, frames=frames, clip=motion_clip, progress=progress
    )
    place_on_front(rows)
    rows.sort(key=lambda r: r["ms"]["median"])
    report = {
        "adapter": gpu.describe(),
        "scene": scene.name,
        "size": list(size),
        "times": list(times),
        "base": base,
        "timing": timing,
        "rows": rows,
    }
    if motion_clip is not None:
        report["clip"] = motion_clip.describe()
    return report


def place_on_front(rows: list[dict]) -> None:
    """Each row's `pareto` (on the front: no row as close or closer has its time interval wholly
    below this row's, image_error.interval_front) and `level_with` (the closer rows whose
    intervals overlap its own: not ordered before it or after it)."""
    keys = ("front_low", "front_high", "flip")
    front = image_error.interval_front(rows, *keys, error_tolerance=FLIP_NOISE)
    level = image_error.level_rows(rows, *keys, error_tolerance=FLIP_NOISE)
    for row, on, others in zip(rows, front, level, strict=True):
        row["pareto"] = on
        row["level_with"] = [rows[j]["name"] for j in others]
