"""The free camera (window/free_camera.py): held keys fly it along its look at its speed, by the
clock; its place is float64, so a million units out it moves as steadily as near the origin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness import hard_cases
from tests.window.offscreen import Clock
from wgpu_lattice.render import uniforms
from wgpu_lattice.scene import camera
from wgpu_lattice.scene.model import load
from wgpu_lattice.window.free_camera import FAST, SPEEDS, FreeCamera
from wgpu_lattice.window.playback import Playback


def flown(position=(0.0, 0.0, 0.0), yaw=0.0, pitch=0.0, speed=2.0):
    tick = Clock()
    return FreeCamera(position, yaw, pitch, speed, tick), tick


def test_held_keys_fly_along_the_look_at_the_speed_by_the_clock():
    free, tick = flown()
    free.hold("w", True)
    tick.now += 0.5
    assert free.position() == (0.0, 0.0, 1.0)  # 2 units/s for 0.5 s, straight ahead (+z)
    free.hold("w", False)
    tick.now += 3.0
    assert free.position() == (0.0, 0.0, 1.0)  # let go: it stays
    free.hold("d", True)
    free.hold("PageUp", True)  # keys held together add up
    tick.now += 0.25
    assert free.position() == (0.5, 0.5, 1.0)
    free.stop()
    free.hold("Shift", True)
    free.hold("s", True)
    tick.now += 0.125
    assert free.position() == (0.5, 0.5, 1.0 - 2.0 * FAST * 0.125)
    assert free.hold("q", True) is False and free.moving


def test_forward_follows_the_look_and_the_sides_stay_level():
    free, tick = flown(yaw=math.pi / 2, pitch=0.5)  # looking right (+x) and up
    free.hold("ArrowUp", True)
    tick.now += 1.0
    x, y, z = free.position()
    assert x == pytest.approx(2.0 * math.cos(0.5)) and y == pytest.approx(2.0 * math.sin(0.5)) and abs(z) < 1e-12
    free.stop()
    start = free.position()
    free.hold("ArrowLeft", True)
    tick.now += 1.0
    moved = np.subtract(free.position(), start)
    np.testing.assert_allclose(moved, (0.0, 0.0, 2.0), atol=1e-12)  # left of +x is +z; no climb


def test_a_turn_or_a_new_speed_mid_flight_keeps_the_way_flown_so_far():
    free, tick = flown()
    free.hold("w", True)
    tick.now += 1.0
    free.look(100.0, 0.0, 100.0, 90.0)  # a drag of one window height: a quarter turn right
    assert free.yaw == pytest.approx(math.pi / 2)
    tick.now += 1.0
    np.testing.assert_allclose(free.position(), (2.0, 0.0, 2.0), atol=1e-12)
    assert free.scroll(-100.0) == 4.0  # one notch away from the user: twice as fast
    tick.now += 1.0
    np.testing.assert_allclose(free.position(), (6.0, 0.0, 2.0), atol=1e-12)
    for _ in range(40):
        free.scroll(100.0)
    assert free.speed == SPEEDS[0]
    free.look(0.0, -1e9, 100.0, 90.0)
    assert free.pitch == pytest.approx(math.radians(85.0))  # no further up than the flight's look


def test_the_place_stays_within_what_a_scene_file_holds():
    free, tick = flown(position=(999.0, 0.0, 0.0), yaw=math.pi / 2, speed=4096.0)
    free.hold("w", True)
    tick.now += 10.0
    x, y, z = free.position()
    assert x == 1000.0 and y == 0.0
    camera.Pose(position=(x, y, z))  # a pose it may be saved as


def test_a_million_units_out_it_moves_as_a_float64_reference_says():
    """Steps of 1/1000 unit a million units out: the place is float64 and the uniform's eye the
    offset within its cell, each step 1/1000 in float32 too (a float32 z there moves in 1/16ths)."""
    z0 = 1e6 + 0.25
    free, tick = flown(position=(0.5, -0.25, z0), speed=1.0 / 8)
    scene = load("lattice")
    eyes = []
    for k in range(10):
        position = free.position()
        assert position == pytest.approx((0.5, -0.25, z0 + k / 1000.0), rel=0, abs=1e-9)  # float64's ulp: 1.2e-10
        view = camera.view_at(scene, 3.0, free.pose())
        u = uniforms.frame_uniforms(view, (96, 54), scene.tracing(54))
        assert view.z_cell == 1_000_000
        eyes.append(u["eye"].astype(np.float64))
        free.hold("w", True)
        tick.now += 0.008  # 1/1000 unit at 1/8 unit a second
        free.hold("w", False)
    reference = np.array([(0.5, -0.25, 0.25 + k / 1000.0) for k in range(10)])
    np.testing.assert_allclose(eyes, reference, rtol=0, atol=1e-7)
    assert np.float32(z0) == np.float32(z0 + 0.009)  # what float32 alone would have shown: no move


@pytest.fixture(scope="module")
def lattice():
    return hard_cases.renderer(z=0.0)


def frame_from(renderer, position, yaw=0.4, pitch=-0.2, time=1.0):
    renderer.render(time, pose=camera.Pose(yaw=yaw, pitch=pitch, position=position))
    return renderer.read()[..., :3].astype(int)


def test_frames_a_million_units_out_move_as_steadily_as_near_ones(lattice):
    """The free camera a million units out (where the z phases are those of z = 0), turned off the
    axis, sees a picture as bright as near the origin (within 10%, measured 3%: only the hashed
    frame sizes differ), and a step of 1/100 unit changes its frame as much as there (within 2x,
    measured 0.77x): no float32 jumps, which would give no change or one of 1/16 unit."""
    far_z = hard_cases.same_phase_z(1e6)

    def change(z):
        a = frame_from(lattice, (0.2, -0.1, z + 0.3))
        b = frame_from(lattice, (0.2, -0.1, z + 0.31))
        return a, np.abs(a - b).mean()

    near, near_change = change(0.0)
    far, far_change = change(far_z)
    assert hard_cases.luminance(far) == pytest.approx(hard_cases.luminance(near), rel=0.10)
    assert near_change > 0.2
    assert 0.5 < far_change / near_change < 2.0


def test_while_recording_it_flies_on_the_recording_s_fixed_step():
    """A recording runs time on 1/fps a frame however slowly the window draws: the free camera
    flies on the same step (its place in frame k of the video is k/fps of flight), and by the wall
    clock again, without a jump, once the recording stops."""
    tick = Clock()
    play = Playback(clock_fn=tick)
    free = FreeCamera((0.0, 0.0, 0.0), speed=1.0, clock_fn=play.motion_clock)
    free.hold("w", True)
    tick.now += 0.5
    assert free.position() == (0.0, 0.0, 0.5)
    play.fixed_step(30.0)  # L starts
    for _ in range(30):  # 30 frames, each 1/3 s of wall clock: a slow window
        tick.now += 1.0 / 3.0
        play.advance()
    assert free.position() == pytest.approx((0.0, 0.0, 1.5))  # 1 s of video, not 10 s of wall clock
    play.fixed_step(None)  # L stops
    assert free.position() == pytest.approx((0.0, 0.0, 1.5))
    tick.now += 0.25
    assert free.position() == pytest.approx((0.0, 0.0, 1.75))
