"""`wgpu-lattice run`: the lattice in a native window (rendercanvas), drawn by the same Renderer.

LatticeWindow opens the canvas, wires its parts and takes the input; its frame loop is a state
machine (states.py: compiling, playing, dragged, accumulating, converged, capturing, closing, with
one place that moves between them) whose frames frames.py draws, state by state. The scene shown
and its builds (switching, reload, the governor's moves) are scenes.py's. The title (title.py)
shows the state in short; the keys (keys.py, listed by H) drive the playback state (playback.py),
captures (capture.py) and, with `watch`, hot reload (reload.py). The backend and its canvas come
from backend.py. While paused the canvas draws only on request, so a paused window leaves the GPU
idle.

Pipelines are built between frames: a scene or quality not built before in this window (the first
one too, in a window of its own) is built at the frame after one that shows "compiling ..."
(scenes.py), so the window never sits black or frozen without saying why.

While paused (and not dragged) a frame adds jittered samples to an accumulation
(Renderer.render(accumulate=k)), up to ACCUMULATE_CAP frames, then the window is idle; any change
of time, view, scene, quality or size starts it again. Without `quality` the governor
(governor.py) picks the render scale and anti-aliasing that hold the frame budget from the frame
times while playing.
"""

from __future__ import annotations

import sys

from ..errors import ExportError
from ..output import atomic
from ..render import gpu
from ..render.limits import LoopLimitError, check_loops
from ..render.renderer import SizeError, check_fits, check_storage
from ..scene.model import load
from ..scene.writer import to_toml
from . import backend as backends
from . import keys
from .backend import FALLBACK_HZ, choose_backend, open_canvas, pacing
from .capture import RECORD_FPS, Captures
from .frames import FrameLoop
from .governor import Governor
from .overlay import Overlay
from .playback import Playback
from .reload import Watcher, scene_file
from .scenes import Scenes
from .states import ACCUMULATE_CAP, FrameStates, State
from .title import Title

__all__ = ["ACCUMULATE_CAP", "LatticeWindow", "State", "budget_fps", "choose_backend", "print_report", "run"]


