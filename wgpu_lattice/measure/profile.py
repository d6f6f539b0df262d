"""`wgpu-lattice profile`: where a frame's time goes, pass by pass.

Each frame is rendered with timestamp queries around its passes and waited for, so the GPU times
(true nanoseconds, see timing.py) can be checked against the wall clock: the passes of a frame
cannot span more than its wall time, and a few frames are then rendered pass by pass, each pass
submitted alone and waited for. Where some pass's timestamps fail that check (timing.rejections:
a zero or empty span, one longer than its frame, one far below the pass's wall time alone, as on
lavapipe), or the adapter has no `timestamp-query`, the report's per-pass figures are the wall
times, and it says so and why. The report records the queue's timestamp period too.

What the table shows: a (GPU) row for each pass whose timestamps pass that check, and for the
others the word "untrusted" and the reason, never their figures as if they were good; a (wall)
row for each pass submitted alone; a share column that adds up to 100%, on the rows of one kind,
those the report's "passes" are (the (GPU) rows where the timestamps are believed, else the
(wall) rows), and the table says which. The set-up is a figure of its own, apart from the frames:
opening the device (where this process had not), making the Renderer (compiling its pipelines,
those this process had not compiled yet, and its textures and buffers), and the first frame, in
which a driver may compile the shaders' machine code (lavapipe does). The Chrome trace has a
frame track (one slice per measured frame, encode to readable), the CPU's encode and wait, the
set-up, and the GPU's pass spans, each with `trusted` in its args (and why not where it is not).
"""

from __future__ import annotations

import json
import time as clock
from dataclasses import dataclass, field

from .. import signals
from ..output import atomic
from ..plural import counted
from ..progress import bar as progress_bar
from ..render import gpu, shaders
from ..render.renderer import Renderer, describe_evals
from ..render.timing import REPEATS, durations_ms, rejections, shares, summary, time_isolated, trusted, untrusted
from ..scene.limits import TIME_RULE, TimeError, check_time, time_ok

PROFILE_FPS = 60.0  # frame k of a profile is at start_time + k / PROFILE_FPS


@dataclass
class FrameRecord:
    cpu_start_ns: int  # perf_counter_ns at the start of encoding
    encode_ns: int  # encode + submit
    wall_ns: int  # encode start to the frame's results being readable
    spans: dict | None  # GPU (begin, end) ns per pass
    steps_mean: float
    steps_max: int
    evals: dict = field(default_factory=dict)  # map() evaluations per pixel, by purpose
    time: float = 0.0  # the frame's scene time, seconds


@dataclass
class SetUp:
    """What a profile's start cost, apart from the frames (perf_counter_ns)."""

    start_ns: int  # before the device
    device_ns: int  # opening the adapter and device; about 0 where the process had opened it
    device_opened: bool  # whether it was opened here (False: earlier in this process)
    renderer_ns: int  # Renderer(): its pipelines compiled, its textures and buffers made
    pipelines_compiled: int  # compute pipelines compiled for it (the rest were this process's already)
    first_frame_ns: int = 0  # the first frame, encode to readable: a driver's own compile is in it

    def to_json(self) -> dict:
        return {
            "device_ms": self.device_ns / 1e6,
            "device_opened": self.device_opened,
            "pipelines_ms": self.renderer_ns / 1e6,
            "pipelines_compiled": self.pipelines_compiled,
            "first_frame_ms": self.first_frame_ns / 1e6,
            "total_ms": (self.device_ns + self.renderer_ns + self.first_frame_ns) / 1e6,
        }


