"""The command line: wgpu-lattice render | join | info | scenes | profile | accuracy | run.

Every mistake a user can make (a LatticeError, or a malformed argument caught by argparse) ends
with exit status 2 and a message saying what was given; any other exception is a bug and shows
its traceback. SIGINT, SIGTERM, SIGHUP, SIGQUIT (and the others signals.py lists) end a command at
its next safe point with one line saying what was kept, and exit status 130, 143, 129 or 131.

Only the standard library and signals.py are imported before main() installs the signal handlers:
everything else (numpy, wgpu, the renderer) loads inside it.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import functools
import math
import os
import re
import sys
import time as clock

from . import signals, streams
from .errors import LatticeError
from .plural import counted
from .scene.limits import ACCUMULATE_LIMIT, CRF, CRF_RANGE, FPS_RANGE, GOP, GOP_MOST, TIME_RULE, parse_size, time_ok

DEFAULT_SIZE = (640, 360)
WINDOW_SIZE = (960, 540)  # run's window
WATCH_S = 0.05  # how often the window's loop looks for a signal
FILE_OPTIONS = {"-o", "--output", "--json", "--trace", "--plot", "--shared-dir"}  # options that take a file name
NEGATIVE_VALUE = re.compile(r"^-(?:\.?[0-9]|inf|nan)", re.IGNORECASE)  # a negative number, a size or -inf
PORT_MOST = 65535


def _number(text: str, kind=float):
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected {'an integer' if kind is int else 'a number'}, got {text!r}"
        ) from None
    return value


def accumulate_count(text: str) -> int:
    """--accumulate: 1 to ACCUMULATE_LIMIT frames."""
    value = at_least(1)(text)
    if value > ACCUMULATE_LIMIT:
        raise argparse.ArgumentTypeError(f"must be at most {ACCUMULATE_LIMIT}, got {value}")
    return value


def gop(text: str) -> int:
    """--gop: 1 to GOP_MOST frames (x264's limit, which ffmpeg would say only after the first
    frame)."""
    value = at_least(1)(text)
    if value > GOP_MOST:
        raise argparse.ArgumentTypeError(f"must be at most {GOP_MOST} (x264's limit), got {value}")
    return value


def at_least(low: int):
    """An argparse type: an integer >= low."""

    def parse(text: str) -> int:
        value = _number(text, int)
        if value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
        return value

    return parse


def scene_time(text: str) -> float:
    t = _number(text)
    if not time_ok(t):
        raise argparse.ArgumentTypeError(f"must be {TIME_RULE}, got {text}")
    return t


def fps(text: str) -> float:
    value = _number(text)
    if not (math.isfinite(value) and FPS_RANGE[0] <= value <= FPS_RANGE[1]):
        raise argparse.ArgumentTypeError(f"must be between {FPS_RANGE[0]:g} and {FPS_RANGE[1]:g}, got {text}")
    return value


def crf(text: str) -> int:
    value = _number(text, int)
    if not CRF_RANGE[0] <= value <= CRF_RANGE[1]:
        raise argparse.ArgumentTypeError(
            f"must be an integer from {CRF_RANGE[0]} to {CRF_RANGE[1]} (lower: closer to the frames, a larger file), "
            f"got {value}"
        )
    return value


def preset(text: str) -> str:
    from .scene.quality import check_preset
    from .scene.rules import SceneError

    try:
        return check_preset(text)
    except SceneError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def positive(text: str) -> float:
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text}")
    return value


def max_fps(text: str) -> float:
    from .window.backend import SLOWEST_FPS, WindowError, check_max_fps

    value = _number(text)
    try:
        return check_max_fps(value)
    except WindowError:
        raise argparse.ArgumentTypeError(
            f"must be 0 (uncapped) or a positive number of at least {SLOWEST_FPS:g} frame a second, got {text}"
        ) from None


def setting(text: str):
    """--set section.key=value (scene/settings.py), its value checked when the scene loads."""
    from .scene.rules import SceneError
    from .scene.settings import parse

    try:
        return parse(text)
    except SceneError as err:
        raise argparse.ArgumentTypeError(str(err).removeprefix(f"--set {text}: ")) from None


def _scene_source(args):
    """The scene `args` name, with their --set values over it (a Settled) where there are any."""
    from .scene.model import source_file
    from .scene.settings import Settled

    settings = getattr(args, "set", None)
    return Settled(source_file(args.scene), settings) if settings else args.scene


def _scene(args):
    from .scene.model import load

    scene = load(_scene_source(args))
    if getattr(args, "quality", None):
        scene = scene.with_quality(args.quality)
    return scene


def workers(text: str) -> int:
    """--workers: at least 1, refused far above this machine's CPU cores, with a warning on
    stderr above them (dask_client.check_workers)."""
    from .output.dask_client import ClusterError, checked_workers

    count = at_least(1)(text)
    try:
        checked = checked_workers(count)  # render() takes it as checked
    except ClusterError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    if checked.warning is not None:
        print(f"wgpu-lattice: warning: {checked.warning}", file=sys.stderr)
    return checked


def scheduler_address(text: str) -> str:
    """A Dask scheduler's address: tcp://HOST:PORT (or another Dask protocol, or HOST:PORT)."""
    found = re.fullmatch(r"([a-z][a-z0-9+.-]*://)?(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):([0-9]{1,5})", text)
    if not found:
        raise argparse.ArgumentTypeError(f"must look like tcp://HOST:PORT, got {text!r}")
    if not 1 <= int(found[3]) <= PORT_MOST:  # else the socket layer takes it modulo 65536
        raise argparse.ArgumentTypeError(f"the port must be from 1 to {PORT_MOST}, got {found[3]} in {text!r}")
    return text


