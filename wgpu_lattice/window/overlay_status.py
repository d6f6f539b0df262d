"""What the overlay's status panel says, as text: the scene and the quality with the render scale
actually traced (every pixel while a paused picture accumulates, whatever the governor's rung),
the fps, the GPU pass times, the time, the pause and the samples in the picture (the count S
writes), a recording's frames and seconds, a field check's result; and the one line it shrinks to
in a compact window (overlay_layout.compact).

Pure text from the window's parts, no ImGui: overlay.py lays it out.
"""

from __future__ import annotations

from pathlib import Path

from ..output import check_file
from ..plural import counted
from ..scene import model as scene_mod
from .states import State


def pass_times(title) -> str:
    """The GPU pass times to show from the window's title (title.Title): the recent frames'
    medians where this pipeline's timestamps passed the wall-clock check, else why not."""
    if title.timing is None:
        return "GPU times: checking..."
    source = title.timing[1]
    if source == "wall-clock":
        return "GPU times: no timestamp queries on this adapter"
    if source != "timestamp-query":
        return "GPU times untrusted on this adapter"
    medians = title.times.medians()
    return "GPU " + "  ".join(f"{name} {ms:.2f} ms" for name, ms in medians.items() if name != "frame")


def held(window) -> bool:
    """Whether the picture is a paused window's accumulation (every pixel traced, jittered)."""
    return window.states.settled() in (State.ACCUMULATING, State.CONVERGED) and window.loop.accumulates


def traced_scale(window) -> float:
    """The render scale the picture on screen is traced at: 1 while it accumulates, else the
    march pass's rows over the window's (the scene's scale, or the governor's, past min_height)."""
    if held(window):
        return 1.0
    renderer = window.renderer
    return round(renderer.march_size[1] / renderer.size[1], 2)


def quality_text(window) -> str:
    """e.g. 'medium, render scale 1, fill within 0.07', 'auto scale 0.55, 21/17 ms' or, paused,
    'medium, render scale 1 (paused: every pixel traced)', 'auto scale 0.55 playing; render scale
    1 (paused: every pixel traced)'."""
    scene = window.renderer.scene
    preset = scene.quality["preset"]
    governor = window.governor
    auto = governor is not None and hasattr(governor, "describe")
    if held(window):  # the governor's choice is for playing frames
        mode = f"{governor.describe()} playing; " if auto else f"{preset}, "
        return mode + "render scale 1 (paused: every pixel traced)"
    if auto:
        return governor.describe()
    text = f"{preset}, render scale {traced_scale(window):g}"
    march = window.renderer.march.constants  # the fill's, at this size (constants.fill)
    if march["FILL"]:
        text += f", fill within {march['FILL_CONTRAST']:g}"
        side = march["EDGE_SIDE"]
        if side > 1:
            text += f", edges as {side}x{side} grids"
    return text


def samples_text(window) -> str:
    """The samples in a paused picture, this frame's included (what S writes as `accumulate`):
    '37/64 samples', 'converged: 64 samples'; '' while playing or dragged."""
    states = window.states
    settled = states.settled()
    if settled is State.DRAGGED:
        return "dragged"
    if settled not in (State.ACCUMULATING, State.CONVERGED):
        return ""
    if states.samples >= states.cap:
        return f"converged: {counted(states.samples, 'sample')}"
    return f"{states.samples}/{states.cap} samples"


def recording_text(window) -> str:
    """'REC 42 frames, 1.4 s' (the video's own length, the frame being drawn in it) while L
    records; '' otherwise."""
    recording = window.captures.recording
    if recording is None:
        return ""
    frames = recording.frames + window.states.capture  # this frame is read back after the overlay
    return f"REC {counted(frames, 'frame')}, {frames / recording.fps:.1f} s"


def fps_text(window) -> str:
    """The frame rate while playing: the title's last frames', or, where a new pipeline (the
    governor's move) has none yet, the frame-time graph's last second's."""
    if window.playback.paused:
        return "fps: - (paused)"
    frame = window.title.times.medians().get("frame")
    if not frame and window.overlay is not None:
        frame = window.overlay.graph.median_ms(1.0)
    return f"{1000.0 / frame:.1f} fps, {frame:.1f} ms a frame" if frame else "fps: -"


def status_lines(window) -> list[str]:
    """The status panel's lines (the state of a LatticeWindow)."""
    scene, play = window.renderer.scene, window.playback
    when = f"T = {play.time:.3f} s, paused" if play.paused else f"T = {play.time:.1f} s"
    samples = samples_text(window)
    when += (f", {samples}" if samples else "") + (f", flight speed {play.speed:g}x" if play.speed != 1.0 else "")
    lines = [f"{scene.name} | {quality_text(window)}", fps_text(window), pass_times(window.title), when]
    if play.free is not None:  # the free camera (C): where it is, and how to leave it
        lines.append(play.free.describe())
    rec = recording_text(window)
    check = check_line(window.scenes.source, scene)
    return lines + [text for text in (rec, check) if text]


def compact_parts(window) -> list[str]:
    """The compact window's one line, in parts, the most wanted first (overlay.py keeps those
    that fit): scene, a recording, the free camera, the pause and samples, fps, time, quality."""
    play, title = window.playback, window.title
    frame = title.times.medians().get("frame")
    samples = samples_text(window)
    paused = "paused" + (f" {samples}" if samples else "") if play.paused else ""
    time = f"T {play.time:.3f} s" if play.paused else f"T {play.time:.1f} s"
    fps = f"{1000.0 / frame:.0f} fps" if frame and not play.paused else ""
    governor = window.governor
    if held(window):
        scale = "scale 1"
    elif governor is not None and hasattr(governor, "setting"):
        scale = f"auto {governor.setting.label()}"
    else:
        scale = f"scale {traced_scale(window):g}"
    free = "free camera" if play.free is not None else ""
    parts = [window.renderer.scene.name, recording_text(window), free, paused, fps, time, scale]
    return [part for part in parts if part]


def check_line(source, scene) -> str | None:
    """The last field check of the scene file `source` (check_file.summary), read again only
    when its result or its field file changes."""
    if isinstance(source, scene_mod.Scene) or not scene_mod.is_path(source):
        return None
    files = [check_file.result_path(source)]
    if scene.geometry["kind"] == "file":
        files.append(Path(scene.geometry["wgsl"]))
    try:
        stamp = tuple(f.stat().st_mtime_ns for f in files)
    except OSError:
        return None
    key = (str(source), stamp)
    if key not in _CHECKS:
        _CHECKS.clear()  # one scene's at a time
        _CHECKS[key] = check_file.summary(source, scene)
    return _CHECKS[key]


_CHECKS: dict = {}  # check_line's last answer, by scene file and the files' modification times


def work_lines(window) -> list[str]:
    """Work under way and questions: a shot saving (capture.py), a quality step to confirm
    (quality_keys.py)."""
    return window.captures.status() + window.scenes.keys.lines()
