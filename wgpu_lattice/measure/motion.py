"""The known motion between two frames of a clip, and the flicker measured with it.

A frame at time t1 is mapped back onto the frame at t0 by what the scene knows of its own motion:

- each pixel centre of frame t1 is traced (the GPU probes, the scene's own tracer) along the ray the
  march pass casts through it (screen_uv_at and camera_ray of camera.wgsl, at full size), which
  gives the world point it sees;
- the lattice turns rigidly about z: sdf.wgsl evaluates the field at R(-spin) p, spin = twist_spin T,
  so a point of the lattice seen at p at t1 was at R(spin(t0) - spin(t1)) p at t0 (0.25 rad/s for the
  built-in scenes; the frame-size pulse, which this leaves out, moves surfaces by well under a pixel);
- that point is projected into the camera at t0: its source position in frame t0.

The flow's mask is False where the warp cannot see the point: a ray that missed (the background), a
source off frame t0, a point hidden at t0 (a ray from the t0 eye toward it hits something nearer by
more than OCCLUSION of its distance), and pixels next to a depth discontinuity in either frame (a
3x3 neighbourhood whose hit distances differ by more than EDGE_JUMP of the nearer, or where some ray
missed): there a pixel blends the foreground with what lies behind it, and the two move apart, so
even the reference's warp misses the next frame there. Measured at 160x90 over 4 frames from T = 2
(lavapipe): on lattice-lambert the reference's own flicker is 5.5 levels without this mask and 2.1
with it (the share of pixels kept falls from 0.92 to 0.32; 0.54 at 320x180); a 4-neighbour test
keeps 0.42 at 2.2. On lattice (GGX, translucency, colour drift, the light riding with the camera)
the shading itself changes from frame to frame, so its raw flicker stays high (the reference's 8.1
with the mask): compare a row's flicker with the reference's, the excess.

    flows = clip_flows(scene, (160, 90), [2.0 + k / 30 for k in range(8)])
    excess = flicker(frames, flows) - flicker(reference_frames, flows)

Images are (H, W, 3 or 4) uint8 sRGB, as the renderer reads them back; flicker is in 8-bit levels of
Rec. 709 luma taken on the sRGB values. The flows depend on the scene's geometry, the size and the
times only (they are traced at the reference preset's tracer, whatever the preset compared): compute
them once per clip and reuse them for every row.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..render import probes
from ..scene import camera, fields
from ..scene.model import Scene

OCCLUSION = 0.02  # a nearer hit by more than this share of the distance hides the point at t0
EDGE_JUMP = 0.05  # neighbours whose hit distances differ by more than this share: a depth discontinuity
LUMA = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709 luma weights
TRACER = "reference"  # the preset whose tracer finds the points (tight epsilon, many steps)


@dataclass(frozen=True)
class Depth:
    """What each pixel centre of one frame sees: the ray's hit distance (inf for a miss), the world
    point (float64; NaN for a miss) and where a depth discontinuity lies next to the pixel."""

    time: float
    t: np.ndarray  # (H, W) float64
    points: np.ndarray  # (H, W, 3) float64 world positions
    edge: np.ndarray  # (H, W) bool


@dataclass(frozen=True)
class Flow:
    """Where each pixel of frame t1 comes from in frame t0: `source` (H, W, 2), x and y in frame t0's
    pixel indices (pixel (i, j)'s centre is (i, j)), and `mask` (H, W), True where the warp sees the
    point (see the module docstring)."""

    t0: float
    t1: float
    source: np.ndarray
    mask: np.ndarray

    @property
    def share(self) -> float:
        """The share of pixels the warp sees."""
        return float(np.mean(self.mask))


def _world_eye(view: camera.View) -> np.ndarray:
    return np.array([view.eye[0], view.eye[1], view.eye[2] + view.z_cell], dtype=np.float64)


def pixel_rays(scene: Scene, size: tuple[int, int], time: float, pose: camera.Pose | None = None):
    """(eye (3,), directions (H, W, 3)) of the rays through every pixel centre of a full-size frame,
    as camera.wgsl casts them (screen_uv_at with x_stretch 1, then camera_ray), in float64."""
    width, height = size
    view = camera.view_at(scene, time, pose)
    right, up, forward = (np.array(a, dtype=np.float64) for a in view.axes)
    x = np.arange(width) + 0.5
    y = np.arange(height) + 0.5
    u = (x - 0.5 * width) / height  # screen_uv_at: the height spans -0.5..0.5, y up
    v = (0.5 * height - y) / height
    s = 2.0 * view.tan_half_fov
    d = forward + s * u[None, :, None] * right + s * v[:, None, None] * up
    return _world_eye(view), d / np.linalg.norm(d, axis=-1, keepdims=True)


def _edges(t: np.ndarray) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood holds a depth discontinuity: hit distances more than EDGE_JUMP
    of the nearer apart, or a hit beside a miss (edges of the image count their own rows only)."""
    h, w = t.shape
    pad = np.pad(t, 1, mode="edge")
    edge = np.zeros((h, w), dtype=bool)
    finite = np.isfinite(t)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            n = pad[1 + dy : 1 + dy + h, 1 + dx : 1 + dx + w]
            n_finite = np.isfinite(n)
            with np.errstate(invalid="ignore"):
                jump = np.abs(n - t) > EDGE_JUMP * np.minimum(n, t)
            edge |= (finite != n_finite) | (finite & n_finite & jump)
    return edge


def depth(scene: Scene, size: tuple[int, int], time: float, pose: camera.Pose | None = None) -> Depth:
    """Trace every pixel centre of a frame of `size` at `time` (the scene's path; `pose` moves it)."""
    width, height = size
    eye, d = pixel_rays(scene, size, time, pose)
    dirs = d.reshape(-1, 3)
    hit = probes.march(np.broadcast_to(eye, dirs.shape), dirs, time, scene.with_quality(TRACER))
    t = np.where(hit.hit, hit.t.astype(np.float64), np.inf).reshape(height, width)
    with np.errstate(invalid="ignore"):
        points = eye + np.where(np.isfinite(t), t, np.nan)[..., None] * d
    return Depth(time=time, t=t, points=points, edge=_edges(t))


def turn(points: np.ndarray, angle: float) -> np.ndarray:
    """Points (..., 3) turned by `angle` radians about the z axis (counter-clockwise seen from +z)."""
    c, s = math.cos(angle), math.sin(angle)
    x, y = points[..., 0], points[..., 1]
    return np.stack([c * x - s * y, s * x + c * y, points[..., 2]], axis=-1)


def spin(scene: Scene, time: float) -> float:
    """The lattice's turn about z at `time`, radians, unreduced (sdf.wgsl's twist: + twist_spin T;
    a field without that key, as the sphere, does not turn)."""
    if "twist_spin" not in fields.of_scene(scene).params:
        return 0.0
    return float(scene.geometry["twist_spin"]) * time


def project(scene: Scene, size: tuple[int, int], time: float, points: np.ndarray, pose: camera.Pose | None = None):
    """(x, y) pixel indices (pixel (i, j)'s centre is (i, j)) where the camera at `time` sees world
    `points` (..., 3), and whether each lies in front of it; the inverse of pixel_rays."""
    width, height = size
    view = camera.view_at(scene, time, pose)
    right, up, forward = (np.array(a, dtype=np.float64) for a in view.axes)
    rel = points - _world_eye(view)
    z = rel @ forward
    with np.errstate(invalid="ignore", divide="ignore"):
        s = 2.0 * view.tan_half_fov * z
        u, v = (rel @ right) / s, (rel @ up) / s
    x = u * height + 0.5 * width - 0.5
    y = 0.5 * height - v * height - 0.5
    with np.errstate(invalid="ignore"):
        return np.stack([x, y], axis=-1), z > 0


def _visible(scene: Scene, time: float, points: np.ndarray, pose: camera.Pose | None) -> np.ndarray:
    """Whether each of (N, 3) world points is seen from the eye at `time`: no hit nearer than it by
    more than OCCLUSION of its distance."""
    eye = _world_eye(camera.view_at(scene, time, pose))
    rel = points - eye
    dist = np.linalg.norm(rel, axis=-1)
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    hit = probes.march(np.broadcast_to(eye, points.shape), rel, time, scene.with_quality(TRACER))
    return ~hit.hit | (hit.t.astype(np.float64) >= dist * (1.0 - OCCLUSION))


def flow_between(
    scene: Scene,
    before: Depth,
    after: Depth,
    *,
    pose0: camera.Pose | None = None,
    edges: bool = True,
) -> Flow:
    """The flow from frame `after` (t1) back to frame `before` (t0), from their traced depths."""
    height, width = after.t.shape
    size = (width, height)
    seen = np.isfinite(after.t)
    back = turn(after.points, spin(scene, before.time) - spin(scene, after.time))
    source, in_front = project(scene, size, before.time, back, pose0)
    with np.errstate(invalid="ignore"):
        inside = (source[..., 0] >= 0) & (source[..., 0] <= width - 1)
        inside &= (source[..., 1] >= 0) & (source[..., 1] <= height - 1)
    mask = seen & in_front & inside
    if edges:
        mask &= ~after.edge
        mask &= ~_taps_any(before.edge, source, mask)
    candidates = np.flatnonzero(mask)
    visible = _visible(scene, before.time, back.reshape(-1, 3)[candidates], pose0)
    mask.ravel()[candidates[~visible]] = False
    return Flow(t0=before.time, t1=after.time, source=np.where(mask[..., None], source, np.nan), mask=mask)


def _taps_any(flags: np.ndarray, source: np.ndarray, where: np.ndarray) -> np.ndarray:
    """Whether any of the four pixels a bilinear tap at `source` reads is flagged (where `where`)."""
    h, w = flags.shape
    out = np.zeros(where.shape, dtype=bool)
    x = np.where(where, source[..., 0], 0.0)
    y = np.where(where, source[..., 1], 0.0)
    x0 = np.clip(np.floor(x).astype(np.int64), 0, w - 1)
    y0 = np.clip(np.floor(y).astype(np.int64), 0, h - 1)
    for dy in (0, 1):
        for dx in (0, 1):
            out |= flags[np.minimum(y0 + dy, h - 1), np.minimum(x0 + dx, w - 1)]
    return out & where


def flow(
    scene: Scene,
    size: tuple[int, int],
    t0: float,
    t1: float,
    *,
    pose0: camera.Pose | None = None,
    pose1: camera.Pose | None = None,
    edges: bool = True,
) -> Flow:
    """The flow from the frame of `size` at `t1` back to the one at `t0` (the scene's camera path; a
    pose moves either camera)."""
    return flow_between(scene, depth(scene, size, t0, pose0), depth(scene, size, t1, pose1), pose0=pose0, edges=edges)


def clip_flows(
    scene: Scene,
    size: tuple[int, int],
    times: Sequence[float],
    *,
    poses: Sequence[camera.Pose | None] | None = None,
    edges: bool = True,
    bar=None,
) -> list[Flow]:
    """The flows between consecutive frames of a clip at `times` (flow k maps frame k+1 onto frame
    k), each frame traced once; `bar` (a tqdm bar) is advanced a frame at a time."""
    return clip_flow_sets(scene, size, times, poses=poses, bar=bar, edges=(edges,))[0]


def clip_flow_sets(
    scene: Scene,
    size: tuple[int, int],
    times: Sequence[float],
    *,
    poses: Sequence[camera.Pose | None] | None = None,
    edges: Sequence[bool] = (True, False),
    bar=None,
) -> list[list[Flow]]:
    """clip_flows for each of `edges` (the mask without the depth edges, and with them), from one
    tracing of each frame: a list of flows for each."""
    poses = list(poses) if poses is not None else [None] * len(times)
    if len(poses) != len(times):
        raise ValueError(f"{len(poses)} poses for {len(times)} times")
    sets, before = [[] for _ in edges], None
    for time, pose in zip(times, poses, strict=True):
        after = depth(scene, size, time, pose)
        if before is not None:
            for flows, dropped in zip(sets, edges, strict=True):
                flows.append(flow_between(scene, before[0], after, pose0=before[1], edges=dropped))
        before = (after, pose)
        if bar is not None:
            bar.update()
    return sets


def _rgb(image: np.ndarray) -> np.ndarray:
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"images must be (H, W, 3) or (H, W, 4), got {image.shape}")
    return image[..., :3].astype(np.float64)


