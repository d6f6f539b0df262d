"""The loop range in a real window under Xvfb (tests/xwindow.py), keys sent with xdotool: I and K
set it on the paused time, the playing window goes round it, and L records exactly its frames,
the first at the in point, then stops by itself."""

from __future__ import annotations

import re
import time

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

from tests.xwindow import Window
from wgpu_lattice import Renderer, load_scene

SIZE = (160, 90)


def title_time(w) -> float | None:
    found = re.search(r"\| (?:paused at )?T = (-?[\d.]+) s", w.title())
    return float(found.group(1)) if found else None


def test_the_loop_range_plays_round_and_l_records_exactly_its_frames(display, tmp_path):
    w = Window(display, "--size", f"{SIZE[0]}x{SIZE[1]}", cwd=tmp_path)
    try:
        w.toggle("space", r"paused at T = ")
        w.key("i")
        start = float(w.wait_line(r"^wgpu-lattice: loop in at T = (\S+) s$").group(1))
        w.key(*["shift+Right"] * 6)  # 6 x 1/6 s: a range of a second
        w.wait(lambda: abs((title_time(w) or start) - (start + 1.0)) < 2e-3, 10, "the time a second on")
        w.key("k")
        found = w.wait_line(r"^wgpu-lattice: loop range T = (\S+) \.\. (\S+) s$")
        assert float(found.group(1)) == start and float(found.group(2)) == pytest.approx(start + 1.0, abs=2e-3)
        w.toggle("space", r"\| T = ")
        seen, end = [], time.monotonic() + 5.0
        while time.monotonic() < end:
            seen.append(title_time(w))
            time.sleep(0.1)
        seen = [t for t in seen if t is not None]
        assert all(start - 0.06 <= t <= start + 1.06 for t in seen), seen  # the title shows 0.1 s
        assert any(b < a - 0.3 for a, b in zip(seen, seen[1:], strict=False)), f"never came round: {seen}"
        w.key("l")
        w.wait_line(r"^wgpu-lattice: recording \S+\.mp4: the loop range T = .* 30 frames at 30 fps")
        done = w.wait_line(
            r"^wgpu-lattice: recorded (\S+\.mp4): 30 frames at 30 fps, T = (\S+) \.\. (\S+) s, 160x90 "
            r"\(the loop range's frames\)$",
            120,
        )
    finally:
        w.close()
    path, first, last = done.group(1), float(done.group(2)), float(done.group(3))
    assert first == pytest.approx(start, abs=5e-4) and last - first == pytest.approx(29 / 30, abs=1e-9)
    assert imageio_ffmpeg.count_frames_and_secs(path)[0] == 30
    video = iio.imread(path, index=None)
    renderer = Renderer(load_scene("lattice").with_quality("medium"), SIZE)
    for frame, t, other in ((video[0], first, last), (video[-1], last, first)):
        renderer.render(t)
        shown = renderer.read()[..., :3].astype(int)
        renderer.render(other)
        elsewhere = renderer.read()[..., :3].astype(int)
        error = np.abs(frame.astype(int) - shown).mean()
        assert error < 6 and error < 0.5 * np.abs(frame.astype(int) - elsewhere).mean()