def _is_stdout(path) -> bool:
    """Whether an output is this process's standard output (/dev/stdout, or the file or pipe it
    is): its own lines then go to stderr, out of the file's way."""
    try:
        here, there = os.fstat(sys.stdout.fileno()), os.stat(path)
    except (OSError, ValueError, AttributeError):
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)


def _fits_any_adapter(size) -> bool:
    """Whether every WebGPU adapter can render `size`: within the limits WebGPU guarantees, a
    texture of 8192 each way and a storage binding of 128 MiB (for 16 bytes a pixel, the most a
    format reads back or an accumulation's mean holds; a buffer may be 256 MiB); a larger one is
    checked against this adapter before `render` says it renders."""
    return max(size) <= 8192 and size[0] * size[1] * 16 <= 128 << 20


def _range_clip(args, scene, time: float):
    """The clip of `render --loop START END` (the frames before END, as the window's L records
    its loop range) or `--seamless` (one seamless period of the scene from `time`, or the line
    that says why it has none); None without either."""
    from .output.export import ExportError
    from .scene.clip import Clip

    if args.loop is None and not args.seamless:
        return None
    given = [name for name, value in (("--frames", args.frames), ("--first", args.first or None)) if value]
    if args.loop is not None and args.time is not None:
        given.insert(0, "--time")
    if given:
        raise ExportError(f"{'--loop' if args.loop is not None else '--seamless'} sets the frames: give no {given[0]}")
    if args.loop is not None:
        start, end = args.loop
    else:
        from .window.timeline import seamless

        found = seamless(scene)
        if not found.period:
            raise ExportError(f"--seamless: {found.line}")
        start, end = time, time + found.period
    try:
        return Clip.over(start, end, args.fps)
    except ValueError as err:
        raise ExportError(f"--loop: {err}") from None


def cmd_render(args) -> int:
    from .output.export import as_clip, check_target
    from .output.formats import default_frames, named

    fmt = named(args.format) if args.format is not None else None
    if args.frames is not None:
        frames = args.frames
    else:
        frames = fmt.default_frames if fmt is not None else default_frames(args.output)
    scene = _scene(args)
    if args.accumulate is not None:
        scene = dataclasses.replace(scene, accumulate=args.accumulate)
    time = args.time if args.time is not None else (scene.time if scene.time is not None else 0.0)
    clip = _range_clip(args, scene, time) or as_clip(time=time, fps=args.fps, first=args.first, frames=frames)
    target = check_target(args.output, clip, args.size, fmt)
    _check_outputs({"-o": args.output}, args.scene)
    say = functools.partial(print, file=sys.stderr if _is_stdout(target.path) else sys.stdout)
    if args.quiet:  # -q: only errors (and a warning about the pixels)
        say = _silent
    on_dask = args.workers is not None or args.cluster is not None
    if args.cluster is None and not _fits_any_adapter(args.size):  # a cluster's adapters are its own
        from .render.renderer import check_fits, check_storage

        # refused before it says it is rendering, here or on this machine's workers
        check_fits(args.size, pixels=target.format.pixels)
        check_storage(scene, args.size, pixels=target.format.pixels, accumulating=scene.accumulate is not None)
    # said at once, before the GPU's libraries load (where every adapter can render the size): the
    # rest takes a second or more
    on = f" on Dask ({args.cluster or f'{args.workers} local workers'})" if on_dask else ""
    frames_said = counted(clip.frames, "frame")
    say(f"rendering {scene.name} at {args.size[0]}x{args.size[1]}{on}: {frames_said} to {args.output}", flush=True)
    from .output.render_files import render_files
    from .render.plan import idle_knobs

    for line in idle_knobs(scene, args.size):  # a knob the user set that this size leaves idle
        say(f"note: {line}")

    start = clock.perf_counter()
    done = render_files(
        scene, args.size, target, clip, gop=args.gop, crf=args.crf, workers=args.workers, address=args.cluster,
        chunk=args.chunk, shared_dir=args.shared_dir, progress=False if args.quiet else None,
        stats=_counts_stats(args, scene),
    )  # fmt: skip
    elapsed = clock.perf_counter() - start
    files, steps = done.files, done.steps
    where = files[0] if len(files) == 1 else f"{files[0]} .. {files[-1].name}"
    span = f" ({clip.span()})" if clip.first else ""
    say(
        f"wrote {where}: {counted(clip.frames, 'frame')}{span} of {scene.name} at {args.size[0]}x{args.size[1]} "
        f"in {elapsed:.1f} s ({clip.frames / elapsed:.2f} fps)"
    )
    if args.stats:
        _say_stats(say, scene, steps, done.how)
    if steps is not None and steps.non_finite:
        print(f"warning: {steps.non_finite} pixels of the last frame were NaN or infinite", file=sys.stderr)
    if target.format.note is not None and (note := target.format.note(clip)):
        say(f"note: {note}")
    return 0


