"""Scene files written by scene/writer.py: every built-in scene reads back equal, floats to the bit;
a view (pose and time) in the file renders the frame the Renderer gives with that pose; mistakes
in a view are one line."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from wgpu_lattice.cli import main
from wgpu_lattice.scene import camera
from wgpu_lattice.scene.camera import Pose
from wgpu_lattice.scene.model import builtin_names, load
from wgpu_lattice.scene.rules import SceneError
from wgpu_lattice.scene.writer import to_toml

SIZE = (96, 54)


def written(tmp_path, scene, name=None, **view):
    path = tmp_path / f"{name or scene.name}.toml"
    path.write_text(to_toml(scene, **view), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_scene_reads_back_equal(tmp_path, name):
    scene = load(name)
    assert load(written(tmp_path, scene)) == scene


def test_knobs_a_preset_and_awkward_values_read_back_to_the_bit(tmp_path):
    base = load("sdf-slice").with_knobs(max_steps=321, epsilon=0.1 + 0.2, render_scale=1 / 3).with_quality("high")
    import dataclasses

    scene = dataclasses.replace(
        base,
        description='tab\there, "quotes", back\\slash, newline\n, bell \x07, del \x7f, é',
        camera={**base.camera, "z": 123456789.123456789, "fov": 1 / 7 * 100},
    )
    back = load(written(tmp_path, scene))
    assert back == scene
    assert back.camera["z"] == 123456789.123456789 and back.quality["epsilon"] == 0.1 + 0.2
    # the preset's knobs stay the preset's: another preset still changes them, the scene's own do not
    assert back.with_quality("low").quality["max_steps"] == 321
    assert back.with_quality("low").quality["thick_step"] == 0.005
    assert back.with_quality("reference").quality["samples"] == 16


def test_a_view_reads_back_as_its_pose_and_time(tmp_path):
    pose = Pose(flight=7.25 + 1e-9, yaw=-0.3, pitch=0.1 + 0.2)
    scene = load(written(tmp_path, load("lattice"), "view", pose=pose, time=5.5))
    assert scene.time == 5.5 and camera.Pose.from_dict(scene.pose) == pose
    assert camera.scene_pose(scene, 5.5) == pose  # at its own time, the view exactly
    # later the camera flies on from there at its path's speed; the turn stays
    assert camera.view_at(scene, 6.5) == camera.view_at(load("lattice"), 6.5, Pose(8.25 + 1e-9, -0.3, 0.1 + 0.2))
    # written again, it is the same file
    assert to_toml(scene) == (tmp_path / "view.toml").read_text(encoding="utf-8")


def test_a_free_camera_view_reads_back_and_stays_there_as_time_runs(tmp_path):
    pose = Pose(yaw=0.4, pitch=-0.1, position=(0.25, -0.5, 1e6 + 0.1))
    scene = load(written(tmp_path, load("lattice"), "free", pose=pose, time=2.0))
    assert "\nx = 0.25\ny = -0.5\nz = 1000000.1\n" in (tmp_path / "free.toml").read_text(encoding="utf-8")
    assert camera.Pose.from_dict(scene.pose) == pose and camera.scene_pose(scene, 9.0) == pose
    later = camera.view_at(scene, 9.0)
    assert (later.z_cell, later.eye) == (1_000_000, (0.25, -0.5, 1e6 + 0.1 - 1_000_000))
    assert later.twist == camera.view_at(load("lattice"), 9.0).twist  # time runs: the twist spins on


@pytest.mark.parametrize(
    "pose, message",
    [
        ({"position": (1001.0, 0.0, 0.0)}, r"x and y within \+-1000"),
        ({"position": (0.0, 0.0, float("nan"))}, "Pose position must be"),
        ({"position": (0.0, 1.0)}, "Pose position must be"),
        ({"flight": 1.0, "position": (0.0, 0.0, 1.0)}, "a flight .* or a position, not both"),
    ],
)
def test_a_pose_that_no_file_could_hold_is_refused(pose, message):
    with pytest.raises(ValueError, match=message):
        Pose(**pose)


def _png(path) -> np.ndarray:
    return np.asarray(Image.open(path))


def test_a_view_file_renders_the_frame_of_its_pose(tmp_path, capsys):
    from wgpu_lattice.render.renderer import Renderer

    scene = load("lattice")
    pose, time = Pose(flight=3.0, yaw=0.35, pitch=-0.2), 2.0
    view = written(tmp_path, scene, "view", pose=pose, time=time)
    out = tmp_path / "view.png"
    size = f"{SIZE[0]}x{SIZE[1]}"
    assert main(["render", "--scene", str(view), "--size", size, "-q", "-o", str(out)]) == 0, capsys.readouterr()
    renderer = Renderer(scene, SIZE)
    renderer.render(time, pose=pose)
    expected = renderer.read()
    assert np.array_equal(_png(out), expected)
    renderer.render(time)  # the scene's own camera: another picture, so the test can tell
    assert not np.array_equal(renderer.read(), expected)
    # an explicit --time wins over the file's
    later = tmp_path / "later.png"
    assert main(["render", "--scene", str(view), "--size", size, "--time", "2.5", "-q", "-o", str(later)]) == 0
    renderer.render(2.5, pose=Pose(flight=3.5, yaw=0.35, pitch=-0.2))
    assert np.array_equal(_png(later), renderer.read())


@pytest.mark.parametrize(
    "text, message",
    [
        ("[pose]\nflight = 2.0\n", "pose.flight is the camera's place at the view's time: give a top-level time"),
        ("time = 1.0\n[pose]\nyaw = 9.0\n", "pose.yaw = 9.0: out of range"),
        ("time = 1.0\n[pose]\npitch = 'up'\n", "pose.pitch = 'up': expected a number"),
        ("time = 1.0\n[pose]\nroll = 0.1\n", "unknown key pose.'roll'"),
        ("time = nan\n", "time = nan: out of range"),
        ("time = 1.0\npose = 3\n", "pose = 3: expected a table [pose]"),
        ("[pose]\nx = 1.0\n", "pose.x is the free camera's place: give pose.z too"),
        ("time = 1.0\n[pose]\nflight = 1.0\nz = 3.0\n", "pose.flight and pose.z are two places for the camera"),
        ("[pose]\nz = 1.0\nx = 5000.0\n", "pose.x = 5000.0: out of range"),
        ("[pose]\nz = 1e13\n", "pose.z = 10000000000000.0: out of range"),
    ],
)
def test_a_bad_view_is_one_line(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneError) as err:
        load(path)
    first, source, caret = err.value.lines()  # at its line of the file, shown with a caret
    assert first.startswith(f"{path}:") and message in first and source.strip() and caret.endswith("^")


def test_a_flight_without_a_time_is_refused_when_written():
    with pytest.raises(SceneError, match="give the time too"):
        to_toml(load("lattice"), pose=Pose(flight=1.0))
