"""Ambient occlusion, the effect the seed lacks, added by its one declaration (scene/effects.py)
and its WGSL (wgsl/occlusion.wgsl): off in every built-in scene, on in a scene file that asks,
darkening creases, counted in its own statistics slot, costed, and swept by the accuracy tool."""

from pathlib import Path

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.measure import accuracy
from wgpu_lattice.render import constants, limits, march_pass
from wgpu_lattice.scene import effects
from wgpu_lattice.scene.model import builtin_names, from_dict, load

ASKS = Path(__file__).resolve().parents[2] / "docs" / "occlusion.toml"  # the lattice, with it on


def frame(scene, size=(160, 90), t=2.0) -> tuple[np.ndarray, object]:
    r = Renderer(scene, size)
    r.render(t)
    return r.read()[..., :3].astype(int), r.stats()


def test_a_new_effect_is_off_unless_a_scene_asks():
    assert not effects.BY_NAME["ambient_occlusion"].default
    for name in builtin_names():
        scene = load(name)
        assert not scene.effects["ambient_occlusion"], name
        assert constants.march(scene)["AMBIENT_OCCLUSION"] is False, name
    asks = load(str(ASKS))
    assert "ambient_occlusion" in asks.march_effects and constants.march(asks)["AO_TAPS"] == 5


def test_it_darkens_the_lattice_where_frames_meet():
    plain, _ = frame(load("lattice"))
    occluded, stats = frame(load(str(ASKS)))
    darker = (plain - occluded > 2).any(-1).mean()
    brighter = (occluded - plain > 2).any(-1).mean()
    assert occluded.mean() < 0.97 * plain.mean()
    assert darker > 0.2 and brighter < 0.05 * darker  # (fill and bloom move a few pixels either way)
    assert stats.evals["occlusion"] > 0


def test_a_convex_field_occludes_nothing():
    """Above a sphere the field at height h along the normal is h: no tap falls short."""
    sphere = load("lambert-sphere")
    plain, _ = frame(sphere)
    occluded, stats = frame(
        from_dict({**sphere_tables(sphere), "effects": {**sphere.effects, "ambient_occlusion": True}}, "x")
    )
    assert np.abs(occluded - plain).max() <= 1
    assert stats.evals["occlusion"] > 0


def sphere_tables(scene) -> dict:
    return {name: dict(getattr(scene, name)) for name in ("geometry", "camera", "view", "marcher")}


def test_its_taps_are_counted_in_its_own_slot():
    """One evaluation a tap for every shaded hit, and none with the effect off."""
    scene = load(str(ASKS)).with_knobs(cone=False, fill=False, ao_taps=7)
    _, on = frame(scene)
    assert on.evals["occlusion"] % 7 == 0 and 0 < on.evals["occlusion"] <= 7 * on.rays
    assert on.evals["occlusion"] == 7 * on.evals["normal"]  # the analytic normal: one gradient a hit
    _, off = frame(load("lattice").with_knobs(cone=False, fill=False))
    assert off.evals["occlusion"] == 0


def test_its_cost_and_loops_follow_from_its_declaration():
    off = load("lattice")
    on = load(str(ASKS))
    assert march_pass.estimated_evals(on) - march_pass.estimated_evals(off) == 5
    assert limits.loop_iterations(on)["march"] - limits.loop_iterations(off)["march"] == 5
    assert limits.loop_iterations(on.with_knobs(ao_taps=20))["march"] - limits.loop_iterations(on)["march"] == 15


@pytest.mark.parametrize("scene, swept", [(str(ASKS), True), ("lattice", False)])
def test_the_accuracy_tool_sweeps_its_taps_where_it_is_on(scene, swept):
    names = {v.name for v in accuracy.variants(load(scene))}
    assert ({"ao_taps=2", "ao_taps=3", "ao_taps=8"} <= names) == swept
    assert any(name.startswith("ao_taps") for name in names) == swept
