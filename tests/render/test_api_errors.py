"""What the Python API refuses, naming the argument: times and points the probes and the
Renderer cannot answer for, sizes that are not two positive integers, pixels it cannot end in, an
unknown pass, a frame a resize dropped."""

from __future__ import annotations

import numpy as np
import pytest

import wgpu_lattice
from wgpu_lattice import Renderer

POINT = [[0.1, 0.2, 0.3]]


@pytest.mark.parametrize("t", [float("nan"), float("inf"), -float("inf"), 1e30, -2e12])
def test_probes_refuse_a_time_they_cannot_use(t):
    with pytest.raises(ValueError, match=r"^time must be a finite number of seconds within \+-1e\+12"):
        wgpu_lattice.sdf(POINT, time=t)
    with pytest.raises(ValueError, match=r"^time must be a finite number"):
        wgpu_lattice.march(POINT, [[0.0, 0.0, 1.0]], time=t)


def test_the_renderer_refuses_a_time_it_cannot_use():
    r = Renderer("lattice", (16, 16))
    with pytest.raises(ValueError, match="^time must be a finite number"):
        r.render(float("nan"))
    r.render(1e12)  # the bound itself is fine


def test_the_renderer_refuses_pixels_it_cannot_end_in():
    with pytest.raises(ValueError, match="^pixels must be one of display, display-float, linear, got 'hdr'"):
        Renderer("lattice", (16, 16), pixels="hdr")


def test_a_renderer_of_float_pixels_shows_no_png():
    """A notebook shows the repr, not a PNG, of a Renderer whose frames are float32."""
    r = Renderer("lattice", (16, 16), pixels="linear")
    r.render(1.0)
    assert r.read().dtype == np.float32 and r._repr_png_() is None


@pytest.mark.parametrize(
    "point, axis", [([0.0, 0.0, 1e20], "z"), ([1e39, 0.0, 0.0], "x"), ([0.0, -2e4, 0.5], "y"), ([1e5, 0.0, 0.0], "x")]
)
def test_probes_refuse_points_they_cannot_represent(point, axis):
    with pytest.raises(ValueError, match=rf"^points\[1\] has {axis} = .*beyond what the probes can represent"):
        wgpu_lattice.sdf([[0.1, 0.2, 0.3], point])
    with pytest.raises(ValueError, match=rf"^origins\[0\] has {axis} ="):
        wgpu_lattice.march([point], [[0.0, 0.0, 1.0]])


def test_probes_answer_at_the_edge_of_their_range():
    """Just inside the bounds the answer is still the float64 reference's, to within a third of
    the thinnest frame (limits.py): the bound is where answers stop describing the point asked."""
    from harness import seed_reference as ref

    p = np.random.default_rng(3).uniform(-1.0, 1.0, (2000, 3)) + [9998.0, -9998.0, 1e6]
    got = wgpu_lattice.sdf(p, 0.5).astype(np.float64)
    clear = ref.slab_distance(p, 0.5) > 1e-2
    assert clear.mean() > 0.9
    assert np.abs(got - ref.lattice(p, 0.5))[clear].max() < 0.016 / 3


@pytest.mark.parametrize("size", [(64.7, 36.2), (64, 36, 3), 64, (64,), ("64", "36"), (True, 36), (0, 36), (64, -1)])
def test_renderer_sizes_must_be_two_positive_integers(size):
    with pytest.raises(ValueError, match=r"^size must be \(width, height\), two positive integers, got "):
        Renderer("lattice", size)


def test_renderer_sizes_may_be_numpy_integers():
    r = Renderer("lattice", np.array([20, 10]))
    assert r.size == (20, 10) and isinstance(r.size[0], int)


def test_an_unknown_pass_is_refused():
    r = Renderer("lattice", (16, 16))
    with pytest.raises(ValueError, match="unknown pass 'bogus': this Renderer's passes are march, refine, post"):
        r.render(0.0, passes=["bogus"])


def test_reading_a_frame_a_resize_dropped_says_so():
    r = Renderer("lattice", (32, 18))
    n = r.render(0.0)
    r.resize((40, 20))
    with pytest.raises(RuntimeError, match=f"frame {n} was dropped by the resize to 40x20"):
        r.read(n)
    with pytest.raises(RuntimeError, match="dropped by the resize"):
        r.read()  # the latest frame is that one
    r.render(0.1)
    assert r.read().shape == (20, 40, 4)


