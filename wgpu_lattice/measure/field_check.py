"""`wgpu-lattice check`: the numerics tools turned on a scene's field, a field file's above all
(docs/fields.md). Every figure is measured on the GPU through the probes (render/probes.py), which
evaluate the scene's own field and run its own tracer, over the view of a 640x360 frame at the
scene times checked:

    lipschitz   how much faster than distance the field changes: the steepest slope over points
                of the view (the camera's rays out to the far distance), each along the gradient
                central differences estimate there, refined about the steepest of them, against
                the declared bound the steps divide by
    overshoot   the share of the view's rays whose hit lies inside the solid (the field there is
                below minus a pixel's footprint), or behind a surface that a careful retrace (the
                `reference` preset with steps of half the bound's) meets more than a pixel sooner
    precision   the field's float32 error where the camera is after a flight, against the start's:
                the scatter of its values along z over steps finer than float32's spacing there,
                about a parabola fit to them; and the z where it first exceeds a pixel's footprint
                at the view's median hit distance
    finite      NaN or infinite values among every value sampled, and colours among the pixels of
                a 160x90 frame at each time (a colour function's, the shading's)
    step limit  the share of the view's rays that end on the step limit, neither hit nor past the
                far distance (a bound too loose, or too few steps)

A field that bounds its own steps by a stretch it reports (the lattice's twist, fields.py) has no
single bound to hold against: its lipschitz row is measured and marked n/a.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..output import atomic
from ..output.check_file import field_hash
from ..progress import bar as progress_bar
from ..render import constants, probes
from ..render.probes import PROBE_HEIGHT
from ..render.renderer import Renderer
from ..scene import camera, fields
from ..scene.model import Scene

SIZE = (640, PROBE_HEIGHT)  # the view checked: the probes trace with the hit test of this frame
TIMES = (0.0, 5.0, 10.0, 20.0)  # scene times checked, seconds
FLIGHT = 3600.0  # seconds of flight whose far end the precision is checked at
GRADIENT_STEP = 1e-3  # world units either side of a point for its central differences
POINTS = 1 << 15  # points of the view whose gradient is taken
STEEPEST, AROUND, SPREAD = 64, 64, 0.02  # the steepest points refined: points about each, and how far
RAYS = (160, 90)  # the view's rays traced per time: a grid over the 640x360 frame
COLOURS = (160, 90)  # the frames rendered per time whose colours the finite row counts
SLACK = 1.01  # a measured gradient within 1% of the declared bound passes (float32's own noise)
OVERSHOOT_LIMIT = 1e-3  # share of rays that may overshoot
STEP_LIMIT_WARN = 0.01  # share of rays ending on the step limit that earns a warning
LADDER = tuple(10.0**k for k in range(10))  # distances along the path the precision is taken at
PRECISION_RAYS = 256  # the view's rays whose hits the precision is taken at
STAIR, SPAN = 16, 1e-3  # the precision row's steps along z, and their span at most (world units)


@dataclass(frozen=True)
class Row:
    """One line of the check: what was measured, what it is held against, the verdict (pass, warn,
    fail or n/a), the fix where it fails, and the figures for the JSON."""

    name: str
    measured: str
    limit: str
    verdict: str
    fix: str | None = None
    data: dict = field(default_factory=dict)


@dataclass(frozen=True)
class FieldCheck:
    scene: str
    field: str  # the field file's path, or the built-in field's name
    sha256: str | None  # of the field file's text
    times: tuple
    rows: tuple

    @property
    def passed(self) -> bool:
        return all(r.verdict != "fail" for r in self.rows)

    def as_dict(self) -> dict:
        return {
            "scene": self.scene, "field": self.field, "sha256": self.sha256, "size": list(SIZE),
            "times": list(self.times), "passed": self.passed,
            "rows": [dataclasses.asdict(r) for r in self.rows],
        }  # fmt: skip


def view_rays(scene: Scene, time: float, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The camera's rays through points (u, v) of the frame, each in [-1, 1] (v up): float64 world
    origins and unit directions."""
    view = camera.view_at(scene, time)
    eye = np.array([view.eye[0], view.eye[1], view.z_cell + view.eye[2]])
    right, up, forward = (np.array(a) for a in view.axes)
    half = view.tan_half_fov
    d = forward + (u * half * SIZE[0] / SIZE[1])[:, None] * right + (v * half)[:, None] * up
    d /= np.linalg.norm(d, axis=1)[:, None]
    return np.broadcast_to(eye, d.shape).copy(), d


def pixel(scene: Scene) -> float:
    """A pixel's footprint of the checked view, per unit of distance."""
    return 2.0 * math.tan(math.radians(scene.camera["fov"]) / 2.0) / SIZE[1]


