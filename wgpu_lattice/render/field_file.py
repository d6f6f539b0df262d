"""A scene's own distance field: the WGSL file its [geometry] wgsl names (scene/fields.py FILE),
read as one part of the modules that trace it, checked for the function the field interface
calls (wgsl/user_field.wgsl), and named in errors as a path the user knows.

A module traced through a field file is named "march:file=/its/path.wgsl" (shaders.with_field);
the part "file=/its/path.wgsl" is the file itself.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from ..scene import field_text, fields
from .shader_error import ShaderError

PREFIX = "file="
SIGNATURE = "fn sdf(p: vec3f, time: f32) -> f32"  # what a field file defines (docs/fields.md)
COLOUR_SIGNATURE = "fn colour(p: vec3f, time: f32) -> vec3f"  # what it may define too
NEEDS = ("common", "sdf")  # what a field file may use: common.wgsl's and sdf.wgsl's functions
_SDF = re.compile(r"\bfn\s+sdf\s*\(([^)]*)\)\s*(?:->\s*([\w<>]+))?")
_COLOUR = re.compile(r"\bfn\s+colour\s*\(([^)]*)\)\s*(?:->\s*([\w<>]+))?")
_FN = re.compile(r"\bfn\s+(\w+)")
_VEC3F = ("vec3f", "vec3<f32>")


def field_of(scene) -> str:
    """The field part of the name of a module that traces `scene`: its kind, or its file's."""
    g = scene.geometry
    return PREFIX + g["wgsl"] if g["kind"] == fields.FILE else g["kind"]


def is_part(name: str) -> bool:
    """Whether a part of a module is a field file (rather than a file of wgsl/)."""
    return name.startswith(PREFIX)


def shown(name: str) -> str:
    """A field file's path as errors show it: relative to the working folder where it is inside;
    one made from text (scene/field_text.py) as its maker named it ("<wgsl string>")."""
    path = Path(name.removeprefix(PREFIX))
    if (made := field_text.shown(path)) is not None:
        return made
    try:
        return os.fspath(path.relative_to(Path.cwd()))
    except ValueError:
        return os.fspath(path)


def source_line(text: str, line: int | None) -> str:
    """Line `line` of a field file's text (empty where there is none)."""
    lines = text.split("\n")
    return lines[line - 1] if line is not None and 0 < line <= len(lines) else ""


def source(name: str) -> str:
    """The text of a field file, with the functions the field interface calls checked: fn sdf
    taking the point (vec3f) and the scene time (f32) and returning the distance (f32), and fn
    colour, where it has one, taking the same and returning the surface's colour (vec3f)."""
    path = Path(name.removeprefix(PREFIX))
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ShaderError(shown(name), None, None, "no such field file (the scene's [geometry] wgsl)") from None
    except UnicodeDecodeError:
        raise ShaderError(shown(name), None, None, "not UTF-8 text (WGSL files are UTF-8)") from None
    code = _code(text)
    found = _SDF.search(code)
    if found is None:
        others = [fn for fn in _FN.findall(code) if "sdf" in fn.lower()]
        hint = f" (it defines {', '.join(others)})" if others else ""
        raise ShaderError(shown(name), None, None, f"no {SIGNATURE}: the field's distance{hint}")
    _check_signature(
        name, code, text, found, "f32", f"the field's distance is {SIGNATURE} (the point, the scene time; the distance)"
    )
    found = _COLOUR.search(code)
    if found is not None:
        message = f"the surface's colour is {COLOUR_SIGNATURE} (the point, the scene time; linear RGB)"
        _check_signature(name, code, text, found, _VEC3F, message)
    return text


def _code(text: str) -> str:
    """A field file's text with its comments blanked (its lines and columns kept)."""
    return re.sub(r"//[^\n]*", lambda m: " " * len(m.group()), text)


