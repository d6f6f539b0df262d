"""Bind groups are made by the names the WGSL gives its bindings: the WGSL is the one source of
their numbers."""

import re
import shutil

import numpy as np

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.render import shaders


def test_bindings_are_read_from_the_wgsl():
    assert shaders.bindings("march") == {
        "frame": 0, "output": 1, "stats": 2, "refine": 3, "cones": 4, "traced": 5, "lanes": 6, "run_counts": 8,
        "planes": 9,
    }  # fmt: skip
    assert shaders.bindings("march", 1)["dispatch_phase"] == 0
    assert shaders.bindings("post")["weights"] == 5 and shaders.bindings("upscale")["small"] == 1


def test_renumbered_bindings_render_the_same_frame(tmp_path, monkeypatch):
    """Swap two binding numbers in a copy of the sources: the Renderer follows them."""
    scene = load_scene("lattice").with_knobs(antialias="adaptive", samples=4, render_scale=0.5, min_height=1)
    before = Renderer(scene, (48, 27))
    before.render(2.0)
    image = before.read()
    folder = tmp_path / "wgsl"
    shutil.copytree(shaders.wgsl_dir(), folder)
    stats, pixel = folder / "stats.wgsl", folder / "pixel.wgsl"
    text = stats.read_text(), pixel.read_text()
    swapped = (
        re.sub(r"@binding\(2\)(\s*var<storage, read_write> stats)", r"@binding(7)\1", text[0]),
        re.sub(r"@binding\(3\)(\s*var<storage, read_write> refine)", r"@binding(2)\1", text[1]),
    )
    assert swapped[0].count("@binding(7)") == 1 and swapped[1].count("@binding(2)") == 1
    stats.write_text(swapped[0])
    pixel.write_text(swapped[1])
    monkeypatch.setenv(shaders.SHADERS_ENV, str(folder))
    shaders.clear()
    try:
        assert shaders.bindings("march") == {
            "frame": 0, "output": 1, "stats": 7, "refine": 2, "cones": 4, "traced": 5, "lanes": 6, "run_counts": 8,
            "planes": 9,
        }  # fmt: skip
        after = Renderer(scene, (48, 27))
        after.render(2.0)
        assert np.array_equal(after.read(), image)
    finally:
        monkeypatch.undo()
        shaders.clear()


def test_the_refine_group_is_read_from_the_wgsl(tmp_path, monkeypatch):
    """REFINE_GROUP changed in a copy of the sources: the Renderer sizes the refine pass by it and
    renders the same frame."""
    scene = load_scene("lattice").with_knobs(antialias="adaptive", samples=4)
    before = Renderer(scene, (48, 27))
    before.render(2.0)
    image, refined = before.read(), before.stats().refined
    folder = tmp_path / "wgsl"
    shutil.copytree(shaders.wgsl_dir(), folder)
    path = folder / "pixel.wgsl"
    text = path.read_text()
    assert "const REFINE_GROUP = 64u;" in text
    path.write_text(text.replace("const REFINE_GROUP = 64u;", "const REFINE_GROUP = 16u;"))
    monkeypatch.setenv(shaders.SHADERS_ENV, str(folder))
    shaders.clear()
    try:
        after = Renderer(scene, (48, 27))
        assert after.march.refine_group == 16
        after.render(2.0)
        assert np.array_equal(after.read(), image) and after.stats().refined == refined > 0
    finally:
        monkeypatch.undo()
        shaders.clear()
