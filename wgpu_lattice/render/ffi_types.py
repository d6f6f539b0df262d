"""wgpu-py's C types, parsed by cffi in one go rather than one at a time (gpu.py calls warm()).

wgpu-py (0.32) names each C type it allocates or casts as a string (`ffi.new("WGPUBufferDescriptor *")`),
and cffi parses each new string on its first use with pycparser, declaring every typedef of
wgpu's header again each time: 20 to 60 ms a type on a 2-core machine, and a first render uses
48 of them (2.9 s of a 3.8 s `render --size 64x36` on a loaded machine, more than the device and
the pipelines together). warm() gives all the type strings wgpu-py's own source spells out to
one pycparser run (about 0.1 s), as the parameters of one declaration, and puts each into cffi's
cache of parsed types, built as cffi builds it (cffi's parse_type_and_quals and _typeof_locked,
for one parameter). Later calls find them there; nothing else changes. It leans on cffi's
internals (cffi 2.x): where they are not what it expects, it parses nothing, and cffi goes on
parsing each type on first use as before.
"""

from __future__ import annotations

import re
from pathlib import Path

# the first argument of the calls wgpu-py names a C type with; new_struct's takes " *" after it
_CALL = re.compile(
    r'\b(new_struct_p|new_struct|new_array|ffi\.(?:new|cast|callback|from_buffer|typeof|sizeof))\(\s*"([^"]+)"'
)


def type_strings(source: str) -> set[str]:
    """The C type strings named by the calls in one file of wgpu-py's source, as cffi is given them."""
    return {text + " *" if call == "new_struct" else text for call, text in _CALL.findall(source)}


def wgpu_type_strings() -> set[str]:
    """The type strings of every module of wgpu-py's wgpu-native backend."""
    from wgpu.backends import wgpu_native

    found = set()
    for path in Path(wgpu_native.__file__).parent.glob("*.py"):
        found |= type_strings(path.read_text(encoding="utf-8"))
    return found


def warm() -> int:
    """Parse the types wgpu-py names that cffi has not parsed yet, in one run; how many it added
    to cffi's cache (0 where there were none, or where cffi is not as expected)."""
    from wgpu.backends.wgpu_native._ffi import ffi

    try:
        parser, cache, lock, build = ffi._parser, ffi._parsed_types, ffi._lock, ffi._get_cached_btype
        with lock:  # cffi's own, held as its _typeof holds it
            todo = sorted(t for t in wgpu_type_strings() if t not in cache)
            if not todo:
                return 0
            ast = parser._parse("void __dummy(\n" + ",\n".join(todo) + "\n);")[0]
            params = ast.ext[-1].type.args.params
            if len(params) != len(todo):
                return 0
            parsed = {}
            for text, node in zip(todo, params, strict=True):
                kind = parser._get_type_and_quals(node.type)[0]
                is_function = kind.is_raw_function
                if is_function:
                    kind = kind.as_function_pointer()
                parsed[text] = (build(kind), is_function)
            cache.update(parsed)
            return len(parsed)
    except Exception:  # only a cache: cffi parses each type itself, as before
        return 0
