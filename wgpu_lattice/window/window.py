"""`wgpu-lattice run`: the lattice in a native window (rendercanvas), drawn by the same Renderer.

LatticeWindow runs the frame loop and wires its parts: each frame the Renderer encodes its passes,
the blit (blit.py) draws its output into the window and the overlay (overlay.py) draws over it;
the title (title.py) shows the state in short; the keys (keys.py, listed by H) drive the playback
state (playback.py), captures (capture.py) and, with `watch`, hot reload (reload.py). The backend
and its canvas come from backend.py. While paused the canvas draws only on request, so a paused
window leaves the GPU idle.

Pipelines are built between frames: a scene or quality not built before in this window (the first
one too, in a window of its own) is built at the frame after one that shows "compiling ..."
(switch), so the window never sits black or frozen without saying why.

While paused (and not dragged) a frame adds jittered samples to an accumulation
(Renderer.render(accumulate=k)), up to ACCUMULATE_CAP frames, then the window is idle; any change
of time, view, scene, quality or size starts it again. Without `quality` the governor
(governor.py) picks the render scale and anti-aliasing that hold the frame budget from the frame
times while playing.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time as clock

from .. import signals
from ..errors import ExportError
from ..output import atomic
from ..render import gpu
from ..render.limits import check_loops
from ..render.renderer import Renderer, SizeError, check_fits
from ..scene.model import load
from ..scene.writer import to_toml
from . import backend as backends
from .backend import FALLBACK_HZ, choose_backend, close_gone, open_canvas, pacing, window_gone
from .blit import Blit
from .capture import RECORD_FPS, Captures
from .governor import Governor
from .keys import KEYS
from .overlay import Overlay
from .playback import Playback
from .reload import RELOAD_ERRORS, Watcher, failure, scene_file
from .title import Title

ACCUMULATE_CAP = 64  # a paused window's frames accumulated, then idle (FLIP is flat past 16)


def print_report(line: str, error: bool | str = False) -> None:
    """The window's report by default: a line on stdout, or on stderr after "error: " (or after
    `error` and ": ", where it is a word such as "reload failed")."""
    if error:
        line = f"{'error' if error is True else error}: {line}"
    print(line, file=sys.stderr if error else sys.stdout, flush=True)


def scene_key(scene) -> str:
    """What a built pipeline depends on, to tell a scene already built in this window."""
    return json.dumps(scene.__dict__, sort_keys=True, default=str)


class LatticeWindow:
    """A canvas driven by one Renderer: keys, mouse, title, captures and hot reload.

    `scene` is a built-in name, a .toml path or a Scene; `quality` a preset over the scene's own,
    pinned; without one the governor adapts the render scale and anti-aliasing to the frame
    budget, unless `adapt` is False (the scene's own quality, pinned: the notebook's canvas).
    `canvas` is a rendercanvas canvas, or one of `backend` (a module from choose_backend) is made.
    `max_fps` paces it (backend.pacing): None at the display's refresh rate with vsync, N at most
    N fps with vsync, 0 as fast as it can without vsync (tearing); `frames` closes the window
    after that many; `watch` reloads the WGSL and the scene file when saved; `record_fps` is the
    frame rate L records at; `shot_size` the size S saves at (None: the window's).
    `report(line, error=False)` is given what the window has to say: captures written, a reload,
    the keys (H), errors it survives (`error` True, or "reload failed"). `overlay` draws the ImGui
    overlay (O hides it too).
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
        shot_size: tuple[int, int] | None = None,
        report=print_report,
        overlay: bool = True,
        adapt: bool = True,
    ):
        self.source, self.quality, self.report = scene, quality, report
        self.live = None  # the scene as the settings panel edited it, over the file's
        self.governor = None if quality or not adapt else Governor(budget_fps(max_fps, backend), report=self.report)
        self.accumulated, self.accumulating = 0, None  # frames in the accumulation, and of what
        self.load_scene()  # a broken scene is the caller's error, before any window opens
        given_canvas = canvas is not None
        self.mode = pacing(max_fps)["update_mode"]  # while playing
        self.canvas = canvas if canvas is not None else open_canvas(backend, size, max_fps)
        self.device = gpu.device()
        self.context = self.canvas.get_wgpu_context()
        self.format = self.context.get_preferred_format(gpu.adapter())
        self.context.configure(device=self.device, format=self.format)
        self.renderer, self.blit = None, Blit(self.device, self.format)  # the Renderer: at the second frame
        self.overlay = Overlay(self.device, self.canvas, self.format) if overlay else None
        self.seen: set[str] = set()  # the scenes built in this window (scene_key)
        self.pending = None  # a switch waiting for its "compiling" frame (switch)
        self.pending_drawn = False
        self.hinted = False  # the unknown key's hint went to the terminal
        self.playback = Playback()
        self.captures = Captures(self.playback, record_fps, report, shot_size)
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
        self.canvas.add_event_handler(self.on_wheel, "wheel")
        if self.overlay is not None:  # before ImGui's own handlers: a paused window draws for it
            self.canvas.add_event_handler(self.wake, "pointer_down", "pointer_move", "pointer_up", "char", order=-100)
        if given_canvas:  # a notebook's or a test's canvas: the pipelines now, its first frame the picture
            self.rebuild()
        else:  # a window of its own: at the second frame, the first saying "compiling"
            self.switch()
        self.canvas.request_draw(self.draw)

    # --- the pipelines ------------------------------------------------------------------

    def load_scene(self, source=None, quality=None):
        """The scene of `source` (None: the one shown, as the settings panel left it) at `quality`."""
        if source is None and self.live is not None:
            scene = self.live
        else:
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

    def rebuild(self, source=None, quality=None, scene=None) -> bool:
        """Switch to another scene (`source`, or a Scene as the settings panel edited it) or
        quality, or reload, now: new pipelines, or the old ones kept and the error shown. Time,
        pause and view carry on either way."""
        given, source = source, self.source if source is None else source
        size = self.renderer.size if self.renderer is not None else self.canvas.get_physical_size()
        if quality:  # a preset chosen ([ or ]) pins the quality: no more adapting
            self.governor = None
        try:
            new = scene if scene is not None else self.load_scene(given, quality)
            self.renderer, self.blit = self.build(new, size)
        except RELOAD_ERRORS as err:
            self.failed(err, source)
            return False
        self.seen.add(scene_key(new))
        self.live = new if scene is not None or (given is None and self.live is not None) else None
        self.source, self.quality, self.error = source, quality or self.quality, None
        self.title.restart()
        self.previous = self.last_draw = None
        if self.watcher is not None:
            self.watcher.scene = scene_file(source)
        self.changed()
        return True

    def failed(self, err, source) -> None:
        """A build that failed: the error kept for the overlay and the title, and reported."""
        self.error = failure(err, scene_file(source))
        shown = f"\n    {self.error.line} | {self.error.source.strip()}" if self.error.source else ""
        if self.renderer is None:  # nothing built yet: no last good pipeline to keep
            raise err
        self.report(f"{self.error} (the last good pipeline keeps running){shown}", error="reload failed")
        self.changed()

    def switch(self, source=None, quality=None, scene=None, then=None) -> None:
        """rebuild(), at once where this window has built that scene before, else at the frame
        after one that shows "compiling ..."; then(ok) after it."""
        if quality:  # a preset chosen pins the quality: no more adapting
            self.governor = None
        try:
            new = scene if scene is not None else self.load_scene(source, quality)
        except RELOAD_ERRORS as err:
            self.failed(err, self.source if source is None else source)
            return
        if scene_key(new) in self.seen:
            ok = self.rebuild(source, quality, scene)
            if then is not None:
                then(ok)
            return
        self.pending, self.pending_drawn = (source, quality, scene, then, new), False
        if self.overlay is not None:
            self.overlay.compiling = f"{new.name} ({new.quality['preset']})"
        self.canvas.request_draw()

    def coming(self):
        """The scene being switched to (keys pressed while it compiles step on from it), else
        the one shown."""
        return self.pending[4] if self.pending is not None else self.renderer.scene

    def build_pending(self) -> None:
        """The switch whose "compiling" frame is on screen, built now (first frame: fatal where it
        fails, since no pipeline runs yet)."""
        (source, quality, scene, then, _), self.pending = self.pending, None
        if self.overlay is not None:
            self.overlay.compiling = None
        try:
            ok = self.rebuild(source, quality, scene)
        except (*RELOAD_ERRORS, SizeError) as err:  # the first build: nothing to fall back on
            self.fatal = err
            self.canvas.close()
            return
        if then is not None:
            then(ok)

    def reload(self) -> None:
        """Rebuild where a watched file has changed since the last frame (the saved file wins
        over the settings panel's edits)."""
        changed = self.watcher.take() if self.watcher is not None else None
        if not changed:
            return
        if any(p.suffix == ".wgsl" for p in changed):
            self.seen.clear()  # the shader caches were cleared: everything compiles again
        names = ", ".join(sorted(p.name for p in changed))
        self.live = None
        self.switch(then=lambda ok: ok and self.report(f"reloaded after {names} changed"))

    # --- input --------------------------------------------------------------------------

    def on_key(self, event) -> None:
        if self.renderer is None or (self.overlay is not None and self.overlay.typing()):
            return  # nothing to act on yet, or the keys are typing into the overlay
        if KEYS.dispatch(self, event):
            self.changed()

    def unknown_key(self, name: str) -> None:
        """A key the table does not have: the overlay hints at H (and, once, the terminal)."""
        if self.overlay is not None:
            self.overlay.hint()
            self.changed()
        if not self.hinted:
            self.hinted = True
            self.report(f"no key {name!r} here: H for help")

    def on_wheel(self, event) -> None:
        if self.renderer is not None:
            speed = self.playback.speed
            if self.playback.scroll(event.get("dy", 0.0)) != speed:
                self.changed()

    def wake(self, _event) -> None:
        """Pointer and typing for the overlay: a paused window draws again to show it."""
        if self.playback.paused and self.overlay is not None and self.overlay.visible:
            self.canvas.request_draw()

    def toggle_help(self) -> bool:
        """The keys panel on or off (with the overlay shown); returns whether it is now on."""
        if self.overlay is None:
            return True
        self.overlay.help = not self.overlay.help or not self.overlay.visible
        self.overlay.visible = True
        return self.overlay.help

    def toggle_overlay(self) -> None:
        if self.overlay is not None:
            self.overlay.visible = not self.overlay.visible

    def save_scene(self, path: str) -> str:
        """Write the scene as shown (the settings panel's edits, the quality) as a scene file;
        returns what happened, for the overlay."""
        try:
            atomic.write_text(path, to_toml(self.renderer.scene))
        except (OSError, ExportError) as err:
            return f"could not write {path}: {getattr(err, 'strerror', None) or err}"
        self.report(f"saved the scene as {path}")
        return f"saved {path}"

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
        if self.pending is not None and self.pending_drawn:
            self.build_pending()
            if self.fatal is not None:
                return
        self.reload()
        size = tuple(int(v) for v in self.canvas.get_physical_size())
        if min(size) < 1:
            return
        if self.pending is not None:  # this frame says "compiling"; the next one builds
            self.pending_drawn = True
            self.canvas.request_draw()
        if self.renderer is None:
            self.draw_compiling()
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
        time, pose, capture = self.playback.time, self.playback.pose(), self.captures.wanted()
        accumulate, passes = self.accumulation(time, size), None
        samples = None if accumulate is None else min(accumulate + 1, ACCUMULATE_CAP)  # in the picture shown
        if accumulate == ACCUMULATE_CAP:  # converged: shown (and saved) as it is, nothing added
            if not capture:
                self.present(target)
                return
            accumulate, passes = None, ()
        try:
            n = self.renderer.render(
                time, pose=pose, image=capture, stats=False, after=lambda e: self.blit_to(e, target),
                accumulate=accumulate, passes=passes,
            )  # fmt: skip
            # (the overlay is drawn after the image is copied out: captures never hold it)
        except signals.Interrupted:  # noted between a heavy frame's bands: the loop's watch closes the window
            return
        if capture:  # the scene as shown: with the accumulated frames its picture holds
            shown = (
                self.renderer.scene if samples is None else dataclasses.replace(self.renderer.scene, accumulate=samples)
            )
            self.captures.take(self.renderer.read(n), time, shown, pose)
        last = self.frames_left is not None and self.frames_left <= 1
        # the previous frame's times (this one is still in flight), or this one's where waiting for
        # it costs nothing: the last frame, one read back already, or a paused window's one frame
        self.note_times(n if last or capture or self.playback.paused else self.previous, now, time, last)
        self.previous = n
        self.title.notes = self.notes()
        self.title.update(now, size, self.renderer.scene, time, self.error, force=last)
        if self.pending is not None:
            self.canvas.set_title(f"{self.title.text} | compiling...")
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
        k = self.accumulated
        if k < ACCUMULATE_CAP:
            self.accumulated += 1
            if self.accumulated < ACCUMULATE_CAP:
                self.canvas.request_draw()
        return k

    def present(self, target) -> None:
        """Draw the Renderer's last picture (and the overlay) again, rendering nothing: a paused
        window that has converged, asked to draw by a key, a reload or the overlay."""
        encoder = self.device.create_command_encoder(label="present")
        self.blit_to(encoder, target)
        self.device.queue.submit([encoder.finish()])
        self.title.notes = self.notes()
        self.title.update(clock.perf_counter(), self.renderer.size, self.renderer.scene, self.playback.time, self.error)

    def govern(self, now: float) -> None:
        """While playing, the frame's time to the governor; a new Renderer where it moves (the
        title and the overlay show the choice; only "at its cheapest" goes to the terminal)."""
        if self.governor is None:
            return
        if self.playback.paused or self.captures.recording is not None:
            self.governor.restart()  # the intervals are not frame costs
            return
        if self.governor.frame(now, self.gpu_ms):
            self.rebuild()

    def notes(self) -> list[str]:
        """What the title adds after the time: the governor's choice, the accumulated samples."""
        notes = [self.governor.describe()] if self.governor is not None else []
        if self.accumulating is not None:
            notes.append(f"{self.accumulated} samples")
        return notes

    def blit_to(self, encoder, target) -> None:
        self.blit.encode(encoder, self.renderer.output, target, self.renderer.timestamp_writes("blit"))
        if self.overlay is not None:
            self.overlay.encode(encoder, target, self)

    def draw_compiling(self) -> None:
        """The first frame, before any pipeline: black, and the overlay's "compiling" notice."""
        target = self.context.get_current_texture()
        encoder = self.device.create_command_encoder()
        encoder.begin_render_pass(
            color_attachments=[
                {"view": target.create_view(), "load_op": "clear", "store_op": "store", "clear_value": (0, 0, 0, 1)}
            ]
        ).end()
        if self.overlay is not None:
            self.overlay.encode(encoder, target, self)
        self.device.queue.submit([encoder.finish()])
        self.canvas.set_title(f"wgpu-lattice: compiling {self.overlay.compiling if self.overlay else ''}...")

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
    shot_size: tuple[int, int] | None = None,
    backend: str = "glfw",
    on_loop=None,
    report=print_report,
    overlay: bool = True,
) -> str:
    """Open the window and run until it is closed (Esc or Q, or after `frames` frames); returns
    the last title with the last frames' pass times (Title.summary). It reports one line as it
    opens: the scene, size, adapter and "H for help". `on_loop(loop)` is called with the backend's
    event loop before it runs (the command line schedules its signal watch there); `report` as for
    LatticeWindow. A size the adapter cannot render is a SizeError, before the window opens or,
    where the window grows past it, when it closes."""
    # a broken scene, loops or a size the adapter cannot run are the user's error before any window
    first = load(scene)
    check_loops(first.with_quality(quality) if quality else first, gpu.adapter().info)
    check_fits(size)
    module = choose_backend(backend)
    window = LatticeWindow(
        scene, size, backend=module, quality=quality, max_fps=max_fps, frames=frames, watch=watch,
        record_fps=record_fps, shot_size=shot_size, report=report, overlay=overlay,
    )  # fmt: skip
    info = gpu.adapter().info
    report(f"opened {first.name} at {size[0]}x{size[1]} on {info.get('device') or 'the adapter'}: H for help")
    if on_loop is not None:
        on_loop(module.loop)
    try:
        module.loop.run()
    finally:
        window.finish()
    if window.fatal is not None:
        raise window.fatal
    return window.title.summary()
