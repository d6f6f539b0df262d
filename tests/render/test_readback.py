"""Frames in flight: a frame's readback is ready once the GPU has finished that frame, while the
next one still renders; nothing per frame waits for the newest submission."""

import time

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene


def heavy(size=(320, 180)) -> Renderer:
    r = Renderer(load_scene("lattice").with_quality("high"), size)
    r.render(0.5)
    r.read()
    return r


def test_the_read_of_frame_n_minus_1_completes_before_frame_n_is_done():
    r = heavy()
    start = time.perf_counter()
    r.render(1.0)
    alone = time.perf_counter()
    r.read()
    one = time.perf_counter() - alone + (alone - start)  # one heavy frame, start to finish
    if alone - start > 0.5 * one:  # a property of the backend, measured: wgpu's OpenGL backend
        pytest.skip(f"submitting took {alone - start:.2f} s of the frame's {one:.2f} s: this backend renders "
                    "before submit returns, so no frame is in flight")  # fmt: skip
    a = r.render(2.0)
    b = r.render(3.0)
    r.read(a)
    first = time.perf_counter()
    r.read(b)
    second = time.perf_counter()
    # frame b still had most of its work ahead when frame a's image was in
    assert second - first > 0.5 * one, (first, second, one)


def test_frames_read_in_flight_are_the_frames_rendered_one_at_a_time():
    r = heavy((64, 36))
    times = [1.0, 1.5, 2.0, 2.5]
    alone = []
    for t in times:
        r.render(t)
        alone.append(r.read())
    assert all(np.array_equal(a, b) for a, b in zip(alone, r.frames(times), strict=True))
    stats_alone = [r.stats(r.render(t)) for t in times]
    numbers = [r.render(t) for t in times[:2]]
    assert [r.stats(n) for n in numbers] == stats_alone[:2]


def test_a_frame_rendered_without_stats_copies_none():
    r = heavy((32, 18))
    n = r.render(1.0, stats=False)
    assert r.read(n)[..., :3].std() > 1
    try:
        r.stats(n)
    except RuntimeError as err:
        assert "stats=False" in str(err)
    else:
        raise AssertionError("stats() of a frame rendered with stats=False must say it was not copied")


def test_a_frame_that_copies_nothing_reads_back_nothing():
    r = Renderer(load_scene("lattice"), (32, 18))
    n = r.render(1.0, image=False, stats=False)
    assert r.timings(n) is None
    r.render(2.0)
    assert r.read()[..., :3].std() > 1
