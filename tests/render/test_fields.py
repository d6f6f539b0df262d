"""The distance fields through their one interface (scene/fields.py, wgsl/field_NAME.wgsl): each
field's map() against a float64 reference, and what its declaration sets: the step bound's
Lipschitz factor, the cost the band budget counts, and the accelerations it allows."""

import dataclasses

import numpy as np
import pytest

import wgpu_lattice
from harness import seed_reference as ref
from wgpu_lattice.render import constants, march_pass, plan, probes
from wgpu_lattice.scene import fields
from wgpu_lattice.scene.model import from_dict, load

SPHERE_CENTRE = np.array([0.0, 0.0, 3.0])


def sphere_scene():
    return from_dict({"geometry": {"kind": "sphere"}}, "sphere")


def declared(monkeypatch, name: str, **changes) -> None:
    """Field `name` declared with `changes` for the rest of the test."""
    monkeypatch.setitem(fields.BY_NAME, name, dataclasses.replace(fields.BY_NAME[name], **changes))


def test_each_field_has_its_own_keys_and_the_schema_takes_them_all():
    assert fields.names() == ("lattice", "sphere")
    assert {"twist", "inner_size"} <= set(fields.BY_NAME["lattice"].params) and not fields.BY_NAME["sphere"].params
    lattice = load("lattice")
    assert constants.field(lattice)["TWIST"] == lattice.geometry["twist"] == 1.0
    assert "TWIST_SPIN" not in constants.field(lattice)  # the camera's: the frame turns by it
    assert constants.field(sphere_scene()) == {}


def test_the_sphere_is_a_distance_from_its_centre():
    p = np.random.default_rng(3).uniform(-3.0, 6.0, (2000, 3))
    got = wgpu_lattice.sdf(p, 0.0, scene=sphere_scene()).astype(np.float64)
    want = np.linalg.norm(p - SPHERE_CENTRE, axis=1) - 1.0
    assert np.abs(got - want).max() < 1e-5


def test_the_lattice_goes_through_the_same_interface():
    p = np.random.default_rng(4).uniform(-2.0, 2.0, (2000, 3))
    got = wgpu_lattice.sdf(p, 1.3).astype(np.float64)
    clear = ref.slab_distance(p, 1.3) > 1e-3  # away from the hash's slab boundaries (test_sdf)
    assert np.abs(got - ref.lattice(p, 1.3))[clear].max() < 2e-5


def test_a_field_s_lipschitz_factor_shortens_every_step(monkeypatch):
    """A field that may change twice as fast as distance is stepped at half its value: the rays
    take more steps to the same hits."""
    scene = sphere_scene()
    origins = np.zeros((64, 3))
    aim = np.random.default_rng(5).uniform(-0.2, 0.2, (64, 3)) + SPHERE_CENTRE
    plain = probes.march(origins, aim, 0.0, scene)
    declared(monkeypatch, "sphere", lipschitz=2.0)
    assert constants.tracer(scene)["LIPSCHITZ"] == 2.0
    halved = probes.march(origins, aim, 0.0, scene)
    assert plain.hit.all() and halved.hit.all()
    assert np.abs(halved.t - plain.t).max() < 1e-3
    assert halved.steps.mean() > 1.5 * plain.steps.mean()


def test_a_field_s_cost_scales_the_band_budget(monkeypatch):
    scene = sphere_scene()
    one = march_pass.estimated_evals(scene)
    declared(monkeypatch, "sphere", cost=0.25)
    assert march_pass.estimated_evals(scene) == pytest.approx(0.25 * one)


def test_a_field_without_the_cone_or_fill_runs_without_them(monkeypatch):
    scene = sphere_scene()
    assert constants.march(scene)["CONE"] and plan.FramePlan.of(scene, (640, 360)).fill  # the default allows both
    declared(monkeypatch, "sphere", cone=False, fill=False)
    assert not constants.march(scene)["CONE"]
    assert not plan.FramePlan.of(scene, (640, 360)).fill
    r = wgpu_lattice.Renderer(scene, (64, 36))
    assert "refine" not in r.passes  # no fill, so nothing left for the refine pass
    r.render(0.0)
    image = r.read().astype(int)
    assert image[18, 32, :3].sum() > 3 * image[2, 2, :3].sum() + 30  # the sphere, lit, on the dark