def _counts_stats(args, scene) -> bool:
    """Whether render counts the march statistics: where it prints them (--stats), or where a
    field file's shading may come out NaN, which its warning names; elsewhere they are compiled out."""
    from .scene import fields

    return args.stats or scene.geometry["kind"] == fields.FILE


def _silent(*_args, **_kwargs) -> None:
    """render -q's lines: none."""


def _say_stats(say, scene, steps, how: str) -> None:
    """render --stats (-v): the march statistics of the last frame, and how it was rendered."""
    from .render.renderer import describe_evals

    if steps is None:
        say(f"march statistics: none, for pictures of {scene.accumulate} accumulated frames")
    else:
        say(f"march steps per ray (last frame): mean {steps.mean:.1f}, max {steps.max}")
        say(f"map evaluations per traced pixel (last frame): {describe_evals(steps.evals_per_pixel())}")
    say(how)


def cmd_join(args) -> int:
    from .output.join import join_chunks

    out, clip = join_chunks(args.chunks, args.output)
    print(
        f"wrote {out}: {counted(len(args.chunks), 'chunk')}, {clip.span()} ({counted(clip.frames, 'frame')}), "
        "packets copied without re-encoding"
    )
    return 0


def cmd_info(args) -> int:
    import json

    if args.credits:
        from .credits import text

        print(text())
        return 0
    from .render import gpu

    info = gpu.describe()
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"adapter   {info['name']}")
    print(f"backend   {info['backend']}")
    print(f"type      {info['type']}{' (software)' if info['software'] else ''}")
    if info["description"]:
        print(f"driver    {info['description']}")
    for name, present in info["features"].items():
        print(f"feature   {name}: {'yes' if present else 'no'}")
    print(f"period    {info['timestamp_period_ns']:g} ns per resolved timestamp tick")
    for name, value in info["limits"].items():
        print(f"limit     {name}: {value}")
    return 0


def cmd_scenes(args) -> int:
    from .scene.quality import PRESETS, describe

    if args.qualities:
        width = max(map(len, PRESETS))
        for name in PRESETS:
            print(f"{name:<{width}}  {describe(name)}")
        return 0
    for line in _scene_rows():
        print(line)
    return 0


def _scene_rows() -> list[str]:
    """The built-in scenes in the seed's figure order, each after the window's number key for it
    (1-9, as keys.py maps them; "-" past 9), its description, then its view and effects."""
    from .scene.model import in_figure_order, load

    rows = []
    for key, (_figure, name) in enumerate(in_figure_order(), 1):
        s = load(name)
        effects = ", ".join(s.march_effects + s.post_effects) or "-"
        rows.append((str(key) if key <= 9 else "-", name, s.view["mode"], effects, s.description))
    width = max(len(r[1]) for r in rows)
    lines = [f"key  {'scene':<{width}}  (the window's number keys, in the seed's figure order)"]
    for key, name, mode, effects, description in rows:
        lines += [
            f"{key:<3}  {name:<{width}}  {description}",
            f"{'':<3}  {'':<{width}}  view: {mode}; effects: {effects}",
        ]
    return lines


def _write_outputs(outputs) -> None:
    """Write each (path or None, write(path), line to print) in turn; an interrupt between them
    says which were written."""
    written = []
    try:
        for path, write, line in outputs:
            if path is not None:
                signals.check()
                write(path)
                written.append(path)
                print(line)
    except signals.Interrupted as err:
        err.outcome = f"kept {', '.join(written)}" if written else "nothing written"
        raise


def _check_outputs(outputs: dict, scene) -> None:
    """Each output (by its option) writable, and none of them another or the scene's file
    (atomic.check_distinct), before any work."""
    from .output.atomic import check_distinct, check_writable
    from .scene.model import is_path

    for path in outputs.values():
        if path is not None:
            check_writable(path)
    check_distinct(outputs, {"the scene file": scene if is_path(scene) else None})


