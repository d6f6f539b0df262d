"""Load the WGSL sources and compose them into shader modules.

The sources are the checkout's top-level ``wgsl/`` folder, shipped in the wheel as package data
(``wgpu_lattice/wgsl/``); wgsl_dir finds either. Each module is named for what it renders, and
holds the entry points of its files in MODULES. Each file names the files it uses in its header, a
line ``// needs: common sdf`` among its first comment lines, and a module is its entry files'
needs, theirs before them, each file once (chain). A module named "march+subgroups" (with_subgroups)
takes the sums over a subgroup's lanes of reduce_subgroup.wgsl, for a device with the "subgroup"
feature; any other, each invocation's own (reduce_plain.wgsl). "codes" is not a file: it declares the scene's
codes (scene.CODES) as WGSL consts, so the names the shaders switch on have their values in one
place.

WGPU_LATTICE_SHADERS=FOLDER reads the sources from another folder (a copy to edit, say, while
`wgpu-lattice run --watch` reloads them). A WGSL error is a ShaderError naming the source file, its
line and column, and naga's message.
"""

from __future__ import annotations

import functools
import os
import re
from importlib import resources
from pathlib import Path

import wgpu

from ..errors import LatticeError
from . import constants, field_file, gpu
from .shader_error import ShaderError, at_source

SHADERS_ENV = "WGPU_LATTICE_SHADERS"
PACKAGE = __package__.partition(".")[0]  # wgpu_lattice
GENERATED = "codes"  # the chain's first part, declared from scene.CODES rather than read from a file

# Each module by the files that hold its entry points (the march module's in the order its passes
# run); the files it is composed from follow from their needs (chain_of).
MODULES = {
    "march": ("cone_pass", "march_pass", "phase_pass", "fill_pass", "refine_pass"),
    "upscale": ("upscale",),
    "accumulate": ("accumulate",),
    "post": ("post", "bloom_tail"),
    "probe": ("probe",),
    "blit": ("blit",),
    "stats_total": ("stats_total",),
}
NEEDS = re.compile(r"^//\s*needs:(.*)$")  # the header line naming the files a file uses
# A needs line's name for the scene's distance field: wgsl/field_NAME.wgsl, NAME the scene's
# [geometry] kind (scene/fields.py). A module composed with one is named "march:sphere"; a module
# named without one has the lattice.
FIELD = "field"
DEFAULT_FIELD = "lattice"
# A field file's (field_file.py) interface is wgsl/user_field.wgsl, whose needs line's `user` is
# the file itself.
USER = "user"
USER_FIELD = "user_field"
# user_field.wgsl's `surface` is its surface's colour: the field file's own fn colour
# (user_colour.wgsl), or the tint every field has (user_tint.wgsl).
SURFACE = "surface"
# A needs line's `reduce` is how an invocation's counts are summed over its subgroup: with the
# subgroup operations (reduce_subgroup.wgsl) in a module named with SUBGROUPS, else each
# invocation alone (reduce_plain.wgsl), which a device without the feature compiles.
REDUCE = "reduce"
SUBGROUPS = "+subgroups"


def wgsl_dir() -> Path:
    """The folder the WGSL sources are read from: $WGPU_LATTICE_SHADERS; else the wheel's, inside
    the package (wgpu_lattice/wgsl/); else the checkout's, beside the package (wgsl/)."""
    override = os.environ.get(SHADERS_ENV)
    if override:
        path = Path(override).expanduser()
        if not path.is_dir():
            raise LatticeError(f"{SHADERS_ENV}={override}: no such folder")
        return path
    package = Path(str(resources.files(PACKAGE)))
    installed = package / "wgsl"
    return installed if installed.is_dir() else package.parent / "wgsl"


