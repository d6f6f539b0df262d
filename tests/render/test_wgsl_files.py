"""The WGSL files: where the loader finds them, each short and saying what it holds, and each
file's `// needs:` header naming what it uses, from which the loader composes every module."""

import re
from pathlib import Path

import pytest

from wgpu_lattice.render import constants, gpu, shaders
from wgpu_lattice.scene import fields

ROOT = Path(__file__).resolve().parents[2]
FILES = sorted(p.stem for p in (ROOT / "wgsl").glob("*.wgsl"))
MOST_LINES = 300
# What a file can declare for another to use, at module scope.
DECLARED = re.compile(r"^(?:@\w+(?:\([^)]*\))?\s*)*(?:fn|struct|const|override|var(?:<[^>]*>)?)\s+(\w+)", re.M)


# What every field's file declares for the tracers (scene/fields.py): the needs name `field` stands
# for the scene's field's file.
FIELD_INTERFACE = {"Field", "field", "map", "gradient", "field_step_scale", "field_ray_step_scale", "field_colour"}
# A field file (examples/gyroid.wgsl is one) offers sdf, which user_field.wgsl makes that interface of.
FIELD_FILE = "file=" + str(ROOT / "examples" / "gyroid.wgsl")


def resolved(name: str, field: str = "lattice") -> str:
    """A needs line's name as the loader takes it: `field` is the file of the scene's field, and
    `lanes` each invocation's own sums (a module named without subgroups)."""
    if name == shaders.REDUCE:
        return "reduce_plain"
    return f"field_{field}" if name == shaders.FIELD else name


def code(name: str) -> str:
    """NAME.wgsl without its comments."""
    return re.sub(r"//[^\n]*", "", shaders.source(name))


def test_a_checkout_reads_its_top_level_wgsl_folder():
    assert shaders.wgsl_dir() == ROOT / "wgsl"
    assert len(FILES) >= 15 and not list((ROOT / "wgpu_lattice").rglob("*.wgsl"))


@pytest.mark.parametrize("name", FILES)
def test_a_file_is_short_and_its_header_says_what_it_holds(name):
    lines = shaders.source(name).split("\n")
    assert len(lines) - 1 <= MOST_LINES, f"{name}.wgsl has {len(lines) - 1} lines"
    header = [line for line in lines[:3] if line.startswith("//")]
    assert any(line.startswith(f"// {name}.wgsl: ") for line in header), header


@pytest.mark.parametrize("name", FILES)
def test_a_file_compiles_with_the_files_its_header_names(name, tmp_path):
    """The needs are enough: the file and its needs alone are a module naga accepts."""
    field = FIELD_FILE if name == shaders.USER_FIELD else shaders.DEFAULT_FIELD
    if name == "user_colour":  # a field file's own colour: one that has one
        coloured = tmp_path / "coloured.wgsl"
        coloured.write_text(
            "fn sdf(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }\n"
            "fn colour(p: vec3f, time: f32) -> vec3f { return abs(p); }\n"
        )
        field = f"file={coloured}"
    if name == "reduce_subgroup" and not gpu.subgroups():
        pytest.skip("the subgroup operations compile only where the device has the feature")
    text = "\n".join(shaders.source(part) for part in shaders.chain(name, field=field))
    gpu.device().create_shader_module(label=name, code=text.replace("OUTPUT_FORMAT", "rgba8unorm"))


def offered(name: str) -> set[str]:
    """The names NAME.wgsl (or the generated codes, or any field's file) declares for other files."""
    if name == shaders.FIELD:
        return FIELD_INTERFACE
    if name == shaders.USER:
        return {"sdf", "colour"}
    if name == shaders.SURFACE:  # user_colour.wgsl or user_tint.wgsl
        return {"surface_colour"}
    if name == shaders.REDUCE:  # reduce_plain.wgsl or reduce_subgroup.wgsl
        return set(DECLARED.findall(code("reduce_plain")))
    return set(constants.codes()) if name == shaders.GENERATED else set(DECLARED.findall(code(name)))


def source_of(other: str, word: str) -> str:
    """The needs name under which file `other` offers `word`: `field` for a field's file (and
    user_field.wgsl, a field file's) offering the field interface, `surface` for a field file's
    colour (user_colour.wgsl or user_tint.wgsl), else its own name."""
    if word in FIELD_INTERFACE and (other.startswith("field_") or other == shaders.USER_FIELD):
        return shaders.FIELD
    if other.startswith("reduce_"):
        return shaders.REDUCE
    return shaders.SURFACE if word in offered(shaders.SURFACE) else other


