"""The camera's pose: the scene's own path by default (to the bit), turned and moved by the window."""

import math

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.render import uniforms
from wgpu_lattice.scene import camera
from wgpu_lattice.scene.model import load

SIZE = (96, 54)


def axes(view):
    return np.array(view.axes)


def test_default_pose_is_the_fixed_axes_to_the_bit():
    scene = load("lattice")
    u = uniforms.frame_uniforms(camera.view_at(scene, 3.0), SIZE, scene.tracing(SIZE[1]))
    for name, axis in zip(("right", "up", "forward"), camera.AXES, strict=True):
        assert u[name].tobytes() == np.array(axis, dtype="<f4").tobytes(), name
    assert camera.view_at(scene, 3.0, camera.Pose()) == camera.view_at(scene, 3.0)


@pytest.mark.parametrize("yaw, pitch", [(0.3, 0.0), (0.0, -0.4), (1.2, 0.7), (-2.5, 1.4)])
def test_turned_axes_stay_orthonormal_and_right_handed(yaw, pitch):
    right, up, forward = axes(camera.view_at(load("lattice"), 0.0, camera.Pose(yaw=yaw, pitch=pitch)))
    m = np.stack([right, up, forward])
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(np.cross(right, up), forward, atol=1e-12)
    assert right[1] == 0.0  # no roll: the horizon stays level
    assert math.isclose(math.atan2(forward[0], forward[2]), yaw) and math.isclose(math.asin(forward[1]), pitch)


def test_flight_time_moves_the_camera_along_its_path():
    scene = load("lattice")
    ahead = camera.view_at(scene, 2.0, camera.Pose(flight=7.25))
    assert (ahead.z_cell, ahead.eye) == (7, (0.0, 0.0, 0.25))
    # the time phases stay the scene time's
    assert ahead.twist == camera.view_at(scene, 2.0).twist and ahead.pulse == camera.view_at(scene, 2.0).pulse


def test_looking_right_moves_the_sphere_left():
    renderer = Renderer("lambert-sphere", SIZE)

    def sphere_x(pose):
        renderer.render(0.0, pose=pose)
        lit = renderer.read()[..., :3].mean(axis=-1) > 90  # the background is about 40
        return np.nonzero(lit)[1].mean()

    ahead = sphere_x(None)
    assert abs(ahead - SIZE[0] / 2) < 3
    assert sphere_x(camera.Pose(yaw=0.2)) < ahead - 5
    assert sphere_x(camera.Pose(yaw=-0.2)) > ahead + 5
