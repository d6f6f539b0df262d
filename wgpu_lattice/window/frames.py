"""What each frame of the window draws, by its state (states.py): the frame loop's draw.

A frame begins (begin: the window gone, a build whose "compiling" frame is on screen, a reload, a
new size, each checked once there), FrameStates says its state, and the state's own short method
draws it: the Renderer encodes its passes, the blit (blit.py) draws its output into the window and
the overlay (overlay.py) draws over it, after the image is copied out, so captures never hold it.
After a frame (done) its times go to the title and, while playing, to the governor.
"""

from __future__ import annotations

import dataclasses
import time as clock
from typing import NamedTuple

from .. import signals
from ..plural import counted
from ..render.limits import LoopLimitError
from ..render.renderer import SizeError
from ..render.renderer import accumulates as can_accumulate
from ..scene.camera import Pose
from .backend import close_gone, window_gone
from .pending_times import PendingTimes
from .states import ACCUMULATE_CAP, PAUSED, State


class Frame(NamedTuple):
    """One frame as it begins: the canvas's texture, the wall clock, and the picture's size,
    scene time and pose; `capture`: it is read back (S, L); `settled`: the state of its picture
    (FrameStates.settled, whatever compiles or is captured over it)."""

    target: object
    now: float
    size: tuple[int, int]
    time: float
    pose: Pose
    capture: bool
    settled: State

    @property
    def paused(self) -> bool:
        return self.settled in PAUSED

    @property
    def held(self) -> bool:
        """Whether the picture is an accumulation (paused, not dragged)."""
        return self.settled in (State.ACCUMULATING, State.CONVERGED)