@pytest.fixture(scope="module")
def small():
    return Renderer("lattice", (16, 9))


@pytest.mark.parametrize(
    "kwargs, named",
    [
        ({"flight": float("inf")}, "Pose flight"),
        ({"flight": float("nan")}, "Pose flight"),
        ({"flight": 1e300}, "Pose flight"),
        ({"flight": "1"}, "Pose flight"),
        ({"yaw": float("nan")}, "Pose yaw"),
        ({"pitch": "up"}, "Pose pitch"),
        ({"pitch": True}, "Pose pitch"),
    ],
)
def test_a_pose_that_is_not_finite_numbers_is_refused(kwargs, named):
    from wgpu_lattice.scene.camera import Pose

    with pytest.raises(ValueError, match=f"^{named} must be"):
        Pose(**kwargs)


@pytest.mark.parametrize(
    "kwargs, named",
    [
        ({"pose": 5}, "pose"),
        ({"jitter": (float("nan"), 0.0)}, "jitter"),
        ({"jitter": 5}, "jitter"),
        ({"jitter": (0.0, 5.0)}, "jitter"),
        ({"jitter": (0.1, 0.2, 0.3)}, "jitter"),
        ({"accumulate": -1}, "accumulate"),
        ({"accumulate": 10**12}, "accumulate"),
        ({"accumulate": 1.5}, "accumulate"),
        ({"accumulate": True}, "accumulate"),
        ({"passes": 5}, "passes"),
        ({"passes": "march"}, "passes"),
    ],
)
def test_render_refuses_arguments_it_cannot_use_naming_them(small, kwargs, named):
    before = small.frame_count
    with pytest.raises(ValueError, match=f"^{named} must be"):
        small.render(0.0, **kwargs)
    assert small.frame_count == before  # nothing was rendered


@pytest.mark.parametrize("frame", ["a", 1.5, True])
def test_read_refuses_a_frame_that_is_no_frame_number(small, frame):
    with pytest.raises(ValueError, match="^frame must be None or a frame number"):
        small.read(frame)


@pytest.mark.parametrize(
    "call, says",
    [
        (lambda: wgpu_lattice.Scene.from_dict({1: 2}), "a scene's keys are names"),
        (lambda: wgpu_lattice.Scene.from_dict(5), "a scene is a dict"),
        (lambda: wgpu_lattice.Scene.from_dict({}, name=5), "a scene's name is text"),
        (lambda: wgpu_lattice.load_scene("lattice").with_quality(5), "a quality preset is a name"),
        (lambda: Renderer("a\x00.toml", (16, 9)), "a name or path holds no NUL character"),
        (lambda: Renderer(5, (16, 9)), "a scene is a built-in scene's name, a .toml path or a Scene"),
    ],
)
def test_scenes_that_are_no_scene_are_a_scene_error(call, says):
    from wgpu_lattice.scene.rules import SceneError

    with pytest.raises(SceneError, match=says):
        call()


@pytest.mark.parametrize(
    "call, named",
    [
        (lambda r: list(r.frames(5)), "times"),
        (lambda r: r.render(True), "time"),
        (lambda r: r.render(0.0, after=5), "after"),
        (lambda r: Renderer("lattice", (16, 9), extra_passes=5), "extra_passes"),
        (lambda r: Renderer("lattice", (16, 9), extra_passes="blit"), "extra_passes"),
        (lambda r: wgpu_lattice.sdf([["a", "b", "c"]]), "points"),
    ],
    ids=["frames-5", "time-True", "after-5", "extra-passes-5", "extra-passes-str", "points-str"],
)
def test_other_arguments_it_cannot_use_are_named(small, call, named):
    with pytest.raises(ValueError, match=f"^{named} must be"):
        call(small)


@pytest.mark.parametrize("max_fps", [-1, float("nan"), 0.5, "fast"])
def test_show_refuses_a_frame_cap_it_cannot_pace_naming_it(max_fps):
    pytest.importorskip("rendercanvas.jupyter")
    with pytest.raises(ValueError, match="^max_fps must be"):
        wgpu_lattice.show("lattice", size=(16, 9), max_fps=max_fps)
