"""The window's frame loop as states (window/states.py): the moves a user causes, with no window.

Each test drives FrameStates as the window does: what happened (a pause, a drag, a switch, a
build, a close) and, as each frame begins and ends, frame() and drawn()."""

import pytest

from wgpu_lattice.window.states import MOVES, FrameStates, State, StateError

CAP = 3  # frames to a converged picture (the window's is ACCUMULATE_CAP, 64)
PICTURE = (0.0, "pose", "renderer", (160, 90))  # time, view, pipeline and size: one picture


def frames(states: FrameStates, n: int, picture=PICTURE, capture: bool = False) -> list[State]:
    """`n` frames drawn; each one's state as it began."""
    seen = []
    for _ in range(n):
        seen.append(states.frame(capture, picture))
        states.drawn()
    return seen


def playing() -> FrameStates:
    """A window of its own as it opens: a "compiling" frame, the build, a frame playing."""
    states = FrameStates(cap=CAP)
    assert states.state is State.COMPILING and not states.compile_due()
    assert states.frame(False, None) is State.COMPILING  # black, saying "compiling ..."
    states.drawn()
    assert states.compile_due()  # the next frame builds
    assert states.built(True) is State.PLAYING
    assert frames(states, 2) == [State.PLAYING, State.PLAYING]
    return states


def converged() -> FrameStates:
    states = playing()
    assert states.pause(True) is State.ACCUMULATING
    assert frames(states, CAP) == [State.ACCUMULATING] * CAP
    assert states.state is State.CONVERGED and states.accumulated == CAP and not states.converging
    return states


def test_a_window_opens_compiling_then_plays():
    states = playing()
    assert not states.compile_due() and states.accumulated == 0  # playing adds no samples


def test_pausing_accumulates_to_the_cap_and_then_the_picture_is_converged():
    states = playing()
    states.pause(True)
    assert states.converging
    states.frame(False, PICTURE)
    assert states.samples == 1  # the picture this frame shows (the title, S) holds its samples too
    states.drawn()
    assert (states.state, states.accumulated) == (State.ACCUMULATING, 1)
    frames(states, CAP - 1)
    assert (states.state, states.accumulated) == (State.CONVERGED, CAP)
    # a key, a reload or the overlay asks for a frame: the converged picture, nothing added
    assert frames(states, 2) == [State.CONVERGED, State.CONVERGED] and states.accumulated == CAP


def test_space_while_converged_plays_and_a_step_accumulates_again():
    states = converged()
    assert states.pause(False) is State.PLAYING
    assert frames(states, 1) == [State.PLAYING]
    states = converged()
    stepped = (1.0 / 60.0,) + PICTURE[1:]  # Right while paused: another time, another picture
    assert states.frame(False, stepped) is State.ACCUMULATING and states.accumulated == 0
    states.drawn()
    assert states.accumulated == 1


def test_a_drag_while_paused_renders_fresh_frames_and_the_release_accumulates_again():
    states = converged()
    assert states.drag(True) is State.DRAGGED
    assert frames(states, 2) == [State.DRAGGED, State.DRAGGED] and states.accumulated == 0
    assert states.drag(False) is State.ACCUMULATING
    assert frames(states, CAP)[-1] is State.ACCUMULATING and states.state is State.CONVERGED


def test_a_capture_is_one_frame_of_the_state_under_it():
    states = playing()
    assert states.frame(True, PICTURE) is State.CAPTURING and states.settled() is State.PLAYING
    assert states.drawn() is State.PLAYING
    states = converged()
    assert states.frame(True, PICTURE) is State.CAPTURING and states.settled() is State.CONVERGED
    assert states.drawn() is State.CONVERGED and states.accumulated == CAP  # copied out, nothing added
    states.pause(False)
    states.pause(True)
    assert states.frame(True, PICTURE) is State.CAPTURING and states.settled() is State.ACCUMULATING
    assert states.drawn() is State.ACCUMULATING and states.accumulated == 1  # its samples counted


def test_a_switch_shows_compiling_over_the_picture_then_builds():
    states = converged()
    assert states.switch() is State.COMPILING and not states.compile_due()
    assert states.frame(False, PICTURE) is State.COMPILING and states.settled() is State.CONVERGED
    states.drawn()
    assert states.compile_due()
    assert states.built(False) is State.CONVERGED  # it failed: the last good picture, as it was
    states.switch()
    frames(states, 1)
    assert states.built(True) is State.ACCUMULATING and states.accumulated == 0  # a new picture


@pytest.mark.parametrize("state", list(State))
def test_the_window_closes_from_any_state_and_nothing_moves_it_after(state):
    states = reach(state)
    assert states.state is state
    err = RuntimeError("the window at 99999x99999 is larger than the adapter renders")
    first = None if state is State.CLOSING else err  # closed by Esc already: no error
    assert states.close(err) is State.CLOSING and states.why is first
    assert states.close() is State.CLOSING and states.why is first  # the first close's reason is kept
    assert states.pause(not states.paused) is State.CLOSING
    assert states.frame(True, PICTURE) is State.CLOSING
    with pytest.raises(StateError):
        states.move(State.PLAYING)


def reach(state: State) -> FrameStates:
    """A FrameStates in `state`, reached as a user would."""
    if state is State.COMPILING:
        return FrameStates(cap=CAP)
    if state is State.PLAYING:
        return playing()
    if state is State.CONVERGED:
        return converged()
    if state is State.CLOSING:
        states = playing()
        states.close()
        return states
    states = converged()
    if state is State.DRAGGED:
        states.drag(True)
    elif state is State.ACCUMULATING:
        states.frame(False, (2.0,) + PICTURE[1:])
    else:
        states.frame(True, PICTURE)
    return states


def test_a_move_the_table_does_not_have_raises():
    states = playing()
    with pytest.raises(StateError, match="no move from playing to converged"):
        states.move(State.CONVERGED)  # a converged picture only by accumulating
    assert states.state is State.PLAYING
    assert all(State.CONVERGED not in MOVES[s] for s in (State.PLAYING, State.DRAGGED))
    assert MOVES[State.CLOSING] == frozenset()