@dataclass
class Profile:
    renderer: Renderer
    frames: list[FrameRecord] = field(default_factory=list)
    isolated: dict[str, list[float]] = field(default_factory=dict)  # wall ms, one pass per submit
    isolated_tries: dict[str, list[float]] = field(default_factory=dict)  # every try, the empty frame's too
    repeats: int = REPEATS  # tries per isolated pass, the least kept
    warmup: int = 0  # frames rendered before the measured ones
    setup: SetUp | None = None  # what the start cost (run_profile measures it)

    @property
    def timestamps(self) -> bool:
        return self.renderer.timer is not None

    def pass_ms(self) -> dict[str, list[float]]:
        out: dict[str, list[float]] = {name: [] for name in self.renderer.passes}
        for f in self.frames:
            if f.spans:
                for name, ms in durations_ms(f.spans).items():
                    out.setdefault(name, []).append(ms)
        return out

    def pass_summary(self) -> dict[str, dict[str, float]]:
        return {name: summary(ms) for name, ms in self.pass_ms().items()} if self.timestamps else {}

    def inconsistent_frames(self) -> int:
        """Frames whose passes add up to more than their wall time (should be none)."""
        bad = 0
        for f in self.frames:
            if f.spans:
                first = min(b for b, _ in f.spans.values())
                last = max(e for _, e in f.spans.values())
                if (last - first) > f.wall_ns:
                    bad += 1
        return bad

    def check_inputs(self) -> tuple[dict[str, float] | None, dict[str, float], list]:
        """What the wall-clock check (timing.trusted) is given: the timestamps' medians (None
        without timestamps), the least isolated wall time of each pass, and each frame's raw
        spans with its wall time."""
        stamped = {n: s["median_ms"] for n, s in self.pass_summary().items()} if self.timestamps else None
        isolated = {n: summary(v)["min_ms"] for n, v in self.isolated.items()}
        return stamped, isolated, [(f.spans, f.wall_ns / 1e6) for f in self.frames if f.spans]

    def timing_source(self) -> str:
        """Where the "passes" figures come from (timing.trusted)."""
        return trusted(*self.check_inputs())[1]

    def rejections(self) -> dict[str, str]:
        """The passes whose timestamps fail the wall-clock check, and why (timing.rejections)."""
        stamped, isolated, frames = self.check_inputs()
        return {} if stamped is None else rejections(stamped, isolated, frames)

    def untrusted(self) -> dict[str, str]:
        """The passes whose timestamps are not believed, each with why (timing.untrusted)."""
        return untrusted(self.renderer.passes, self.rejections())

    def to_json(self) -> dict:
        """The report. "passes" holds the timestamp figures, or, where they fail the wall-clock
        check, each pass's isolated wall time (see "timing"); both are kept apart too. "shares"
        are each pass's percentage of the "passes" medians' sum (adding up to 100), "untrusted"
        the passes whose timestamps are not believed and why, "setup" the start's costs."""
        r = self.renderer
        wall = [f.wall_ns / 1e6 for f in self.frames]
        isolated = {name: summary(v) for name, v in self.isolated.items()}
        source = self.timing_source()
        passes = self.pass_summary() if source == "timestamp-query" else isolated
        data = {
            "adapter": gpu.describe(),
            "scene": r.scene.name,
            "size": list(r.size),
            "quality": r.scene.quality["preset"],
            "frames": len(self.frames),
            "warmup": self.warmup,
            "timing": source,
            "timestamp_rejections": self.rejections(),
            "passes": passes,
            "shares": shares({name: s["median_ms"] for name, s in passes.items()}),
            "shares_of": "timestamps" if source == "timestamp-query" else "isolated wall times",
            "untrusted": self.untrusted(),
            "setup": self.setup.to_json() if self.setup is not None else None,
            "timestamp_passes": self.pass_summary(),
            "frame_wall_ms": summary(wall),
            "cpu_encode_ms": summary(f.encode_ns / 1e6 for f in self.frames),
            "fps": 1000.0 / summary(wall)["median_ms"] if wall else 0.0,
            "mean_steps": sum(f.steps_mean for f in self.frames) / max(len(self.frames), 1),
            "max_steps": max((f.steps_max for f in self.frames), default=0),
            "evals_per_pixel": {
                k: sum(f.evals.get(k, 0.0) for f in self.frames) / max(len(self.frames), 1)
                for k in (self.frames[0].evals if self.frames else {})
            },
            "isolated_wall_ms": isolated,
            # every try behind it (timing.time_isolated): each pass alone and the empty frame, ms,
            # so that a reader can apply the check again
            "isolated_tries_ms": self.isolated_tries,
            "timestamps_trustworthy": source == "timestamp-query" and self.inconsistent_frames() == 0,
        }
        return data

    def trace_events(self) -> list[dict]:
        """Chrome trace events. pid 1 'GPU': the passes' spans, each with `trusted` (and the
        reason where it is false) in its args; pid 2 'CPU': 'frames' (one slice per measured
        frame, encode to readable), 'main' (encode+submit and the wait) and 'set-up' (device,
        Renderer, first frame). Times in microseconds from the start of the set-up."""
        events = [
            {"ph": "M", "pid": 1, "name": "process_name", "args": {"name": "GPU"}},
            {"ph": "M", "pid": 1, "tid": 1, "name": "thread_name", "args": {"name": "passes"}},
            {"ph": "M", "pid": 2, "name": "process_name", "args": {"name": "CPU"}},
            {"ph": "M", "pid": 2, "tid": 1, "name": "thread_name", "args": {"name": "main"}},
            {"ph": "M", "pid": 2, "tid": 2, "name": "thread_name", "args": {"name": "frames"}},
            {"ph": "M", "pid": 2, "tid": 3, "name": "thread_name", "args": {"name": "set-up"}},
        ]
        if not self.frames:
            return events
        origin = self.setup.start_ns if self.setup is not None else self.frames[0].cpu_start_ns

        def slice_(pid: int, tid: int, name: str, cat: str, start_ns: float, dur_ns: float, **args) -> dict:
            ts = (start_ns - origin) / 1e3
            return {
                "ph": "X",
                "pid": pid,
                "tid": tid,
                "name": name,
                "cat": cat,
                "ts": ts,
                "dur": dur_ns / 1e3,
                "args": args,
            }

        if self.setup is not None:
            u = self.setup
            device_end = u.start_ns + u.device_ns
            events.append(slice_(2, 3, "open device", "setup", u.start_ns, u.device_ns, opened=u.device_opened))
            events.append(
                slice_(2, 3, "Renderer (pipelines)", "setup", device_end, u.renderer_ns, compiled=u.pipelines_compiled)
            )
            events.append(slice_(2, 3, "first frame", "setup", device_end + u.renderer_ns, u.first_frame_ns))
        bad = self.untrusted()
        for k, f in enumerate(self.frames):
            events.append(slice_(2, 2, f"frame {k}", "frame", f.cpu_start_ns, f.wall_ns, frame=k, time=f.time))
            events.append(slice_(2, 1, "encode+submit", "cpu", f.cpu_start_ns, f.encode_ns, frame=k))
            events.append(slice_(2, 1, "wait", "cpu", f.cpu_start_ns + f.encode_ns, f.wall_ns - f.encode_ns, frame=k))
            if f.spans:
                # GPU clock to the CPU timeline: the first pass starts when submission ends.
                gpu0 = min(b for b, _ in f.spans.values())
                for name, (b, e) in sorted(f.spans.items(), key=lambda kv: kv[1][0]):
                    why = {"untrusted": bad[name]} if name in bad else {}
                    start = f.cpu_start_ns + f.encode_ns + (b - gpu0)
                    events.append(slice_(1, 1, name, "gpu", start, e - b, frame=k, trusted=name not in bad, **why))
        return events


