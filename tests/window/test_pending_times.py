"""Which earlier frame's pass times the window's title reads after a frame (window/pending_times.py):
the newest already back, never one still on the GPU unless the next frame would push it out of
the readback ring."""

from __future__ import annotations

import numpy as np
import pytest
from rendercanvas.offscreen import RenderCanvas

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.window.pending_times import PendingTimes


class Ring:
    """A Renderer as PendingTimes sees it: frames 0..latest, those in `back` read back already."""

    def __init__(self, latest: int, back=(), ring: int = 3, gone=()):
        self.frame_count, self.back, self.gone = latest + 1, set(back), set(gone)
        self.readback = type("Readback", (), {"ring": ring})()
        self.asked = []

    def ready(self, n: int) -> bool:
        self.asked.append(n)
        if n in self.gone:
            raise RuntimeError(f"frame {n} was dropped by the resize")
        return n in self.back


def pending(*frames: int) -> PendingTimes:
    p = PendingTimes()
    for n in frames:
        p.add(n)
    return p


def test_the_newest_frame_back_is_read_and_the_ones_before_it_are_forgotten():
    p = pending(4, 5)
    assert p.take(Ring(6, back={4, 5})) == 5 and list(p.frames) == []
    p = pending(4, 5)
    assert p.take(Ring(6, back={4})) == 4 and list(p.frames) == [5]


def test_a_frame_still_on_the_gpu_waits_for_the_next_frame_unless_it_leaves_the_ring():
    p = pending(5)
    assert p.take(Ring(6)) is None and list(p.frames) == [5]  # taken next frame
    assert p.take(Ring(7)) == 5  # frame 8 would take its buffers: read now, waiting if it must
    assert pending(5).take(Ring(6, ring=2)) == 5
    assert pending().take(Ring(0)) is None


def test_frames_dropped_by_a_resize_are_forgotten():
    p = pending(2, 3)
    assert p.take(Ring(4, back={3}, gone={2})) is None and list(p.frames) == []


def test_the_window_reads_its_frames_times_once_back(tmp_path, monkeypatch):
    """A real window's frames: each frame's times come from one of the window's frames drawn
    before it, a frame's times are read at most once, and most frames bring some."""
    from wgpu_lattice.window.window import LatticeWindow

    monkeypatch.chdir(tmp_path)
    size = (48, 27)
    w = LatticeWindow("lattice", size, canvas=RenderCanvas(size=size), quality="low", report=lambda *a, **k: None)
    try:
        taken = []
        take = w.loop.pending.take

        def recorded(renderer):
            taken.append((renderer.frame_count - 1, take(renderer)))
            return taken[-1][1]

        monkeypatch.setattr(w.loop.pending, "take", recorded)
        for _ in range(6):
            w.canvas.draw()
        assert len(taken) == 6 and taken[0][1] is None  # the first frame has none before it
        drawn = [latest for latest, _ in taken]  # the window's own frames (the title's check renders more)
        read = [n for _, n in taken if n is not None]
        assert all(n in drawn[:k] for k, (_, n) in enumerate(taken) if n is not None)
        assert read == sorted(set(read)) and len(read) >= 3
        assert w.title.times.frames and all("march" in t for t in w.title.times.frames)
    finally:
        w.finish()


def test_ready_and_read_agree_on_a_real_renderer():
    r = Renderer(load_scene("lattice").with_quality("low"), (32, 18), timestamps=True)
    frames = [r.render(t) for t in (1.0, 2.0)]
    p = pending(*frames)
    r.wait()
    assert p.take(r) == frames[-1]
    assert np.all(r.read(frames[-1])[..., 3] == 255)
    with pytest.raises(RuntimeError, match="ring"):
        r.ready(frames[0] - 10)
