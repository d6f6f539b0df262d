"""Jittered frames and their accumulation (render/accumulate.py, Renderer.render(accumulate=k)):
the picture converges towards the `reference` preset, the jitter moves samples by true pixels,
and a count of 0 starts afresh."""

import math

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.measure.image_error import flip_error
from wgpu_lattice.render import accumulate
from wgpu_lattice.scene.model import from_dict, load

SIZE = (160, 90)
T = 2.0


def rgb(renderer: Renderer) -> np.ndarray:
    return renderer.read()[..., :3]


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    r = Renderer(load("lattice").with_quality("reference"), SIZE)
    r.render(T)
    return rgb(r)


def test_accumulation_converges_past_high(reference):
    """The default quality, paused and accumulating: its FLIP against the reference falls from
    frame 1 to 4 to 16, and after 16 frames it is closer to the reference than `high` is (measured
    on lavapipe at 160x90: 0.064, 0.025, 0.013 against high's 0.027)."""
    high = Renderer(load("lattice").with_quality("high"), SIZE)
    high.render(T)
    r = Renderer("lattice", SIZE)
    flips = {}
    for k in range(16):
        r.render(T, accumulate=k)
        if k + 1 in (1, 4, 16):
            flips[k + 1] = flip_error(reference, rgb(r))
    assert flips[1] > flips[4] > flips[16]
    assert flips[16] < flip_error(reference, rgb(high))


def test_a_count_of_zero_starts_afresh():
    """Accumulating at one time, then starting again (k = 0) at another, shows the new time's
    first frame alone, as a fresh Renderer's first accumulating frame."""
    r = Renderer("lattice", (96, 54))
    for k in range(3):
        r.render(1.0, accumulate=k)
    r.render(3.0, accumulate=0)
    fresh = Renderer("lattice", (96, 54))
    fresh.render(3.0, accumulate=0)
    assert rgb(r).tobytes() == rgb(fresh).tobytes()


def test_jitter_moves_the_samples_by_whole_pixels():
    """A jitter of one pixel to the right shows each column's right neighbour: the jitter is in
    the traced image's pixels (the seed's quality traces every pixel; no post pass, which would
    vignette by the pixel's place)."""
    scene = from_dict({"effects": {"bloom": False, "vignette": False}}, "plain").with_quality("seed")
    r = Renderer(scene, (96, 54))
    r.render(T)
    still = rgb(r).astype(int)
    r.render(T, jitter=(1.0, 0.0))
    moved = rgb(r).astype(int)
    close = np.abs(moved[:, :-1] - still[:, 1:]).max(axis=-1) <= 1
    assert close.mean() > 0.99
    assert np.abs(moved - still).max(axis=-1).mean() > 5  # and it did move


def test_the_first_16_frames_take_the_references_samples():
    """Frames 0..15 jitter to the 16 positions of the reference's rotated 4x4 grid (each cell's
    centre turned by atan(1/2) about the pixel's centre), each once; the first four lie in four
    different quadrants, every even count has its centroid at the pixel's centre, and the frames
    after stay within the pixel."""
    angle = math.atan(0.5)
    turn = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    cells = np.array([((i + 0.5) / 4 - 0.5, (j + 0.5) / 4 - 0.5) for j in range(4) for i in range(4)])
    grid = cells @ turn.T
    first = np.array([accumulate.jitter(k) for k in range(16)])
    matched = np.abs(first[:, None, :] - grid[None, :, :]).max(axis=-1) < 1e-12
    assert matched.sum(axis=1).tolist() == [1] * 16 and matched.sum(axis=0).tolist() == [1] * 16
    assert len({(x > 0, y > 0) for x, y in first[:4]}) == 4
    for count in range(2, 17, 2):
        assert np.abs(first[:count].mean(axis=0)).max() < 1e-12
    later = np.array([accumulate.jitter(k) for k in range(16, 272)])
    assert np.all(np.abs(later) <= 0.5)
    # spread over the pixel: every quarter of it holds about a quarter of the later samples
    quarters = np.histogram2d(later[:, 0], later[:, 1], bins=2, range=[[-0.5, 0.5], [-0.5, 0.5]])[0]
    assert quarters.min() >= 56


def test_render_accumulate_writes_the_converged_picture_and_its_scene_file_says_so(reference, tmp_path, capsys):
    """`render --accumulate 16` averages 16 jittered frames into the PNG: what a paused window shows
    after 16 frames (Renderer.picture), closer to the reference than one plain frame; a scene file
    with `accumulate = 16` renders the same, and a count past the limit is one line."""
    import dataclasses

    from wgpu_lattice.cli import main
    from wgpu_lattice.scene.writer import to_toml

    out = tmp_path / "still.png"
    assert main(["render", "--size", "160x90", "--time", "2", "--accumulate", "16", "--stats", "-o", str(out)]) == 0
    assert "none, for pictures of 16 accumulated frames" in capsys.readouterr().out
    import imageio.v3 as iio

    still = iio.imread(out)[..., :3]
    r = Renderer("lattice", SIZE)
    for k in range(16):
        r.render(T, accumulate=k)
    assert np.array_equal(still, rgb(r))
    plain = Renderer("lattice", SIZE)
    plain.render(T)
    assert flip_error(reference, still) < 0.8 * flip_error(reference, rgb(plain))
    view = tmp_path / "still.toml"
    view.write_text(to_toml(dataclasses.replace(load("lattice"), accumulate=16), time=T), encoding="utf-8")
    again = tmp_path / "again.png"
    assert main(["render", "--scene", str(view), "--size", "160x90", "-q", "-o", str(again)]) == 0
    assert np.array_equal(iio.imread(again)[..., :3], still)
    with pytest.raises(SystemExit):
        main(["render", "--accumulate", "5000", "-o", str(tmp_path / "x.png")])
    assert "must be at most 4096" in capsys.readouterr().err
