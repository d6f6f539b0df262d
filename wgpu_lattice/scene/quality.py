"""The quality model: the knobs that trade image accuracy for time, and the presets that set them.

Every knob can be set in a scene's [quality] table (over its preset) and is swept by
`wgpu-lattice accuracy`:

    max_steps       sphere-tracing (or fixed-step) iterations before a ray gives up
    max_dist        far distance: a ray past it is a miss
    epsilon_mode    "pixel": a ray hits where the field is below epsilon pixel footprints at its
                    distance t (the footprint is t * 2 tan(fov / 2) / height); "absolute": below
                    epsilon world units, as most shaders do
    epsilon         see epsilon_mode
    epsilon_near    in pixel mode, nearer the camera than this distance (world units) the hit
                    epsilon stops shrinking: it is epsilon footprints at epsilon_near (0: it shrinks
                    with t down to float32's floor, HIT_FLOOR). A small image's near hits are where
                    its rays spend their steps (the seed's absolute 0.001 holds there too)
    safe_step       divide steps by the twist's local stretch (march.wgsl step_scale)
    relax           over-relaxed sphere tracing: steps of relax times the safe radius, back to the
                    plain step where the spheres do not overlap (march.wgsl sphere_trace; 1: off)
    cone            cone march each block of 4x2 pixels first, and start its rays where the cone
                    stopped
    phases          trace in phases: the march pass gives each ray this many steps, and the rays
                    still running are listed and traced on in dispatches of their own (as many
                    steps again, then more), so that a GPU's SIMD groups wait less for their longest
                    ray (render/phases.py; the same picture; 0: one loop)
    normals         "tetrahedral" (4 taps, Quilez), "central" (6 taps, central differences), or
                    "analytic" (the distance functions' own gradient, by the chain rule: one
                    evaluation; it gives no curvature, so specular_aa must be 0)
    normal_epsilon  the normals' finite-difference step, in epsilon_mode's unit (pixel footprints,
                    or world units; with supersampling, footprints of a sample)
    specular_aa     geometric specular anti-aliasing: how much the normal's turn across a pixel
                    widens the GGX lobe (0: off)
    specular_footprint  GGX filtered over the pixel's footprint: the share of the lobes of the
                    field's gradient a pixel away on the hit's tangent plane, four of them (the glint
                    along a bar's edge that the centre's ray misses; 0: off; GGX's knob, declared
                    in effects.py; any normals)
    thick_steps     steps of the backwards thickness march (translucency; the effects' knobs are
                    declared with them, in effects.py)
    thick_step      its shortest step inside the solid, world units (the exit is placed between
                    the last two points by the secant)
    antialias       "off" (one sample at the pixel's centre), "full" (supersampling: `samples` on a
                    rotated n x n grid) or "adaptive" (the grid only where the centre sample finds
                    an edge crossing the pixel: a surface it grazed, or a crease at its hit)
    samples         samples per pixel of the anti-aliasing grid (1, 4, 9, ...)
    render_scale    the march pass renders at this fraction of the size, resampled bilinearly (by the
                    post pass, or an upscale pass where none runs)
    min_height      but traces at least this many rows (every row of a shorter image): a small image
                    is not made smaller still; nor does fill, where its first pass would trace fewer
                    (but for the edge grid's fill: edge_below)
    fill            with antialias "off": trace one pixel of each 2x2 first; each of the others is
                    the mean of the traced pixels about it where their colours agree within
                    fill_contrast, and is traced where they do not (adaptive sampling by contrast:
                    fill_pass.wgsl fill_main)
    fill_contrast   how far apart those colours may be, tone-mapped (c / (1 + c)), in any channel
    fill_seams      and where two traced pixels face one way, probe the field where the untraced
                    pixel's ray crosses their planes, and trace it where it meets neither (a seam
                    or a step their colours cannot show; two map() calls a pixel)
    fill_grazes     and trace an untraced pixel where a traced neighbour's ray passed a surface
                    within 1.5 footprints short of its hit (or passed one and missed): a bar thinner
                    than the traced pixels' spacing, between them, that their colours cannot show
    edge_samples    with fill: the pixels at an edge (those the fill pass lists, and the traced
                    pixels whose neighbours differ by more than edge_contrast) are traced again as
                    a rotated grid of this many samples, from a little before the surface their
                    rays met (1: one ray for a listed pixel, the traced ones kept)
    edge_below      but only where the image has fewer rows than this (0: at every size fill runs),
                    and is traced at its own size (not at a render scale below 1, a governor's rung)
    edge_contrast   and where it runs, a pixel is at an edge where its neighbours differ by more than
                    this (in place of fill_contrast, for the untraced pixels too)
    edge_all_below  and on an image of fewer rows than this, where they differ at all (a contrast of
                    0: each pixel of so small an image spans more of the lattice than its neighbours
                    show; 0: never)

The presets run from the seed's own naive choices to the ground truth the accuracy tool measures
against.
"""

