"""`wgpu-lattice run`: the lattice in a native window (rendercanvas), drawn by the same Renderer.

LatticeWindow runs the frame loop and wires its parts: each frame the Renderer encodes its passes
and the blit (blit.py) draws its output into the window; the title (title.py) shows the state and
the pass times; the keys (keys.py, printed by H) drive the playback state (playback.py), captures
(capture.py) and, with `watch`, hot reload (reload.py). The backend and its canvas come from
backend.py. While paused the canvas draws only on request, so a paused window leaves the GPU idle,
once it has converged: a paused window's frames (not dragged) add jittered samples to an
accumulation (Renderer.render(accumulate=k)), up to ACCUMULATE_CAP frames, and any change of time,
view, scene, quality or size starts it again. Without `quality` the governor (governor.py) picks
the render scale and anti-aliasing that hold the frame budget from the frame times while playing.
"""

from __future__ import annotations

import sys
import time as clock

from .. import signals
from ..render import gpu
from ..render.limits import check_loops
from ..render.renderer import Renderer, SizeError, check_fits
from ..scene.model import load
from . import backend as backends
from .backend import FALLBACK_HZ, choose_backend, close_gone, open_canvas, pacing, window_gone
from .blit import Blit
from .capture import RECORD_FPS, Captures
from .governor import Governor
from .keys import KEYS
from .playback import Playback
from .reload import RELOAD_ERRORS, Watcher, failure, scene_file
from .title import Title

ACCUMULATE_CAP = 64  # a paused window's frames accumulated, then idle (FLIP is flat past 16)


def print_report(line: str, error: bool = False) -> None:
    """The window's report by default: a line on stdout, or on stderr after "error: "."""
    print(f"error: {line}" if error else line, file=sys.stderr if error else sys.stdout, flush=True)


