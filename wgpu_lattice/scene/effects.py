"""The effects a scene turns on or off, each declared once: everything the program knows of an
effect follows from its Effect here.

    name      the [effects] key that turns it on (a scene file's `ggx = false`)
    stage     the pass that compiles it in: "march" (shading) or "post" (bloom and vignette)
    default   on in a scene that does not say: the seed's own effects are; a new one is not
    settings  its own [effects] keys: key -> (rule, default) (the settings panel edits them)
    host      those of its settings the pass reads on the CPU, not compiled in (bloom_radius)
    knobs     the quality knobs it reads: key -> (rule, default); a preset that sets none takes
              the default
    sweep     the values the accuracy tool sweeps each knob through (in a scene that has it on)
    evals     map() evaluations it adds to a shaded sample, from the quality knobs, erring high:
              the cost model the band budget (march_pass.bands) and the accuracy tool use
    loops     loop iterations it adds to a shaded sample (limits.check_loops)
    slot      the statistics slot its map() evaluations are counted in (stats.EVALS), or None

The render layer compiles an effect in by its names alone (render/constants.py): the effect as a
boolean override constant named by its upper case, each setting (but the host ones) and knob
likewise; no WGSL name is written here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from .rules import Number

THICK_ENTRY = 8  # the thickness march's steps that walk into the solid, before its THICK_STEPS


def _none(_quality: dict) -> int:
    return 0


@dataclass(frozen=True)
class Effect:
    """One effect (see the module docstring)."""

    name: str
    stage: str
    summary: str
    default: bool = False
    settings: dict = field(default_factory=dict)
    host: tuple = ()
    knobs: dict = field(default_factory=dict)
    sweep: dict = field(default_factory=dict)
    evals: Callable[[dict], float] = _none
    loops: Callable[[dict], int] = _none
    slot: str | None = None


EFFECTS = (
    Effect("lambert", "march", "Lambert diffuse from the point light", default=True),
    Effect(
        "ggx", "march", "GGX specular: a metallic sheen", default=True,
        settings={"roughness": (Number(0.02, 1.0), 0.35)},
        knobs={"specular_footprint": (Number(0.0, 1.0), 0.0)},
        sweep={"specular_footprint": (0.25, 0.5, 1.0)},
        evals=lambda q: 8 if q["specular_footprint"] > 0.0 else 0,  # 4 gradients, as march_pass counts one
        loops=lambda q: 4 if q["specular_footprint"] > 0.0 else 0,
    ),
    Effect(
        "translucency", "march", "a backwards march through the solid that fakes light passing through",
        default=True,
        knobs={"thick_steps": (Number(1, 1000, integer=True), 32), "thick_step": (Number(1e-4, 0.1), 0.005)},
        sweep={"thick_steps": (4, 8, 16), "thick_step": (0.002, 0.005, 0.02)},
        evals=lambda q: q["thick_steps"],
        loops=lambda q: THICK_ENTRY + q["thick_steps"],
        slot="thickness",
    ),
    Effect("colour", "march", "colour from the world position", default=True),
    Effect(
        "ambient_occlusion", "march", "creases and corners darkened: a few taps of the field along the normal",
        settings={"ao_radius": (Number(0.005, 1.0), 0.1), "ao_strength": (Number(0.0, 1.0), 0.8)},
        knobs={"ao_taps": (Number(1, 32, integer=True), 5)},
        sweep={"ao_taps": (2, 3, 8)},
        evals=lambda q: q["ao_taps"],
        loops=lambda q: q["ao_taps"],
        slot="occlusion",
    ),
    Effect("fog", "march", "exponential fog", default=True, settings={"fog_density": (Number(0.0, 10.0), 0.1)}),
    Effect(
        "bloom", "post", "a glow around bright pixels", default=True,
        settings={
            "bloom_threshold": (Number(0.0, 10.0), 0.6),
            "bloom_strength": (Number(0.0, 10.0), 0.5),
            "bloom_radius": (Number(0.001, 0.5), 0.03),  # the glow's scale, a share of the image height
        },
        host=("bloom_radius",),  # the pyramid's level weights (bloom.py)
    ),
    Effect(
        "vignette", "post", "darkened corners", default=True,
        settings={"vignette_strength": (Number(0.0, 1.0), 0.55)},
    ),
)  # fmt: skip

BY_NAME = {effect.name: effect for effect in EFFECTS}


def of_stage(stage: str) -> tuple[str, ...]:
    """The names of the effects a stage compiles in, in their order."""
    return tuple(effect.name for effect in EFFECTS if effect.stage == stage)


def schema() -> dict:
    """The [effects] keys of every effect: its switch, then its settings: key -> (rule, default)."""
    keys = {}
    for effect in EFFECTS:
        keys[effect.name] = (bool, effect.default)
        keys.update(effect.settings)
    return keys


def knobs() -> dict:
    """The quality knobs the effects read: key -> (rule, default)."""
    return {key: spec for effect in EFFECTS for key, spec in effect.knobs.items()}


def sweeps() -> dict:
    """The accuracy tool's sweep of each effect's knobs: key -> values."""
    return {key: values for effect in EFFECTS for key, values in effect.sweep.items()}


def owner(knob: str) -> str | None:
    """The effect that reads quality knob `knob`, or None for the tracer's own knobs."""
    return next((effect.name for effect in EFFECTS if knob in effect.knobs), None)


def evals(names, quality: dict) -> float:
    """Map evaluations the effects `names` add to a shaded sample, at `quality`."""
    return sum(BY_NAME[name].evals(quality) for name in names)


def loops(names, quality: dict) -> int:
    """Loop iterations the effects `names` add to a shaded sample, at `quality`."""
    return sum(BY_NAME[name].loops(quality) for name in names)


def slots() -> tuple[str, ...]:
    """The statistics slots of the effects that count their map() evaluations."""
    return tuple(effect.slot for effect in EFFECTS if effect.slot is not None)
