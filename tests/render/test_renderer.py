"""The Renderer: frames deterministic and showing the lattice, the camera, post pass, pipelining,
resizing and step counts as documented, and no GPU object made per frame or compiled twice."""

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.scene.model import from_dict

SIZE = (160, 90)


@pytest.fixture(scope="module")
def lattice():
    return Renderer("lattice", SIZE)


def test_frame_is_deterministic(lattice):
    lattice.render(5.0)
    a = lattice.read()
    lattice.render(5.0)
    b = lattice.read()
    assert a.tobytes() == b.tobytes()


def test_frame_shows_the_lattice(lattice):
    lattice.render(1.0)
    img = lattice.read()
    assert img.shape == (SIZE[1], SIZE[0], 4) and img.dtype == np.uint8
    assert np.all(img[..., 3] == 255)
    luma = img[..., :3].mean(axis=-1)
    # lit frames and dark gaps: a real picture, not a flat fill
    assert luma.std() > 20
    assert (luma > 130).mean() > 0.05 and (luma < 60).mean() > 0.05  # lit, under the tone curve
    # the colour gradient mixes white and blue: blue dominates somewhere
    assert (img[..., 2].astype(int) - img[..., 0] > 20).mean() > 0.05


def test_camera_position_is_speed_times_time():
    """A camera at z = 0.25 (speed 0) sees what the flying camera sees at T = 0.25 with the
    time phases held: the same image when twist_spin and the pulse (variation) are off."""
    still = {"twist_spin": 0.0, "variation": 0.0}
    moving = Renderer(from_dict({"geometry": still, "effects": {"colour": False}}, "moving"), (64, 36))
    moving.render(0.25)
    placed = Renderer(
        from_dict({"geometry": still, "effects": {"colour": False}, "camera": {"speed": 0.0, "z": 0.25}}, "placed"),
        (64, 36),
    )
    placed.render(0.0)
    assert moving.read().tobytes() == placed.read().tobytes()


def test_post_pass_blooms_and_vignettes():
    def frame(**effects):
        r = Renderer(from_dict({"effects": {"bloom": False, "vignette": False, **effects}}, "post"), (96, 54))
        r.render(2.0)
        return r.read()[..., :3].astype(float)

    plain, bloom, vignette = frame(), frame(bloom=True), frame(vignette=True)
    # bloom only adds light, and it adds it around the bright pixels
    assert np.all(bloom >= plain - 1) and bloom.mean() > plain.mean() + 1

    # vignette: the corners darken far more than the centre, and lose colour
    def corner(a):
        return np.concatenate([a[:8, :8], a[:8, -8:], a[-8:, :8], a[-8:, -8:]]).reshape(-1, 3)

    def centre(a):
        return a[23:31, 44:52].reshape(-1, 3)

    assert corner(vignette).mean() < 0.8 * corner(plain).mean()
    assert abs(centre(vignette).mean() - centre(plain).mean()) < 2

    def saturation(px):
        return (px.max(axis=1) - px.min(axis=1)).mean()

    assert saturation(corner(vignette)) < 0.7 * saturation(corner(plain))


def test_image_false_frames_are_not_readable():
    r = Renderer(load_scene("lattice").with_knobs(render_scale=1.0, edge_samples=1), (16, 16))  # a ray a pixel
    r.render(0.0, image=False)
    with pytest.raises(RuntimeError, match="image=False"):
        r.read()
    assert r.stats().rays == 256  # the step counts were still copied


def test_pipelined_frames_match_single_frames():
    r = Renderer("lattice", (64, 36))
    times = [0.0, 0.1, 0.2]
    streamed = list(r.frames(times))
    for t, img in zip(times, streamed, strict=True):
        r.render(t)
        assert r.read().tobytes() == img.tobytes()


def test_read_of_an_overwritten_frame_is_an_error():
    r = Renderer("lattice", (32, 18), ring=2)
    first = r.render(0.0)
    r.render(0.1)
    r.render(0.2)
    with pytest.raises(RuntimeError, match="not readable"):
        r.read(first)


def test_steps_are_counted_per_pixel(lattice):
    lattice.render(2.0)
    st = lattice.stats()
    max_steps = lattice.scene.quality["max_steps"]
    assert 1.0 <= st.mean <= max_steps
    assert st.max <= max_steps


def test_resize_keeps_working():
    r = Renderer("lattice", (40, 30))
    r.resize((50, 20))
    r.render(1.0)
    assert r.read().shape == (20, 50, 4)


def test_bad_size_is_a_clear_error():
    with pytest.raises(ValueError, match=r"two positive integers, got \(0, 10\)"):
        Renderer("lattice", (0, 10))
    with pytest.raises(ValueError, match="100000x10 is outside 1.."):
        Renderer("lattice", (100000, 10))


def test_describe_names_passes_and_effects(lattice):
    d = lattice.describe()
    assert d["passes"] == ["march", "refine", "post"]  # below 360 rows the default refines its edges
    assert "ggx" in d["march_effects"] and "bloom" in d["post_effects"]


def test_no_post_effects_means_one_pass():
    scene = from_dict(
        {"effects": {"bloom": False, "vignette": False}, "quality": {"render_scale": 1.0, "fill": False}}, "no-post"
    )
    r = Renderer(scene, (48, 27))
    assert r.passes == ["march"] and r.post is None and r.march_target is r.output
    r.render(2.0)
    assert r.dispatched == ["march"]
    img = r.read()
    assert img[..., :3].std() > 10