def check_times(start_time: float, count: int, fps: float = PROFILE_FPS, what: str = "measured") -> None:
    """A TimeError unless the `count` frames from start_time at `fps` (run_profile's) are all at
    scene times the renderer takes (limits.check_time); the message names them as the frames
    `what` ("measured", "each row times"), their spacing and where they would end, in full (1e12 +
    1/60 is not 1e+12)."""
    check_time(start_time, "the first frame's time")
    last = start_time + (count - 1) / fps
    if not time_ok(last):
        raise TimeError(
            f"the {counted(count, 'frame')} {what}, 1/{fps:g} s apart from {start_time!r} s, would end at {last!r} s: "
            f"a scene time must be {TIME_RULE}"
        )


def run_profile(
    scene,
    size,
    *,
    frames: int = 120,
    warmup: int = 10,
    start_time: float = 0.0,
    fps: float = PROFILE_FPS,
    timestamps: bool = True,
    progress: bool | None = None,
    isolated_frames: int = 5,
    repeats: int = REPEATS,
) -> Profile:
    """Render warmup + frames frames, one at a time, and record each one's times; then time a
    few frames pass by pass on the wall clock. Frame k is at start_time + k / fps: a frame past
    the scene times the renderer takes is a TimeError before any is rendered."""
    check_times(start_time, warmup + frames, fps)
    t_start = clock.perf_counter_ns()
    opened = gpu.device.cache_info().currsize == 0  # not yet opened in this process
    gpu.device()
    t_device = clock.perf_counter_ns()
    pipelines = shaders.compiled_pipelines()
    renderer = Renderer(scene, size, timestamps=timestamps)
    t_renderer = clock.perf_counter_ns()
    setup = SetUp(t_start, t_device - t_start, opened, t_renderer - t_device, shaders.compiled_pipelines() - pipelines)
    prof = Profile(renderer, repeats=repeats, warmup=warmup, setup=setup)
    isolated_frames = min(isolated_frames, frames)
    bar = progress_bar(warmup + frames + isolated_frames, "profiling", "frame", progress)
    for k in range(warmup + frames):
        signals.check()
        t0 = clock.perf_counter_ns()
        n = renderer.render(start_time + k / fps, image=False)
        t1 = clock.perf_counter_ns()
        spans = renderer.pass_spans(n)  # waits for this frame
        steps = renderer.stats(n)
        t2 = clock.perf_counter_ns()
        if k == 0:
            setup.first_frame_ns = t2 - t0
        if k >= warmup:
            evals = steps.evals_per_pixel()
            time = start_time + k / fps
            prof.frames.append(FrameRecord(t0, t1 - t0, t2 - t0, spans, steps.mean, steps.max, evals, time))
        bar.update()
    for k in range(isolated_frames):
        signals.check()
        for name, ms in time_isolated(renderer, start_time + k / fps, repeats, prof.isolated_tries).items():
            prof.isolated.setdefault(name, []).append(ms)
        bar.update()
    bar.close()
    return prof