def warp(image: np.ndarray, flow: Flow) -> np.ndarray:
    """Frame t0's image resampled bilinearly at the flow's sources: frame t1 as the known motion
    predicts it, (H, W, 3) float64 in the image's levels; NaN where the mask is False."""
    rgb = _rgb(image)
    h, w = rgb.shape[:2]
    if flow.source.shape[:2] != (h, w):
        raise ValueError(f"the flow is for {flow.source.shape[1]}x{flow.source.shape[0]}, the image {w}x{h}")
    x = np.where(flow.mask, flow.source[..., 0], 0.0)
    y = np.where(flow.mask, flow.source[..., 1], 0.0)
    x0 = np.clip(np.floor(x).astype(np.int64), 0, max(w - 2, 0))
    y0 = np.clip(np.floor(y).astype(np.int64), 0, max(h - 2, 0))
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    top = rgb[y0, x0] * (1.0 - fx) + rgb[y0, x1] * fx
    bottom = rgb[y1, x0] * (1.0 - fx) + rgb[y1, x1] * fx
    return np.where(flow.mask[..., None], top * (1.0 - fy) + bottom * fy, np.nan)


def luma(rgb: np.ndarray) -> np.ndarray:
    """Rec. 709 luma of (..., 3 or more) values (the first three channels), in their levels."""
    return np.asarray(rgb, dtype=np.float64)[..., :3] @ LUMA


