"""The window's playback state, on a clock the test moves by hand."""

import math

import pytest

from tests.window.offscreen import Clock
from wgpu_lattice.scene.camera import Pose
from wgpu_lattice.window.playback import PITCH_LIMIT, SPEEDS, Playback


@pytest.fixture
def clock():
    return Clock()


@pytest.fixture
def play(clock):
    return Playback(clock_fn=clock)


def test_time_runs_with_the_clock_and_stands_still_while_paused(play, clock):
    clock.now += 2.5
    assert play.time == 2.5
    assert play.toggle_pause() is True
    clock.now += 10.0
    assert play.time == 2.5
    assert play.toggle_pause() is False
    clock.now += 1.0
    assert play.time == 3.5


def test_steps_are_a_frame_while_paused_and_a_second_while_playing(play, clock):
    play.step(+1)
    assert play.time == 1.0
    play.step(-1, big=True)
    assert play.time == -9.0
    play.toggle_pause()
    play.step(+1)
    assert play.time == pytest.approx(-9.0 + 1 / 60)
    play.step(-1, big=True)
    assert play.time == pytest.approx(-9.0 + 1 / 60 - 10 / 60)


def test_reset_goes_back_to_the_start_and_keeps_the_pause(clock):
    play = Playback(start=4.0, clock_fn=clock)
    clock.now += 3.0
    play.toggle_pause()
    play.change_speed(+1)
    play.look(50, 20, 100, 60)
    play.reset()
    assert (play.time, play.speed, play.yaw, play.pitch, play.paused) == (4.0, 1.0, 0.0, 0.0, True)
    assert play.pose() == Pose()


def test_the_default_pose_is_the_scene_s_own_camera(play, clock):
    clock.now += 7.0
    assert play.pose() == Pose(flight=None, yaw=0.0, pitch=0.0)


def test_flight_speed_moves_the_camera_faster_without_a_jump(play, clock):
    clock.now += 4.0
    assert play.change_speed(+1) == 2.0
    assert play.flight() == 4.0  # no jump when the speed changes
    clock.now += 1.0
    assert (play.time, play.pose().flight) == (5.0, 6.0)
    play.change_speed(-2)
    clock.now += 2.0
    assert (play.time, play.flight()) == (7.0, 7.0)  # 2 s at half speed: 1 unit on
    # stepping time moves the camera at the current speed
    play.step(+1)
    assert (play.time, play.pose().flight) == (8.0, 7.5)


def test_flight_speed_stops_at_the_ends(play):
    for _ in range(20):
        play.change_speed(+1)
    assert play.speed == SPEEDS[-1] == 16.0
    for _ in range(20):
        play.change_speed(-1)
    assert play.speed == SPEEDS[0] == 1 / 16


def test_a_fixed_step_runs_time_frame_by_frame(play, clock):
    clock.now += 2.0
    play.fixed_step(30.0)
    times = []
    for _ in range(4):
        times.append(play.time)
        clock.now += 5.0  # however slow the window is
        play.advance()
    assert times == [2.0, 2.0 + 1 / 30, 2.0 + 2 / 30, 2.0 + 3 / 30]
    play.toggle_pause()
    play.advance()
    assert play.time == 2.0 + 4 / 30
    play.toggle_pause()
    play.fixed_step(None)
    clock.now += 1.0
    assert play.time == pytest.approx(3.0 + 4 / 30)


def test_dragging_the_window_height_turns_by_the_field_of_view(play):
    play.look(90, 0, 90, 60)
    assert play.yaw == pytest.approx(math.radians(60))
    play.look(0, -45, 90, 60)  # up the screen: look up
    assert play.pitch == pytest.approx(math.radians(30))
    play.look(0, -900, 90, 60)
    assert play.pitch == PITCH_LIMIT
    play.look(-90 * 7, 0, 90, 60)  # yaw wraps into (-pi, pi]
    assert -math.pi <= play.yaw <= math.pi
    assert play.pose().yaw == play.yaw and play.pose().pitch == play.pitch