from __future__ import annotations

import math

from ..plural import counted
from . import effects
from .rules import Choice, Number, SceneError, check, closest

KNOBS = {
    "max_steps": Number(1, 100000, integer=True),
    "max_dist": Number(0.1, 1e5),
    "epsilon_mode": Choice(("pixel", "absolute")),
    "epsilon": Number(1e-6, 100.0),
    "epsilon_near": Number(0.0, 1000.0),
    "safe_step": bool,
    "relax": Number(1.0, 1.9),
    "cone": bool,
    "phases": Number(0, 100000, integer=True),
    "normals": Choice(("tetrahedral", "central", "analytic")),
    "normal_epsilon": Number(1e-6, 100.0),
    "specular_aa": Number(0.0, 10.0),
    "antialias": Choice(("off", "adaptive", "full")),
    "samples": Number(1, 64, integer=True),
    "render_scale": Number(0.125, 1.0),
    "min_height": Number(1, 100000, integer=True),
    "fill": bool,
    "fill_contrast": Number(0.0, 1.0),
    "fill_seams": bool,
    "fill_grazes": bool,
    "edge_samples": Number(1, 64, integer=True),
    "edge_below": Number(0, 100000, integer=True),
    "edge_contrast": Number(0.0, 1.0),
    "edge_all_below": Number(0, 100000, integer=True),
    **{key: rule for key, (rule, _default) in effects.knobs().items()},  # the effects' own (effects.py)
}

# Rays at 0.03 pixel footprints (the reference's), but nearer the camera than 2 units those of 2
# units (at 160x90 the tight near hits cost the seed's speed), over-relaxed steps of 1.25 and a
# cone march per 4x2 block, traced in phases (8 steps, then 8, 8, 8, 16, 16, 32, 64) where the adapter has
# wide SIMD groups (a GPU: limits.wide_simd); normals from the field's own gradient, the GGX lobe left as it is (the
# widening put dots along grazing highlights); one pixel of each 2x2 traced, the rest filled in
# where their traced neighbours agree within 0.07 and traced where not, from 180 rows up (a first
# pass of at least 90 rows: below, without the edge grid, the filled picture was further from the
# reference than the seed's); no seam probes: with the field's own normals a crease draws
# no line for them to find, and the time they took buys more of the contrast test (faster and
# nearer the reference). Below 360 rows, where a frame is cheap and one ray a pixel crawls (the far
# lattice's bars thinner than a pixel), each pixel whose neighbours differ by more than 0.04 is
# traced as a 2x2 rotated grid, with fill at every such size (a first pass of any height): the
# temporal error halfway from the seed's to high's or better on every lattice scene at 320x180, at
# 0.44 to 0.79 of the seed's speed there (benchmarks/results/clip_table_edges_default.json), and
# still FLIP 0.67 to 0.89 of the seed's at 128x72 and 160x90; below 64 rows each pixel whose
# neighbours differ at all (at 64x36 a contrast of 0.004 left FLIP at 0.93 of the seed's on
# lattice-lambert, 0 at 0.65: clip_table_small_contrast_64*.json), still FLIP 0.48 to 0.75 of the
# seed's at 64x36 and 96x54 (clip_table_small_default.json). From 360 rows up one ray a pixel, at
# 1.7 to 2.3 times the seed's speed (clip_table_edges_640.json).
MEDIUM = {"max_steps": 200, "max_dist": 40.0, "epsilon_mode": "pixel", "epsilon": 0.03, "epsilon_near": 2.0,
          "safe_step": True, "relax": 1.25, "cone": True, "phases": 8, "normals": "analytic", "normal_epsilon": 0.015,
          "specular_aa": 0.0, "thick_steps": 32, "thick_step": 0.005, "antialias": "off", "samples": 1,
          "render_scale": 1.0, "min_height": 90, "fill": True, "fill_contrast": 0.07, "fill_seams": False,
          "fill_grazes": False, "edge_samples": 4, "edge_below": 360, "edge_contrast": 0.04,
          "edge_all_below": 64}  # fmt: skip

