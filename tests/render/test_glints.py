"""Glints: the thin highlights along the bars' lit edges, which the reference draws as lines and one
sample a pixel misses or breaks into dots, kept by GGX filtered over the pixel's footprint
(quality.specular_footprint, wgsl/shade.wgsl footprint_ggx); measured by measure/highlights.py."""

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.measure import highlights
from wgpu_lattice.scene import effects
from wgpu_lattice.scene.model import load

# lattice-ggx at 320x180, T = 2: a bar's lower edge, lit at a grazing angle, runs down the left of
# the picture as a thin line in the reference, with a dozen more about the tunnel
SIZE = (320, 180)
TIME = 2.0


def still(scene) -> np.ndarray:
    r = Renderer(scene, SIZE)
    r.render(TIME)
    return r.read()[..., :3].copy()


@pytest.fixture(scope="module")
def reference():
    return still(load("lattice-ggx").with_quality("reference"))


def test_the_thin_lines_of_the_reference_survive(reference):
    lines = highlights.thin_highlights(reference)
    assert lines.sum() > 100 and lines[55:80, 0:60].sum() > 20  # the left bar's edge is one
    plain = still(load("lattice-ggx").with_knobs(fill=False))
    kept = still(load("lattice-ggx").with_knobs(fill=False, specular_footprint=0.25))
    assert highlights.recall(reference, kept) > 0.95
    assert highlights.recall(reference, kept) > highlights.recall(reference, plain) + 0.05
    assert highlights.fireflies(kept) <= highlights.fireflies(plain)  # lines, not dots


def test_a_flat_face_is_left_as_it_was():
    plain = still(load("lattice-lambert").with_knobs(specular_footprint=0.25))  # no GGX: nothing to filter
    assert (plain == still(load("lattice-lambert"))).all()
    on = still(load("lattice-ggx").with_knobs(fill=False, specular_footprint=0.25))
    off = still(load("lattice-ggx").with_knobs(fill=False))
    changed = (np.abs(on.astype(int) - off.astype(int)) > 2).any(-1)
    y = highlights.luma(off) * 255.0
    around = np.lib.stride_tricks.sliding_window_view(np.pad(y, 3, mode="edge"), (7, 7))
    flat = around.max(axis=(-2, -1)) - around.min(axis=(-2, -1)) < 3.0  # 7x7 within 3 levels: a face
    assert flat.mean() > 0.2 and changed.mean() > 0.02  # the edges change
    assert changed[flat].mean() < 0.005


def test_it_is_declared_once_off_by_default_and_costed():
    ggx = effects.BY_NAME["ggx"]
    assert ggx.knobs["specular_footprint"][1] == 0.0
    q = load("lattice-ggx").quality
    assert q["specular_footprint"] == 0.0 and ggx.evals(q) == 0
    assert ggx.evals({**q, "specular_footprint": 0.5}) == 8 and ggx.loops({**q, "specular_footprint": 0.5}) == 4
