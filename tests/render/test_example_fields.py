"""The example scenes' own fields (examples/*.toml and their WGSL): each field on the GPU is its
float64 numpy version's (tests/example_fields.py), a small render of each shows the surfaces a
float64 sphere tracer of that field finds, with their normals, and each declared Lipschitz bound
lies just above the steepest slope a float64 sampler finds in what the camera sees."""

import tomllib

import numpy as np
import pytest

import wgpu_lattice
from tests.example_fields import EXAMPLES, FIELDS, sphere_trace, steepest_slope
from wgpu_lattice.render import constants
from wgpu_lattice.scene.model import from_dict, load

SEEN = ((-3.0, -3.0, -1.0), (3.0, 3.0, 24.0))  # about the camera's path over its first 24 s
SIZE = (64, 36)


def example(name: str, **tables) -> wgpu_lattice.Scene:
    """The example scene `name`, with some of its tables replaced."""
    data = tomllib.loads((EXAMPLES / f"{name}.toml").read_text())
    return from_dict({**data, **tables}, name, EXAMPLES)


def pixel_rays(scene, size, time):
    """The camera's rays through the pixel centres at `time`, row by row (camera.wgsl's)."""
    w, h = size
    x, y = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    s = 2.0 * np.tan(np.radians(scene.camera["fov"]) / 2.0) * np.stack([x - w / 2, h / 2 - y], -1).reshape(-1, 2) / h
    d = np.concatenate([s, np.ones((len(s), 1))], axis=1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.tile([0.0, 0.0, scene.camera["z"] + scene.camera["speed"] * time], (len(d), 1))
    return o, d


def normals(sdf, p, time, h=1e-4):
    e = np.eye(3) * h
    g = np.stack([sdf(p + e[k], time) - sdf(p - e[k], time) for k in range(3)], axis=1)
    return g / np.linalg.norm(g, axis=1, keepdims=True)


@pytest.mark.parametrize("name", ["blobs", "fractal"])
def test_its_distance_is_the_float64_field_s(name):
    scene = load(str(EXAMPLES / f"{name}.toml"))
    p = np.random.default_rng(4).uniform(*SEEN, (4000, 3))
    for time in (0.0, 2.5):
        got = wgpu_lattice.sdf(p, time, scene=scene).astype(np.float64)
        assert np.abs(got - FIELDS[name](p, time)).max() < 2e-5, time


@pytest.mark.parametrize("name", list(FIELDS))
def test_a_small_render_shows_the_float64_tracer_s_surfaces(name):
    """The normals view at 64x36, one sample a pixel: a pixel shows a surface where the float64
    tracer's ray through its centre hits one, coloured by the float64 field's normal there."""
    time = 1.5
    scene = example(name, view={"mode": "normals"}, effects={"tone_map": False, "bloom": False, "vignette": False})
    renderer = wgpu_lattice.Renderer(scene, SIZE)
    renderer.render(time=time)
    shown = renderer.read()[..., :3].reshape(-1, 3) / 127.5 - 1.0  # the view writes 0.5 + 0.5 n as it is
    drawn = np.abs(np.linalg.norm(shown, axis=1) - 1.0) < 0.1  # a unit normal; the background is not one

    o, d = pixel_rays(scene, SIZE, time)
    tracing, q = scene.tracing(SIZE[1]), scene.quality
    hit = lambda t: np.maximum(tracing["epsilon_slope"] * t, tracing["epsilon_floor"])  # noqa: E731
    lipschitz = constants.tracer(scene)["LIPSCHITZ"]
    t = sphere_trace(FIELDS[name], o, d, time, lipschitz, hit, q["max_steps"], q["max_dist"])
    found = np.isfinite(t)
    assert found.mean() > 0.5 and (drawn == found).mean() > 0.95, f"{(drawn == found).mean():.3f} agree"

    both = drawn & found
    want = normals(FIELDS[name], o[both] + d[both] * t[both, None], time)
    turn = np.degrees(np.arccos(np.clip(np.sum(want * shown[both], axis=1), -1.0, 1.0)))
    assert np.median(turn) < 2.0 and (turn < 10.0).mean() > 0.9, f"median {np.median(turn):.1f} degrees"


@pytest.mark.parametrize("name", list(FIELDS))
def test_its_declared_bound_is_just_above_the_steepest_slope_found(name):
    """The bound holds where the sampler looks, and is not so far above it that the tracer crawls."""
    bound = constants.tracer(load(str(EXAMPLES / f"{name}.toml")))["LIPSCHITZ"]
    slope = steepest_slope(FIELDS[name], *SEEN, times=(0.0, 2.5), pairs=20_000, rounds=4)
    assert 0.9 * bound < slope <= bound, f"steepest slope {slope:.3f}, declared {bound}"


@pytest.mark.parametrize("size, time", [((128, 72), 10.0), ((192, 108), 9.5)])
def test_the_blobs_shade_no_nan_where_view_and_light_meet(size, time):
    # GGX's dot(l, h) came out past 1 by rounding where the view met the light, and pow(1 - l.h, 5)
    # was NaN: 1 and 2 pixels of these frames, drawn black (shade.wgsl clamps it now)
    r = wgpu_lattice.Renderer(load(str(EXAMPLES / "blobs.toml")).with_quality("reference"), size)
    r.render(time)
    assert r.stats().non_finite == 0
