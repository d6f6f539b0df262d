"""A start that does only what the frame needs: wgpu-py's C types parsed in one go (ffi_types.py),
and the pipelines of the passes a frame dispatches, each compiled once per process (shaders.py).
Timings are in benchmarks/start_time.py; these check what is built, not how fast."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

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
        env={**os.environ, "PYTHONPATH": str(ROOT)},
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


# --- pipelines: only the frame's, and each once per process -------------------------------------


def created(monkeypatch) -> list[str]:
    """The labels of the compute and render pipelines the device creates from now on."""
    import wgpu

    from wgpu_lattice.render import gpu

    labels = []
    kind = type(gpu.device())
    for name in ("create_compute_pipeline", "create_render_pipeline"):
        make = getattr(kind, name)

        def counting(self, *args, _make=make, **kwargs):
            labels.append(kwargs.get("label", ""))
            return _make(self, *args, **kwargs)

        monkeypatch.setattr(kind, name, counting)
    assert isinstance(gpu.device(), wgpu.GPUDevice)
    return labels


def variant(strength: float, *, bloom: bool, cone: bool, antialias: str):
    """The default scene with bloom, the cone pass and adaptive anti-aliasing as asked (no fill,
    so with anti-aliasing off no refine pass either), and a
    vignette strength and a twist no other test uses, so that neither its post nor its march
    pipelines are in the cache yet (whichever tests ran before in this process)."""
    import dataclasses

    from wgpu_lattice.scene.model import load

    scene = load("lattice").with_knobs(cone=cone, antialias=antialias, samples=4, render_scale=1.0, fill=False)
    effects = {**scene.effects, "bloom": bloom, "vignette_strength": strength}
    return dataclasses.replace(scene, effects=effects, geometry={**scene.geometry, "twist": strength / 7})


def test_a_frame_without_refine_cone_or_bloom_compiles_none_of_their_pipelines(monkeypatch):
    from wgpu_lattice.render.renderer import Renderer

    labels = created(monkeypatch)
    plain = Renderer(variant(0.3125, bloom=False, cone=False, antialias="off"), (32, 18))
    plain.render(1.0)
    assert plain.read()[..., :3].any()
    assert sorted(labels) == ["march main", "post composite"]
    labels.clear()
    Renderer(variant(0.3125, bloom=True, cone=True, antialias="adaptive"), (32, 18)).render(1.0)
    assert sorted(labels) == sorted(
        ["march main", "march cone_main", "march refine_main", "post bright_down", "post down", "post up",
         "post up_top", "post composite"]
    )  # fmt: skip


def test_a_scene_or_quality_seen_before_compiles_nothing_again(monkeypatch):
    """Switching back and forth between scenes and qualities, as the window does, at other sizes,
    and the window's blit for a canvas format seen before: no pipeline is created twice."""
    from wgpu_lattice.render import shaders
    from wgpu_lattice.render.renderer import Renderer
    from wgpu_lattice.scene.model import load

    labels = created(monkeypatch)
    scenes = [variant(0.296875, bloom=True, cone=True, antialias="off"), load("lattice").with_quality("low"),
              load("normals").with_quality("medium")]  # fmt: skip
    for scene in scenes:
        Renderer(scene, (24, 16)).render(0.5)
        shaders.render_pipeline("blit", "bgra8unorm", {"DECODE_SRGB": False})
    first_time = len(labels)
    assert first_time > 0
    for scene in scenes[::-1] + scenes:
        r = Renderer(scene, (40, 20))
        r.render(2.0)
        r.resize((20, 12))
        r.render(2.0)
        shaders.render_pipeline("blit", "bgra8unorm", {"DECODE_SRGB": False})
    assert len(labels) == first_time, labels[first_time:]


# --- render says what it does at once ------------------------------------------------------------


def test_render_says_what_it_renders_before_the_gpu_is_touched(tmp_path):
    """The start line comes before the adapter is looked for: with no adapter to be had it is
    there, and then the error."""
    out = tmp_path / "a.png"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "WGPU_LATTICE_ADAPTER": "no-such-adapter"}
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice.cli", "render", "--size", "16x9", "-o", str(out)],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == f"rendering lattice at 16x9: 1 frame to {out}\n"
    assert proc.stderr.startswith("wgpu-lattice: error: no adapter matches WGPU_LATTICE_ADAPTER")
    assert not out.exists()


@pytest.mark.benchmarks
def test_start_time_reports_each_part_for_both_checkouts(tmp_path):
    out = tmp_path / "start.json"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "start_time.py"), "--runs", "1", "--size", "16x9",
         "--compare", str(ROOT), "--out", str(out)],
        capture_output=True, text=True, timeout=300, env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    report = json.loads(out.read_text())
    for result in report["results"].values():
        parts = result["parts_median_s"]
        for part in ("import wgpu", "device", "pipeline march main", "first frame", "PNG write"):
            assert parts[part] > 0, part
        assert 0 < result["first_output_median_s"] < result["wall_median_s"]
    assert "new / old" in proc.stdout and "first output line at" in proc.stdout