@pytest.mark.parametrize("name", FILES)
def test_a_file_s_header_names_the_files_it_draws_on(name):
    """The needs are the files whose names the file uses: each one it names offers something it
    uses, and each name it uses that another file declares comes from a file it names."""
    text = re.sub(r"\bstruct\s+\w+\s*\{[^}]*\}", "", code(name))  # fields are read as .name
    local = set(re.findall(r"\b(?:let|var)\s+(\w+)", text))
    for params in re.findall(r"\bfn\s+\w+\s*\(([^)]*)\)", text):
        local |= set(re.findall(r"(\w+)\s*:", params))
    words = set(re.findall(r"(?<![.\w])([A-Za-z_]\w*)", text)) - offered(name) - local
    for needed in shaders.needs(name):
        assert words & offered(needed), f"{name}.wgsl needs {needed} but uses nothing of it"
    for word in sorted(words):
        sources = {
            source_of(other, word) for other in [shaders.GENERATED, *FILES] if other != name and word in offered(other)
        }
        assert not sources or sources & set(shaders.needs(name)), f"{name}.wgsl uses {word} of {sorted(sources)}"


def test_each_module_is_its_entry_files_after_what_they_need():
    for module, entries in shaders.MODULES.items():
        files = shaders.chain_of(module)
        assert files[-1] == entries[-1] and set(entries) <= set(files), module
        for k, name in enumerate(files):
            assert {resolved(n) for n in shaders.needs(name)} <= set(files[:k]), (module, name)
    assert shaders.chain_of("march")[:2] == ("codes", "common")
    assert {"tiles", "pixel", "stats", "render_path", "cone_pass"} <= set(shaders.chain_of("march"))
    assert shaders.chain_of("blit") == ("blit",)


def test_every_field_is_a_declaration_and_a_file_with_the_interface():
    """A field is its Field in scene/fields.py and its wgsl/field_NAME.wgsl, which offers what the
    tracers call; a module composed with a field has that field's file in place of `field`."""
    assert {f"field_{name}" for name in fields.names()} == {name for name in FILES if name.startswith("field_")}
    for name in fields.names():
        assert offered(f"field_{name}") >= FIELD_INTERFACE, name
        files = shaders.chain_of(shaders.with_field("march", name))
        assert f"field_{name}" in files and not {f for f in files if f.startswith("field_")} - {f"field_{name}"}
    assert "field_lattice" in shaders.chain_of("march")  # a module named without one has the lattice


def test_the_lanes_are_summed_over_subgroups_only_in_a_module_named_for_them():
    """`reduce` is reduce_subgroup.wgsl in a "+subgroups" module, reduce_plain.wgsl in any other;
    both offer the same functions, so either composes with the files that need them."""
    plain, sub = shaders.chain_of("march:sphere"), shaders.chain_of(shaders.with_subgroups("march:sphere"))
    assert "reduce_plain" in plain and "reduce_subgroup" not in plain
    assert "reduce_subgroup" in sub and "reduce_plain" not in sub and "field_sphere" in sub
    assert shaders.with_subgroups("march:sphere") == "march+subgroups:sphere"
    assert shaders.base_of("march+subgroups:sphere") == "march"
    assert offered("reduce_plain") == offered("reduce_subgroup") >= {"sum_lanes", "first_lane"}


def test_how_it_works_lists_every_file():
    table = (ROOT / "docs" / "how-it-works.md").read_text().split("## The shaders", 1)[1].split("\n## ", 1)[0]
    assert set(re.findall(r"^\| `(\w+)\.wgsl` \|", table, re.M)) == set(FILES)


def needs_line(folder: Path, name: str, files: str) -> int:
    """Set NAME.wgsl's needs header in a copy of the sources to `files`; its line number."""
    path = folder / f"{name}.wgsl"
    lines = path.read_text().split("\n")
    number = next(n for n, line in enumerate(lines) if line.startswith("// needs:"))
    lines[number] = f"// needs: {files}"
    path.write_text("\n".join(lines))
    return number + 1


def test_a_needs_line_naming_no_file_is_an_error_at_that_line(wgsl_copy):
    line = needs_line(wgsl_copy, "stats", "common pixel nowhere")
    with pytest.raises(shaders.ShaderError) as caught:
        shaders.module("march")
    assert str(caught.value) == f"stats.wgsl:{line}: needs nowhere: there is no nowhere.wgsl"


def test_needs_that_go_round_are_an_error_naming_the_loop(wgsl_copy):
    (wgsl_copy / "common.wgsl").write_text("// needs: tiles\n" + (wgsl_copy / "common.wgsl").read_text())
    with pytest.raises(shaders.ShaderError) as caught:
        shaders.chain_of("post")
    assert str(caught.value) == "tiles.wgsl:1: the needs go round: common -> tiles -> common"


def test_a_shader_folder_of_one_s_own_is_composed_by_its_own_headers(wgsl_copy):
    """WGPU_LATTICE_SHADERS: a file added to the copy, and named in a header there, joins the module."""
    (wgsl_copy / "extra.wgsl").write_text("// needs: common\n// extra.wgsl: one more const.\nconst EXTRA = 7u;\n")
    needs_line(wgsl_copy, "tiles", "common extra")
    assert shaders.wgsl_dir() == wgsl_copy
    files = shaders.chain_of("march")
    assert files.index("extra") < files.index("tiles") and "extra" not in shaders.chain_of("post")
    assert "const EXTRA = 7u;" in shaders.compose("march")
    shaders.module("march")
