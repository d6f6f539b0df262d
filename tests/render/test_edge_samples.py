"""Edges traced as a grid (quality.edge_samples): with fill, the pixels the fill pass finds at an
edge, the traced ones among them, are each the mean of a rotated grid of rays, so the picture
there is a pixel's average and not one sample of it; the rest of the picture is the default's."""

from pathlib import Path

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.cli import main
from wgpu_lattice.measure import image_error, motion
from wgpu_lattice.render import constants, limits
from wgpu_lattice.render.plan import FramePlan, idle_knobs
from wgpu_lattice.scene.rules import SceneError

SIZE = (320, 180)  # fill from 180 rows up: the first pass traces 160x90


def render(scene, times=(2.0,), size=SIZE):
    r = Renderer(scene, size)
    frames = []
    for t in times:
        r.render(t)
        frames.append(r.read())
    return frames, r.stats()


@pytest.fixture(scope="module")
def lambert():
    """lattice-lambert at T = 2: the reference, one ray a pixel (edge_samples = 1, the default from
    360 rows up), and 4 edge samples at the same contrast (the default's are at 0.04)."""
    scene = load_scene("lattice-lambert")
    (reference,), _ = render(scene.with_quality("reference"))
    (plain,), plain_stats = render(scene.with_knobs(edge_samples=1))
    (edges,), edge_stats = render(scene.with_knobs(edge_samples=4, edge_contrast=0.07))
    return reference, plain, plain_stats, edges, edge_stats


def test_the_edges_come_nearer_the_reference(lambert):
    """FLIP against the reference: measured 0.0502 -> 0.0355 (lavapipe)."""
    reference, plain, _, edges, _ = lambert
    before, after = image_error.flip_error(reference, plain), image_error.flip_error(reference, edges)
    assert after < 0.85 * before, (before, after)