class LatticeWindow:
    """A canvas driven by one Renderer: keys, mouse, title, captures and hot reload.

    `scene` is a built-in name, a .toml path or a Scene; `quality` a preset over the scene's own.
    `canvas` is a rendercanvas canvas, or one of `backend` (a module from choose_backend) is made.
    `max_fps` paces it (backend.pacing): None at the display's refresh rate with vsync, N at most
    N fps with vsync, 0 as fast as it can without vsync (tearing); `frames` closes the window
    after that many; `watch` reloads the WGSL and the scene file when saved; `record_fps` is the
    frame rate L records at.
    `report(line, error=False)` is given what the window has to say: captures written, a reload,
    the keys (H), errors it survives.
    """

    def __init__(
        self,
        scene,
        size=(960, 540),
        *,
        canvas=None,
        backend=None,
        quality: str | None = None,
        max_fps: float | None = None,
        frames: int | None = None,
        watch: bool = False,
        record_fps: float = RECORD_FPS,
        report=print_report,
    ):
        self.source, self.quality, self.report = scene, quality, report
        self.governor = None if quality else Governor(budget_fps(max_fps, backend), report=self.report)
        self.accumulated, self.accumulating = 0, None  # frames in the accumulation, and of what
        first = self.load_scene()
        self.mode = pacing(max_fps)["update_mode"]  # while playing
        self.canvas = canvas if canvas is not None else open_canvas(backend, size, max_fps)
        self.device = gpu.device()
        self.context = self.canvas.get_wgpu_context()
        self.format = self.context.get_preferred_format(gpu.adapter())
        self.context.configure(device=self.device, format=self.format)
        self.renderer, self.blit = self.build(first, self.canvas.get_physical_size())
        self.playback = Playback()
        self.captures = Captures(self.playback, record_fps, report)
        self.title = Title(self.canvas, self.playback, self.captures)
        self.frames_left = frames
        self.last_draw = None  # when the previous frame was drawn, while playing
        self.previous = None  # this window's previous frame (the check renders frames too)
        self.error = None  # why the last reload failed; the last good pipeline keeps running
        self.drag = None  # where the pointer was, while the left button is down
        self.fatal = None  # why the window closed itself: a size the adapter cannot render
        self.gpu_ms = None  # the last timed frame's GPU time, where the timestamps are trusted
        self.watcher = Watcher(scene_file(scene), self.canvas.request_draw) if watch else None
        self.canvas.add_event_handler(self.on_key, "key_down")
        self.canvas.add_event_handler(self.on_pointer, "pointer_down", "pointer_move", "pointer_up")
        self.canvas.request_draw(self.draw)

    # --- the pipelines ------------------------------------------------------------------

    def load_scene(self, source=None, quality=None):
        scene = load(self.source if source is None else source)
        quality = quality or self.quality
        scene = scene.with_quality(quality) if quality else scene
        if self.governor is not None:  # adapting: the governor's rung over the scene's quality
            scene = scene.with_knobs(**self.governor.knobs())
        return scene

    def build(self, scene, size) -> tuple[Renderer, Blit]:
        """A Renderer and the blit for `scene`; raises (and changes nothing) where the WGSL or
        the scene is broken."""
        size = tuple(max(1, int(v)) for v in size)
        return Renderer(scene, size, timestamps=True, extra_passes=("blit",)), Blit(self.device, self.format)

    def rebuild(self, source=None, quality=None) -> bool:
        """Switch to another scene or quality, or reload: new pipelines, or the old ones kept and
        the error shown. Time, pause and view carry on either way."""
        source = self.source if source is None else source
        if quality:  # a preset chosen (Q) pins the quality: no more adapting
            self.governor = None
        try:
            self.renderer, self.blit = self.build(self.load_scene(source, quality), self.renderer.size)
        except RELOAD_ERRORS as err:
            self.error = failure(err, scene_file(source))
            self.report(f"{self.error} (the last good pipeline keeps running)", error=True)
            self.changed()
            return False
        self.source, self.quality, self.error = source, quality or self.quality, None
        self.title.restart()
        self.previous = self.last_draw = None
        if self.watcher is not None:
            self.watcher.scene = scene_file(source)
        self.changed()
        return True

    def reload(self) -> None:
        """Rebuild where a watched file has changed since the last frame."""
        changed = self.watcher.take() if self.watcher is not None else None
        if changed and self.rebuild():
            self.report(f"reloaded after {', '.join(sorted(p.name for p in changed))} changed")

    # --- input --------------------------------------------------------------------------

    def on_key(self, event) -> None:
        if KEYS.dispatch(self, event):
            self.changed()

    def on_pointer(self, event) -> None:
        kind, x, y = event["event_type"], event.get("x", 0.0), event.get("y", 0.0)
        if kind == "pointer_down" and event.get("button") == 1:
            self.drag = (x, y)
        elif kind == "pointer_up":
            self.drag = None
        elif kind == "pointer_move" and self.drag is not None and 1 in event.get("buttons", ()):
            height = self.canvas.get_logical_size()[1]
            self.playback.look(x - self.drag[0], y - self.drag[1], height, self.renderer.scene.camera["fov"])
            self.drag = (x, y)
            self.changed()

    def toggle_pause(self) -> None:
        """Pause (the canvas then draws only on request) or play again."""
        paused = self.playback.toggle_pause()
        self.canvas.set_update_mode("ondemand" if paused else self.mode)
        self.last_draw = None

    def changed(self) -> None:
        """Something the picture or the title shows has changed: draw (a paused window draws
        only on request) and write the title with it."""
        self.title.refresh()
        self.canvas.request_draw()

    # --- drawing ------------------------------------------------------------------------

    def draw(self) -> None:
        if window_gone(self.canvas):  # destroyed by another X client: no surface to draw to
            close_gone(self.canvas)
            return
        self.reload()
        size = tuple(int(v) for v in self.canvas.get_physical_size())
        if min(size) < 1:
            return
        try:
            self.renderer.resize(size)
        except SizeError as err:  # made larger than the adapter renders: closed, with the reason
            self.fatal = SizeError(f"the window at {err}")
            self.canvas.close()
            return
        self.captures.fit(size)
        target = self.context.get_current_texture()
        now = clock.perf_counter()
        time, capture = self.playback.time, self.captures.wanted()
        accumulate = self.accumulation(time, size)
        try:
            n = self.renderer.render(
                time, pose=self.playback.pose(), image=capture, stats=False, after=lambda e: self.blit_to(e, target),
                accumulate=accumulate,
            )  # fmt: skip
        except signals.Interrupted:  # noted between a heavy frame's bands: the loop's watch closes the window
            return
        if capture:
            self.captures.take(self.renderer.read(n), time, self.renderer.scene)
        last = self.frames_left is not None and self.frames_left <= 1
        # the previous frame's times (this one is still in flight), or this one's where waiting for
        # it costs nothing: the last frame, one read back already, or a paused window's one frame
        self.note_times(n if last or capture or self.playback.paused else self.previous, now, time, last)
        self.previous = n
        self.title.notes = self.notes()
        self.title.update(now, size, self.renderer.scene, time, self.error, force=last)
        self.govern(now)
        self.last_draw = None if self.playback.paused else now
        if self.frames_left is not None:
            self.frames_left -= 1
            if self.frames_left <= 0:
                self.canvas.close()

    def accumulation(self, time: float, size) -> int | None:
        """This frame's count for Renderer.render(accumulate=): while paused and not dragged, the
        frames accumulated of this very picture (0 where time, view, pipeline or size changed),
        another draw requested until ACCUMULATE_CAP; else None."""
        if not self.playback.paused or self.drag is not None:
            self.accumulating = None
            return None
        what = (time, self.playback.pose(), self.renderer, size)
        if what != self.accumulating:
            self.accumulated, self.accumulating = 0, what
        k, self.accumulated = self.accumulated, self.accumulated + 1
        if self.accumulated < ACCUMULATE_CAP:
            self.canvas.request_draw()
        return k

    def govern(self, now: float) -> None:
        """While playing, the frame's time to the governor; a new Renderer where it moves."""
        if self.governor is None:
            return
        if self.playback.paused or self.captures.recording is not None:
            self.governor.restart()  # the intervals are not frame costs
            return
        if self.governor.frame(now, self.gpu_ms) and self.rebuild():
            self.report(f"quality: {self.governor.describe()}")

    def notes(self) -> list[str]:
        """What the title adds after the time: the governor's choice, the accumulated samples."""
        notes = [self.governor.describe()] if self.governor is not None else []
        if self.accumulating is not None:
            notes.append(f"{self.accumulated} samples")
        return notes

    def blit_to(self, encoder, target) -> None:
        self.blit.encode(encoder, self.renderer.output, target, self.renderer.timestamp_writes("blit"))

    def note_times(self, frame: int | None, now: float, time: float, last: bool) -> None:
        """Give the title the pass times of `frame` and the wall time since the last draw."""
        if frame is None:
            return
        try:
            times = self.renderer.timings(frame) or {}
        except RuntimeError:  # resized since: that frame's buffers are gone
            times = {}
        if not self.playback.paused and self.last_draw is not None:
            times["frame"] = (now - self.last_draw) * 1000.0
        trusted = self.title.timing is not None and self.title.timing[1] == "timestamp-query"
        self.gpu_ms = sum(ms for name, ms in times.items() if name != "frame") if trusted and times else None
        # the wall-clock check at once where few frames come (paused, or the last one)
        self.title.add(times, self.renderer, time, check_now=self.playback.paused or last)

    def finish(self) -> None:
        """After the window has closed: end a recording, stop watching."""
        self.captures.stop()
        if self.watcher is not None:
            self.watcher.stop()