def cmd_profile(args) -> int:
    from .measure.profile import format_table, run_profile, write_json, write_trace

    _check_outputs({"--json": args.json, "--trace": args.trace}, args.scene)
    prof = run_profile(
        _scene(args),
        args.size,
        frames=args.frames,
        warmup=args.warmup,
        timestamps=not args.wall_clock,
        progress=None if not args.quiet else False,
    )
    print(format_table(prof))
    _write_outputs(
        [
            (args.json, lambda path: write_json(prof, path), f"wrote {args.json}"),
            (
                args.trace,
                lambda path: write_trace(prof, path),
                f"wrote {args.trace} (open it in Perfetto or chrome://tracing)",
            ),
        ]
    )
    return 0


def cmd_accuracy(args) -> int:
    from .errors import ExportError
    from .measure.accuracy import SWEEPS, parse_sweep, run_accuracy
    from .measure.accuracy_report import format_table, plot, write_json
    from .measure.rounds import Settings

    _check_outputs({"--json": args.json, "--plot": args.plot}, args.scene)
    if args.plot is not None and not args.plot.lower().endswith(".png"):
        raise ExportError(f"the plot is a PNG: {args.plot!r} must end in .png")
    sweeps = dict(parse_sweep(k) for k in args.knob) if args.knob else SWEEPS
    scene = _scene(args)
    settings = Settings(width=args.width, max_rounds=args.rounds, max_seconds=args.seconds)
    report = run_accuracy(
        scene, args.size, args.time, base=args.quality or scene.quality["preset"], sweeps=sweeps, settings=settings,
        frames=args.frames, clip=args.clip, fps=args.fps, progress=None if not args.quiet else False,
    )  # fmt: skip
    print(format_table(report))
    _write_outputs(
        [
            (args.json, lambda path: write_json(report, path), f"wrote {args.json}"),
            (args.plot, lambda path: plot(report, path), f"wrote {args.plot}"),
        ]
    )
    return 0


def cmd_check(args) -> int:
    from .measure.field_check import format_table, run_check, write_json
    from .output.check_file import result_path
    from .scene.model import is_path

    json_path = args.json
    if json_path is None and is_path(args.scene):
        json_path = str(result_path(args.scene))
    _check_outputs({"--json" if args.json is not None else "the result file": json_path}, args.scene)
    check = run_check(_scene(args), tuple(args.time), flight=args.flight, progress=None if not args.quiet else False)
    print(format_table(check))
    _write_outputs([(json_path, lambda path: write_json(check, path), f"wrote {json_path}")])
    return 0 if check.passed else 1


def _report(line: str, error: bool | str = False) -> None:
    """How `run` prints what the window reports: a line after the program's name; errors on
    stderr, after "error: " or the window's own word for them ("reload failed: ")."""
    label = f"{'error' if error is True else error}: " if error else ""
    print(f"wgpu-lattice: {label}{line}", file=sys.stderr if error else sys.stdout, flush=True)


def _window_hint(err) -> str:
    """A WindowError's line, with what the command line offers instead: `render` for files, or
    xvfb-run, where there is no display; the --backend flag where a toolkit is missing."""
    from .window.backend import MissingToolkit, NoDisplay

    if isinstance(err, NoDisplay):
        return f"{err}; use `render` for files, or run it under xvfb-run"
    if isinstance(err, MissingToolkit):
        return f"--backend {err.backend} needs {err.package}, which is not installed: pip install {err.package}"
    return str(err)


def _watch_signals(loop) -> None:
    """The event loop's run() puts a SIGINT handler of its own in place of ours (one that closes
    the window from inside the handler, wherever that lands: mid-frame it can crash wgpu-native,
    and the exit status is 0). Ours again once the loop runs, and a task of the loop looks for a
    noted signal every WATCH_S, between frames, where closing the window is safe."""

    def watch(first: bool = False) -> None:
        if first:
            signals.install()
        if signals.pending():
            loop.stop()
        else:
            loop.call_later(WATCH_S, watch)

    loop.call_soon(watch, True)


def cmd_run(args) -> int:
    from .window.backend import WindowError
    from .window.window import run

    try:
        title = run(
            _scene_source(args), args.size, quality=args.quality, max_fps=args.max_fps, frames=args.frames,
            watch=args.watch, record_fps=args.record_fps, shot_size=args.shot_size, backend=args.backend,
            on_loop=_watch_signals, report=_report, overlay=args.overlay,
        )  # fmt: skip
    except WindowError as err:
        raise WindowError(_window_hint(err)) from None
    signals.install()  # the loop's exit leaves its own handler on SIGTERM
    try:
        signals.check()
    except signals.Interrupted as err:
        err.outcome = "closed the window"
        raise
    if title:
        print(title)
    return 0