def far(scene: Scene) -> float:
    return float(constants.reach(scene))


def gradients(scene: Scene, points: np.ndarray, time: float) -> tuple[np.ndarray, np.ndarray]:
    """The field's slope at `points`: its difference across 2 GRADIENT_STEP along the gradient
    that central differences estimate there, over that length. A difference quotient can never
    exceed the field's true bound, where the estimated gradient's own length can (its differences
    along x and y may come from two walls across a crease); where the field is smooth the two
    agree. Also every value sampled (for the finite row); both float64 from the GPU's float32."""
    n, h = len(points), GRADIENT_STEP
    offsets = np.concatenate([np.eye(3), -np.eye(3)]) * h
    around = (points[:, None, :] + offsets[None]).reshape(-1, 3)
    values = probes.sdf(np.vstack([points, around]), time, scene).astype(np.float64)
    taps = values[n:].reshape(n, 6)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        g = taps[:, :3] - taps[:, 3:]
        g = np.nan_to_num(g / np.linalg.norm(g, axis=1)[:, None], nan=0.0, posinf=0.0, neginf=0.0)
        g[~g.any(axis=1)] = (1.0, 0.0, 0.0)  # a flat field: any direction
        ends = probes.sdf(np.vstack([points + g * h, points - g * h]), time, scene).astype(np.float64)
        slope = np.abs(ends[:n] - ends[n:]) / (2.0 * h)
    return slope, np.concatenate([values, ends])


def _view_points(scene: Scene, time: float, n: int, rng: np.random.Generator) -> np.ndarray:
    o, d = view_rays(scene, time, rng.uniform(-1, 1, n), rng.uniform(-1, 1, n))
    return o + d * rng.uniform(0.0, far(scene), n)[:, None]


def lipschitz(scene: Scene, times, rng, values: list) -> Row:
    """The steepest gradient over the view at `times`, refined about the steepest points."""
    per_time = POINTS // len(times)
    best = (0.0, None, None)
    for time in times:
        pts = _view_points(scene, time, per_time, rng)
        g, vals = gradients(scene, pts, time)
        values.append(vals)
        top = pts[np.argsort(np.nan_to_num(g, nan=0.0))[-STEEPEST:]]
        near = (top[:, None, :] + rng.normal(0.0, SPREAD, (STEEPEST, AROUND, 3))).reshape(-1, 3)
        g2, vals2 = gradients(scene, near, time)
        values.append(vals2)
        for pts_, g_ in ((pts, g), (near, g2)):
            finite = np.where(np.isfinite(g_), g_, 0.0)
            i = int(np.argmax(finite))
            if finite[i] > best[0]:
                best = (float(finite[i]), pts_[i], time)
    measured, at, when = best
    f = fields.of_scene(scene)
    declared = f.lipschitz
    data = {"declared": declared, "measured": measured, "at": None if at is None else at.tolist(), "time": when,
            "points": (per_time + STEEPEST * AROUND) * len(times)}  # fmt: skip
    shown = f"{measured:.3f}" + ("" if at is None else f" at ({at[0]:.2f}, {at[1]:.2f}, {at[2]:.2f}), T = {when:g}")
    if f.stretch:
        return Row("lipschitz", shown, "its own (a stretch along rays)", "n/a", data=data)
    if measured > declared * SLACK:
        fix = f"the field's gradient reaches {measured:.3g}: set lipschitz = {suggested(measured):g}"
        return Row("lipschitz", shown, f"{declared:g} declared", "fail", fix, data)
    return Row("lipschitz", shown, f"{declared:g} declared", "pass", data=data)


def suggested(measured: float) -> float:
    """A bound a little above a measured gradient: 2% over it, rounded up to two figures."""
    target = measured * 1.02
    unit = 10.0 ** (math.floor(math.log10(target)) - 1)
    return round(math.ceil(target / unit - 1e-9) * unit, 10)


def careful(scene: Scene, measured: float) -> Scene:
    """The scene traced with care: the reference preset, not over-relaxed, every step half what
    the larger of the declared bound and the `measured` gradient allows (a built-in field keeps
    its own bound)."""
    ref = scene.with_quality("reference").with_knobs(relax=1.0)
    if scene.geometry["kind"] != fields.FILE:
        return ref
    geometry = {**scene.geometry, "lipschitz": 2.0 * max(scene.geometry["lipschitz"], measured)}
    return dataclasses.replace(ref, geometry=geometry)