# WGSL's built-in functions (the WGSL spec, section 17): a field file that declares one hides it
# from every file of the module, the shaders' own among them.
BUILTINS = frozenset(
    (
        "abs",
        "acos",
        "acosh",
        "all",
        "any",
        "arrayLength",
        "asin",
        "asinh",
        "atan",
        "atan2",
        "atanh",
        "bitcast",
        "ceil",
        "clamp",
        "cos",
        "cosh",
        "countLeadingZeros",
        "countOneBits",
        "countTrailingZeros",
        "cross",
        "degrees",
        "determinant",
        "distance",
        "dot",
        "dot4I8Packed",
        "dot4U8Packed",
        "dpdx",
        "dpdxCoarse",
        "dpdxFine",
        "dpdy",
        "dpdyCoarse",
        "dpdyFine",
        "exp",
        "exp2",
        "extractBits",
        "faceForward",
        "firstLeadingBit",
        "firstTrailingBit",
        "floor",
        "fma",
        "fract",
        "frexp",
        "fwidth",
        "fwidthCoarse",
        "fwidthFine",
        "insertBits",
        "inverseSqrt",
        "ldexp",
        "length",
        "log",
        "log2",
        "max",
        "min",
        "mix",
        "modf",
        "normalize",
        "pack2x16float",
        "pack2x16snorm",
        "pack2x16unorm",
        "pack4x8snorm",
        "pack4x8unorm",
        "pow",
        "quantizeToF16",
        "radians",
        "reflect",
        "refract",
        "reverseBits",
        "round",
        "saturate",
        "select",
        "sign",
        "sin",
        "sinh",
        "smoothstep",
        "sqrt",
        "step",
        "storageBarrier",
        "tan",
        "tanh",
        "textureBarrier",
        "textureDimensions",
        "textureGather",
        "textureLoad",
        "textureSample",
        "textureSampleLevel",
        "textureStore",
        "transpose",
        "trunc",
        "unpack2x16float",
        "unpack2x16snorm",
        "unpack2x16unorm",
        "unpack4x8snorm",
        "unpack4x8unorm",
        "workgroupBarrier",
        "workgroupUniformLoad",
        "atomicAdd",
        "atomicLoad",
        "atomicStore",
        "atomicMax",
        "atomicMin",
        "atomicSub",
    )
)
# A declaration (its kind, its name): at module scope where it starts a line (shaders.declared).
DECLARED = re.compile(
    r"^[ \t]*(?:@\w+(?:\([^)]*\))?\s*)*(fn|struct|const|override|var(?:<[^>]*>)?|alias)\s+(\w+)", re.M
)


def check_names(name: str, text: str, shaders: dict[str, str]) -> None:
    """A ShaderError at the first module-scope name of a field file that is a WGSL built-in
    function's or a name of the shaders' own (`shaders`: name -> the file that declares it), which
    the module would take for the file's: each is the user's to rename."""
    code = _code(text)
    depth_at = _depths(code)
    for found in DECLARED.finditer(code):
        if depth_at[found.start(2)]:
            continue  # a function's own let, var or const
        word = found.group(2)
        if word in BUILTINS:
            why = f"WGSL's built-in {word}(), which the shaders call"
        elif word in shaders:
            why = f"the shaders' own {word} ({shaders[word]})"
        else:
            continue
        line = code.count("\n", 0, found.start(2)) + 1
        column = found.start(2) - (code.rfind("\n", 0, found.start(2)) + 1) + 1
        message = f"{found.group(1).split('<')[0]} {word} would hide {why}: rename it"
        raise ShaderError(shown(name), line, column, message, source_line(text, line))


def _depths(code: str) -> list[int]:
    """The brace depth at each character of `code`."""
    depth, out = 0, []
    for ch in code:
        depth += ch == "{"
        depth -= ch == "}"
        out.append(depth)
    return out


def has_colour(name: str) -> bool:
    """Whether a field file defines fn colour (its surface's colour, in place of the tint)."""
    return _COLOUR.search(_code(source(name))) is not None


def _check_signature(name: str, code: str, text: str, found: re.Match, returns, message: str) -> None:
    """A ShaderError at `found`, a fn of the field interface, unless it takes (vec3f, f32) and
    returns `returns` (a type's name, or the names of one type)."""
    params = [p.strip() for p in found.group(1).split(",") if p.strip()]
    types = [p.partition(":")[2].replace(" ", "") for p in params]
    returns = (returns,) if isinstance(returns, str) else returns
    if len(types) != 2 or types[0] not in _VEC3F or types[1] != "f32" or found.group(2) not in returns:
        line = code.count("\n", 0, found.start()) + 1
        column = found.start() - (code.rfind("\n", 0, found.start()) + 1) + 1
        raise ShaderError(shown(name), line, column, message, source_line(text, line))
