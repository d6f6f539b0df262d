"""A start that does only what the frame needs: wgpu-py's C types parsed in one go (ffi_types.py),
and the pipelines of the passes a frame dispatches, each compiled once per process (shaders.py).
Timings are in benchmarks/start_time.py; these check what is built, not how fast."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# In a fresh process (cffi's cache is per process): count the types cffi parses one at a time
# after the device is made, through a first frame read back.
COUNT_PARSES = """
import json, numpy as np
from wgpu.backends.wgpu_native._ffi import ffi
from wgpu_lattice.render import gpu
from wgpu_lattice.render.renderer import Renderer
gpu.device()
one_by_one = []
parse = ffi._parser.parse_type
ffi._parser.parse_type = lambda cdecl: one_by_one.append(cdecl) or parse(cdecl)
r = Renderer("lattice", (32, 18))
r.render(1.0)
image = r.read()
print(json.dumps({"one_by_one": one_by_one, "warmed": len(ffi._parsed_types), "lit": int((image[..., :3] > 0).sum())}))
"""


def test_a_first_frame_parses_no_c_type_one_at_a_time():
    proc = subprocess.run(
        [sys.executable, "-c", COUNT_PARSES], capture_output=True, text=True, timeout=300, cwd=ROOT,
        env={**__import__("os").environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["one_by_one"] == [], f"cffi parsed these one at a time: {got['one_by_one']}"
    assert got["warmed"] > 40 and got["lit"] > 0


def test_the_types_warmed_are_the_ones_cffi_builds_itself():
    """Each type warm() puts in cffi's cache is the type cffi's own parse gives for that string."""
    from cffi import FFI
    from wgpu.backends.wgpu_native._ffi import ffi, get_wgpu_header

    from wgpu_lattice.render import ffi_types

    ffi_types.warm()
    fresh = FFI()  # cffi's own answer, type by type, from the same header
    fresh.cdef(get_wgpu_header())
    for text in sorted(ffi_types.wgpu_type_strings())[::7]:  # a seventh of them: each parse is slow
        ours, theirs = ffi._typeof(text, True), fresh._typeof(text, True)  # function types too
        assert (ours.cname, ours.kind) == (theirs.cname, theirs.kind), text
        item = ours.item if ours.kind in ("pointer", "array") and ours.item.kind == "struct" else None
        if item is not None:  # the struct's layout: its fields and their offsets
            assert [(n, f.offset) for n, f in item.fields] == [(n, f.offset) for n, f in theirs.item.fields], text