def pair_flicker(before: np.ndarray, after: np.ndarray, flow: Flow) -> float:
    """The mean |luma(after) - luma(warp(before))| over the flow's mask, 8-bit levels."""
    if not flow.mask.any():
        raise ValueError(f"the flow from t = {flow.t1:g} to {flow.t0:g} sees no pixel: nothing to compare")
    diff = np.abs(luma(_rgb(after)) - luma(warp(before, flow)))
    return float(np.mean(diff[flow.mask]))


def _change(before: np.ndarray, after: np.ndarray, flow: Flow) -> np.ndarray:
    """luma(after) - luma(warp(before)) on the flow's mask: what changed that the motion does not explain."""
    return (luma(_rgb(after)) - luma(warp(before, flow)))[flow.mask]


def pair_temporal_error(before, after, reference_before, reference_after, flow: Flow) -> float:
    """The mean |change - the reference's change| over the flow's mask, 8-bit levels of luma: the
    part of a pair's flicker that the reference does not have (a crawl the reference holds still),
    whichever way it goes. Where the reference's own shading changes (a light riding with the
    camera), a row that changes as it does scores 0 there."""
    if not flow.mask.any():
        raise ValueError(f"the flow from t = {flow.t1:g} to {flow.t0:g} sees no pixel: nothing to compare")
    own = _change(before, after, flow)
    return float(np.mean(np.abs(own - _change(reference_before, reference_after, flow))))


