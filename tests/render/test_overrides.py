"""The override constants of each pass, Python's side against the WGSL's: an override with no
default is one every pipeline that reads it is given, and an override with a default holds what
Python sets for the default scene (a default that differs would apply nowhere, and mislead)."""

import re

import numpy as np
import pytest
import wgpu

from wgpu_lattice import Renderer
from wgpu_lattice.render import constants, shaders
from wgpu_lattice.scene import fields, model

DEFAULT = model.load("lattice")  # the scene a Renderer and the command line render by default


def _march(s):
    return {**constants.march(s), **constants.display(s)}


def _post(s):
    return {**constants.post(s), **constants.display(s)}


# Each pipeline Python builds: its chain and entry point, what the Scene sets on it, and what the
# pass plan sets (renderer.py, probes.py, window.py: workgroup sizes and what the pass writes or
# reads, which depend on the pass rather than on the scene; REFINE_GROUPS, the adapter's limit).
# what the march pass sets per pass and size: the plan's (COUNT_STATS too), and the lane measurement's (lanes.py)
MARCH_PASS = {"GROUP", "ENCODE_SRGB", "FILL", "FILL_CONTRAST", "EDGE_SIDE", "REFINE_GROUPS", "COUNT_STATS", "LANES",
              "LANES_CONE", "LANES_MARCH", "LANES_REFINE", "LANES_LISTED"}  # fmt: skip
PIPELINES = [
    *[("march", entry, _march, MARCH_PASS) for entry in ("main", "refine_main", "cone_main", "fill_main")],
    *[("march", entry, _march, MARCH_PASS) for entry in ("phase_main", "thick_main", "shade_main")],
    ("upscale", "main", constants.display, {"GROUP", "ENCODE_SRGB"}),
    ("accumulate", "main", constants.display, {"GROUP", "ENCODE_SRGB"}),
    *[("post", entry, _post, {"GROUP", "SCALED"}) for entry in ("bright_down", "down", "up", "up_top", "tail_main")],
    ("post", "composite", _post, {"GROUP", "SCALED", "ENCODE_SRGB"}),
    ("probe", "sdf_main", constants.field, {"GROUP"}),
    ("probe", "march_main", lambda s: {**constants.field(s), **constants.tracer(s)}, {"GROUP"}),
    ("blit", "vs_main", lambda s: {}, set()),
    ("blit", "fs_main", lambda s: {}, {"DECODE_SRGB"}),
    ("stats_total", "main", lambda s: {}, {"RECORD_WORDS", "MAX_WORD"}),
]


def strip_comments(text: str) -> str:
    return re.sub(r"//[^\n]*", "", text)


def declared_overrides(text: str) -> dict[str, tuple[str, str | None]]:
    """name -> (type, default text or None) of each override in a WGSL text."""
    found = re.findall(r"^override\s+(\w+)\s*(?::\s*(\w+))?\s*(?:=\s*([^;]+?))?\s*;", strip_comments(text), re.M)
    return {name: (type_name, default or None) for name, type_name, default in found}


def module_items(text: str) -> dict[str, str]:
    """Each declaration at module scope (fn, struct, override, const, var, alias) by name: its text,
    attributes included. A declaration ends at a ';' or a '}' outside any braces."""
    text = strip_comments(text)
    items, depth, start = {}, 0, 0
    for i, ch in enumerate(text):
        depth += {"{": 1, "}": -1}.get(ch, 0)
        if depth == 0 and ch in ";}":
            item = text[start : i + 1]
            start = i + 1
            name = re.search(r"\b(?:fn|struct|override|const|alias|var(?:<[^>]*>)?)\s+(\w+)", item)
            if name:
                items[name.group(1)] = item
    return items


def reached_overrides(text: str, entry: str) -> set[str]:
    """The overrides an entry point reads: named in it, its attributes, or anything it names in turn
    (a name that is also a field or a local counts too: this errs towards more)."""
    items = module_items(text)
    seen, todo = set(), [entry]
    while todo:
        name = todo.pop()
        if name not in seen and name in items:
            seen.add(name)
            todo.extend(re.findall(r"\b[A-Za-z_]\w*\b", items[name]))
    return seen & set(declared_overrides(text))


def wgsl_value(text: str):
    """An override's default as Python would pass it: true/false, a number (200u, 0.35, 1e-3f) or
    one of the scene's codes (NORMALS_CENTRAL)."""
    codes = constants.codes()
    if text in codes:
        return codes[text]
    if text in ("true", "false"):
        return text == "true"
    return float(text.rstrip("uif")) if not text.startswith("0x") else int(text.rstrip("ui"), 16)


def same(type_name: str, a, b) -> bool:
    if type_name == "f32":
        return np.float32(a) == np.float32(b)  # what the pipeline holds
    return a == b and isinstance(a, bool) == isinstance(b, bool)