@functools.cache
def source(name: str) -> str:
    """The text of wgsl/NAME.wgsl, or the generated "codes" declarations."""
    if name == GENERATED:
        lines = [f"const {key}: u32 = {value}u;" for key, value in constants.codes().items()]
        return "// codes.wgsl (generated from scene.CODES by shaders.py)\n" + "\n".join(lines) + "\n"
    if field_file.is_part(name):
        text = field_file.source(name)
        field_file.check_names(name, text, declared(name))
        return text
    path = wgsl_dir() / f"{name}.wgsl"
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        if os.environ.get(SHADERS_ENV):
            raise LatticeError(f"shader source {path} is missing ({SHADERS_ENV} names its folder)") from None
        raise FileNotFoundError(f"shader source {path} is missing: reinstall wgpu-lattice") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:  # WGSL is UTF-8: the byte, and where it is
        line = data.count(b"\n", 0, err.start) + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        message = f"not UTF-8 text: byte {err.start} is {data[err.start : err.start + 1]!r} (WGSL files are UTF-8)"
        shown_line = data.split(b"\n")[line - 1].decode("utf-8", "replace")
        raise ShaderError(path.name, line, column, message, shown_line) from None


@functools.cache
def declared(field: str) -> dict[str, str]:
    """The module-scope names of the shaders' files that a field file `field` is composed with
    (fn, struct, const, override, var), each with its file: what the field file may not name
    its own."""
    names = dict.fromkeys(constants.codes(), GENERATED)
    for entries in MODULES.values():
        files = chain(*entries, field=field)
        if field not in files:
            continue
        for name in files:
            if name != field and name != GENERATED:
                for _, word in field_file.DECLARED.findall(source(name)):
                    names.setdefault(word, f"{name}.wgsl")
    return names


def wgsl_const(file: str, name: str) -> int:
    """The integer const NAME of wgsl/FILE.wgsl (`const NAME = 64u;`, `const NAME: u32 = 64u;`), as
    the shaders read it (source): a size the WGSL declares and Python sizes by."""
    pattern = rf"^const {re.escape(name)}\s*(?::\s*\w+\s*)?=\s*(0x[0-9a-fA-F]+|\d+)[ui]?\s*;"
    found = re.search(pattern, source(file), re.M)
    if found is None:
        raise ValueError(f"{file}.wgsl declares no integer const {name}")
    return int(found.group(1), 0)


def needs(name: str) -> tuple[str, ...]:
    """The files wgsl/NAME.wgsl names on its header's `// needs:` line (its leading comment lines),
    in order; none for the generated codes or a file with no such line."""
    return _needs(name)[1]


def _needs(name: str) -> tuple[int | None, tuple[str, ...]]:
    """The line of NAME.wgsl's `// needs:` header (None where it has none) and the files it names."""
    if name == GENERATED:
        return None, ()
    if field_file.is_part(name):
        return None, field_file.NEEDS
    for number, line in enumerate(source(name).split("\n"), start=1):
        if not line.startswith("//"):
            break
        found = NEEDS.match(line)
        if found:
            return number, tuple(found.group(1).split())
    return None, ()


def with_field(module: str, field: str) -> str:
    """The name of module `module` composed with the distance field `field` ("march:sphere", or
    "march:file=PATH" for a field file)."""
    return f"{module}:{field}"


def of_scene(module: str, scene) -> str:
    """The name of module `module` composed with the field `scene` traces."""
    return with_field(module, field_file.field_of(scene))


def with_subgroups(module: str) -> str:
    """The name of module `module` ("march:sphere") summing over subgroups ("march+subgroups:sphere")."""
    base, colon, field = module.partition(":")
    return base if base.endswith(SUBGROUPS) else f"{base}{SUBGROUPS}{colon}{field}"


def base_of(module: str) -> str:
    """The MODULES name of a module's name ("march" of "march+subgroups:sphere")."""
    return module.partition(":")[0].removesuffix(SUBGROUPS)