def shown_default(value) -> str:
    """An option's default as the command line writes it: 640x360, 30, 2 30, lattice.mp4."""
    if isinstance(value, tuple) and len(value) == 2 and all(isinstance(v, int) for v in value):
        return f"{value[0]}x{value[1]}"
    if isinstance(value, (list, tuple)):
        return " ".join(map(shown_default, value))
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Every option's help ends with its default, "(default 30)", unless it says it already or has
    none (None, or a flag: on or off is what its name says), wrapped between words only;
    descriptions and epilogs keep their own line breaks."""

    def _get_help_string(self, action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "default" in text
            or default is None
            or isinstance(default, bool)
            or default is argparse.SUPPRESS
            or not action.option_strings
        ):
            return text
        return f"{text} (default {shown_default(default).replace('%', '%%')})"

    def _split_lines(self, text: str, width: int) -> list[str]:
        """argparse's wrapping, less its breaks at hyphens: lattice-ggx and --shot-size stay whole."""
        import textwrap

        return textwrap.wrap(self._whitespace_matcher.sub(" ", text).strip(), width, break_on_hyphens=False)


def _scene_args(q, size: tuple[int, int] = DEFAULT_SIZE) -> None:
    """The options every command that renders a scene takes."""
    q.add_argument("--scene", default="lattice", help=_scene_help())
    q.add_argument(
        "--size", type=parse_size, default=size, metavar="WxH", help="the image's width and height in pixels"
    )
    _quality_arg(q)
    _set_arg(q)


def _scene_help() -> str:
    from .scene.model import builtin_names

    return f"a built-in scene ({', '.join(builtin_names())}) or the path of a .toml file"


def _set_arg(q) -> None:
    q.add_argument(
        "--set", type=setting, action="append", metavar="SECTION.KEY=VALUE",
        help="a scene file's value, over the scene's own and checked as the file's are (repeat for more): "
        "geometry.twist=0.5, effects.bloom=false, view.mode=normals (docs/scenes.md lists the keys)",
    )  # fmt: skip


def _quality_arg(q) -> None:
    from .scene.quality import PRESETS

    q.add_argument(
        "--quality", type=preset, metavar="|".join(PRESETS), help="the quality preset (default: the scene's own)"
    )


def _add_render(sub) -> None:
    """`render`: frames to the output formats' files (output/formats.py), here or on Dask."""
    from .output import formats

    r = sub.add_parser("render", help=f"render frames to {formats.names()}")
    _scene_args(r)
    r.add_argument(
        "--time", type=scene_time,
        help="scene time of the first frame, seconds (default: the scene file's time where it holds a view, else 0)",
    )  # fmt: skip
    r.add_argument("--frames", type=at_least(1), help="number of frames (default 1 for an image, 90 for a video)")
    r.add_argument("--first", type=at_least(0), default=0, help="first frame number: render frames FIRST..FIRST+N-1")
    r.add_argument("--fps", type=fps, default=30.0, help="frames per second; frame k is at TIME + k/FPS")
    r.add_argument(
        "--loop", type=scene_time, nargs=2, metavar=("START", "END"),
        help="the frames of the range START .. END, END not one (the window's loop range, as L records it)",
    )  # fmt: skip
    r.add_argument(
        "--seamless", action="store_true",
        help="one period of the scene's seamless loop from TIME (or says why it has none), END not one",
    )  # fmt: skip
    r.add_argument("--gop", type=gop, default=GOP, help=f"MP4 frames per closed GOP (default {GOP})")
    r.add_argument(
        "--crf", type=crf, default=CRF, metavar="N",
        help=f"MP4 quality: x264's constant rate factor, {CRF_RANGE[0]} (closest to the frames, largest) to "
        f"{CRF_RANGE[1]} (smallest) (default {CRF}); chunks join only at one CRF",
    )  # fmt: skip
    r.add_argument(
        "--accumulate", type=accumulate_count, metavar="N",
        help="average N jittered frames into each picture, every pixel traced: a still that converges, as a "
        "paused window shows (default: the scene file's accumulate where it holds one, else one plain frame)",
    )  # fmt: skip
    r.add_argument(
        "-o", "--output", default="lattice.mp4",
        help=f"{formats.examples().replace('%', '%%')} (docs/render.md: what each holds)",
    )  # fmt: skip
    r.add_argument(
        "--format", choices=[f.suffix[1:] for f in formats.FORMATS],
        help="the output's format, for a name that ends in none: a device or a FIFO (/dev/stdout: the lines "
        "render prints then go to stderr)",
    )  # fmt: skip
    talk = r.add_mutually_exclusive_group()
    talk.add_argument("-q", "--quiet", action="store_true", help="print only errors: no progress bar, no lines")
    talk.add_argument(
        "-v", "--stats", action="store_true",
        help="also print the last frame's march statistics (steps per ray, map evaluations) and the passes run",
    )  # fmt: skip
    where = r.add_mutually_exclusive_group()
    where.add_argument("--workers", type=workers, metavar="N", help="render on a local Dask cluster of N processes")
    where.add_argument(
        "--cluster", type=scheduler_address, metavar="tcp://HOST:PORT", help="render on the Dask scheduler there"
    )
    r.add_argument(
        "--chunk", type=at_least(1), metavar="FRAMES",
        help="frames per Dask task, for an MP4 whole GOPs (default: about 4 tasks a worker)",
    )  # fmt: skip
    r.add_argument("--shared-dir", metavar="PATH", help="a folder every worker writes chunks to (else bytes travel)")
    r.set_defaults(func=cmd_render)


