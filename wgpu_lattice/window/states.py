"""The window's frame loop as states: what the next frame draws, and the one place that moves
between them (FrameStates.move, checked against MOVES).

Pure Python, no window: the window tells FrameStates what happened (a pause, a drag, a switch
waiting for its "compiling" frame, a build, a close) and, as each frame begins, whether it is
captured and what its picture is (time, view, pipeline, size); FrameStates says which state the
frame is in, and the window's draw dispatches on it (frames.py).

=============  ========================================================================
state          a frame in it
=============  ========================================================================
COMPILING      shows "compiling ..." over the last picture (black before the first); the
               next frame builds the pipelines (a window of its own opens in it)
PLAYING        time runs: a fresh frame, the governor judging its time
DRAGGED        paused while the view is dragged: a fresh frame, nothing accumulated
ACCUMULATING   paused: jittered samples added to the picture, another draw asked for
CONVERGED      paused, ACCUMULATE_CAP frames in: the picture drawn again, nothing rendered
               (the canvas draws only on request, so the GPU idles)
CAPTURING      the frame of the state under it (settled()), read back for S or L
CLOSING        nothing: Esc or Q, --frames done, a fatal error, the window gone
=============  ========================================================================

A change of time, view, pipeline or size (the picture), a pause or a drag starts the accumulation
again: CONVERGED goes back to ACCUMULATING. CONVERGED is reached only by accumulating; CLOSING
is the end.
"""

from __future__ import annotations

import enum

ACCUMULATE_CAP = 64  # a paused window's frames accumulated, then idle (FLIP is flat past 16)


class State(enum.Enum):
    COMPILING = "compiling"
    PLAYING = "playing"
    DRAGGED = "dragged"
    ACCUMULATING = "accumulating"
    CONVERGED = "converged"
    CAPTURING = "capturing"
    CLOSING = "closing"


_RUNNING = {State.COMPILING, State.PLAYING, State.DRAGGED, State.ACCUMULATING, State.CAPTURING, State.CLOSING}

# The moves allowed, from each state (staying where it is is always allowed). CONVERGED only from
# where samples were added (ACCUMULATING, CAPTURING over it), or from a build that failed and so
# left the converged picture as it was (COMPILING).
MOVES: dict[State, frozenset[State]] = {
    State.COMPILING: frozenset(_RUNNING | {State.CONVERGED}),
    State.PLAYING: frozenset(_RUNNING),
    State.DRAGGED: frozenset(_RUNNING),
    State.ACCUMULATING: frozenset(_RUNNING | {State.CONVERGED}),
    State.CONVERGED: frozenset(_RUNNING),
    State.CAPTURING: frozenset(_RUNNING | {State.CONVERGED}),
    State.CLOSING: frozenset(),
}

PAUSED = frozenset({State.DRAGGED, State.ACCUMULATING, State.CONVERGED})  # the settled states of a paused window


class StateError(RuntimeError):
    """A move MOVES does not allow: a bug in the window, never the user's doing."""


class FrameStates:
    """The state of a window's frame loop (module docstring). It opens COMPILING: nothing is built
    yet. `cap` frames make a converged picture.

    Facts it keeps: `paused`, `dragged`, `capture` (this frame is read back), `switching` (a
    switch waits for its "compiling" frame, `shown` once that frame is drawn), `accumulated` (the
    frames in the picture, of `picture`), `why` (the error it closed for)."""

    def __init__(self, cap: int = ACCUMULATE_CAP):
        self.cap = cap
        self.state = State.COMPILING
        self.paused = self.dragged = self.capture = False
        self.switching, self.shown = True, False
        self.accumulated, self.picture = 0, None
        self.adding = False  # this frame adds samples to the picture
        self.why = None  # why the window closed itself (CLOSING): run() raises it

    # --- the one place that moves ------------------------------------------------------------

    def move(self, to: State) -> State:
        """Move to `to`; a StateError where MOVES does not allow it."""
        if to is not self.state and to not in MOVES[self.state]:
            raise StateError(f"no move from {self.state.value} to {to.value}")
        self.state = to
        return to

    def settled(self) -> State:
        """The state the picture is in, whatever compiles or is captured over it."""
        if not self.paused:
            return State.PLAYING
        if self.dragged:
            return State.DRAGGED
        return State.CONVERGED if self.accumulated >= self.cap else State.ACCUMULATING

    def wanted(self) -> State:
        """The state the facts call for now."""
        if self.state is State.CLOSING:
            return State.CLOSING
        if self.switching:
            return State.COMPILING
        return State.CAPTURING if self.capture else self.settled()

    def _update(self) -> State:
        return self.move(self.wanted())

    # --- what happened ------------------------------------------------------------------------

    def restart(self) -> None:
        """The picture changed: the accumulation starts again."""
        self.accumulated, self.picture = 0, None

    def pause(self, paused: bool) -> State:
        self.paused = paused
        self.restart()
        return self._update()

    def drag(self, dragged: bool) -> State:
        self.dragged = dragged
        self.restart()
        return self._update()

    def switch(self) -> State:
        """A switch waits for its "compiling" frame: the frame after that one builds."""
        self.switching, self.shown = True, False
        return self._update()

    def compile_due(self) -> bool:
        """Whether this frame builds: the "compiling" frame is on screen."""
        return self.state is State.COMPILING and self.switching and self.shown

    def built(self, ok: bool = True) -> State:
        """The pipelines were built (`ok`; else the last good ones are kept, and the picture)."""
        self.switching = False
        if ok:
            self.restart()
        return self._update()

    def close(self, why: Exception | None = None) -> State:
        """Nothing more is drawn: Esc or Q, --frames done, the window gone, or `why` (an error the
        window cannot go on after: run() raises it). A close after the first keeps its reason."""
        if self.state is not State.CLOSING:
            self.why = why
        return self.move(State.CLOSING)

    # --- each frame -------------------------------------------------------------------------

    def frame(self, capture: bool, picture) -> State:
        """A frame begins: whether it is read back (`capture`) and its picture (anything that
        compares equal while the picture stays the same; None: none yet). Returns its state."""
        self.capture = capture
        if picture != self.picture:
            self.accumulated, self.picture = 0, picture
        state = self._update()
        if state is State.COMPILING:
            self.shown = True  # this frame says "compiling": the next one builds
        self.adding = self.settled() is State.ACCUMULATING and picture is not None
        return state

    def drawn(self) -> State:
        """The frame is drawn: its samples counted (to CONVERGED at the cap), a capture done."""
        if self.adding:
            self.accumulated += 1
            self.adding = False
        self.capture = False
        return self._update()

    @property
    def samples(self) -> int:
        """The frames in the picture shown: those accumulated, this frame's included."""
        return self.accumulated + self.adding

    @property
    def completes(self) -> bool:
        """Whether this frame's samples make the picture converged (the window then idles)."""
        return self.adding and self.samples >= self.cap

    @property
    def converging(self) -> bool:
        """Whether another frame adds samples (a paused window then asks for it)."""
        return self.settled() is State.ACCUMULATING
