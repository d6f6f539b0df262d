"""A scene as the WGSL sees it: the override constants of each pipeline, and the codes.

The scene layer names no WGSL identifier; this module is where its values get their WGSL names.
The naming rule: a scene key's override constant is the key in upper case (`roughness` is
ROUGHNESS, the effect `ggx` is the boolean GGX), so an effect declared in scene/effects.py is
compiled in with no line here. The codes the shaders switch on (scene.model.CODES) are WGSL
consts named KIND_VALUE (VIEW_SDF_SLICE, MARCHER_FIXED_STEP, ...). A field's WGSL is its own file,
composed into the modules that trace it (shaders.with_field).
"""

from __future__ import annotations

import math

from ..scene import effects as effects_model
from ..scene import fields
from ..scene.model import CODES, DRIFT_Z, Scene
from . import gpu, limits
from .layouts import EVAL_SLOTS


def codes() -> dict[str, int]:
    """CODES as the WGSL names them ({"VIEW_SHADED": 0, ..., "MARCHER_FIXED_STEP": 1}), and the
    statistics slots (layouts.EVAL_SLOTS: SLOT_TRACE, ..., and EVAL_SLOTS, how many)."""
    named = {
        f"{kind}_{name}".upper().replace("-", "_"): code
        for kind, names in CODES.items()
        for name, code in names.items()
    }
    slots = {f"SLOT_{name.upper()}": slot for slot, name in enumerate(EVAL_SLOTS)}
    return {**named, **slots, "EVAL_SLOTS": len(EVAL_SLOTS)}


def field(scene: Scene) -> dict:
    """Override constants of the scene's distance field (wgsl/field_NAME.wgsl): its [geometry]
    keys (but those the CPU reads) and its fixed values, by their upper case (scene/fields.py)."""
    f = fields.of_scene(scene)
    if f.name == fields.FILE:  # a field file's own parameters, by the names its overrides have
        return {key: value for key, value in scene.geometry.items() if key not in fields.schema() and key != "kind"}
    values = {key.upper(): scene.geometry[key] for key in f.params if key not in f.host}
    if f.name == "lattice":  # its twist's phase, wrapped where the adapter's sine needs it
        values["REDUCE_PHASE"] = limits.loose_fast_math(gpu.adapter().info)
    return {**values, **{key.upper(): value for key, value in f.fixed.items()}}


def reach(scene: Scene) -> float:
    """How far a ray goes: the quality's max_dist, or a field file's `far` where it is nearer."""
    far = scene.geometry["far"]
    return min(scene.quality["max_dist"], far) if far > 0 else scene.quality["max_dist"]


def tracer(scene: Scene) -> dict:
    """Override constants of march.wgsl's tracers, shared by the render and the probe pipelines
    (the hit epsilon depends on the image size: it reaches them in the frame uniforms), and the
    field's Lipschitz factor, which their step bound divides by."""
    q, m = scene.quality, scene.marcher
    return {
        "MAX_STEPS": q["max_steps"],
        "MAX_DIST": reach(scene),
        "MARCHER": CODES["marcher"][m["kind"]],
        "SAFE_STEP": q["safe_step"],
        "RELAX": q["relax"],
        "FIXED_STEP": m["fixed_step"],
        "LIPSCHITZ": fields.of_scene(scene).lipschitz,
    }


def effects(scene: Scene, stage: str) -> dict:
    """Override constants of the effects a stage compiles in (scene/effects.py): each effect's
    switch (on where the scene has it on), its settings and its knobs, by their upper case."""
    on = set(scene.march_effects if stage == "march" else scene.post_effects)
    out = {}
    for effect in effects_model.EFFECTS:
        if effect.stage != stage:
            continue
        out[effect.name.upper()] = effect.name in on
        out.update({key.upper(): scene.effects[key] for key in effect.settings if key not in effect.host})
        out.update({key.upper(): scene.quality[key] for key in effect.knobs})
    return out


def march(scene: Scene) -> dict:
    """Override constants of the march/shade pipeline: geometry, tracer, normals, anti-aliasing,
    view and the shading effects."""
    q, view = scene.quality, scene.view
    return {
        **field(scene),
        **tracer(scene),
        "CONE": q["cone"] and fields.of_scene(scene).cone,  # where the field allows it
        "PHASE_STEPS": phase_steps(scene),
        "FILL_SEAMS": q["fill_seams"],  # FILL, FILL_CONTRAST and EDGE_SIDE are the frame plan's (fill())
        "FILL_GRAZES": q["fill_grazes"],
        "NORMALS": CODES["normals"][q["normals"]],
        "SPECULAR_AA": q["specular_aa"],
        "SAMPLES_SIDE": math.isqrt(q["samples"]),
        "ANTIALIAS": CODES["antialias"][q["antialias"]] if q["samples"] > 1 else CODES["antialias"]["off"],
        "VIEW": CODES["view"][view["mode"]],
        "SLICE_SCALE": view["slice_scale"],
        "COST_SCALE": view["cost_scale"] or q["max_steps"],
        **effects(scene, "march"),
        "DRIFT_Z": DRIFT_Z,
    }


def fill(plan) -> dict:
    """The fill pass's constants at the frame plan's size: whether it runs, and the grid of a pixel
    at an edge with the contrast that finds one (plan.contrast: edge_contrast where it traces grids)."""
    return {"FILL": plan.fill, "FILL_CONTRAST": plan.contrast, "EDGE_SIDE": plan.edges}


def phase_steps(scene: Scene) -> int:
    """The march pass's first phase's steps (phases.py), where the scene traces in phases: its
    `phases` knob on an adapter of wide SIMD groups (limits.wide_simd), for rays of one
    sphere-traced sample a pixel, shaded (not the debug views that trace no ray or count steps);
    0 elsewhere."""
    q, view = scene.quality, scene.view["mode"]
    one_sample = q["antialias"] != "full" or q["samples"] == 1
    traced = scene.marcher["kind"] == "sphere-trace" and view in ("shaded", "normals")
    return q["phases"] if one_sample and traced and limits.wide_simd(gpu.adapter().info) else 0


def display(scene: Scene) -> dict:
    """Override constants of the display curve, for whichever pass writes the final image: the
    tone curve and the sRGB encoding in the shaded view only (the debug views are written linear:
    their values as they are, as the Shadertoy figures write them)."""
    e, shaded = scene.effects, scene.view["mode"] == "shaded"
    return {"TONE_MAP": shaded and e["tone_map"], "WHITE_POINT": e["white_point"], "SRGB": shaded}


def post(scene: Scene) -> dict:
    """Override constants of the bloom/vignette pipeline."""
    return effects(scene, "post")