LABEL = 16  # the width of a row's label


def _row(label: str, s: dict, share: float | None = None) -> str:
    figures = f"{s['min_ms']:9.2f}{s['median_ms']:9.2f}{s['p95_ms']:9.2f}{s['max_ms']:9.2f}"
    return f"{label:<{LABEL}}{figures}" + (f"{share:7.1f}%" if share is not None else "")


def pass_rows(prof: Profile, data: dict) -> list[str]:
    """The table's rows of times: a (GPU) row per pass, "untrusted" with the reason where its
    timestamps fail the wall-clock check; a (wall) row per pass submitted alone; CPU encode and
    the frame's wall time; the share column on the rows the report's "passes" are, and a note
    saying which."""
    on_gpu = data["timing"] == "timestamp-query"  # which rows the shares are on
    shares = data["shares"]
    lines = [f"{'':<{LABEL}}{'min':>9}{'median':>9}{'p95':>9}{'max':>9}{'share':>8}"]
    for name, s in data["timestamp_passes"].items():
        label = f"{name} (GPU)"
        if name in data["untrusted"]:
            lines.append(f"{label:<{LABEL}}untrusted: {data['untrusted'][name]}")
        else:
            lines.append(_row(label, s, shares.get(name) if on_gpu else None))
    for name, s in data["isolated_wall_ms"].items():
        lines.append(_row(f"{name} (wall)", s, None if on_gpu else shares.get(name)))
    lines += [_row("CPU encode", data["cpu_encode_ms"]), _row("frame wall", data["frame_wall_ms"])]
    kind = "(GPU)" if on_gpu else "(wall)"
    lines.append(
        "(GPU: timestamp queries inside the frame; wall: each pass submitted alone and waited for,\n"
        f" the least of {prof.repeats} tries, less the same frame with no pass in it;\n"
        f" share: of the summed medians of the {kind} rows only, the figures reported)"
    )
    return lines