def temporal_error(frames: Sequence[np.ndarray], reference: Sequence[np.ndarray], flows: Sequence[Flow]) -> float:
    """A clip's temporal error against the reference's frames: the mean over consecutive pairs of
    pair_temporal_error (flows as flicker takes them). Unlike the flicker's excess, a row whose
    frames change where the reference's do not, and a row still where the reference's change,
    both score above 0, and errors in opposite places do not cancel."""
    if len(frames) != len(reference):
        raise ValueError(f"{len(frames)} frames against {len(reference)} of the reference")
    _check_pairs(frames, flows)
    pairs = [k for k, f in enumerate(flows) if f.mask.any()]
    if not pairs:
        raise ValueError("the flows see no pixel of the clip: nothing to compare")
    return float(
        np.mean(
            [pair_temporal_error(frames[k], frames[k + 1], reference[k], reference[k + 1], flows[k]) for k in pairs]
        )
    )


def _check_pairs(frames: Sequence[np.ndarray], flows: Sequence[Flow]) -> None:
    if len(frames) < 2:
        raise ValueError(f"a clip's motion needs two frames or more, got {len(frames)}")
    if len(flows) != len(frames) - 1:
        raise ValueError(f"{len(frames)} frames need {len(frames) - 1} flows, got {len(flows)}")


def flicker(frames: Sequence[np.ndarray], flows: Sequence[Flow]) -> float:
    """The motion-compensated flicker of a clip: the mean over consecutive pairs of pair_flicker, in
    8-bit levels of luma. flows[k] maps frame k+1 onto frame k (clip_flows). A pair whose flow sees
    no pixel (a tiny frame all edges) is left out; a ValueError if every pair is."""
    _check_pairs(frames, flows)
    pairs = [(a, b, f) for a, b, f in zip(frames[:-1], frames[1:], flows, strict=True) if f.mask.any()]
    if not pairs:
        raise ValueError("the flows see no pixel of the clip: nothing to compare")
    return float(np.mean([pair_flicker(a, b, f) for a, b, f in pairs]))
