"""A frame's march pass run a dispatch at a time (MarchPass.dispatching, which
benchmarks/dispatches.py times): each dispatch writes what it alone writes, the three in turn make
the whole frame, and a name the pass lacks is a one-line ValueError."""

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.scene.model import load

SIZE = (320, 180)  # the default fills from 180 rows up
T = 2.0


def renderer(**knobs):
    # no bloom, so the march pass writes the output itself and each pixel is what a dispatch wrote
    return Renderer(load("lattice-lambert").with_knobs(**knobs), SIZE)


def test_each_dispatch_writes_its_own_pixels_and_in_turn_they_make_the_frame():
    r = renderer()
    assert r.march.present() == ("cone", "main", "fill")
    whole = r.read(r.render(T, passes=["march"]))
    fresh = renderer()
    fresh.march.dispatching(["cone", "main"])
    traced = fresh.read(fresh.render(T, passes=["march"]))
    assert np.array_equal(traced[::2, ::2], whole[::2, ::2])  # the traced quarter, as in the frame
    untouched = np.ones(traced.shape[:2], dtype=bool)
    untouched[::2, ::2] = False
    assert not traced[untouched].any()  # nothing written between: the fill pass did not run
    fresh.march.dispatching(["fill"])  # on the traced pixels and cone stops the frame before left
    filled = fresh.read(fresh.render(T, passes=["march"]))
    assert np.array_equal(filled, whole)
    fresh.march.dispatching(None)
    assert fresh.march.dispatches == ("cone", "main", "fill")


def test_without_the_cone_and_fill_the_pass_has_only_its_main_dispatch():
    r = renderer(cone=False, fill=False)
    assert r.march.present() == ("main",)
    with pytest.raises(ValueError, match=r"^unknown dispatch 'fill': this march pass has main$"):
        r.march.dispatching(["fill"])
