"""A LatticeWindow on an offscreen canvas, for the in-process window tests: what it reported is
kept in its `reported`, as (line, error) pairs; and a Clock the tests move by hand."""

from __future__ import annotations


def offscreen_window(source, size: tuple[int, int], **options):
    """A LatticeWindow of `source` (a scene name, a path or a Scene) at `size` on rendercanvas's
    offscreen canvas, with `options` (quality, record_fps, shot_size, ...); not yet drawn."""
    from rendercanvas.offscreen import RenderCanvas

    from wgpu_lattice.window.window import LatticeWindow

    reported: list = []
    w = LatticeWindow(
        source, size, canvas=RenderCanvas(size=size),
        report=lambda line, error=False: reported.append((line, error)), **options,
    )  # fmt: skip
    w.reported = reported
    return w


class Clock:
    """A clock the test moves by hand (`now`, in seconds), for the window's playback and camera."""

    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now
