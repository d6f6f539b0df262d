"""Bounded submissions: a heavy frame's march pass goes to the GPU in bands of workgroup rows, a
submission each, and renders the same frame."""

import os
import signal
import threading
import time

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene, signals
from wgpu_lattice.render import limits
from wgpu_lattice.render.march_pass import GROUP, bands, estimated_evals


def test_each_band_stays_under_the_budget_and_the_default_is_one_submission():
    for preset, size in (("reference", (3840, 2160)), ("high", (3840, 2160)), ("reference", (1920, 1080))):
        scene = load_scene("lattice").with_quality(preset)
        groups = (-(-size[0] // GROUP), -(-size[1] // GROUP))
        split = bands(groups, estimated_evals(scene), limits.SUBMIT_EVALS)
        assert len(split) > 1, preset
        next_row = 0
        for (column, first), (columns, rows) in split:  # whole rows, one band after the other
            assert (column, first, columns) == (0, next_row, groups[0])
            assert rows * columns * GROUP * GROUP * estimated_evals(scene) <= limits.SUBMIT_EVALS
            next_row += rows
        assert next_row == groups[1]
    medium = load_scene("lattice")
    assert len(bands((480, 270), estimated_evals(medium), limits.SUBMIT_EVALS)) == 1  # the default at 4K: one
    # on the CPU, bands of about 0.1 s: the default at 640x360 is still one, reference at 640x360 many
    assert len(bands((40, 23), estimated_evals(medium), limits.SOFTWARE_SUBMIT_EVALS)) == 1
    assert (
        len(
            bands(
                (80, 45), estimated_evals(load_scene("lattice").with_quality("reference")), limits.SOFTWARE_SUBMIT_EVALS
            )
        )
        > 5
    )
    # the estimate errs high against what the march pass counts
    r = Renderer(load_scene("lattice").with_quality("reference"), (48, 27))
    r.render(2.0)
    assert r.stats().evals_per_pixel()["total"] < estimated_evals(r.scene)


# supersampled every pixel; and the default at 320x180: fill after the last band, and the refine
# pass's edge grids
@pytest.mark.parametrize("preset, size, rows", [("high", (72, 45), 6), ("medium", (320, 180), 12)])
def test_a_frame_in_bands_is_the_frame_in_one_submission(preset, size, rows, monkeypatch):
    scene = load_scene("lattice-ggx").with_quality(preset)
    whole = Renderer(scene, size, timestamps=True)
    assert whole.march.bands == 1
    whole.render(3.0)
    image, stats = whole.read(), whole.stats()
    monkeypatch.setattr(limits, "SUBMIT_EVALS", 1.0)  # a band a row of workgroups
    monkeypatch.setattr(limits, "SOFTWARE_SUBMIT_EVALS", 1.0)
    banded = Renderer(scene, size, timestamps=True)
    assert banded.march.bands == whole.march.groups[1] == rows
    submits = []
    queue = banded.device.queue
    original = queue.submit
    monkeypatch.setattr(queue, "submit", lambda buffers: (submits.append(1), original(buffers))[1])
    banded.render(3.0)
    monkeypatch.undo()
    assert len(submits) == rows
    assert np.array_equal(banded.read(), image) and banded.stats() == stats
    assert set(banded.timings()) == set(whole.timings())


@pytest.mark.soak
def test_a_signal_stops_a_heavy_frame_within_a_second():
    """Issue 23, defect 3: a heavy frame (reference at 960x540: about 2 s on lavapipe) is stopped
    between its bands: Interrupted comes within a second of the signal, mid-frame, where before it
    came only after the frame (and a second signal landing in the same wait was lost)."""
    r = Renderer(load_scene("lattice").with_quality("reference"), (960, 540))
    assert r.march.bands > 3
    fired = []

    def send():
        time.sleep(0.4)
        fired.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    with signals.handled():
        sender = threading.Thread(target=send)
        start = time.perf_counter()
        sender.start()
        with pytest.raises(signals.Interrupted):
            for k in range(5):
                r.render(1.0 + k)
                r.read()
        stopped = time.perf_counter()
        sender.join()
    assert fired and stopped - fired[0] < 1.0 and stopped - start < 2.0, (start, fired, stopped)