def counting(method, name, made):
    def call(*args, **kwargs):
        made.append(name)
        return method(*args, **kwargs)

    return call


def test_no_gpu_object_is_created_per_frame(monkeypatch):
    """After the first frame, frames create no pipeline, bind group, texture or buffer: only a
    size or scene change does."""
    from wgpu_lattice.render import gpu

    for knobs in ({}, {"antialias": "adaptive", "samples": 4}, {"render_scale": 0.5, "min_height": 1}):
        r = Renderer(load_scene("lattice").with_knobs(**knobs), (48, 27))
        r.render(0.0)
        r.read()
        device = gpu.device()
        made = []
        for name in ("create_buffer", "create_buffer_with_data", "create_texture", "create_bind_group",
                     "create_compute_pipeline", "create_render_pipeline", "create_sampler"):  # fmt: skip
            original = getattr(device, name)
            monkeypatch.setattr(device, name, counting(original, name, made))
        for k in range(5):
            r.render(0.1 * k)
            r.read()
            r.stats()
        assert made == [], (knobs, made)
        r.resize((40, 30))
        assert made, "a resize makes the size-dependent objects anew"
        monkeypatch.undo()


def test_map_evaluations_are_counted_by_purpose():
    """Without the cone, tracing costs one evaluation a step; central normals six a hit; the
    cone's march adds to tracing and saves more than it costs."""
    plain = Renderer(load_scene("lattice").with_knobs(cone=False), (64, 36))
    plain.render(2.0)
    st = plain.stats()
    assert st.evals["trace"] == round(st.mean * st.rays)
    assert st.evals["normal"] % 6 == 0 and 0 < st.evals["normal"] <= 6 * st.rays
    assert st.evals["thickness"] > 0 and st.evals["antialias"] == 0
    per = st.evals_per_pixel()
    assert per["total"] == pytest.approx(sum(v for k, v in per.items() if k != "total"))
    coned = Renderer(load_scene("lattice").with_knobs(cone=True), (64, 36))
    coned.render(2.0)
    assert coned.stats().evals["trace"] < st.evals["trace"]


@pytest.mark.parametrize("t", [2.0, 30.0])
def test_the_cone_start_skips_no_surface(t):
    """Rays that start where their block's cone stopped find what rays from the eye find: the
    frames differ only where a hit moves within its epsilon (edges; measured 0.7% of pixels by
    more than 8 levels). A cone 20 times too narrow, which runs into frames, moved 6.7%."""
    images = []
    for cone in (False, True):
        r = Renderer(load_scene("lattice").with_knobs(cone=cone, render_scale=1.0), (160, 90))
        r.render(t)
        images.append(r.read()[..., :3].astype(int))
    off = np.abs(images[0] - images[1]).max(axis=2) > 8
    assert off.mean() < 0.025


def test_a_scene_and_quality_seen_before_compiles_nothing(monkeypatch):
    """Pipelines are cached by their constants: a second Renderer of a scene, or a switch back to
    one seen in this process, creates no pipeline; another quality does."""
    from wgpu_lattice.render import gpu

    scene = load_scene("lattice").with_knobs(antialias="adaptive", samples=4, render_scale=0.5, min_height=1)
    Renderer(scene, (48, 27))
    device, made = gpu.device(), []
    monkeypatch.setattr(device, "create_compute_pipeline", counting(device.create_compute_pipeline, "pipeline", made))
    r = Renderer(scene, (32, 18))
    r.render(1.0)
    assert r.read()[..., :3].std() > 5 and made == []
    Renderer(scene.with_knobs(max_steps=77), (32, 18))
    assert made, "another quality is another pipeline"
    count = len(made)
    Renderer(scene, (32, 18))
    assert len(made) == count


def test_a_scaled_render_spans_the_output_s_field_of_view():
    """Issue 20's aspect bug: at a render scale the traced size is rounded each way (480x270 at
    0.25 traces 120x68, a 1.765 aspect for 1.778), and the picture was stretched, its outer columns
    a pixel or more off the full-scale render's, in opposite directions on the two sides. Now the
    left and right edges line up with the full-scale render alike (a common offset is the blur's)."""
    size, scale, w = (480, 270), 0.25, 480
    base = load_scene("lattice")
    full = Renderer(base.with_knobs(render_scale=1.0), size)
    full.render(2.0)
    scaled = Renderer(base.with_knobs(render_scale=scale, min_height=1), size)
    scaled.render(2.0)
    assert scaled.march_size == (120, 68)
    a = full.read()[..., :3].astype(float).mean(-1)
    b = scaled.read()[..., :3].astype(float).mean(-1)
    box = np.ones(4) / 4  # the full render blurred about as the scaled one is
    a = np.apply_along_axis(lambda r: np.convolve(r, box, mode="same"), 1, a)
    a = np.apply_along_axis(lambda c: np.convolve(c, box, mode="same"), 0, a)

    def best_shift(cols):
        errors = {s: np.abs(np.stack([np.interp(cols + s, np.arange(w), row) for row in a]) - b[:, cols]).mean()
                  for s in np.arange(-4, 4.01, 0.25)}  # fmt: skip
        return min(errors, key=errors.get)

    left, right = best_shift(np.arange(8, 48)), best_shift(np.arange(w - 48, w - 8))
    assert abs(left - right) <= 0.5, (left, right)
