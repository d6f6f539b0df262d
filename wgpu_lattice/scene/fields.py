"""The distance fields a scene can trace, each declared once: everything the program knows of a
field follows from its Field here and its WGSL file.

    name        the [geometry] kind that picks it (`kind = "sphere"`)
    params      its own [geometry] keys: key -> (rule, default)
    host        those of its params the CPU reads, not compiled in (the lattice's twist_spin: the
                camera turns the frame by it, in float64)
    fixed       values of the field that are no scene's to set (the twist's frequency, shared with
                the camera)
    lipschitz   how much faster than distance the field may change: a step is the field's value
                divided by it (1 for a true distance)
    stretch     its step bound also divides by a stretch of space along the ray that the field
                reports where it is evaluated (the lattice's twist); such a field's WGSL
                implements it
    cost        one map() evaluation's cost against the lattice's, for the band budget
    cone        the cone march may run before tracing: the field's step bound holds in every
                direction, not only along a ray
    fill        the fill pass may fill in pixels from their neighbours (its seam probes evaluate
                the field where an untraced pixel's ray crosses its neighbours' planes)

Its WGSL is the file wgsl/field_NAME.wgsl, which defines the interface the tracers call:
field(p) (the distance, and what the step bound needs), gradient(p), and the step bound,
field_step_scale(p, f) and field_ray_step_scale(p, f, v, m). The render layer compiles a field in
by its names alone (render/constants.py): each param and fixed value as an override constant
named by its upper case. No WGSL name is written here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .rules import Number

TWIST_FREQ = 0.15  # twist angle = amplitude * sin(0.15 z) + spin * T, per unit of z (the seed's)


@dataclass(frozen=True)
class Field:
    """One distance field (see the module docstring)."""

    name: str
    summary: str
    params: dict = field(default_factory=dict)
    host: tuple = ()
    fixed: dict = field(default_factory=dict)
    lipschitz: float = 1.0
    stretch: bool = False
    cost: float = 1.0
    cone: bool = True
    fill: bool = True


FIELDS = (
    Field(
        "lattice",
        "the seed's lattice of box frames: cells of 1 with a frame pulsing per cell, an inner frame "
        "turned 45 degrees in cells of 0.5, the whole twisted about z",
        params={
            "twist": (Number(-4.0, 4.0), 1.0),  # twist amplitude, in units of pi
            "twist_spin": (Number(-10.0, 10.0), 0.25),  # rad per second added to the twist
            "variation": (Number(0.0, 0.1), 0.03),  # per-cell size variation of the outer frame
            "outer_thickness": (Number(0.001, 0.1), 0.028),
            "inner_size": (Number(0.01, 0.24), 0.175),
            "inner_thickness": (Number(0.001, 0.1), 0.016),
        },
        host=("twist_spin",),
        fixed={"twist_freq": TWIST_FREQ},
        stretch=True,
    ),
    Field("sphere", "the seed's first figures' sphere: radius 1, two units in front of the camera's start"),
)

BY_NAME = {f.name: f for f in FIELDS}

# A scene's own field: `kind = "file"` (or `wgsl` alone) and `wgsl`, a WGSL file beside the scene
# file holding fn sdf(p: vec3f, time: f32) -> f32 (docs/fields.md), with its declared Lipschitz
# bound. It runs the general path: no cone march (whose bound per block is the lattice's), fill
# and refine within its bound.
FILE = "file"
FILE_PARAMS = {
    "wgsl": (str, ""),  # the field file, relative to the scene file's folder
    "lipschitz": (Number(1.0, 1000.0), 1.0),  # how much faster than distance its value may change
    "far": (Number(0.0, 1e5), 0.0),  # how far from the camera it reaches: rays stop there (0: max_dist)
}
# A field file's own parameters are its f32 overrides, each with its default, and a range for the
# settings panel in a comment after it: `override radius: f32 = 1.0;   // 0.5 .. 2`. The scene file
# sets them in [geometry] by name (`radius = 1.2`).
_OVERRIDE = re.compile(
    r"^\s*override\s+(\w+)\s*:\s*f32\s*=\s*([-+0-9.eE]+)\s*;[ \t]*(?://[ \t]*([-+0-9.eE]+)\s*\.\.\s*([-+0-9.eE]+))?",
    re.M,
)


def file_params(text: str) -> dict:
    """The parameters a field file's text declares: name -> (rule, default). Without a range, a
    parameter ranges from 0 to four times its default (or from -1 to 1 about a default of 0), and
    wider where the default lies outside."""
    params = {}
    for name, default, low, high in _OVERRIDE.findall(text):
        value = float(default)
        if low:
            lo, hi = sorted((float(low), float(high)))
        else:
            lo, hi = (-1.0, 1.0) if value == 0 else sorted((0.0, 4.0 * value))
        params[name] = (Number(min(lo, value), max(hi, value)), value)
    return params


def names() -> tuple[str, ...]:
    """The built-in fields, each a declaration and its WGSL file."""
    return tuple(BY_NAME)


def kinds() -> tuple[str, ...]:
    """What [geometry] kind may be: a built-in field, or a field file."""
    return (*names(), FILE)


def of_scene(scene) -> Field:
    """The field a scene traces (its [geometry] kind): a built-in's declaration, or its file's."""
    g = scene.geometry
    if g["kind"] == FILE:
        return Field(FILE, f"the field of {g['wgsl']}", lipschitz=g["lipschitz"], cone=False)
    return BY_NAME[g["kind"]]


def schema() -> dict:
    """The [geometry] keys of every field, after `kind`: key -> (rule, default). A key belongs to
    the field that declares it; the others ignore it."""
    keys = {}
    for f in FIELDS:
        keys.update(f.params)
    return {**keys, **FILE_PARAMS}
