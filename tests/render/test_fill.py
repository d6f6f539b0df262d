"""The fill knob: one pixel of each 2x2 traced first, the others the mean of their traced
neighbours where those agree within fill_contrast, else traced (fill_pass.wgsl fill_main)."""

import dataclasses

import numpy as np
import pytest

from harness import hard_cases
from wgpu_lattice import Renderer
from wgpu_lattice.measure import image_error
from wgpu_lattice.render.march_pass import buffer_bytes
from wgpu_lattice.render.plan import FramePlan
from wgpu_lattice.scene import camera
from wgpu_lattice.scene.model import from_dict, load

T = 2.0


def frame(scene, size, **knobs):
    """The 8-bit picture and the march statistics of one frame."""
    r = Renderer(scene.with_knobs(render_scale=1.0, min_height=1, **{"edge_samples": 1, **knobs}), size)
    n = r.render(T)
    return r.read(n)[..., :3], r.stats(n)


def levels(a, b):
    """|a - b| in 8-bit levels, per pixel and channel."""
    return np.abs(a.astype(np.int16) - b.astype(np.int16))


@pytest.mark.parametrize("name", ["lattice", "lattice-ggx"])
def test_fill_traces_fewer_rays_and_stays_closer_to_the_reference_than_the_seed(name):
    scene = load(name).with_quality("medium")
    size = (320, 180)  # from 180 rows up (below, where its first pass traces fewer than 90, the
    # default leaves it off: min_height)
    full, full_stats = frame(scene, size, fill=False)
    filled, stats = frame(scene, size, fill=True, fill_contrast=0.1)
    pixels = size[0] * size[1]
    assert full_stats.rays == pixels
    assert pixels / 4 < stats.rays < 0.6 * pixels  # a quarter first, then the disagreeing ones
    reference, _ = frame(scene.with_quality("reference"), size)
    seed, _ = frame(scene.with_quality("seed"), size)
    error = image_error.flip_error(reference, filled)
    assert error < image_error.flip_error(reference, seed)
    assert error < 1.4 * image_error.flip_error(reference, full)
    if name == "lattice-ggx":  # no bloom to carry a filled pixel's difference onto its neighbours
        # the traced quarter is the full trace's, up to where a ray from another cone start stops
        traced = levels(full[::2, ::2], filled[::2, ::2])
        assert np.mean(traced) < 0.5 and np.percentile(traced, 99) < 8


def test_a_contrast_of_zero_traces_every_pixel_its_neighbours_disagree_on():
    scene = load("lattice").with_quality("medium")
    full, _ = frame(scene, (96, 54), fill=False)
    strict, stats = frame(scene, (96, 54), fill=True, fill_contrast=0.0)
    loose, loose_stats = frame(scene, (96, 54), fill=True, fill_contrast=0.3)
    assert stats.rays > 0.9 * 96 * 54  # the lattice's shading changes almost everywhere
    assert loose_stats.rays < stats.rays
    assert image_error.flip_error(full, strict) < image_error.flip_error(full, loose)