def trace_rows(scene: Scene, times, measured: float, values: list) -> tuple[Row, Row, float]:
    """The overshoot and step-limit rows from the view's rays at `times`, against a careful
    retrace given the `measured` gradient, and the median hit distance (the precision row's pixel
    is one there)."""
    u = (np.arange(RAYS[0]) + 0.5) / RAYS[0] * 2 - 1
    v = (np.arange(RAYS[1]) + 0.5) / RAYS[1] * 2 - 1
    uu, vv = (a.ravel() for a in np.meshgrid(u, v))
    ref_scene, px = careful(scene, measured), pixel(scene)
    rays = inside = through = limited = 0
    hits = []
    for time in times:
        o, d = view_rays(scene, time, uu, vv)
        r = probes.march(o, d, time, scene)
        ref = probes.march(o, d, time, ref_scene)
        values += [r.t[r.hit], ref.t[ref.hit]]
        tol = px * np.where(r.hit, r.t, 0.0) + scene.tracing(SIZE[1])["epsilon_floor"]
        at_hit = probes.sdf(o[r.hit] + d[r.hit] * r.t[r.hit, None], time, scene).astype(np.float64)
        values.append(at_hit)
        inside += int(np.sum(at_hit < -tol[r.hit]))
        ended = r.hit | (r.steps < scene.quality["max_steps"])  # not out of steps (the step-limit row)
        sooner = ended & ref.hit & (ref.t < np.minimum(r.t, far(scene)) - px * ref.t - tol)
        through += int(np.sum(sooner))
        limited += int(np.sum(~ended))
        rays += len(o)
        hits.append(r.t[r.hit])
    share = (inside + through) / rays
    data = {"rays": rays, "inside": inside, "through": through, "share": share}
    over = Row(
        "overshoot", f"{100 * share:.2f}% of {rays:,} rays ({inside} inside, {through} through)",
        f"{100 * OVERSHOOT_LIMIT:g}%", "pass" if share <= OVERSHOOT_LIMIT else "fail",
        None if share <= OVERSHOOT_LIMIT else overshoot_fix(scene),
        data,
    )  # fmt: skip
    lshare = limited / rays
    steps = Row(
        "step limit", f"{100 * lshare:.2f}% of rays", f"{100 * STEP_LIMIT_WARN:g}%",
        "pass" if lshare <= STEP_LIMIT_WARN else "warn",
        None if lshare <= STEP_LIMIT_WARN else "rays run out of steps: raise max_steps, or tighten lipschitz",
        {"rays": rays, "limited": limited, "share": lshare},
    )  # fmt: skip
    all_hits = np.concatenate(hits)
    return over, steps, float(np.median(all_hits)) if len(all_hits) else 1.0


def surface_points(scene: Scene, z: float, time: float, dirs: np.ndarray, t_hit: float) -> np.ndarray:
    """Where the view's rays `dirs` from a camera at (0, 0, z) meet the surface, or are t_hit
    along where they miss it (float64)."""
    o = np.broadcast_to(np.array([0.0, 0.0, z]), dirs.shape)
    r = probes.march(o, dirs, time, scene)
    return o + dirs * np.where(r.hit, r.t, t_hit)[:, None]


def overshoot_fix(scene: Scene) -> str:
    if scene.geometry["kind"] == fields.FILE:
        return "steps pass through the surface: raise lipschitz (or lower relax)"
    return "steps pass through the surface: the built-in field's own bound does not hold everywhere (lower relax)"


def stair_error(scene: Scene, points: np.ndarray, time: float) -> float:
    """The field's float32 error at `points`: at each, STAIR + 1 values along z over a span of
    float32's spacing there (at most SPAN), about the midpoint between two z that float32 holds,
    against the line through the span's ends. Where the field sees z rounded to float32, its
    values jump there by the rounding's whole effect and the line is off by up to half of it; a
    field precise there keeps to the line but for its curvature over the span. The median over
    the points of the largest gap (a point whose span holds a crease is off the line for its own
    reason)."""
    base = points.astype(np.float32).astype(np.float64)
    spacing = np.spacing(np.abs(base[:, 2]).astype(np.float32)).astype(np.float64)
    span = np.minimum(spacing, SPAN)
    steps = np.arange(STAIR + 1) / STAIR
    pts = np.repeat(base[:, None, :], STAIR + 1, axis=1)
    pts[:, :, 2] += ((spacing - span) / 2)[:, None] + span[:, None] * steps[None, :]
    f = probes.sdf(pts.reshape(-1, 3), time, scene).astype(np.float64).reshape(len(base), STAIR + 1)
    line = f[:, :1] * (1.0 - steps) + f[:, -1:] * steps
    return float(np.median(np.max(np.abs(f - line), axis=1)))


