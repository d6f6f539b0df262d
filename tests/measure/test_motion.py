"""The known motion between frames (measure/motion.py): the flow, the warp and the flicker."""

import dataclasses
import math

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene, sdf
from wgpu_lattice.measure import motion
from wgpu_lattice.scene.camera import Pose

SIZE = (160, 90)
FPS = 30.0
T0 = 2.0


def render(scene, times, preset="high", poses=None, size=SIZE):
    r = Renderer(scene.with_quality(preset), size)
    frames = []
    for t, pose in zip(times, poses or [None] * len(times), strict=True):
        r.render(t, pose=pose)
        frames.append(r.read())
    return frames


def luma_error(a, b, mask):
    diff = motion.luma(np.asarray(a, dtype=float)) - motion.luma(np.asarray(b, dtype=float))
    return float(np.mean(np.abs(diff)[mask]))


def test_the_lattice_turns_forward_by_its_spin():
    """A surface point seen at t1, turned back by spin(t0) - spin(t1), is on the surface at t0; the
    opposite turn is not (the frame-size pulse moves the surface a little, well under the turn)."""
    scene = load_scene("lattice")
    t1 = T0 + 1 / FPS
    after = motion.depth(scene, (64, 36), t1)
    seen = np.isfinite(after.t)
    assert seen.mean() > 0.9
    points = after.points[seen]
    angle = motion.spin(scene, T0) - motion.spin(scene, t1)
    assert angle == pytest.approx(-0.25 / FPS)
    right = np.abs(sdf(motion.turn(points, angle), T0, scene)).mean()
    wrong = np.abs(sdf(motion.turn(points, -angle), T0, scene)).mean()
    assert right < 3e-4 and wrong > 5 * right, (right, wrong)


def test_rays_and_projection_are_inverse_and_follow_the_pose():
    scene = load_scene("lattice")
    pose = Pose(yaw=0.01, pitch=-0.02)
    eye, dirs = motion.pixel_rays(scene, (32, 18), 1.0, pose)
    source, in_front = motion.project(scene, (32, 18), 1.0, eye + 3.0 * dirs, pose)
    ys, xs = np.mgrid[0:18, 0:32]
    assert in_front.all()
    np.testing.assert_allclose(source[..., 0], xs, atol=1e-9)
    np.testing.assert_allclose(source[..., 1], ys, atol=1e-9)
    # the centre ray of an even-sized frame passes between the middle pixels, along the turned forward
    forward = np.array([math.sin(0.01) * math.cos(-0.02), math.sin(-0.02), math.cos(0.01) * math.cos(-0.02)])
    centre = dirs[8:10, 15:17].mean(axis=(0, 1))
    np.testing.assert_allclose(centre / np.linalg.norm(centre), forward, atol=1e-12)


def test_a_static_clip_has_zero_flicker_and_a_sub_pixel_jitter_raises_it():
    """The same frame at the same time twice: the flow is the identity, the flicker zero (to float64
    rounding of the resample). The camera nudged by a third of a pixel each frame, which the flows
    do not know of, flickers."""
    scene = load_scene("lattice")
    times = [T0] * 3
    flows = motion.clip_flows(scene, SIZE, times)
    ys, xs = np.mgrid[0 : SIZE[1], 0 : SIZE[0]]
    for f in flows:
        assert f.share > 0.25
        np.testing.assert_allclose(f.source[f.mask], np.stack([xs, ys], axis=-1)[f.mask], atol=1e-9)
    still = render(scene, times)
    assert motion.flicker(still, flows) == pytest.approx(0.0, abs=1e-9)
    pixel = 2.0 * math.tan(math.radians(scene.camera["fov"]) / 2) / SIZE[1]  # radians a pixel at the centre
    poses = [Pose(yaw=s * pixel / 3, pitch=-s * pixel / 3) for s in (1, -1, 1)]
    jittered = render(scene, times, poses=poses)
    assert motion.flicker(jittered, flows) > 1.0


def test_jitter_raises_the_flicker_of_a_moving_clip():
    scene = load_scene("lattice-lambert")
    times = [T0 + k / FPS for k in range(3)]
    flows = motion.clip_flows(scene, SIZE, times)
    pixel = 2.0 * math.tan(math.radians(scene.camera["fov"]) / 2) / SIZE[1]
    poses = [Pose(yaw=s * pixel / 3) for s in (1, -1, 1)]
    plain = motion.flicker(render(scene, times), flows)
    jittered = motion.flicker(render(scene, times, poses=poses), flows)
    assert jittered > 1.3 * plain, (plain, jittered)


def test_the_warp_of_a_frame_matches_the_next_where_both_see_the_surface():
    """lattice-lambert at `high` (its shading moves only with the light): the previous frame warped by
    the known motion is within about 2 levels of the next render on the mask (measured 2.2, median
    0), against 15 for the previous frame as it is."""
    scene = load_scene("lattice-lambert")
    t1 = T0 + 1 / FPS
    f = motion.flow(scene, SIZE, T0, t1)
    assert 0.25 < f.share < 1.0
    before, after = render(scene, [T0, t1])
    warped = motion.warp(before, f)
    assert np.isnan(warped[~f.mask]).all() and np.isfinite(warped[f.mask]).all()
    err = luma_error(after[..., :3], warped, f.mask)
    still = luma_error(after[..., :3], before[..., :3], f.mask)
    assert err < 3.0 and err < 0.25 * still, (err, still)
    assert motion.pair_flicker(before, after, f) == pytest.approx(err)