@pytest.mark.parametrize("size", [(64, 36), (65, 37), (33, 20)])
def test_the_pixels_past_the_last_traced_column_and_row_are_traced(size):
    """With every contrast let through (1.0), only the first pass's pixels and those at the right
    and bottom edges with no traced pixel past them are traced (the seed's sphere: a round face
    and the background, where no seam is probed; the lattice's faces are, and add more)."""
    scene = load("lambert-sphere").with_quality("medium")
    full, _ = frame(scene, size, fill=False)
    filled, stats = frame(scene, size, fill=True, fill_contrast=1.0)
    w, h = size
    cells = -(-w // 2) * -(-h // 2)
    column = h if w % 2 == 0 else 0  # the last column is untraced, with nothing past it
    row = w if h % 2 == 0 else 0
    assert stats.rays == cells + column + row - (1 if column and row else 0)
    if column:
        assert np.mean(levels(full[:, -1], filled[:, -1])) < 0.5
    if row:
        assert np.mean(levels(full[-1], filled[-1])) < 0.5
    _, lattice = frame(load("lattice-ggx").with_quality("medium"), size, fill=True, fill_contrast=1.0)
    assert lattice.rays >= cells + column + row - (1 if column and row else 0)


def test_a_seam_between_two_traced_pixels_on_one_face_is_traced():
    """A 1-pixel seam where two bars meet, at 45 degrees (lattice-ggx, 640x360, T = 2, the crop at
    x 440..512, y 270..330): its pixels all lie off the traced lattice of even pixels, and both
    sides are one face, lit alike; the probe of the field finds it, where colours could not. (The
    seam is dark where central differences straddle the crease, as the reference's do, though
    faintly; the field's own gradient draws none.)"""
    scene = load("lattice-ggx").with_quality("medium").with_knobs(normals="central", fill_seams=True)
    full, _ = frame(scene, (640, 360), fill=False)
    filled, _ = frame(scene, (640, 360), fill=True, fill_contrast=0.1)
    crop = (slice(270, 330), slice(440, 512))
    lum = full[crop].astype(int).sum(axis=2)
    # the seam's pixels in the full trace: darker than both their left and right neighbours
    line = (lum[:, 1:-1] < lum[:, :-2] - 90) & (lum[:, 1:-1] < lum[:, 2:] - 90)
    assert line.sum() > 20
    got = filled[crop].astype(int).sum(axis=2)[:, 1:-1]
    # dark in the filled picture too
    assert np.mean(np.abs(got[line] - lum[:, 1:-1][line]) < 60) > 0.9
    # and not without the probes (fill_seams, off in medium: its own normals draw no seam here)
    plain, _ = frame(scene.with_knobs(fill_seams=False), (640, 360), fill=True, fill_contrast=0.1)
    got = plain[crop].astype(int).sum(axis=2)[:, 1:-1]
    assert np.mean(np.abs(got[line] - lum[:, 1:-1][line]) < 60) < 0.5


def test_the_sphere_s_silhouette_is_traced():
    """The seed's sphere on its background: every pixel the edge crosses differs from a neighbour
    by far more than the contrast, so the filled picture is the full trace's at the silhouette."""
    scene = load("lambert-sphere")
    full, _ = frame(scene, (96, 54), fill=False)
    filled, stats = frame(scene, (96, 54), fill=True, fill_contrast=0.05)
    assert stats.rays < 0.7 * 96 * 54
    assert np.max(levels(full, filled)) < 40  # no pixel of the edge blended with the background
    assert np.mean(levels(full, filled)) < 0.5


def test_fill_applies_only_where_its_first_pass_keeps_min_height_rows():
    """But for the edge grid's: with it fill runs at any size (tests/render/test_edge_samples.py)."""
    scene = load("lattice").with_quality("medium").with_knobs(render_scale=1.0, fill=True, min_height=90)
    one_ray = scene.with_knobs(edge_samples=1)
    assert not FramePlan.of(one_ray, (160, 90)).fill  # its first pass would trace 45 rows
    assert FramePlan.of(one_ray, (320, 180)).fill
    assert "refine" in FramePlan.of(one_ray, (320, 180)).passes
    assert "refine" not in FramePlan.of(one_ray, (160, 90)).passes
    assert FramePlan.of(scene, (160, 90)).fill and FramePlan.of(scene, (64, 36)).fill


def test_the_views_and_accumulation_trace_every_pixel():
    scene = load("lattice").with_quality("medium").with_knobs(render_scale=1.0, fill=True, min_height=1)
    assert FramePlan.of(scene, (64, 36)).fill
    assert not FramePlan.of(scene, (64, 36)).accumulating().fill
    for view in ("normals", "step-cost", "sdf-slice"):
        shown = dataclasses.replace(scene, view={**scene.view, "mode": view})
        assert not FramePlan.of(shown, (64, 36)).fill
    assert not FramePlan.of(scene.with_knobs(antialias="full", samples=4), (64, 36)).fill


def test_the_fill_keeps_16_bytes_a_traced_pixel_and_32_where_it_probes_for_seams():
    """What the march pass writes for the fill pass and the fill reads again, four times: at 640x360
    a quarter of the pixels are traced, each keeping its colour and near, and its plane only for
    the seam probe (else one record is bound)."""
    scene = load("lattice").with_quality("medium").with_knobs(render_scale=1.0)
    for seams, per_pixel in ((False, 16), (True, 32)):
        s = scene.with_knobs(fill_seams=seams)
        kept = buffer_bytes(s, FramePlan.of(s, (640, 360)), (640, 360))
        assert kept["traced"] + kept["planes"] == per_pixel * 320 * 180 + (16 if not seams else 0)


def test_the_filled_pixels_are_the_mean_of_their_traced_neighbours():
    """With every contrast let through, the pixel right of a traced one on the sphere is the mean
    of its left and right neighbours in tone-mapped light (c / (1 + c)): in the linear output,
    with no bloom or vignette, what the fill stored, to the half floats' precision."""
    scene = from_dict(
        {
            "geometry": {"kind": "sphere"},
            "camera": {"speed": 0.0},
            "effects": {"bloom": False, "vignette": False},
            "quality": {
                "render_scale": 1.0,
                "min_height": 1,
                "antialias": "off",
                "fill": True,
                "fill_contrast": 1.0,
                "edge_samples": 1,
            },
        },
        "fill-only",
    )
    r = Renderer(scene, (96, 54), pixels="linear")
    r.render(2.0)
    img = r.read()[..., :3].astype(np.float64)
    left, right, filled = (img[0::2, k : k + 92 : 2] for k in (0, 2, 1))
    tone = (left / (1 + left) + right / (1 + right)) / 2
    assert np.std(filled) > 0.05  # the sphere's shading, not a flat background
    assert np.allclose(filled, tone / (1 - tone), rtol=2e-3, atol=1e-4)  # halves: 2^-11 apart


def test_an_eye_inside_a_bar_fills_the_picture_it_traces():
    """With the eye inside the solid (a million units out, where the cells' hashed sizes put a bar
    about it), every ray hits at t = 0. The traced pixels must say so: a hit at 0 once read as no
    surface met, so each pixel the fill listed started its ray near max_dist and drew a far bar
    (at 96x54 with every pixel listed the picture came out at half its brightness)."""
    pose = camera.Pose(yaw=0.4, pitch=-0.2, position=(0.2, -0.1, hard_cases.same_phase_z(1e6) + 0.3))
    scene = from_dict({**hard_cases.PLAIN, "camera": {"z": 0.0}}, "numerics")
    pictures = []
    for knobs in ({"fill": False}, {"fill_contrast": 0.0}):
        r = Renderer(scene.with_knobs(render_scale=1.0, min_height=1, edge_samples=1, **knobs), (96, 54))
        r.render(1.0, pose=pose)
        pictures.append(r.read()[..., :3])
    assert np.mean(levels(*pictures)) < 1.0