def print_report(line: str, error: bool | str = False) -> None:
    """The window's report by default: a line on stdout, or on stderr after "error: " (or after
    `error` and ": ", where it is a word such as "reload failed")."""
    if error:
        line = f"{'error' if error is True else error}: {line}"
    print(line, file=sys.stderr if error else sys.stdout, flush=True)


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
    overlay (O hides it too). `states` is its frame loop's state (states.FrameStates), `loop`
    the loop that draws its frames (frames.FrameLoop), `scenes` the scene shown and its builds
    (scenes.Scenes).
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
        self.report = report
        budget = budget_fps(max_fps, backend)
        governor = None if quality or not adapt else Governor(budget, report=report)
        self.scenes = Scenes(self, scene, quality, governor, budget)
        self.scenes.load()  # a broken scene is the caller's error, before any window opens
        self.states = FrameStates()
        given_canvas = canvas is not None
        self.mode = pacing(max_fps)["update_mode"]  # while playing
        self.canvas = canvas if canvas is not None else open_canvas(backend, size, max_fps)
        self.device = gpu.device()
        self.context = self.canvas.get_wgpu_context()
        self.format = self.context.get_preferred_format(gpu.adapter())
        self.context.configure(device=self.device, format=self.format)
        self.overlay = Overlay(self.device, self.canvas, self.format) if overlay else None
        self.hinted = False  # the unknown key's hint went to the terminal
        self.playback = Playback()
        self.captures = Captures(self.playback, record_fps, report, shot_size)
        self.title = Title(self.canvas, self.playback, self.captures)
        self.loop = FrameLoop(self, frames)
        self.title.notes = self.loop.notes
        self.drag = None  # where the pointer was, while the left button is down
        self.watcher = Watcher(scene_file(scene), self.canvas.request_draw) if watch else None
        self.canvas.add_event_handler(self.on_key, "key_down")
        self.canvas.add_event_handler(self.on_key_up, "key_up")
        self.canvas.add_event_handler(self.on_pointer, "pointer_down", "pointer_move", "pointer_up")
        self.canvas.add_event_handler(self.on_wheel, "wheel")
        self.canvas.add_event_handler(lambda _event: self.states.close(), "close")
        if self.overlay is not None:  # before ImGui's own handlers: a paused window draws for it
            events = ("pointer_down", "pointer_move", "pointer_up", "char", "key_down", "key_up")
            self.canvas.add_event_handler(self.wake, *events, order=-100)
        if given_canvas:  # a notebook's or a test's canvas: the pipelines now, its first frame the picture
            self.states.built(self.rebuild())
        else:  # a window of its own: at the second frame, the first saying "compiling"
            self.switch()
        self.canvas.request_draw(self.loop.draw)

    # --- the scene (scenes.py) -----------------------------------------------------------------

    @property
    def renderer(self):
        return self.scenes.renderer

    @property
    def blit(self):
        return self.scenes.blit

    @property
    def governor(self):
        return self.scenes.governor

    @property
    def error(self):
        """Why the last build failed (reload.Failure); the last good pipeline keeps running."""
        return self.scenes.error

    @property
    def fatal(self) -> Exception | None:
        """Why the window closed itself (a first build that failed, a size the adapter cannot
        render), which run() raises; None where it closed as asked."""
        return self.states.why

    @property
    def accumulated(self) -> int:
        """The frames in the picture a paused window shows."""
        return self.states.accumulated

    def rebuild(self, source=None, quality=None, scene=None) -> bool:
        return self.scenes.rebuild(source, quality, scene)

    def switch(self, source=None, quality=None, scene=None, then=None) -> None:
        self.scenes.switch(source, quality, scene, then)

    def coming(self):
        return self.scenes.coming()

    def rebuilt(self) -> None:
        """New pipelines: the pass times start afresh, the watcher follows the scene file."""
        self.title.restart()
        self.loop.restart(self.renderer)
        if self.watcher is not None:
            self.watcher.scene = scene_file(self.scenes.source)
        self.changed()

    def close(self, why: Exception | None = None) -> None:
        """Close the window (Esc, Q, --frames): nothing is drawn after; `why` is an error it
        cannot go on after (a first build that failed, a size the adapter cannot render), which
        run() raises."""
        self.states.close(why)
        self.canvas.close()

    # --- input --------------------------------------------------------------------------

    def on_key(self, event) -> None:
        if self.renderer is None or (self.overlay is not None and self.overlay.typing()):
            return  # nothing to act on yet, or the keys are typing into the overlay
        if keys.dispatch(self, event):
            self.changed()

    def on_key_up(self, event) -> None:
        if keys.release(self, event):  # a free camera's move let go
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
        """Pointer, keys and typing for the overlay: a paused window draws again, so that ImGui
        takes them (a key typed into a field, Enter) and shows what they did."""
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
        except (OSError, ExportError, ValueError) as err:  # ValueError: a name Path cannot take (a NUL)
            return f"could not write {path}: {getattr(err, 'strerror', None) or err}"
        self.report(f"saved the scene as {path}")
        return f"saved {path}"

    def on_pointer(self, event) -> None:
        kind, x, y = event["event_type"], event.get("x", 0.0), event.get("y", 0.0)
        if kind == "pointer_down" and event.get("button") == 1:
            self.drag = (x, y)
            self.states.drag(True)
        elif kind == "pointer_up" and self.drag is not None:
            self.drag = None
            self.states.drag(False)
            self.changed()  # a paused window accumulates again
        elif kind == "pointer_move" and self.drag is not None and 1 in event.get("buttons", ()):
            height = self.canvas.get_logical_size()[1]
            self.playback.look(x - self.drag[0], y - self.drag[1], height, self.renderer.scene.camera["fov"])
            self.drag = (x, y)
            self.changed()

    def toggle_pause(self) -> None:
        """Pause (the canvas then draws only on request) or play again."""
        paused = self.playback.toggle_pause()
        self.states.pause(paused)
        self.canvas.set_update_mode("ondemand" if paused else self.mode)

    def changed(self) -> None:
        """Something the picture or the title shows has changed: draw (a paused window draws
        only on request) and write the title with it."""
        self.title.refresh()
        self.canvas.request_draw()

    def finish(self) -> None:
        """After the window has closed: end a recording, finish the shots saving, stop watching."""
        self.captures.finish()
        if self.watcher is not None:
            self.watcher.stop()


def budget_fps(max_fps: float | None, backend=None) -> float:
    """The governor's frame budget: `max_fps` N, else the display's refresh rate (FALLBACK_HZ
    where the backend names none, as under Xvfb)."""
    if max_fps:
        return float(max_fps)
    return (backends.refresh_rate(backend) if backend is not None else None) or FALLBACK_HZ


def check_sizes(scene, size, shot_size=None) -> None:
    """A SizeError, before the window opens, where the adapter cannot render `scene` in a window
    of `size` or save it at `shot_size` (S): its frames (renderer.check_fits, check_storage), and
    for a shot the accumulation a shot of a paused window renders. (A paused window that cannot
    hold one shows its frame: FrameLoop.fit_accumulation.)"""
    check_fits(size)
    check_storage(scene, size)
    if shot_size is None:
        return
    try:
        check_fits(shot_size)
        check_storage(scene, shot_size)
        check_storage(scene, shot_size, accumulating=True)
    except SizeError as err:
        raise SizeError(f"--shot-size: {err}") from None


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
    LatticeWindow. A size the adapter cannot render is a SizeError, and one whose loops pass the
    adapter's a LoopLimitError, before the window opens or, where it is resized to one, when it
    closes."""
    # a broken scene, loops or a size the adapter cannot run are the user's error before any window
    first = load(scene)
    first = first.with_quality(quality) if quality else first
    check_sizes(first, size, shot_size)
    check_loops(first, gpu.adapter().info, size)
    if shot_size is not None:  # S saves at it: its loops too (an edge grid below 360 rows)
        try:
            check_loops(first, gpu.adapter().info, shot_size)
        except LoopLimitError as err:
            raise LoopLimitError(f"--shot-size: {err}") from None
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
