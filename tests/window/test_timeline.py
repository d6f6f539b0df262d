"""The timeline's numbers (window/timeline.py): the seamless period of a scene, held to the seed's
field in float64 numpy (harness/seed_reference.py) at camera-relative points, and the one-line
reason where there is none; a range's frames (scene/clip.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from harness import seed_reference as seed
from wgpu_lattice.scene.camera import view_at
from wgpu_lattice.scene.clip import Clip, range_frames
from wgpu_lattice.scene.model import Scene, load
from wgpu_lattice.window.timeline import seamless

RNG = np.random.default_rng(36)
POINTS = RNG.uniform(-3.0, 3.0, (4000, 3)) + (0.0, 0.0, 4.0)  # in front of the camera, relative to it


def scene(**tables) -> Scene:
    return Scene.from_dict(tables, name="t")


def still_lattice(p: np.ndarray, angle: float) -> np.ndarray:
    """The lattice with no twist along z and no variation (outer frames of 0.35), turned by `angle`
    about z, in float64: the field a scene of twist = 0, variation = 0 traces."""
    c, s = math.cos(angle), math.sin(angle)
    q = np.stack([p[:, 0] * c + p[:, 1] * s, -p[:, 0] * s + p[:, 1] * c, p[:, 2]], axis=1)
    outer = seed.sd_box_frame(seed.glsl_mod(q, 1.0) - 0.5, 0.35, seed.OUTER_THICKNESS)
    c2 = seed.glsl_mod(q, 0.5) - 0.25
    turned = np.stack([seed.SQ * (c2[:, 0] + c2[:, 1]), seed.SQ * (c2[:, 1] - c2[:, 0]), c2[:, 2]], axis=1)
    return np.minimum(outer, seed.sd_box_frame(turned, seed.INNER_SIZE, seed.INNER_THICKNESS))


def test_the_seed_s_lattice_seen_from_a_still_camera_repeats_after_8_pi():
    found = seamless(scene(camera={"speed": 0.0}, effects={"colour": False}))
    assert found.period == pytest.approx(8.0 * math.pi, rel=1e-15)
    assert found.line == "seamless loop every 25.133 s (J)"
    for t in (0.0, 3.7, 1000.25):  # the seed's field (its spin 0.25, its pulse 3, its hash) at T and T + P
        np.testing.assert_allclose(seed.lattice(POINTS, t + found.period), seed.lattice(POINTS, t), atol=1e-9)
        # and not sooner: half the period, or a quarter turn, moves it
        for sooner in (found.period / 2, 2.0 * math.pi, 2.0 * math.pi / 3.0):
            assert np.abs(seed.lattice(POINTS, t + sooner) - seed.lattice(POINTS, t)).max() > 1e-3


def test_with_the_colour_the_still_lattice_waits_for_its_drift_too():
    found = seamless(scene(camera={"speed": 0.0}))
    assert found.period == pytest.approx(40.0 * math.pi, rel=1e-15)
    base = view_at(scene(camera={"speed": 0.0}), 2.0)
    later = view_at(scene(camera={"speed": 0.0}), 2.0 + found.period)
    # the phases the shader takes, reduced in float64: the colour's drift and the pulse come round
    assert math.remainder(later.drift - base.drift, 2.0 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert math.remainder(later.pulse - base.pulse, 2.0 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert math.remainder(later.twist - base.twist, 2.0 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_a_flight_through_cells_that_do_not_vary_repeats_after_whole_cells_and_a_quarter_turn():
    spin = math.pi / 8.0  # a quarter turn in 4 s; the camera crosses a cell a second
    flying = scene(geometry={"twist": 0.0, "variation": 0.0, "twist_spin": spin}, effects={"colour": False})
    found = seamless(flying)
    assert found.period == pytest.approx(4.0, rel=1e-12)
    assert seamless(flying, flight_speed=0.5).period == pytest.approx(4.0, rel=1e-12)  # 2 cells in 4 s
    for t in (0.5, 17.0):
        now, later = view_at(flying, t), view_at(flying, t + found.period)
        assert later.z_cell - now.z_cell == 4 and later.eye == pytest.approx(now.eye, abs=1e-12)
        # the field about the camera, in float64: the same after the period, not after a second
        at = [POINTS + (0.0, 0.0, v.z_cell + v.eye[2]) for v in (now, later)]
        np.testing.assert_allclose(still_lattice(at[1], spin * (t + 4.0)), still_lattice(at[0], spin * t), atol=1e-9)
        sooner = POINTS + (0.0, 0.0, now.z_cell + now.eye[2] + 1.0)
        assert np.abs(still_lattice(sooner, spin * (t + 1.0)) - still_lattice(at[0], spin * t)).max() > 1e-3


@pytest.mark.parametrize(
    ("tables", "flight_speed", "line"),
    [
        (
            {},
            1.0,
            "no seamless loop: the cells vary in size (variation 0.03): a flight never repeats",
        ),
        (
            {"geometry": {"variation": 0.0, "twist_spin": 0.0}, "effects": {"colour": False}},
            1.0,
            "no seamless loop: the flight through a cell (every 1 s) and the twist along z (every 41.89 s) never "
            "come round together",
        ),
        (
            {"geometry": {"variation": 0.0, "twist": 0.0}, "effects": {"colour": False}},
            1.0,
            "no seamless loop: the flight through a cell (every 1 s) and a quarter turn of the spin (every 6.283 s) "
            "never come round together",
        ),
        (
            {"geometry": {"variation": 0.0, "twist": 0.0, "twist_spin": 0.0}, "effects": {"colour": True}},
            1.0,
            "no seamless loop: the flight through a cell (every 1 s) and the colour's drift (every 43.33 s) never "
            "come round together",
        ),
        (
            {"geometry": {"kind": "sphere"}},
            1.0,
            "no seamless loop: the camera flies away from the sphere: its picture never repeats",
        ),
        (
            {"camera": {"speed": 0.0}, "geometry": {"twist_spin": 1e-3}, "effects": {"colour": False}},
            1.0,
            "no seamless loop: the picture repeats only every 6283 s, over an hour",
        ),
    ],
)
def test_a_scene_that_never_repeats_says_why_in_one_line(tables, flight_speed, line):
    found = seamless(scene(**tables), flight_speed)
    assert (found.period, found.line) == (None, line)


def test_a_still_picture_loops_over_any_range():
    for name in ("lambert-sphere", "sdf-slice", "normals"):
        assert seamless(load(name)) == seamless(load("lambert-sphere"))
        assert seamless(load(name)).period == 0.0
        assert seamless(load(name)).line == "the picture does not change with time: any range loops"


def test_a_field_file_that_reads_its_time_has_no_known_period(tmp_path):
    files = {
        "moving": "fn sdf(p: vec3f, t: f32) -> f32 { if (t > 1.0) { return 1.0; } return length(p) - 1.0; }",
        "still": "// t is not read\nfn sdf(p: vec3f, t: f32) -> f32 { return length(p) - 1.0; }",
        "painted": "fn sdf(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }\n"
        "fn colour(p: vec3f, time: f32) -> vec3f { return vec3f(sin(time)); }",
        "sneaky": "fn sdf(p: vec3f, t: f32) -> f32 { return length(p) - 1.0 + 0.1 * sin(frame.time); }",
    }
    for name, text in files.items():
        (tmp_path / f"{name}.wgsl").write_text(text + "\n")

    def found(name, **tables):
        tables = {"camera": {"speed": 0.0}, "effects": {"colour": False}, **tables}
        return seamless(scene(geometry={"wgsl": str(tmp_path / f"{name}.wgsl")}, **tables))

    for name in ("moving", "painted", "sneaky"):
        assert (found(name).period, found(name).line) == (
            None,
            f"no seamless loop: the field file {name}.wgsl moves with time: its period is unknown",
        )
    assert found("still").period == 0.0
    assert found("still", effects={"colour": True}).period == pytest.approx(20.0 * math.pi)  # the tint drifts
    assert found("still", camera={"speed": 1.0}).line == (
        "no seamless loop: the camera flies through still.wgsl, whose repeat along z is unknown"
    )


@pytest.mark.parametrize(
    ("start", "end", "fps", "frames"),
    [
        (1.0, 1.2, 24.0, 5),
        (0.0, 1.0, 30.0, 30),
        (2.0, 2.0 + 8 * math.pi, 30.0, 754),
        (0.1, 0.3, 10.0, 2),
        (5.0, 5.001, 30.0, 1),
    ],
)
def test_a_range_holds_the_frames_before_its_end(start, end, fps, frames):
    assert range_frames(start, end, fps) == frames
    clip = Clip.over(start, end, fps)
    assert (clip.time, clip.fps, clip.first, clip.frames) == (start, fps, 0, frames)
    assert clip.time_of(clip.last) < end <= clip.time_of(clip.end) + 1e-9


def test_a_range_that_does_not_end_after_it_starts_is_refused():
    with pytest.raises(ValueError, match=r"a range ends after it starts, got 2\.0 \.\. 1\.0"):
        Clip.over(2.0, 1.0)