def budget_fps(max_fps: float | None, backend=None) -> float:
    """The governor's frame budget: `max_fps` N, else the display's refresh rate (FALLBACK_HZ
    where the backend names none, as under Xvfb)."""
    if max_fps:
        return float(max_fps)
    return (backends.refresh_rate(backend) if backend is not None else None) or FALLBACK_HZ


def run(
    scene,
    size,
    *,
    quality: str | None = None,
    max_fps: float | None = None,
    frames: int | None = None,
    watch: bool = False,
    record_fps: float = RECORD_FPS,
    backend: str = "glfw",
    on_loop=None,
    report=print_report,
) -> str:
    """Open the window and run until it is closed (Esc, or after `frames` frames); returns the
    last title. `on_loop(loop)` is called with the backend's event loop before it runs (the
    command line schedules its signal watch there); `report` as for LatticeWindow. A size the
    adapter cannot render is a SizeError, before the window opens or, where the window grows past
    it, when it closes."""
    # a broken scene, loops or a size the adapter cannot run are the user's error before any window
    first = load(scene)
    check_loops(first.with_quality(quality) if quality else first, gpu.adapter().info)
    check_fits(size)
    module = choose_backend(backend)
    window = LatticeWindow(
        scene, size, backend=module, quality=quality, max_fps=max_fps, frames=frames, watch=watch,
        record_fps=record_fps, report=report,
    )  # fmt: skip
    if on_loop is not None:
        on_loop(module.loop)
    try:
        module.loop.run()
    finally:
        window.finish()
    if window.fatal is not None:
        raise window.fatal
    return window.title.text