def test_the_normals_view_warps_to_within_a_few_levels():
    """The normals view of the lattice shows geometry only (the normals turn by 0.25 / 30 rad a frame):
    the warp's own error on the mask, bilinear resampling of sharp face boundaries and the pulse
    (measured 1.9 levels, against 12.7 unwarped)."""
    base = load_scene("lattice")
    scene = dataclasses.replace(base, view={**base.view, "mode": "normals"})
    t1 = T0 + 1 / FPS
    f = motion.flow(scene, SIZE, T0, t1)
    before, after = render(scene, [T0, t1])
    err = luma_error(after[..., :3], motion.warp(before, f), f.mask)
    still = luma_error(after[..., :3], before[..., :3], f.mask)
    assert err < 2.5 and err < 0.2 * still, (err, still)


def test_the_mask_leaves_out_misses_and_the_frame_edge_and_edges_can_be_kept():
    scene = load_scene("lattice")
    t1 = T0 + 1 / FPS
    before, after = motion.depth(scene, SIZE, T0), motion.depth(scene, SIZE, t1)
    f = motion.flow_between(scene, before, after)
    loose = motion.flow_between(scene, before, after, edges=False)
    assert not (f.mask & ~loose.mask).any() and loose.share > f.share + 0.2
    assert not (f.mask & after.edge).any()
    inside = loose.source[loose.mask]
    assert inside.min() >= 0 and inside[:, 0].max() <= SIZE[0] - 1 and inside[:, 1].max() <= SIZE[1] - 1
    # the camera flies forward, so what the border of the earlier frame sees is off the later one
    backward = motion.flow_between(scene, after, before, edges=False)
    for border in (backward.mask[0], backward.mask[-1], backward.mask[:, 0], backward.mask[:, -1]):
        assert border.mean() < 0.1
    assert backward.mask[30:60, 50:110].mean() > 0.8  # and the middle is seen


def test_bad_inputs_are_value_errors():
    scene = load_scene("lattice")
    f = motion.flow(scene, (16, 9), T0, T0)
    image = np.zeros((9, 16, 4), np.uint8)
    with pytest.raises(ValueError, match="two frames"):
        motion.flicker([image], [])
    with pytest.raises(ValueError, match="need 1 flows"):
        motion.flicker([image, image], [f, f])
    with pytest.raises(ValueError, match="the flow is for 16x9"):
        motion.warp(np.zeros((10, 16, 3), np.uint8), f)


def identity_flow(h, w, mask=None):
    ys, xs = np.mgrid[0:h, 0:w]
    source = np.stack([xs, ys], axis=-1).astype(np.float64)
    return motion.Flow(0.0, 1.0, source, np.ones((h, w), bool) if mask is None else mask)


def test_the_temporal_error_is_the_change_the_reference_does_not_make():
    """Synthetic frames under the identity flow: a row that changes as the reference does scores 0
    (a light riding with the camera is not an error); a crawl the reference holds still scores its
    mean change; a row held still where the reference changes scores the reference's change; a
    crawl and its opposite do not cancel, as they do in the flicker's excess."""
    rng = np.random.default_rng(5)
    h, w = 12, 20
    base = rng.integers(40, 200, (h, w, 3)).astype(np.uint8)
    lit = np.clip(base.astype(int) + 10, 0, 255).astype(np.uint8)  # every level up by 10: luma +10
    flows = [identity_flow(h, w)] * 2
    reference = [base, lit, base]
    assert motion.temporal_error(reference, reference, flows) == 0.0
    assert motion.temporal_error([base, base, base], reference, flows) == pytest.approx(10.0)
    speckle = base.copy()
    speckle[::2, ::2] = 255 - speckle[::2, ::2]  # a quarter of the pixels flipped, then back
    still = [base, base, base]
    crawl = motion.temporal_error([base, speckle, base], still, flows)
    expected = np.abs(motion.luma(speckle.astype(float)) - motion.luma(base.astype(float))).mean()
    assert crawl == pytest.approx(expected) and crawl > 5
    # flicker's excess over a reference that flickers as much, elsewhere, is 0; the temporal error is not
    other = base.copy()
    other[1::2, 1::2] = 255 - other[1::2, 1::2]
    assert motion.temporal_error([base, speckle, base], [base, other, base], flows) > crawl
    # only the mask counts
    mask = np.zeros((h, w), bool)
    mask[1::2, :] = True
    assert motion.temporal_error([base, speckle, base], still, [identity_flow(h, w, mask)] * 2) == 0.0
    with pytest.raises(ValueError, match="3 frames against 2"):
        motion.temporal_error([base, base, base], [base, base], flows)
    with pytest.raises(ValueError, match="see no pixel"):
        motion.temporal_error([base, base], [base, base], [identity_flow(h, w, np.zeros((h, w), bool))])