def test_time_stays_within_the_range_the_renderer_takes(play, clock):
    """Set, stepped, run or recorded past +-1e12 s, time is held at the end of the range, and the
    flight with it (camera.FLIGHT_LIMIT), so every frame is one the renderer draws."""
    from wgpu_lattice.scene.camera import FLIGHT_LIMIT

    assert play.set_time(5e15) == 1e12 and play.time == 1e12
    play.step(1, big=True)
    clock.now += 100.0
    assert play.time == 1e12
    play.fixed_step(30.0)
    for _ in range(10):
        play.advance()
    assert play.time == 1e12
    play.fixed_step(None)
    assert play.set_time(-math.inf) == -1e12
    for _ in range(12):  # the flight runs ahead of time at 16x, then back and forth
        play.change_speed(8)
        play.set_time(1e12)
        play.change_speed(-8)
        play.set_time(-1e12)
    assert abs(play.pose().flight) == FLIGHT_LIMIT
    with pytest.raises(ValueError, match="^T must be a number of seconds, got nan"):
        play.set_time(math.nan)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_wheel_or_drag_that_is_not_finite_changes_nothing(play, bad):
    """Whatever a backend sends, the view stays one the renderer draws (camera.Pose refuses NaN)."""
    play.look(bad, 3.0, 100.0, 60.0)
    play.look(3.0, bad, 100.0, 60.0)
    assert play.scroll(bad) == 1.0
    assert (play.yaw, play.pitch, play.speed) == (0.0, 0.0, 1.0)
    play.pose()
    assert play.scroll(-1e300) == SPEEDS[-1] and play.scroll(1e300) == SPEEDS[0]


def test_the_loop_range_is_played_round(play, clock):
    clock.now += 2.0
    assert play.mark_in() == "loop in at T = 2.000 s"
    clock.now += 1.5
    assert play.mark_out() == "loop range T = 2.000 .. 3.500 s"
    assert play.loop == (2.0, 3.5)
    clock.now += 0.25  # past out: on from in, as far as it went past
    assert play.time == pytest.approx(2.25)
    clock.now += 1.5 * 7  # seven rounds later, the same place
    assert play.time == pytest.approx(2.25)
    assert play.flight() == play.time  # the camera comes round with it
    play.fixed_step(10.0)  # a recording's fixed step comes round the same way
    for _ in range(13):
        play.advance()
    assert play.time == pytest.approx(2.05)
    play.fixed_step(None)
    play.clear_loop()
    clock.now += 5.0
    assert play.loop is None and play.time == pytest.approx(7.05)


def test_an_out_point_before_the_in_point_is_refused_and_an_in_point_keeps_the_out(play, clock):
    clock.now += 3.0
    play.mark_in()
    play.set_time(1.0)
    assert play.mark_out() == "loop out not set: T = 1.000 s is not after the in point, T = 3.000 s"
    assert play.loop is None and play.loop_in == 3.0
    play.set_time(4.0)
    play.mark_out()
    play.set_time(5.0)  # past out: 3 + (5 - 3) mod 1
    assert play.time == pytest.approx(3.0)
    play.toggle_pause()
    play.set_time(3.5)
    assert play.mark_in() == "loop range T = 3.500 .. 4.000 s"
    play.set_time(0.5)  # before in: played on into the range
    assert play.mark_in() == "loop range T = 0.500 .. 4.000 s"
    assert play.loop == (0.5, 4.0)
    with pytest.raises(ValueError, match="a loop range ends after it starts"):
        play.set_loop(2.0, 2.0)


def test_without_an_in_point_the_out_point_makes_a_range_from_the_start(play):
    play.toggle_pause()
    play.set_time(2.5)
    assert play.mark_out() == "loop range T = 0.000 .. 2.500 s"
    assert play.loop == (0.0, 2.5)