class FrameLoop:
    """The frame loop of `window` (a LatticeWindow, which owns the canvas and the parts), drawn by
    its FrameStates (`window.states`); `frames` closes the window after that many (None: never)."""

    def __init__(self, window, frames: int | None = None):
        self.window, self.states = window, window.states
        self.frames_left = frames
        self.pending = PendingTimes()  # the frames whose times are not read yet (read once back)
        self.last_draw = None  # when the previous frame was drawn, while playing
        self.gpu_ms = None  # the last timed frame's GPU time, where the timestamps are trusted
        self.blit_writes = None  # the blit's timestamp_writes, for the Renderer built
        self.drawing: State | None = None  # the state the last frame was drawn in (None: none drawn)
        self.accumulates = True  # whether the Renderer can accumulate at its size (fit_accumulation)
        self.draws = {
            State.COMPILING: self.compiling,
            State.PLAYING: self.fresh,
            State.DRAGGED: self.fresh,
            State.ACCUMULATING: self.accumulating,
            State.CONVERGED: self.converged,
            State.CAPTURING: self.capturing,
            State.CLOSING: lambda _frame: False,
        }

    def restart(self, renderer) -> None:
        """A new Renderer: no previous frame to read times from, its blit's timestamps."""
        self.pending, self.last_draw = PendingTimes(), None
        self.blit_writes = renderer.timestamp_writes("blit")
        self.fit_accumulation()

    def draw(self) -> None:
        """The canvas's draw callback: one frame, as its state draws it. An interrupt raised in it
        (signals.check between a heavy frame's bands, in a frame, a capture or the title's
        wall-clock check) ends the frame there: the loop's watch closes the window (cli.cmd_run),
        where raised out of the callback it was 'Task exception was never retrieved'."""
        try:
            self._draw()
        except signals.Interrupted:
            return

    def _draw(self) -> None:
        frame = self.begin()
        self.drawing = None if frame is None else self.states.state
        if frame is None or self.draws[self.drawing](frame) is False:
            return  # nothing to draw, interrupted, or closed
        accumulating = self.states.drawn() is State.ACCUMULATING
        unsettled = self.window.overlay is not None and not self.window.overlay.settled  # panels moving
        if self.window.captures.turn() or accumulating or unsettled:  # a shot's turn (capture.py) between frames
            self.window.canvas.request_draw()  # a paused window draws on request: the next samples, the overlay's

    def begin(self) -> Frame | None:
        """The checks before a frame, and its state (FrameStates.frame); None: nothing to draw."""
        window, states = self.window, self.states
        canvas = window.canvas
        if window_gone(canvas):  # destroyed by another X client: no surface to draw to
            states.close()
            close_gone(canvas)
            return None
        if states.state is State.CLOSING:
            return None
        if states.compile_due() and not window.scenes.build_pending():
            return None  # the first build failed: closed, with the reason
        if window.watcher is not None:
            window.scenes.reload(window.watcher)
        size = tuple(int(v) for v in canvas.get_physical_size())
        if min(size) < 1:  # minimised
            return None
        renderer = window.renderer
        if renderer is not None and size != renderer.size and not self.resized(size):
            return None
        time, pose = window.playback.time, window.playback.pose()
        capture = renderer is not None and window.captures.wanted()
        states.frame(capture, None if renderer is None else (time, pose, renderer, size))
        target = window.context.get_current_texture()
        return Frame(target, clock.perf_counter(), size, time, pose, capture, states.settled())

    def resized(self, size) -> bool:
        """The window has a new size: the Renderer's textures at it, a recording of another size
        ended; False where the adapter cannot render it (the window closes with the reason)."""
        try:
            self.window.renderer.resize(size)
        except (SizeError, LoopLimitError) as err:  # its textures, bindings or loops (an edge grid's)
            self.window.close(_at(size, err))
            return False
        self.window.captures.fit(size)
        if self.window.governor is not None:
            self.window.governor.forget_costs()
        self.fit_accumulation()
        return True

    def fit_accumulation(self) -> None:
        """Where the adapter cannot hold an accumulation at the window's size, a paused window's
        picture is its one frame (converged after it), said once; else ACCUMULATE_CAP frames."""
        renderer = self.window.renderer
        accumulates = can_accumulate(renderer)
        if not accumulates and self.accumulates:
            self.window.report(
                f"at {renderer.size[0]}x{renderer.size[1]} this adapter cannot hold an accumulation: "
                "a paused picture is one frame"
            )
        self.accumulates = accumulates
        self.states.cap = ACCUMULATE_CAP if accumulates else 1

    # --- the states' frames -------------------------------------------------------------------

    def compiling(self, frame: Frame):
        """This frame says "compiling ..." over the picture (drawn as its state draws it; black
        before the first); the next one builds."""
        window = self.window
        window.canvas.request_draw()
        if window.renderer is None:
            return self.draw_compiling(frame.target)
        drawn = self.draws[frame.settled](frame)
        window.canvas.set_title(f"{window.title.text} | compiling...")
        return drawn

    def fresh(self, frame: Frame, accumulate: int | None = None, passes=None):
        """A frame rendered anew (PLAYING, DRAGGED), or with `accumulate` k the accumulation's
        frame k (ACCUMULATING); `passes` () renders nothing and copies the picture out (a capture
        of a converged one)."""
        renderer, target = self.window.renderer, frame.target
        try:
            n = renderer.render(
                frame.time, pose=frame.pose, image=frame.capture, stats=False, after=lambda e: self.blit_to(e, target),
                accumulate=accumulate, passes=passes,
            )  # fmt: skip
        except signals.Interrupted:  # noted between a heavy frame's bands: the loop's watch closes the window
            return False
        if frame.capture:
            self.capture(frame, n)
        self.done(frame, n)
        return True

    def capture(self, frame: Frame, n: int) -> None:
        """Frame `n` read back for S or L, with the scene as shown: the accumulated frames its
        picture holds."""
        renderer = self.window.renderer
        shown = renderer.scene
        if frame.held and self.accumulates:
            shown = dataclasses.replace(shown, accumulate=self.states.samples)
        self.window.captures.take(renderer.read(n), frame.time, shown, frame.pose)

    def accumulating(self, frame: Frame):
        if not self.accumulates:  # the picture is this one frame (fit_accumulation)
            return self.fresh(frame)
        return self.fresh(frame, accumulate=self.states.accumulated)

    def converged(self, frame: Frame):
        """The converged picture drawn again, rendering nothing (a key, a reload or the overlay
        asked), or copied out for a capture."""
        if frame.capture:
            return self.fresh(frame, passes=())
        self.present(frame.target)
        return True

    def capturing(self, frame: Frame):
        """A capture: the frame of the state under it, read back (fresh)."""
        return self.draws[frame.settled](frame)

    # --- after a frame ------------------------------------------------------------------------

    def done(self, frame: Frame, n: int) -> None:
        """After frame `n` rendered: its times, the title, the governor, --frames."""
        window = self.window
        last = self.frames_left is not None and self.frames_left <= 1
        # an earlier frame's times, once back (pending_times.py: this one is still in flight), or this
        # one's where waiting for it costs nothing: the last frame, one read back already, a paused one
        self.note_times(frame, n if last or frame.capture or frame.paused else self.pending.take(window.renderer), last)
        self.pending.add(n)
        # the title written at once where no frame may come after (the last, one that converges)
        # and for a frame S saves, so that its samples are the count the scene file gets
        force = last or self.states.completes or (frame.capture and window.captures.recording is None)
        window.title.update(frame.now, frame.size, window.renderer.scene, frame.time, window.error, force=force)
        self.govern(frame)
        self.last_draw = None if frame.paused else frame.now
        if self.frames_left is not None:
            self.frames_left -= 1
            if self.frames_left <= 0:
                window.close()

    def note_times(self, frame: Frame, n: int | None, last: bool) -> None:
        """Give the title the pass times of frame `n` and the wall time since the last draw."""
        if n is None:
            return
        window = self.window
        try:
            times = window.renderer.timings(n) or {}
        except RuntimeError:  # resized since: that frame's buffers are gone
            times = {}
        if not frame.paused and self.last_draw is not None:
            times["frame"] = (frame.now - self.last_draw) * 1000.0
        stamped = window.title.stamped and times
        self.gpu_ms = sum(ms for name, ms in times.items() if name != "frame") if stamped else None
        if window.overlay is not None:
            window.overlay.graph.add(frame.now, times, window.title.stamped)
        # the wall-clock check at once where few frames come (paused, or the last one)
        window.title.add(times, window.renderer, frame.time, check_now=frame.paused or last)

    def govern(self, frame: Frame) -> None:
        """While playing, the frame's time to the governor; a new Renderer where it moves (the
        title and the overlay show the choice; only "at its cheapest" goes to the terminal)."""
        window, governor = self.window, self.window.governor
        if governor is None:
            return
        before = governor.rung
        if frame.paused or window.captures.recording is not None:
            governor.restart()  # the intervals are not frame costs
        elif governor.frame(frame.now, self.gpu_ms) and not window.rebuild():  # the error is shown
            governor.refused(before, limit=isinstance(window.scenes.failed_with, (SizeError, LoopLimitError)))

    def notes(self) -> list[str]:
        """What the title adds after the time: the governor's choice (a paused picture is traced at
        full scale, whatever it chose), the accumulated samples."""
        governor, held = self.window.governor, self.states.settled() in (State.ACCUMULATING, State.CONVERGED)
        paused = " (paused: scale 1)" if held and self.accumulates else ""  # what a paused picture traces
        notes = [] if governor is None else [governor.describe() + paused]
        if self.window.renderer is not None and held:
            notes.append(counted(self.states.samples, "sample"))
        return notes

    # --- encoding -----------------------------------------------------------------------------

    def present(self, target) -> None:
        """Draw the Renderer's last picture (and the overlay) again, rendering nothing."""
        window = self.window
        encoder = window.device.create_command_encoder(label="present")
        self.blit_to(encoder, target)
        window.device.queue.submit([encoder.finish()])
        renderer = window.renderer
        window.title.update(clock.perf_counter(), renderer.size, renderer.scene, window.playback.time, window.error)

    def blit_to(self, encoder, target) -> None:
        window = self.window
        window.blit.encode(encoder, window.renderer.output, target, self.blit_writes)
        if window.overlay is not None:
            window.overlay.encode(encoder, target, window)

    def draw_compiling(self, target) -> bool:
        """The first frame, before any pipeline: black, and the overlay's "compiling" notice."""
        window = self.window
        encoder = window.device.create_command_encoder()
        encoder.begin_render_pass(
            color_attachments=[
                {"view": target.create_view(), "load_op": "clear", "store_op": "store", "clear_value": (0, 0, 0, 1)}
            ]
        ).end()
        if window.overlay is not None:
            window.overlay.encode(encoder, target, window)
        window.device.queue.submit([encoder.finish()])
        window.canvas.set_title(f"wgpu-lattice: compiling {window.overlay.compiling if window.overlay else ''}...")
        return True


def _at(size, err):
    """The window's error at `size`: a SizeError names the size itself, a LoopLimitError not."""
    at = "" if isinstance(err, SizeError) else f"{size[0]}x{size[1]}: "
    return type(err)(f"the window at {at}{err}")