def test_only_pixels_at_an_edge_change_and_each_traces_its_grid(lambert):
    """Pixels change only where the default's picture has contrast about them (its 5x5 luma spans
    more than 8 levels): a face's inside is untouched. The refined pixels are the default's and
    the traced ones at an edge, each four rays in place of one."""
    _, plain, plain_stats, edges, edge_stats = lambert
    changed = np.any(plain != edges, axis=-1)
    assert 0.05 < changed.mean() < 0.6
    luma = motion.luma(plain[..., :3].astype(float))
    h, w = luma.shape
    pad = np.pad(luma, 2, mode="edge")
    windows = np.stack([pad[dy : dy + h, dx : dx + w] for dy in range(5) for dx in range(5)])
    contrast = windows.max(axis=0) - windows.min(axis=0)
    assert (contrast[changed] > 8).mean() > 0.99
    traced_again = edge_stats.refined - plain_stats.refined
    assert traced_again > 0.05 * (SIZE[0] // 2) * (SIZE[1] // 2)  # traced pixels listed too
    assert edge_stats.rays == plain_stats.rays - plain_stats.refined + 4 * edge_stats.refined


def test_the_crawl_settles():
    """Three frames of the clip from T = 2: the change from frame to frame that the reference
    does not make (motion.temporal_error, over the flows with the depth edges kept) falls from one
    ray a pixel to the default's grids at 320x180 (measured 4.55 -> 2.32 levels)."""
    scene = load_scene("lattice-lambert")
    times = [2.0 + k / 30 for k in range(3)]
    flows = motion.clip_flows(scene, SIZE, times, edges=False)  # as the accuracy tool takes it
    reference, _ = render(scene.with_quality("reference"), times)
    plain, _ = render(scene.with_knobs(edge_samples=1), times)
    edges, _ = render(scene, times)
    before = motion.temporal_error(plain, reference, flows)
    after = motion.temporal_error(edges, reference, flows)
    assert after < 0.7 * before, (before, after)


def test_the_default_traces_grids_below_360_rows():
    """Below 360 rows (edge_below) the default fills at any size and traces an edge as a 2x2 grid,
    found at the contrast edge_contrast, and below 64 rows (edge_all_below) at a contrast of 0; from
    360 rows, and in `low`, one ray a pixel, with fill from 180 rows up (min_height)."""
    scene = load_scene("lattice")
    heights = (9, 36, 63, 64, 90, 178, 180, 359, 360, 1080)
    plans = {h: FramePlan.of(scene, (16 * h // 9, h)) for h in heights}
    assert {h: p.edges for h, p in plans.items()} == {**dict.fromkeys(heights[:-2], 2), 360: 1, 1080: 1}
    assert all(p.fill for p in plans.values())
    contrast = {h: p.contrast for h, p in plans.items()}
    assert contrast == {9: 0.0, 36: 0.0, 63: 0.0, 64: 0.04, 90: 0.04, 178: 0.04, 180: 0.04, 359: 0.04,
                        360: 0.07, 1080: 0.07}  # fmt: skip
    one_ray = scene.with_knobs(edge_samples=1)
    assert not FramePlan.of(one_ray, (320, 178)).fill and FramePlan.of(one_ray, (320, 180)).fill
    assert FramePlan.of(scene.with_knobs(edge_below=0), (1920, 1080)).edges == 2  # 0: at every size
    assert FramePlan.of(scene.with_quality("low"), (640, 359)).edges == 1
    # at a render scale (the window governor's cheaper rungs) speed comes first: no grid
    assert FramePlan.of(scene.with_knobs(render_scale=0.55, min_height=1), (320, 180)).edges == 1
    assert FramePlan.of(scene.with_knobs(render_scale=1.0, min_height=1), (320, 180)).edges == 2
    fill = {h: constants.fill(FramePlan.of(scene, (16 * h // 9, h))) for h in (180, 360)}
    assert fill[180] == {"FILL": True, "FILL_CONTRAST": 0.04, "EDGE_SIDE": 2}
    assert fill[360] == {"FILL": True, "FILL_CONTRAST": 0.07, "EDGE_SIDE": 1}


def test_a_knob_the_size_leaves_idle_is_said():
    """A fill or edge knob the scene sets that does nothing at a size is a line (the command line
    prints it as a note); the knobs that act, and the preset's own, are not."""
    scene = load_scene("lattice")
    assert idle_knobs(scene, (320, 180)) == [] and idle_knobs(scene, (64, 36)) == []  # the preset's
    nine = scene.with_knobs(edge_samples=9)
    assert idle_knobs(nine, (320, 180)) == []
    assert idle_knobs(nine, (640, 360)) == [
        "quality.edge_samples = 9 does nothing at 640x360: the grid runs below quality.edge_below = 360 rows"
        " (0: at every size)"
    ]
    assert idle_knobs(nine.with_knobs(edge_below=0), (640, 360)) == []
    (line,) = idle_knobs(nine.with_knobs(render_scale=0.5, min_height=1), (320, 180))
    assert line.endswith("does nothing at 320x180: the grid runs only at render scale 1")
    (line,) = idle_knobs(scene.with_knobs(fill_grazes=True, antialias="adaptive", samples=4), (160, 90))
    assert line.startswith("quality.fill_grazes = true does nothing at 160x90: fill is off there")
    (line,) = idle_knobs(scene.with_knobs(edge_contrast=0.02), (64, 36))
    assert line.endswith(
        "below quality.edge_all_below = 64 rows the grid takes every pixel whose neighbours differ at all"
    )
    assert idle_knobs(scene.with_knobs(edge_contrast=0.02), (114, 64)) == []
    (line,) = idle_knobs(scene.with_knobs(edge_all_below=100), (640, 360))
    assert line.endswith("no edge grid runs there (quality.edge_below = 360)")
    (line,) = idle_knobs(scene.with_knobs(edge_all_below=32), (320, 180))
    assert line.endswith("from that many rows up the grid finds its edges at quality.edge_contrast = 0.04")
    assert idle_knobs(scene.with_knobs(edge_all_below=32), (48, 27)) == []
    (line,) = idle_knobs(scene.with_knobs(fill_contrast=0.1), (320, 180))
    assert line.endswith("with the edge grid the fill takes quality.edge_contrast")
    assert idle_knobs(scene.with_knobs(fill_contrast=0.1), (640, 360)) == []
    (line,) = idle_knobs(scene.with_knobs(edge_contrast=0.02), (640, 360))
    assert line.endswith("no edge grid runs there (quality.edge_below = 360)")
    (line,) = idle_knobs(scene.with_knobs(edge_contrast=0.02, edge_samples=1), (320, 180))
    assert line.endswith("no edge grid runs there (quality.edge_samples is 1)")


def test_the_command_line_says_which_knobs_do_nothing(tmp_path, capsys):
    out = tmp_path / "frame.png"
    assert main(["render", "--size", "640x360", "--set", "quality.edge_samples=4", "-o", str(out)]) == 0
    notes = [line for line in capsys.readouterr().out.splitlines() if line.startswith("note: quality.")]
    assert notes == ["note: quality.edge_samples = 4 does nothing at 640x360: the grid runs below"
                     " quality.edge_below = 360 rows (0: at every size)"]  # fmt: skip


def test_a_resize_across_360_rows_takes_the_grid_up_or_drops_it():
    """A window resized from 640x360 to 320x180 and back draws what a renderer made at that size does."""
    scene = load_scene("lattice-ggx")
    r = Renderer(scene, (640, 360))
    wide = r.read(r.render(2.0))
    r.resize(SIZE)
    assert r.march.constants["EDGE_SIDE"] == 2
    (fresh,), _ = render(scene)
    np.testing.assert_array_equal(r.read(r.render(2.0)), fresh)
    r.resize((640, 360))
    assert r.march.constants["EDGE_SIDE"] == 1
    np.testing.assert_array_equal(r.read(r.render(2.0)), wide)


def test_a_gpu_s_phases_give_the_same_picture(monkeypatch):
    """Where the march pass traces in phases, the grid's pixels are traced in one go: the picture is
    the one-loop frame's."""
    scene = load_scene("lattice-ggx").with_knobs(edge_samples=4)
    (one_loop,), stats = render(scene)
    monkeypatch.setattr(limits, "wide_simd", lambda info: True)
    (phased,), phased_stats = render(scene)
    np.testing.assert_array_equal(phased, one_loop)
    assert phased_stats == stats


def test_edge_samples_is_a_square_and_needs_fill():
    scene = load_scene("lattice")
    with pytest.raises(SceneError, match=r"quality.edge_samples = 3: expected a square number"):
        scene.with_knobs(edge_samples=3)
    # without fill nothing lists a traced pixel: the knob leaves the picture as it is (at 320x180,
    # where fill would run)
    (a,), _ = render(scene.with_knobs(fill=False, edge_samples=1), size=SIZE)
    (b,), _ = render(scene.with_knobs(fill=False, edge_samples=4), size=SIZE)
    np.testing.assert_array_equal(a, b)


def test_fill_grazes_traces_the_bars_between_traced_pixels():
    """A lattice with bars at half their width (benchmarks/scenes/tight-thin-wide.toml) at 320x180:
    bars thinner than the traced pixels' spacing fall between them, where both colours agree and
    the fill fills them in. With fill_grazes the pixels beside a traced ray that passed a surface
    short of its hit are traced: more pixels listed, and nearer the reference (measured FLIP
    0.0721 -> 0.0597, lavapipe; 3.4 times the pixels listed)."""
    scene = load_scene(Path(__file__).parents[2] / "benchmarks" / "scenes" / "tight-thin-wide.toml")
    (reference,), _ = render(scene.with_quality("reference"))
    (plain,), plain_stats = render(scene.with_knobs(edge_samples=1))
    (grazes,), graze_stats = render(scene.with_knobs(edge_samples=1, fill_grazes=True))
    assert graze_stats.refined > 2 * plain_stats.refined
    before, after = image_error.flip_error(reference, plain), image_error.flip_error(reference, grazes)
    assert after < 0.9 * before, (before, after)


def test_the_far_tunnel_comes_to_the_reference_s_average(lambert):
    """Where the reference's rays meet the lattice more than 3 units away (the tunnel's far walls,
    bars under a pixel wide), one ray a pixel (edge_samples = 1) sees a bar or the dark behind it: its
    mean there is 2.6 levels dark of the reference's (seed's 9.1), each pixel 12.3 levels off.
    With edge_samples its mean is within 0.4 levels of the reference's, and with fill_grazes too
    each pixel is 4.7 levels off (`high`'s 4.5; measured on lavapipe)."""
    reference, plain, _, edges, _ = lambert
    scene = load_scene("lattice-lambert")
    t = motion.depth(scene, SIZE, 2.0).t
    far = np.isfinite(t) & (t > 3.0)
    assert far.sum() > 500
    (both,), _ = render(scene.with_knobs(edge_samples=4, edge_contrast=0.07, fill_grazes=True))
    luma = {name: motion.luma(im[..., :3].astype(float))[far] for name, im in
            (("reference", reference), ("default", plain), ("edges", edges), ("both", both))}  # fmt: skip
    off = {name: abs(v.mean() - luma["reference"].mean()) for name, v in luma.items()}
    assert off["edges"] < 0.3 * off["default"], off
    pixels = {name: np.abs(v - luma["reference"]).mean() for name, v in luma.items()}
    assert pixels["both"] < 0.5 * pixels["default"], pixels