def default_drift(text: str, chain: str, scene: model.Scene) -> list[str]:
    """The overrides in `text` (a composed `chain`) whose default is not what Python sets for
    `scene`: a value the Scene sets otherwise, one Python never sets, or one the pass plan sets
    (whose value depends on the pass, so that no default is right)."""
    by_scene, by_plan = {}, set()
    for c, _, of_scene, plan in PIPELINES:
        if c == chain:
            by_scene.update(of_scene(scene))
            by_plan |= plan
    everywhere = {k: v for _, _, of_scene, _ in PIPELINES for k, v in of_scene(scene).items()}
    problems = []
    declared = declared_overrides(text)
    for name, (type_name, default) in declared.items():
        if default is None:
            continue
        passed = by_scene.get(name, everywhere.get(name))  # march.wgsl's NORMALS is the march pass's
        if set(re.findall(r"\b[A-Za-z_]\w*\b", default)) & set(declared):  # computed from others
            if passed is not None:
                problems.append(f"{name} = {default}: computed in the WGSL, yet Python sets it")
            continue
        if name in by_plan:
            problems.append(f"{name} = {default}: the pass plan sets it, per pass")
        elif passed is None:
            problems.append(f"{name} = {default}: Python never sets it")
        elif not same(type_name, wgsl_value(default), passed):
            problems.append(f"{name} = {default}: Python sets {passed!r} for the default scene")
    return problems


@pytest.mark.parametrize("chain", sorted(shaders.MODULES))
def test_an_override_s_default_is_what_python_sets_for_the_default_scene(chain):
    assert default_drift(shaders.compose(chain), chain, DEFAULT) == []


def test_an_override_computed_from_others_is_python_s_to_leave_alone():
    text = shaders.compose("march")
    assert "override TWIST_AMPLITUDE: f32 = PI * TWIST;" in text  # the lattice's, in radians
    assert "TWIST_AMPLITUDE" not in constants.march(DEFAULT)
    planted = text.replace(
        "override TWIST_AMPLITUDE: f32 = PI * TWIST;",
        "override TWIST_AMPLITUDE: f32 = PI * TWIST;\noverride ROUGH_TOO: f32 = ROUGHNESS;",
    )
    assert default_drift(planted, "march", DEFAULT) == []
    planted = text.replace(
        "override TWIST: f32;", "override TWIST: f32;\noverride ROUGHNESS2: f32 = ROUGHNESS;"
    ).replace("override ROUGHNESS: f32;", "override ROUGHNESS: f32 = 0.35 * TWIST;")
    assert default_drift(planted, "march", DEFAULT) == [
        "ROUGHNESS = 0.35 * TWIST: computed in the WGSL, yet Python sets it"
    ]


def test_a_drifted_default_is_found():
    text = shaders.compose("march")
    assert "override THICK_STEPS: u32;" in text
    for default, problems in (("32u", []), ("16u", ["THICK_STEPS = 16u: Python sets 32 for the default scene"])):
        planted = text.replace("override THICK_STEPS: u32;", f"override THICK_STEPS: u32 = {default};")
        assert default_drift(planted, "march", DEFAULT) == problems
    planted = text.replace("override GROUP: u32;", "override GROUP: u32 = 8u;")
    assert default_drift(planted, "march", DEFAULT) == ["GROUP = 8u: the pass plan sets it, per pass"]


@pytest.mark.parametrize("field", fields.names())
@pytest.mark.parametrize("chain, entry, constants, plan", PIPELINES, ids=[f"{c}-{e}" for c, e, *_ in PIPELINES])
def test_python_sets_every_override_without_a_default_that_an_entry_point_reads(chain, entry, constants, plan, field):
    scene = model.from_dict({"geometry": {"kind": field}}, field)
    text = shaders.compose(shaders.with_field(chain, field))
    declared = declared_overrides(text)
    needed = {name for name in reached_overrides(text, entry) if declared[name][1] is None}
    assert needed - set(constants(scene)) - plan == set()
    if entry == "main" and chain == "march":
        assert {"GROUP", "THICK_STEPS", "NORMALS", "MAX_STEPS", "TONE_MAP", "LIPSCHITZ"} <= needed
    if entry == "sdf_main":
        assert "MAX_STEPS" not in needed  # the probes trace no ray there
    if field == "lattice" and (chain, entry) in (("march", "main"), ("probe", "sdf_main")):
        assert {"TWIST", "INNER_SIZE"} <= needed  # the field's own, from its [geometry] keys


def test_the_pipelines_are_every_entry_point():
    for chain in shaders.MODULES:
        text = strip_comments(shaders.compose(chain))
        entries = set(re.findall(r"@(?:compute|vertex|fragment)\b[^;{]*?\bfn\s+(\w+)", text))
        assert entries == {e for c, e, *_ in PIPELINES if c == chain}, chain


def test_a_pipeline_built_without_an_override_it_reads_fails_naming_it(monkeypatch):
    full = constants.march

    def without_thick_steps(scene):
        return {k: v for k, v in full(scene).items() if k != "THICK_STEPS"}

    monkeypatch.setattr(constants, "march", without_thick_steps)
    with pytest.raises(wgpu.GPUValidationError, match="THICK_STEPS"):
        Renderer(DEFAULT, (16, 9))