def _part(name: str, field: str, subgroups: bool = False) -> str:
    """A needs line's name as the loader takes it for a module of `field`: `field` is the field's
    file (user_field.wgsl for a field file), `user` a field file itself, `surface` its colour;
    `reduce` the subgroups' sums with `subgroups`, else each invocation's own."""
    if name == REDUCE:
        return "reduce_subgroup" if subgroups else "reduce_plain"
    if name == FIELD:
        return USER_FIELD if field_file.is_part(field) else f"{FIELD}_{field}"
    if name in (USER, SURFACE):
        if not field_file.is_part(field):
            raise ShaderError(f"{USER_FIELD}.wgsl", None, None, "composed without a field file")
        if name == SURFACE:
            return "user_colour" if field_file.has_colour(field) else "user_tint"
        return field
    return name


def chain_of(module: str) -> tuple[str, ...]:
    """The files module `module` ("march", "march:FIELD" or "march+subgroups:FIELD") is composed
    from, in order (chain)."""
    base, _, field = module.partition(":")
    return chain(*MODULES[base_of(module)], field=field or DEFAULT_FIELD, subgroups=base.endswith(SUBGROUPS))


@functools.cache
def chain(*files: str, field: str = DEFAULT_FIELD, subgroups: bool = False) -> tuple[str, ...]:
    """The files that `files` are composed with, in order: their needs and theirs, each after the
    files it needs and each once (depth first), each of `files` after its needs; a need of the
    field is the file of `field`, and of `reduce` reduce_subgroup.wgsl with `subgroups`. A needs line
    naming no file, or files that need each other, is a ShaderError at that line."""
    order: list[str] = []

    def visit(name: str, path: tuple[str, ...]) -> None:
        if name in order:
            return
        path = (*path, name)
        line, names = _needs(name)
        for needed in names:
            needed = _part(needed, field, subgroups)
            if needed in path:
                loop = " -> ".join((*path[path.index(needed) :], needed))
                raise ShaderError(f"{name}.wgsl", line, None, f"the needs go round: {loop}")
            if needed != GENERATED and not field_file.is_part(needed) and not (wgsl_dir() / f"{needed}.wgsl").is_file():
                raise ShaderError(f"{name}.wgsl", line, None, f"needs {needed}: there is no {needed}.wgsl")
            visit(needed, path)
        order.append(name)

    for name in files:
        visit(name, ())
    return tuple(order)


def compose(module: str, substitutions: dict[str, str] | None = None) -> str:
    """The WGSL text of one module: its files joined, placeholders replaced."""
    text = "\n".join(source(name) for name in chain_of(module))
    for key, value in (substitutions or {}).items():
        text = text.replace(key, value)
    return text


def shown(name: str) -> str:
    """A part of a module as errors name it: NAME.wgsl, "codes", or a field file's path."""
    if name == GENERATED:
        return name
    return field_file.shown(name) if field_file.is_part(name) else f"{name}.wgsl"


def locate(module: str, line: int) -> tuple[str, int]:
    """The file (NAME.wgsl, "codes" for the generated part, or a field file's path) and its line
    that line `line` of compose(module) comes from. Placeholders hold no newlines, so
    substitutions move no line."""
    part, line = _part_at(module, line)
    return shown(part), line


def _part_at(module: str, line: int) -> tuple[str, int]:
    start = 1
    for name in chain_of(module):
        length = source(name).count("\n") + 1  # the join's newline ends each part's last line
        if line < start + length:
            return name, line - start + 1
        start += length
    raise ValueError(f"line {line} is past the end of the composed {module!r} module")


_PLACE = re.compile(r"┌─ [^\n]*?:(\d+):(\d+)")
_MESSAGE = re.compile(r"^Shader .*?error: (.+)$", re.MULTILINE)
_NOTE = re.compile(r"^\s*= (.+)$", re.MULTILINE)


def shader_error(chain: str, err: Exception) -> ShaderError:
    """naga's report of a module composed from `chain` (wgpu raises it as a GPUValidationError),
    with its line mapped back to the source file and moved to the broken line (at_source)."""
    text = str(err)
    message = _MESSAGE.search(text)
    message = message.group(1).strip() if message else text.strip().splitlines()[-1].strip()
    note = _NOTE.search(text)
    if note and note.group(1).strip() not in message:
        message = f"{message}: {note.group(1).strip()}"
    place = _PLACE.search(text)
    if place is None:
        return ShaderError(f"{MODULES[base_of(chain)][-1]}.wgsl ({chain} module)", None, None, message)
    part, line = _part_at(chain, int(place.group(1)))
    return at_source(shown(part), source(part), line, int(place.group(2)), message)