PRESETS = {
    # The seed's naive choices: a fixed epsilon, about 100 steps, 6-tap normals, the full thickness
    # march, no bound on the twist's stretch, one sample a pixel.
    "seed": {"max_steps": 100, "max_dist": 40.0, "epsilon_mode": "absolute", "epsilon": 0.001, "epsilon_near": 0.0,
             "safe_step": False, "relax": 1.0, "cone": False, "phases": 0, "normals": "central",
             "normal_epsilon": 0.0005, "specular_aa": 0.0, "thick_steps": 32, "thick_step": 0.002, "antialias": "off",
             "samples": 1, "render_scale": 1.0, "min_height": 1, "fill": False, "fill_contrast": 0.1,
             "fill_seams": True, "fill_grazes": False, "edge_samples": 1, "edge_below": 0,
             "edge_contrast": 0.1, "edge_all_below": 0},
    # medium's tracing at half the size each way, upscaled (at least 45 rows; filled in where its
    # first pass has 45 rows or more): about a sixteenth of the rays from 180 rows up. (Coarser rays
    # and normals at 0.4 of the size were slower than this at 640x360 and further from the reference.)
    "low": {**MEDIUM, "render_scale": 0.5, "min_height": 45, "edge_samples": 1},
    "medium": MEDIUM,
    # medium's tracing at every pixel, with 2x2 supersampling on the rotated grid (the wider
    # epsilon, normals and GGX lobe it had before were further from the reference at 4 samples,
    # at 160x90 further than medium itself).
    "high": {**MEDIUM, "antialias": "full", "samples": 4, "min_height": 1, "fill": False, "edge_samples": 1},
    # The ground truth: tight epsilon and normals, many steps, the safe step, 4x4 samples a pixel,
    # and no filtering that approximates what the samples resolve.
    "reference": {"max_steps": 1500, "max_dist": 80.0, "epsilon_mode": "pixel", "epsilon": 0.03, "epsilon_near": 0.0,
                  "safe_step": True, "relax": 1.0, "cone": False, "phases": 0, "normals": "central",
                  "normal_epsilon": 0.015, "specular_aa": 0.0, "thick_steps": 64, "thick_step": 0.002,
                  "antialias": "full", "samples": 16, "render_scale": 1.0, "min_height": 1, "fill": False,
                  "fill_contrast": 0.1, "fill_seams": True, "fill_grazes": False, "edge_samples": 1, "edge_below": 0,
                  "edge_contrast": 0.1, "edge_all_below": 0},
}  # fmt: skip
# An effect's knob a preset does not set is at the effect's default.
PRESETS = {name: {**{key: default for key, (_rule, default) in effects.knobs().items()}, **values}
           for name, values in PRESETS.items()}  # fmt: skip
DEFAULT = "medium"
HIT_FLOOR = 1e-4  # the smallest hit epsilon in pixel mode, world units (float32 near t = 0)
NORMAL_FLOOR = 2e-4  # and the smallest step of the normals' differences


def check_preset(name: str) -> str:
    if not isinstance(name, str):
        raise SceneError(f"a quality preset is a name ({', '.join(PRESETS)}), not {name!r}")
    if name not in PRESETS:
        raise SceneError(f"unknown quality preset {name!r}{closest(name, PRESETS)}")
    return name


def check_knob_name(name: str) -> str:
    if name not in KNOBS:
        raise SceneError(f"unknown knob {name!r}{closest(name, KNOBS)}")
    return name


def check_knob(name: str, value):
    """A knob's value, converted, or a SceneError naming the knob and what is allowed."""
    check_knob_name(name)
    value = check(f"quality.{name}", value, KNOBS[name])
    if name in ("samples", "edge_samples") and math.isqrt(value) ** 2 != value:
        raise SceneError(
            f"quality.{name} = {value}: expected a square number (1, 4, 9, 16, 25, 36, 49, 64)", key=f"quality.{name}"
        )
    return value