def _add_join(sub) -> None:
    """`join`: MP4 chunks into one file."""
    j = sub.add_parser("join", help="join MP4 chunks of consecutive frame ranges without re-encoding")
    j.add_argument("chunks", nargs="+", metavar="CHUNK.mp4", help="MP4s written by render (any order)")
    j.add_argument("-o", "--output", required=True, metavar="OUT.mp4", help="the joined MP4 to write (required)")
    j.set_defaults(func=cmd_join)


def _add_info(sub) -> None:
    """`info`: the adapter, or the credits."""
    i = sub.add_parser("info", help="the adapter, its features and limits")
    i.add_argument("--json", action="store_true", help="print the same as JSON, for scripts")
    i.add_argument("--credits", action="store_true", help="the works this project draws on, and its licence")
    i.set_defaults(func=cmd_info)


def _add_profile(sub) -> None:
    """`profile`: per-pass times."""
    pr = sub.add_parser(
        "profile",
        help="per-pass times (GPU timestamps where the wall clock confirms them), shares, set-up and compile time",
    )
    _scene_args(pr)
    pr.add_argument("--frames", type=at_least(1), default=120, help="frames measured (default 120)")
    pr.add_argument("--warmup", type=at_least(0), default=10, help="frames rendered first and not counted")
    pr.add_argument("--json", metavar="FILE", help="write the figures as JSON")
    pr.add_argument(
        "--trace",
        metavar="FILE",
        help="write a Chrome trace-event file (Perfetto): a slice per frame, the CPU's work, the set-up, "
        "and the GPU's pass spans, each marked trusted or not",
    )
    pr.add_argument("--wall-clock", action="store_true", help="time whole frames only, no timestamp queries")
    pr.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    pr.set_defaults(func=cmd_profile)