_BINDING = re.compile(r"@group\((\d+)\)\s*@binding\((\d+)\)\s*var(?:<[^>]*>)?\s+(\w+)")


def bindings(chain: str, group: int = 0) -> dict[str, int]:
    """The binding numbers of a group (0: the frame's resources; 1: a dispatch's own, phases.py)
    in a module, by the names its variables have in the WGSL: the WGSL is their one source, and
    the bind groups are made by name."""
    found = _BINDING.findall(compose(chain))
    return {name: int(number) for g, number, name in found if int(g) == group}


def bind_group(pipeline, chain: str, resources: dict, group: int = 0):
    """A bind group of group `group` of a pipeline made from `chain`, its resources named as the
    WGSL names its bindings (bindings)."""
    numbers = bindings(chain, group)
    entries = [{"binding": numbers[name], "resource": resource} for name, resource in resources.items()]
    return gpu.device().create_bind_group(layout=pipeline.get_bind_group_layout(group), entries=entries)


def covering(size, group: int) -> tuple[int, int]:
    """Workgroups of group x group pixels covering an image of `size` (width, height, ...)."""
    return -(-size[0] // group), -(-size[1] // group)


def clear() -> None:
    """Forget the sources, modules and pipelines made so far, so the next ones read the files again."""
    source.cache_clear()
    declared.cache_clear()
    chain.cache_clear()
    module.cache_clear()
    _compute_pipeline.cache_clear()
    _render_pipeline.cache_clear()


def pipeline_constants(values: dict) -> dict:
    """Override constants as wgpu takes them: numbers, with booleans as 0.0 or 1.0."""
    return {k: float(v) if isinstance(v, bool) else v for k, v in values.items()}


@functools.cache
def module(chain: str, output_format: str = "rgba16float"):
    """A compiled shader module, cached per device until clear(); a ShaderError where the WGSL
    does not compile."""
    code = compose(chain, {"OUTPUT_FORMAT": output_format})
    try:
        return gpu.device().create_shader_module(label=chain, code=code)
    except wgpu.GPUValidationError as err:
        raise shader_error(chain, err) from None


def compute_pipeline(chain: str, constants: dict, output_format: str = "rgba16float", entry: str = "main"):
    """The compute pipeline of one entry point of a module with its override constants, compiled
    once per process: every Renderer, probe and switch back to a scene already seen reuses it."""
    values = tuple(sorted(pipeline_constants(constants).items()))
    return _compute_pipeline(chain, entry, output_format, values)


def compiled_pipelines() -> int:
    """How many compute pipelines this process holds (each compiled once)."""
    return _compute_pipeline.cache_info().currsize


@functools.cache
def _compute_pipeline(chain: str, entry: str, output_format: str, constants: tuple):
    return gpu.device().create_compute_pipeline(
        label=f"{base_of(chain)} {entry}",  # "march main", whatever its field
        layout="auto",
        compute={"module": module(chain, output_format), "entry_point": entry, "constants": dict(constants)},
    )


def render_pipeline(chain: str, target_format: str, constants: dict):
    """The render pipeline of a module's vs_main and fs_main (one triangle list into one target of
    `target_format`), compiled once per process like compute_pipeline."""
    return _render_pipeline(chain, target_format, tuple(sorted(pipeline_constants(constants).items())))


@functools.cache
def _render_pipeline(chain: str, target_format: str, constants: tuple):
    shader = module(chain)
    return gpu.device().create_render_pipeline(
        label=chain,
        layout="auto",
        vertex={"module": shader, "entry_point": "vs_main"},
        fragment={
            "module": shader,
            "entry_point": "fs_main",
            "targets": [{"format": target_format}],
            "constants": dict(constants),
        },
        primitive={"topology": "triangle-list"},
    )
