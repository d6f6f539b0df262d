"""The Python side of every Python/WGSL contract against the WGSL itself: struct layouts parsed
from the WGSL sources, the consts Python reads from them, the codes the shaders switch on, and the
constants Python overrides."""

import re
import shutil

import numpy as np
import pytest

from wgpu_lattice.render import (
    bloom,
    constants,
    gpu,
    lanes,
    layouts,
    march_pass,
    phases,
    post_pass,
    probes,
    renderer,
    shaders,
)
from wgpu_lattice.scene import model as scene

# WGSL's layout rules for the types these structs use: (size, alignment) in bytes.
WGSL_TYPES = {"f32": (4, 4), "u32": (4, 4), "i32": (4, 4), "vec2f": (8, 8), "vec3f": (12, 16), "vec4f": (16, 16),
              "vec2u": (8, 8), "vec3u": (12, 16), "vec4u": (16, 16)}  # fmt: skip
# The aliases the shaders declare (alias NAME = TYPE;), by name.
ALIASES = dict(re.findall(r"^alias (\w+) = ([^;]+);", shaders.source("pixel"), re.M))


def wgsl_type(text: str) -> tuple[int, int]:
    """(size, alignment) of a WGSL type: a scalar or vector, atomic<T> (as T), array<T, N>, or a
    runtime-sized array<T> (size 0: it takes the rest of the buffer)."""
    text = text.replace(" ", "")
    text = ALIASES.get(text, text).replace(" ", "")
    if text.startswith("atomic<"):
        return wgsl_type(text[len("atomic<") : -1])
    if text.startswith("array<"):
        element, comma, count = text[len("array<") : -1].rpartition(",")
        if not comma:  # array<T>
            return 0, wgsl_type(count)[1]
        size, align = wgsl_type(element)
        count = constants.codes().get(count, count)  # array<u32, EVAL_SLOTS>: a const the loader declares
        return int(count) * (-(-size // align) * align), align
    return WGSL_TYPES[text]


def wgsl_struct(file: str, name: str) -> tuple[list[tuple[str, int]], int]:
    """(field name, offset) of a struct in wgsl/FILE.wgsl, and its size, by WGSL's rules."""
    text = shaders.source(file)
    body = re.search(rf"struct {name} \{{(.*?)\n\}}", text, re.S)
    assert body, f"no struct {name} in {file}.wgsl"
    fields, offset, largest = [], 0, 1
    for field_name, type_text in re.findall(r"^\s*(\w+)\s*:\s*(.+?),\s*(?://.*)?$", body.group(1), re.M):
        size, align = wgsl_type(type_text)
        offset = -(-offset // align) * align
        fields.append((field_name, offset))
        offset += size
        largest = max(largest, align)
    return fields, -(-offset // largest) * largest


@pytest.mark.parametrize(
    "file, struct, dtype",
    [
        ("common", "Frame", layouts.FRAME),
        ("probe", "Probe", layouts.PROBE),
        ("probe", "ProbeResult", layouts.PROBE_RESULT),
        ("stats", "WorkgroupStats", layouts.WORKGROUP_STATS),
        ("cone_pass", "ConeStop", layouts.CONE_STOP),
        ("pixel", "TracedColour", layouts.TRACED),
        ("pixel", "TracedPlane", layouts.TRACED_PLANE),
        ("phases", "Running", layouts.RUNNING),
        ("phase_pass", "Phase", layouts.PHASE),
        ("post", "BloomWeights", layouts.BLOOM_WEIGHTS),
    ],
)
def test_layout_mirrors_the_wgsl_struct(file, struct, dtype):
    fields, size = wgsl_struct(file, struct)
    assert [(n, dtype.fields[n][1]) for n in dtype.names] == fields
    assert dtype.itemsize == size


def test_refine_list_is_its_header_then_the_pixels():
    fields, _ = wgsl_struct("pixel", "RefineList")
    header = layouts.REFINE_LIST_HEADER
    assert [(n, header.fields[n][1]) for n in header.names] == fields[:-1]
    assert fields[-1] == ("pixels", header.itemsize) and header.itemsize == 16
    assert re.search(r"^\s*pixels: array<u32>,", shaders.source("pixel"), re.M)
    assert layouts.REFINE_LIST_PIXEL.type is np.uint32
    assert header.fields["dispatch"][0].shape == (3,)  # x, y, z: what an indirect dispatch reads
    # the Renderer sizes its list by these: a header, then a pixel for each the march pass traces
    r = renderer.Renderer(scene.load("lattice").with_knobs(antialias="adaptive", samples=4, render_scale=1.0), (8, 4))
    assert r.march.refine_list.size == header.itemsize + layouts.REFINE_LIST_PIXEL.itemsize * 32
    assert march_pass.empty_refine_list().tobytes() == np.array([0, 1, 1, 0], dtype=np.uint32).tobytes()


def test_bloom_tail_is_its_header_then_the_weights():
    fields, _ = wgsl_struct("bloom_tail", "BloomTail")
    header = layouts.BLOOM_TAIL_HEADER
    assert [(n, header.fields[n][1]) for n in header.names] == fields[:-1]
    assert fields[-1] == ("weights", header.itemsize)
    assert re.search(r"^\s*weights: array<f32>,", shaders.source("bloom_tail"), re.M)
    assert shaders.wgsl_const("bloom_tail", "TAIL_MOST") == bloom.TAIL_MOST


def test_each_bloom_weights_slot_is_a_uniform_binding_offset_apart():
    slot = layouts.BLOOM_WEIGHTS_SLOT
    assert [slot.fields[n][1] for n in slot.names] == [layouts.BLOOM_WEIGHTS.fields[n][1] for n in slot.names]
    assert slot.itemsize % gpu.device().limits["min-uniform-buffer-offset-alignment"] == 0


def test_wgsl_const_reads_the_sources_the_shaders_read(tmp_path, monkeypatch):
    assert shaders.wgsl_const("pixel", "REFINE_GROUP") == 64
    with pytest.raises(ValueError, match="declares no integer const NOWHERE"):
        shaders.wgsl_const("pixel", "NOWHERE")
    folder = tmp_path / "wgsl"
    shutil.copytree(shaders.wgsl_dir(), folder)
    path = folder / "pixel.wgsl"
    path.write_text(path.read_text().replace("const REFINE_GROUP = 64u;", "const REFINE_GROUP: u32 = 32u;"))
    monkeypatch.setenv(shaders.SHADERS_ENV, str(folder))
    shaders.clear()
    try:
        assert shaders.wgsl_const("pixel", "REFINE_GROUP") == 32
    finally:
        monkeypatch.delenv(shaders.SHADERS_ENV)
        shaders.clear()
    assert shaders.wgsl_const("pixel", "REFINE_GROUP") == 64


def test_layouts_scalar_kinds_match():
    """A u32 field is an unsigned integer on both sides, a float a float."""
    for file, struct, dtype in [("common", "Frame", layouts.FRAME), ("probe", "ProbeResult", layouts.PROBE_RESULT)]:
        text = re.search(rf"struct {struct} \{{(.*?)\}}", shaders.source(file), re.S).group(1)
        for name, type_name in re.findall(r"^\s*(\w+)\s*:\s*(\w+)", text, re.M):
            base = dtype.fields[name][0].base
            assert (base == np.uint32) == type_name.startswith(("u32", "vec2u", "vec3u", "vec4u")), name


def overrides(chain: str) -> set[str]:
    """The overrides a module declares, less those computed from others in the WGSL
    (`override TWIST_AMPLITUDE: f32 = PI * TWIST;`), which Python leaves alone."""
    found = re.findall(r"^override (\w+)[^=;]*(?:=([^;]*))?;", shaders.compose(chain), re.M)
    names = {name for name, _ in found}
    return {name for name, value in found if not set(re.findall(r"\b[A-Za-z_]\w*\b", value)) & names}


def test_every_constant_python_sets_is_an_override_of_its_shader():
    march = scene.load("lattice")
    display = set(constants.display(march))
    assert set(constants.march(march)) | display | {"GROUP", "ENCODE_SRGB", "REFINE_GROUPS"} <= overrides("march")
    assert display | {"GROUP", "ENCODE_SRGB"} == overrides("upscale")
    assert set(constants.post(march)) | display | {"GROUP", "SCALED", "ENCODE_SRGB"} <= overrides("post")
    assert set(constants.field(march)) | set(constants.tracer(march)) | {"GROUP"} <= overrides("probe")


def test_every_override_is_set_by_python():
    """An override Python never sets is a constant in disguise."""
    s = scene.load("lattice")
    # FILL, FILL_CONTRAST, EDGE_SIDE and COUNT_STATS: the frame plan's (constants.fill);
    # REFINE_GROUPS: the adapter's (march_pass.refine_groups)
    by_renderer = {
        "GROUP",
        "ENCODE_SRGB",
        "FILL",
        "FILL_CONTRAST",
        "EDGE_SIDE",
        "REFINE_GROUPS",
        "COUNT_STATS",
        *constants.display(s),
    }
    by_renderer |= set(lanes.constants({}))
    assert overrides("march") - set(constants.march(s)) == by_renderer
    assert overrides("post") - set(constants.post(s)) == {"GROUP", "SCALED", "ENCODE_SRGB", *constants.display(s)}


def test_workgroup_sizes_come_from_python():
    """Each workgroup size is an override Python sets (GROUP), or a const Python reads from the
    WGSL (shaders.wgsl_const): no number is written on both sides."""
    # and REFINE_GROUP, PHASE_GROUP, and the bloom tail's one workgroup (TAIL_GROUP: Python dispatches one)
    consts = {
        "REFINE_GROUP": shaders.wgsl_const("pixel", "REFINE_GROUP"),
        "PHASE_GROUP": phases.PHASE_GROUP,
        "TAIL_GROUP": shaders.wgsl_const("bloom_tail", "TAIL_GROUP"),
    }
    for chain in ("march", "upscale", "post", "probe"):
        sizes = re.findall(r"@workgroup_size\(([^)]*)\)", shaders.compose(chain))
        names = {name.strip() for size in sizes for name in size.split(",")}
        assert sizes and names <= {"GROUP", *consts}, (chain, sizes)
        assert "GROUP" in overrides(chain)
    assert march_pass.GROUP == 8 and post_pass.GROUP == 8 and probes.PROBE_GROUP == 64
    assert consts["TAIL_GROUP"] <= 256  # WebGPU's least maxComputeInvocationsPerWorkgroup


def test_codes_the_shaders_use_are_declared_from_the_scene():
    text = shaders.compose("march")
    used = set(re.findall(r"\b((?:GEOMETRY|VIEW|MARCHER)_[A-Z_]+)\b", text))
    declared = constants.codes()
    assert used <= set(declared)
    assert {"VIEW_SDF_SLICE", "VIEW_NORMALS", "VIEW_STEP_COST", "MARCHER_FIXED_STEP"} <= used
    for name, code in declared.items():
        assert f"const {name}: u32 = {code}u;" in text
    assert not re.search(r"\b(VIEW|MARCHER|GEOMETRY) [!=]= \d", text), "a code compared with a bare number"