def _add_run(sub) -> None:
    """`run`: the window."""
    from .window.backend import PACING_HELP

    w = sub.add_parser(
        "run", help="the lattice in a window, with an on-screen overlay",
        epilog=f"{PACING_HELP}\n\nIn the window, H lists the keys; O hides the overlay.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    _scene_args(w, WINDOW_SIZE)
    for action in w._actions:
        if "--quality" in action.option_strings:  # in the window a preset pins the quality
            action.help = (
                "pin this quality preset, [ ] then step the presets and G adapts again (default: none: the "
                "window picks the render scale and the anti-aliasing that hold its frame budget, from its frame times)"
            )
    w.add_argument(
        "--max-fps", type=max_fps, metavar="N",
        help="at most N frames a second, vsync on (default: the display's refresh rate; 0: uncapped, "
        "vsync off, tears: for benchmarks only; see pacing below)",
    )  # fmt: skip
    w.add_argument("--frames", type=at_least(1), help="close after this many frames")
    w.add_argument(
        "--watch", action="store_true", help="reload the WGSL files and the scene file when one is saved"
    )  # fmt: skip
    w.add_argument("--record-fps", type=fps, default=30.0, help="frame rate of the MP4 that L records (default 30)")
    w.add_argument(
        "--shot-size", type=parse_size, metavar="WxH",
        help="the size S saves the view at, rendered anew at that size in turns with the window's frames "
        "(default: the window's size)",
    )  # fmt: skip
    w.add_argument("--backend", choices=("glfw", "qt"), default="glfw", help="rendercanvas backend (qt: PySide6)")
    w.add_argument(
        "--no-overlay", dest="overlay", action="store_false", help="start with no on-screen overlay and no ImGui"
    )  # fmt: skip
    w.set_defaults(func=cmd_run)


def _rounds_args(a) -> None:
    """accuracy's rounds: when they stop (measure/rounds.py)."""
    from .measure.rounds import MAX_ROUNDS, MAX_SECONDS, WIDTH

    for flag, kind, default, metavar, text in (
        ("--width", positive, WIDTH, "SHARE",
         "time the rows in rounds until each row's interval is at most this share of its median wide"),
        ("--rounds", at_least(2), MAX_ROUNDS, "N", "but at most N rounds"),
        ("--seconds", positive, MAX_SECONDS, "S", "and no new round after S seconds of timing"),
    ):  # fmt: skip
        a.add_argument(flag, type=kind, default=default, metavar=metavar, help=f"{text} (default {default:g})")


def _add_accuracy(sub) -> None:
    """`accuracy`: image error against the reference, next to time."""
    a = sub.add_parser("accuracy", help="image error against a converged reference, next to time, per quality")
    _scene_args(a)
    a.add_argument(
        "--time", type=scene_time, nargs="+", default=[2.0, 30.0], help="scene times compared (default 2 30)"
    )
    a.add_argument("--knob", action="append", metavar="NAME[=V,V...]", help=_knob_help())
    _rounds_args(a)
    a.add_argument(
        "--frames", type=at_least(1), default=1,
        help="frames each row renders at each time in a round, the least counted (default 1)",
    )  # fmt: skip
    a.add_argument(
        "--clip", type=at_least(2), metavar="N",
        help="also render N consecutive frames from each time: per-frame FLIP and the motion-compensated flicker",
    )  # fmt: skip
    a.add_argument("--fps", type=fps, default=30.0, help="the clip's frame rate (default 30)")
    a.add_argument("--json", metavar="FILE", help="write the rows as JSON")
    a.add_argument("--plot", metavar="FILE.png", help="draw error (and flicker, with --clip) against time")
    a.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    a.set_defaults(func=cmd_accuracy)


def _knob_help() -> str:
    from .scene.quality import KNOBS

    return (
        "sweep only this knob (repeat for more), optionally through these values (default: every knob, each "
        f"through its own values); the knobs: {', '.join(KNOBS)} (docs/accuracy.md)"
    )


def _add_check(sub) -> None:
    """`check`: the field's numerics (measure/field_check.py)."""
    c = sub.add_parser(
        "check",
        help="check a scene's field: its Lipschitz bound measured against the declared one, overshoot, "
        "float32 precision along the flight, NaN and infinite values, rays out of steps",
        epilog="Exits 1 when the field fails, with the fix. A scene file's result is also written beside it "
        "(NAME.check.json), where the window's overlay shows it.",
    )
    c.add_argument("scene", nargs="?", default="lattice", help=_scene_help())
    _quality_arg(c)
    c.add_argument("--time", type=scene_time, nargs="+", default=[0.0, 5.0, 10.0, 20.0], help="scene times checked")
    c.add_argument(
        "--flight", type=positive, default=3600.0, metavar="SECONDS",
        help="the flight whose far end the precision is checked at",
    )  # fmt: skip
    c.add_argument(
        "--json", metavar="FILE", help="write the result as JSON (default: NAME.check.json beside a scene file)"
    )
    c.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    c.set_defaults(func=cmd_check)


def _add_scenes(sub) -> None:
    """`scenes`: the built-in scenes or the quality presets."""
    s = sub.add_parser("scenes", help="list the built-in scenes, after the window's number key for each")
    s.add_argument("--qualities", action="store_true", help="list the quality presets and their settings instead")
    s.set_defaults(func=cmd_scenes)


def _near(given: str, options) -> str | None:
    """The option or choice nearest a mistyped one, where one is near enough to be meant."""
    import difflib

    near = difflib.get_close_matches(given, list(options), n=1, cutoff=0.6)
    return near[0] if near else None


class Parser(argparse.ArgumentParser):
    """argparse's parser, with a did-you-mean for a mistyped option (`render --sise` -> --size),
    command (`rendr`) or choice (`--format pgn`), said by the command's own usage."""

    def parse_args(self, args=None, namespace=None):
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            command = self._command_parser(parsed)
            guesses = [_near(arg.partition("=")[0], command._long_options()) for arg in extras if arg.startswith("--")]
            meant = ", ".join(g for g in dict.fromkeys(guesses) if g)
            command.error(
                f"unrecognized arguments: {' '.join(extras)}" + (f" (did you mean {meant}?)" if meant else "")
            )
        return parsed

    def _command_parser(self, parsed) -> argparse.ArgumentParser:
        """The subcommand's parser that `parsed` ran (this one where there is none)."""
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                return action.choices.get(getattr(parsed, action.dest, None), self)
        return self

    def _long_options(self) -> list[str]:
        return [o for action in self._actions for o in action.option_strings if o.startswith("--")]

    def _check_value(self, action, value):
        if action.choices is not None and value not in action.choices:
            near = _near(str(value), map(str, action.choices))
            meant = f"did you mean {near!r}? " if near else ""
            choices = ", ".join(map(repr, action.choices))
            raise argparse.ArgumentError(action, f"invalid choice: {value!r} ({meant}choose from {choices})")
        super()._check_value(action, value)


def build_parser() -> argparse.ArgumentParser:
    from ._version import __version__

    p = Parser(
        prog="wgpu-lattice",
        description="An infinite lattice of wireframe cube frames, sphere traced on the GPU through wgpu: "
        "in a window (run), to PNG, MP4 or GIF (render), profiled (profile) and measured (accuracy).",
        epilog="Start with `wgpu-lattice run` (a window; H for its keys) or `wgpu-lattice render -o lattice.mp4`; "
        "`wgpu-lattice COMMAND --help` for a command's options.",
    )
    p.add_argument("--version", action="version", version=f"wgpu-lattice {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for add in (_add_render, _add_join, _add_info, _add_profile, _add_run, _add_accuracy, _add_check, _add_scenes):
        add(sub)
    for name in GPU_COMMANDS:
        _adapter_arg(sub.choices[name])
    for parser in (p, *sub.choices.values()):  # every option's default in its help (HelpFormatter)
        parser.formatter_class = HelpFormatter
        # A value such as -1e12, -inf or -5x5 is a value, not an option: argparse's own pattern
        # (an attribute of every parser, the same in Python 3.11 to 3.13) takes only -5 and -0.5
        # for numbers and says "expected one argument" of the rest.
        parser._negative_number_matcher = NEGATIVE_VALUE
    return p


GPU_COMMANDS = ("render", "info", "profile", "run", "accuracy", "check")  # those that make a GPU device


def _adapter_arg(q) -> None:
    q.add_argument(
        "--adapter", metavar="TEXT",
        help="use the first adapter whose description holds TEXT (any case; `wgpu-lattice info` shows it), "
        "as WGPU_LATTICE_ADAPTER=TEXT does (default: a discrete GPU, then an integrated one, then the CPU)",
    )  # fmt: skip


def _choose_adapter(args) -> None:
    """--adapter TEXT: WGPU_LATTICE_ADAPTER for this process and the workers it starts, its error
    naming the option (render/gpu.py). Set before any device is made: the process keeps its one."""
    if getattr(args, "adapter", None) is None:
        return
    from .render import gpu

    os.environ[gpu.ADAPTER_ENV] = args.adapter
    gpu.ASKED_BY["name"] = "--adapter"


def _gpu_error(err: Exception) -> bool:
    wgpu = sys.modules.get("wgpu")  # only loaded by the commands that use the GPU
    return wgpu is not None and isinstance(err, wgpu.GPUError)


def _one_line(text: str) -> str:
    """A message as one line: a line break in it (a file name may hold one) written \\n, as repr
    writes it."""
    return re.sub(r"[\r\n]", lambda m: repr(m[0])[1:-1], text)


def _file_values(argv: list[str]) -> list[str]:
    """argv with a file name that starts with "-" joined to its option (`-o -take.png` written
    `-o=-take.png`), as getopt takes the word after -o whatever it is; argparse would take it for
    an option and say only "expected one argument". A short option (-q) or a long one (--frames)
    is left as it is: such a name is written ./-q or --output=--frames."""
    out = []
    for arg in argv:
        if out and out[-1] in FILE_OPTIONS and re.fullmatch(r"-[^-].+", arg, re.DOTALL):
            out[-1] = f"{out[-1]}={arg}"
        else:
            out.append(arg)
    return out


def _command(argv, program: bool) -> int:
    """main(), within its guards: the command's exit status, its errors said in one line."""
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        if not argv:  # a bare wgpu-lattice: what it does, not an error
            build_parser().print_help()
            return 0
        args = build_parser().parse_args(_file_values(argv))
        _choose_adapter(args)
        signals.check()  # a signal during the imports
        return args.func(args)
    except signals.Interrupted as err:
        if program:
            signals.ending()
        said = _one_line(err.outcome or "nothing written")
        print(f"wgpu-lattice: interrupted by {err.name}: {said}", file=sys.stderr)
        return err.exit_status
    except LatticeError as err:
        first, *excerpt = err.lines()  # an error at a place in a file: its source line and caret
        print(f"wgpu-lattice: error: {_one_line(first)}", *map(_one_line, excerpt), sep="\n", file=sys.stderr)
        return 2
    except Exception as err:
        if not _gpu_error(err):
            raise
        from .render.gpu import error_text

        print(f"wgpu-lattice: GPU error: {error_text(err)}", file=sys.stderr)
        return 2


def _stream_status(status: int) -> int:
    """The exit status, and the one line, for a standard output that could not be written (a
    reader gone: `render | head -c 10`; a full device: `> /dev/full`): the command ran to its end
    (streams.py), and only its report was lost."""
    failed = streams.failure()
    if failed is None or failed[0] != streams.STDOUT:
        return status  # nothing failed, or only stderr, where nothing more can be said
    err = failed[1]
    with contextlib.suppress(OSError):
        print(
            f"wgpu-lattice: error: cannot write to standard output ({err.strerror or err}): the rest of the "
            "report is lost",
            file=sys.stderr,
            flush=True,
        )
    return status or streams.exit_status(err)


def main(argv=None) -> int:
    program = argv is None  # the process itself, which ends when main() returns
    with signals.handled():
        try:
            with streams.guarded():
                status = _command(argv, program)
        except SystemExit as exit_:  # argparse's --help, --version and usage errors
            code = exit_.code if isinstance(exit_.code, int) else 2 if exit_.code else 0
            if streams.failure() is None:
                raise
            status = code
        return _stream_status(status)


if __name__ == "__main__":
    sys.exit(main())