def check_together(quality: dict) -> None:
    """A SceneError where two knobs cannot work together."""
    if quality.get("normals") == "analytic" and quality.get("specular_aa", 0.0) > 0.0:
        raise SceneError(
            f"quality.specular_aa = {quality['specular_aa']:g} needs the curvature that finite differences"
            " find: with quality.normals = 'analytic' set it to 0, or choose normals 'central'",
            key="quality.specular_aa",
        )


def parse_knob_value(name: str, text: str):
    """A knob's value from command-line text ("200", "0.5", "true", "central")."""
    rule = KNOBS[check_knob_name(name)]
    if rule is bool:
        value = {"true": True, "false": False, "on": True, "off": False}.get(text.lower(), text)
    elif isinstance(rule, Number):
        try:
            value = int(text) if rule.integer else float(text)
        except ValueError:
            value = text
    else:
        value = text
    return check_knob(name, value)


def footprint(fov_degrees: float, height: int) -> float:
    """A pixel's width at distance 1 through an image `height` pixels tall with this vertical
    field of view."""
    return 2.0 * math.tan(math.radians(fov_degrees) / 2.0) / height


def tracing(quality: dict, fov_degrees: float, height: int) -> dict[str, float]:
    """The Frame uniforms of the hit test and the normals (common.wgsl): a ray hits where
    map < max(epsilon_slope * t, epsilon_floor), the normals' step is max(normal_epsilon_slope * t,
    normal_epsilon_floor). In pixel mode epsilon is in pixel footprints and normal_epsilon in sample
    footprints (a pixel's over the side of its sample grid, which is also the footprint the
    specular anti-aliasing filters over); in absolute mode both are world units."""
    fp = footprint(fov_degrees, height)
    side = math.isqrt(quality["samples"]) if quality["antialias"] != "off" else 1
    sample = fp / side  # what one of a pixel's n x n samples covers
    if quality["epsilon_mode"] == "absolute":
        hit, normal = (0.0, quality["epsilon"]), (0.0, quality["normal_epsilon"])
    else:
        hit = (quality["epsilon"] * fp, max(quality["epsilon"] * fp * quality["epsilon_near"], HIT_FLOOR))
        normal = (quality["normal_epsilon"] * sample, NORMAL_FLOOR)
    return {"epsilon_slope": hit[0], "epsilon_floor": hit[1], "normal_epsilon_slope": normal[0],
            "normal_epsilon_floor": normal[1], "footprint": sample}  # fmt: skip


def describe(name: str) -> str:
    """One line of a preset's settings, for `wgpu-lattice scenes --qualities`."""
    q = PRESETS[name]
    unit = " px" if q["epsilon_mode"] == "pixel" else " (absolute)"
    return (
        f"{q['max_steps']} steps to {q['max_dist']:g}, epsilon {q['epsilon']:g}{unit}"
        + (f" (as at {q['epsilon_near']:g} units nearer than that)" if q["epsilon_near"] > 0 else "")
        + (f", steps over-relaxed by {q['relax']:g}" if q["relax"] > 1.0 else "")
        + ", "
        f"safe step {'on' if q['safe_step'] else 'off'}, {q['normals']} normals at {q['normal_epsilon']:g}{unit}, "
        f"specular AA {q['specular_aa']:g}, {q['thick_steps']} thickness steps, "
        f"anti-aliasing {q['antialias']}"
        + (f" ({counted(q['samples'], 'sample')})" if q["antialias"] != "off" else "")
        + f", scale {q['render_scale']:g}"
        + (f" (at least {q['min_height']} rows)" if q["render_scale"] < 1.0 and q["min_height"] > 1 else "")
        + (
            f", fill within {q['fill_contrast']:g} from {round(2 * q['min_height'] / q['render_scale'])} rows"
            if q["fill"]
            else ""
        )
        + (
            f" (below {q['edge_below']} rows at any size within {q['edge_contrast']:g}, each pixel at an edge"
            f" {counted(q['edge_samples'], 'ray')}"
            + (f"; below {q['edge_all_below']} rows within 0" if q["edge_all_below"] else "")
            + ")"
            if q["fill"] and q["edge_samples"] > 1 and q["edge_below"]
            else ""
        )
    )
