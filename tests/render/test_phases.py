"""Tracing in phases (render/phases.py): the rays the march and refine passes leave running are
traced on in dispatches of their own, the hits shaded apart, and the picture and statistics are
the ones one loop gives. A GPU traces so (limits.wide_simd); lavapipe does not, so these tests
make it trace as a GPU does, and check against its own one-loop frames."""

import contextlib

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.render import constants, lanes, limits, phases
from wgpu_lattice.scene.model import builtin_names

# one of each 2x2 traced, the rest filled in and the edges traced as grids in one go (below 360
# rows), or one ray a listed pixel refined in phases (round 1: at 360 rows and up, here pinned at
# 320x180 by edge_samples 1), and every pixel traced; the other built-in scenes in the soak tier
# (each compiles its pipelines twice)
CASES = [
    ("lattice-ggx", (320, 180), {}),
    ("lattice-ggx", (320, 180), {"edge_samples": 1}),
    ("lattice", (160, 90), {}),
    *[pytest.param(n, (320, 180), {}, marks=pytest.mark.soak) for n in builtin_names() if n != "lattice-ggx"],
]


@pytest.fixture
def as_gpu(monkeypatch):
    """Renderers made while this is on trace in phases, as on a GPU's wide SIMD groups."""
    monkeypatch.setattr(limits, "wide_simd", lambda info: True)


def frame(scene, size, time=2.0, counting=True):
    """A Renderer's frame at `time`: the Renderer (counting its lanes), the image and the statistics."""
    with lanes.counting() if counting else contextlib.nullcontext():
        r = Renderer(scene, size)
    r.render(time)
    return r, r.read(), r.stats()


def test_a_cpu_adapter_traces_in_one_loop():
    """lavapipe's 8 lanes gain less than the extra dispatches cost: the knob is on, the phases off."""
    scene = load_scene("lattice")
    assert scene.quality["phases"] == 8
    assert constants.march(scene)["PHASE_STEPS"] == 0
    assert Renderer(scene, (64, 36)).march.phases is None


@pytest.mark.parametrize("name, size, knobs", CASES)
def test_the_phases_give_the_one_loop_s_pixels_and_statistics(name, size, knobs, as_gpu):
    scene = load_scene(name).with_knobs(**knobs)
    _, image, stats = frame(scene.with_knobs(phases=0), size, counting=False)
    phased, phased_image, phased_stats = frame(scene, size, counting=False)
    if constants.phase_steps(scene) == 0:  # a debug view, or a fixed-step marcher: one loop
        assert phased.march.phases is None
    np.testing.assert_array_equal(phased_image, image)
    assert phased_stats == stats


def test_rays_go_through_every_phase_and_both_rounds(as_gpu):
    # one ray a listed pixel (below 360 rows the default traces an edge's grid in one go)
    r, _, stats = frame(load_scene("lattice").with_knobs(edge_samples=1), (320, 180))
    counts = lanes.read(r)
    rounds = [[len(counts[f"round {k} phase {j}"]) for j in range(1, phases.PHASES + 1)] for k in range(2)]
    for listed in rounds:
        assert all(n > 0 for n in listed[:3]) and listed == sorted(listed, reverse=True)  # fewer each phase
    assert len(counts["round 0 shade"]) > 0 and len(counts["round 1 shade"]) > 0
    assert len(counts["refine"]) == stats.refined


@pytest.mark.parametrize("name, size", [("lattice-ggx", (320, 180)), ("lattice", (160, 90))])
def test_a_full_list_finishes_its_rays_where_they_are(name, size, as_gpu, monkeypatch):
    """Lists of 50 rays: the rest are traced to their end where they were listed; (lattice, with
    the translucency) the 50 hits listed have their thickness marched apart, the others in place
    (one ray a listed pixel, so that the refine pass lists its rays too)."""
    scene = load_scene(name).with_knobs(edge_samples=1)
    _, image, stats = frame(scene.with_knobs(phases=0), size)
    monkeypatch.setattr(phases, "capacity", lambda rays, binding: 50)
    r, phased_image, phased_stats = frame(scene, size)
    counts = lanes.read(r)
    assert r.march.phases.rays == 50 and len(counts["round 0 phase 1"]) == 50
    assert len(counts["round 0 shade"]) == 50
    assert len(counts.get("round 0 thick 1", [])) == (50 if r.march.phases.thick else 0)
    np.testing.assert_array_equal(phased_image, image)
    assert phased_stats == stats