def setup_line(data: dict) -> str | None:
    """The set-up's costs, as one line: the device, the pipelines, the first frame."""
    u = data["setup"]
    if u is None:
        return None
    device = f"device {u['device_ms']:.0f} ms" if u["device_opened"] else "device open already"
    compiled = u["pipelines_compiled"]
    pipelines = f"{compiled} pipeline{'s' if compiled != 1 else ''} compiled" if compiled else "pipelines cached"
    return (
        f"set-up   {u['total_ms']:.0f} ms: {device}, Renderer {u['pipelines_ms']:.0f} ms ({pipelines}; textures,\n"
        f"         buffers), first frame {u['first_frame_ms']:.0f} ms (with the driver's own shader compile)"
    )


def format_table(prof: Profile) -> str:
    data = prof.to_json()
    a = data["adapter"]
    lines = [
        f"adapter  {a['name']} ({a['backend']}, {a['type']}), timestamp period {a['timestamp_period_ns']:g} ns",
        f"scene    {data['scene']} at {data['size'][0]}x{data['size'][1]}, quality {data['quality']}, "
        f"{counted(data['frames'], 'frame')}",
    ]
    if not prof.timestamps:
        why = (
            "this adapter has no timestamp-query"
            if not gpu.has_feature("timestamp-query")
            else "timestamp queries were turned off"
        )
        lines.append(f"timing   wall clock per submitted frame only ({why}): no per-pass GPU times")
    setup = setup_line(data)
    if setup is not None:
        lines.append(setup)
    lines.append("")
    lines.extend(pass_rows(prof, data))
    lines.append("")
    lines.append(
        f"about {data['fps']:.1f} fps (one frame at a time); mean march steps per ray {data['mean_steps']:.1f}"
    )
    lines.append(f"map evaluations per traced pixel: {describe_evals(data['evals_per_pixel'])}")
    if prof.warmup == 0:
        lines.append(
            "note: no warm-up frames, so these figures include the first frame's one-off costs "
            "(pipeline compilation, first use of each buffer); a warm-up of 1 frame or more leaves them out"
        )
    if prof.timing_source() == "isolated-wall-clock":
        why = "; ".join(f"{name}: {reason}" for name, reason in data["timestamp_rejections"].items())
        lines.append(
            f"warning: this adapter's timestamps fail the wall-clock check ({why}); "
            "the (wall) rows are the figures reported, and the (GPU) rows marked untrusted are not times"
        )
    bad = prof.inconsistent_frames()
    if bad:
        lines.append(
            f"warning: in {counted(bad, 'frame')} the GPU passes span more than the frame's wall time; "
            "this adapter's timestamps are not trustworthy"
        )
    return "\n".join(lines)


def _dump(data: dict, path, **options) -> None:
    """Write JSON whole or not at all (atomic.py): a full disk leaves no cut file."""
    with atomic.replacing(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, **options)


def write_json(prof: Profile, path) -> None:
    _dump(prof.to_json(), path, indent=2)


def write_trace(prof: Profile, path) -> None:
    _dump({"traceEvents": prof.trace_events(), "displayTimeUnit": "ms"}, path)
