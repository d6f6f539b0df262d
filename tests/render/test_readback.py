"""Frames in flight: a frame's readback is ready once the GPU has finished that frame, while the
next one still renders; nothing per frame waits for the newest submission; a ring of RING buffer
sets, frames() reading each picture while RING - 1 more are rendered."""

import time

import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.render.readback import RING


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


def test_the_ring_is_three_and_frames_reads_each_picture_two_frames_behind():
    r = heavy((48, 27))
    times = [1.0, 1.25, 1.5, 1.75, 2.0, 2.25]
    alone = []
    for t in times:
        r.render(t)
        alone.append(r.read())
    assert RING == 3 and r.readback.ring == 3
    rendered = []  # frames rendered when each image came
    for image in r.frames(times):
        rendered.append(r.frame_count)
        assert np.array_equal(image, alone[len(rendered) - 1])
    start = rendered[0] - 3  # the frame number of times[0]
    assert [n - start for n in rendered] == [3, 4, 5, 6, 6, 6]


@pytest.mark.parametrize("ring", [1, 2, 4])
def test_frames_with_a_ring_of_any_size_are_the_frames_rendered_one_at_a_time(ring):
    r = Renderer(load_scene("lattice").with_quality("low"), (32, 18), ring=ring)
    times = [0.5, 1.0, 1.5, 2.0, 2.5]
    alone = [r.read(r.render(t)) for t in times]
    assert all(np.array_equal(a, b) for a, b in zip(alone, r.frames(times), strict=True))


@pytest.mark.parametrize("read_first", [True, False])
def test_a_frame_stays_readable_until_ring_more_are_rendered(read_first):
    r = Renderer(load_scene("lattice").with_quality("low"), (32, 18))
    n = r.render(1.0)
    image = r.read(n) if read_first else None
    for k in range(RING - 1):
        r.render(2.0 + k)
        r.render(9.0, readback=False)  # frames without readback take no buffers
    again = r.read(n)
    assert image is None or np.array_equal(again, image)
    r.render(5.0)
    with pytest.raises(RuntimeError, match=f"frame {n} is not readable: the readback ring of {RING} holds"):
        r.read(n)
    with pytest.raises(RuntimeError, match="readback ring of 3"):
        r.ready(n)


def test_ready_turns_true_after_wait_without_a_read():
    r = heavy((48, 27))
    n = r.render(1.0)
    m = r.render(2.0)
    r.wait()
    assert r.ready(n) and r.ready(m) and r.ready()
    assert r.readback.frames[n].contents is None and r.readback.frames[m].contents is None  # nothing read
    assert np.array_equal(r.read(n), r.read(r.render(1.0)))
    nothing = r.render(3.0, image=False, stats=False)  # no timestamps: nothing copied, ready at once
    assert r.ready(nothing)


def test_reading_a_ready_frame_waits_for_nothing(monkeypatch):
    """Once ready() says so, read(), stats() and timings() neither wait on a promise nor poll."""
    from wgpu.backends.wgpu_native import GPUDevice, GPUPromise

    r = Renderer(load_scene("lattice").with_quality("low"), (32, 18), timestamps=True)
    n = r.render(1.0)
    r.wait()
    assert r.ready(n)

    def waits(*_args, **_kwargs):
        raise AssertionError("a ready frame's read waited")

    for cls, name in ((GPUPromise, "_sync_wait"), (GPUDevice, "_poll"), (GPUDevice, "_poll_wait")):
        monkeypatch.setattr(cls, name, waits)
    assert r.read(n)[..., :3].std() > 1 and r.stats(n).rays > 0
    timings = r.timings(n)
    assert timings is None or "march" in timings  # None: an adapter without timestamp queries


def test_a_ring_of_no_frames_is_a_clear_error():
    for ring in (0, -1, 2.0, True, "3"):
        with pytest.raises(ValueError, match=r"ring must be a whole number of frames, 1 or more, got"):
            Renderer(load_scene("lattice").with_quality("low"), (16, 9), ring=ring)