def test_the_thickness_march_runs_in_dispatches_of_its_own(as_gpu):
    """lattice (the translucency): every hit's march gets the first dispatch's evaluations, the
    marches still going each dispatch fewer, none given more than its budget, the last taking them
    to their end; the shading pass marches none itself (one ray a listed pixel)."""
    r, _, stats = frame(load_scene("lattice").with_knobs(edge_samples=1), (320, 180))
    counts = lanes.read(r)
    slot = list(stats.evals).index("thickness")
    budgets = phases.thick_budgets(r.march.constants["THICK_STEPS"])
    for k in range(2):
        thick = [counts[f"round {k} thick {i}"] for i in range(1, phases.THICK + 1)]
        assert len(thick[0]) == len(counts[f"round {k} shade"]) > 0
        listed = [len(c) for c in thick]
        assert listed[1] > 0 and listed == sorted(listed, reverse=True)
        for c, budget in zip(thick, budgets, strict=True):
            assert c[:, slot].max(initial=0) <= budget and (c[:, slot] > 0).all()
        assert counts[f"round {k} shade"][:, slot].sum() == 0
    assert sum(int(c[:, slot].sum()) for n, c in counts.items() if "thick" in n) == stats.evals["thickness"]


def test_without_the_translucency_no_thickness_dispatch_runs(as_gpu):
    r, _, _ = frame(load_scene("lattice-ggx"), (160, 90))
    assert not r.march.phases.thick and not any("thick" in n for n in lanes.read(r))


@pytest.mark.parametrize("phased", [False, True], ids=["one loop", "phases"])
def test_the_lanes_counts_add_up_to_the_statistics(phased, monkeypatch):
    monkeypatch.setattr(limits, "wide_simd", lambda info: phased)
    r, _, stats = frame(load_scene("lattice"), (320, 180))
    counts = lanes.read(r)
    assert ("round 0 shade" in counts) == phased
    summed = np.sum([c.sum(axis=0) for c in counts.values() if len(c)], axis=0)
    assert dict(zip(stats.evals, summed.tolist(), strict=True)) == stats.evals


def test_lane_efficiency_is_work_over_what_the_groups_spent():
    counts = np.array([[4, 1], [2, 1], [0, 0], [2, 1], [3, 0]])
    # width 2: groups (4, 2), (0, 2), (3, pad): the trace 3 of 3 + 2 + ... each slot a loop of its own
    work = counts.sum()
    spent = 2 * (4 + 1) + 2 * (2 + 1) + 2 * (3 + 0)
    assert lanes.efficiency(counts, 2) == pytest.approx(work / spent)
    assert lanes.efficiency(counts[:, :1], 1) == 1.0
    assert lanes.efficiency(np.zeros((4, 2)), 32) == 1.0


def test_a_renderer_built_outside_counting_refuses_to_read_lanes():
    with pytest.raises(RuntimeError, match="lanes.counting"):
        lanes.read(Renderer("lattice", (64, 36)))


def test_lane_records_past_the_adapter_s_binding_are_refused(as_gpu, monkeypatch):
    """A frame whose phases' records would end past the buffer (as a 4K frame's past lavapipe's
    128 MiB): read() says so in one line rather than counting the missing records as idle lanes."""
    made = lanes.buffer
    monkeypatch.setattr(lanes, "buffer", lambda device, at: made(device, {**at, "end": at["listed"] + 100}))
    r, _, _ = frame(load_scene("lattice"), (160, 90))
    with pytest.raises(RuntimeError, match="do not fit the adapter's largest binding") as err:
        lanes.read(r)
    assert "\n" not in str(err.value)


def test_every_dispatch_has_its_count_and_its_lane_records_end():
    """A round's counts (phases.wgsl run_counts): each phase's list, then each thickness
    dispatch's, before the hits'; lanes.wgsl's ends: one a dispatch of both rounds."""
    assert phases.PHASES < phases.THICK_COUNTS
    assert phases.THICK_COUNTS + phases.THICK - 1 < phases.SHADE_COUNT < phases.ROUND_COUNTS
    assert len(phases.order(thick=True)) <= lanes.LANE_ENDS


def test_the_thickness_march_s_entry_steps_are_one_number():
    """scene/effects.py counts the thickness march's loop with THICK_ENTRY (the loop limit), the
    phases budget its dispatches with shade.wgsl's: the same steps."""
    from wgpu_lattice.render import shaders
    from wgpu_lattice.scene import effects

    assert effects.THICK_ENTRY == shaders.wgsl_const("shade", "THICK_ENTRY") == phases.THICK_ENTRY