def precision(scene: Scene, time: float, t_hit: float, rng, flight: float = FLIGHT) -> Row:
    """The float32 error at the start, along a ladder of distances and at the far end of a flight
    of `flight` seconds, at the surface the view meets there, against a pixel's footprint at the
    median hit distance."""
    cam = scene.camera
    z0, speed = float(cam["z"]), float(cam["speed"])
    sign = 1.0 if speed >= 0 else -1.0
    _, dirs = view_rays(scene, time, rng.uniform(-1, 1, PRECISION_RAYS), rng.uniform(-1, 1, PRECISION_RAYS))
    limit = pixel(scene) * t_hit

    def at(z):
        when = time if speed == 0 else time + (z - z0) / speed
        return stair_error(scene, surface_points(scene, z, when, dirs, t_hit), when)

    ladder = [(z0 + sign * d, at(z0 + sign * d)) for d in LADDER if abs(z0 + sign * d) <= 1e12]
    z_far = z0 + speed * flight
    start, end = at(z0), at(z_far)
    passes = next((z for z, e in ladder if e > limit), None)
    data = {"pixel": limit, "hit_distance": t_hit, "start": start, "far_z": z_far, "far": end,
            "ladder": [{"z": z, "error": e} for z, e in ladder], "passes_pixel_at": passes}  # fmt: skip
    where = "under a pixel at every z checked" if passes is None else f"over a pixel from z = {passes:g}"
    shown = f"{start:.1e} at the start, {end:.1e} at z = {z_far:g} ({flight:g} s); {where}"
    ok = end <= limit
    fix = None if ok else f"the field loses float32 precision on the flight: {where}"
    return Row("precision", shown, f"a pixel: {limit:.1e}", "pass" if ok else "fail", fix, data)


def finite(values: list, colours: tuple[int, int]) -> Row:
    """NaN and infinite values among every value sampled, and the pixels whose shaded colour was
    NaN or infinite, of `colours` (bad, of all)."""
    allv = np.concatenate([np.ravel(v) for v in values])
    nan, inf = int(np.isnan(allv).sum()), int(np.isinf(allv).sum())
    bad, pixels = colours
    ok = nan == 0 and inf == 0 and bad == 0
    fix = None
    if nan or inf:
        fix = "the field returns NaN or infinity somewhere in the view"
    elif bad:
        fix = "the shading comes out NaN or infinite (a colour function's, or the normals' where the field is flat)"
    shown = f"{nan} NaN, {inf} infinite of {len(allv):,} values; {bad} of {pixels:,} colours"
    data = {"nan": nan, "inf": inf, "values": len(allv), "bad_colours": bad, "colours": pixels}
    return Row("finite", shown, "none", "pass" if ok else "fail", fix, data)


def colours(scene: Scene, times) -> tuple[int, int]:
    """The pixels of COLOURS frames at `times` whose shaded colour was NaN or infinite (the
    march statistics count them), and how many pixels there were."""
    renderer = Renderer(scene, COLOURS)
    bad = 0
    for time in times:
        renderer.render(time)
        bad += renderer.stats().non_finite
    return bad, COLOURS[0] * COLOURS[1] * len(times)


def run_check(scene: Scene, times=TIMES, flight: float = FLIGHT, progress: bool | None = None) -> FieldCheck:
    """The field check of `scene` at scene `times` (module docstring)."""
    rng = np.random.default_rng(20261225)
    values: list = []
    with progress_bar(4, "checking the field", "part", progress) as bar:
        lip = lipschitz(scene, times, rng, values)
        bar.update()
        over, steps, t_hit = trace_rows(scene, times, lip.data["measured"], values)
        bar.update()
        prec = precision(scene, times[0], t_hit, rng, flight)
        bar.update()
        shaded = colours(scene, times)
        bar.update()
    g = scene.geometry
    name = Path(g["wgsl"]).name if g["kind"] == fields.FILE else g["kind"]
    rows = (lip, over, prec, finite(values, shaded), steps)
    return FieldCheck(scene.name, name, field_hash(scene), tuple(times), rows)


def format_table(check: FieldCheck) -> str:
    head = f"field check of {check.scene} ({check.field}): a {SIZE[0]}x{SIZE[1]} view at T = "
    head += ", ".join(f"{t:g}" for t in check.times) + " s"
    widths = (11, max(len(r.measured) for r in check.rows), max(len(r.limit) for r in check.rows))
    lines = [head, f"{'':{widths[0]}}  {'measured':{widths[1]}}  {'against':{widths[2]}}  verdict"]
    for r in check.rows:
        lines.append(f"{r.name:{widths[0]}}  {r.measured:{widths[1]}}  {r.limit:{widths[2]}}  {r.verdict}")
    lines += [f"fix: {r.fix}" for r in check.rows if r.fix]
    lines.append("the field passes" if check.passed else "the field fails the check")
    return "\n".join(lines)


def write_json(check: FieldCheck, path) -> None:
    atomic.write_text(path, json.dumps(check.as_dict(), indent=1) + "\n")
