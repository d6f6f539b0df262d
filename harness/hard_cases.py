"""Rendered frames far along z and late in time, set up to be held against frames near the origin.

Shared by tests/render/test_numerics.py (which asserts that the far and late frames match the near ones)
and benchmarks/stability.py (which prints and records the same comparisons), so both look at the
same cases: small 96x54 frames of the lattice scene with bloom and vignette off, at T = 0, 1, 2.5
and 4 s; far cases at an integer z where the twist and colour phases are those of z = 0
(same_phase_z), and late cases LATE seconds on, where every time phase has turned by whole turns.
There only the hashed frame sizes differ, so the statistics should agree closely.
"""

from __future__ import annotations

import math

import numpy as np

from wgpu_lattice.render.renderer import Renderer
from wgpu_lattice.scene.fields import TWIST_FREQ
from wgpu_lattice.scene.model import DRIFT_Z, from_dict
from wgpu_lattice.scene.quality import PRESETS

MAX_STEPS = PRESETS["medium"]["max_steps"]  # the lattice scene's quality
SIZE = (96, 54)
PLAIN = {"effects": {"bloom": False, "vignette": False}}  # march pass writes the 8-bit image


class UnsoundFrame(AssertionError):
    """A rendered hard case holds NaN or infinite colours, or step counts outside 1..MAX_STEPS."""


def renderer(**camera):
    return Renderer(from_dict({**PLAIN, "camera": camera}, "numerics"), SIZE)


def luminance(img):
    return float((img[..., :3].astype(np.float64) @ [0.2126, 0.7152, 0.0722]).mean())


def frame(r, time):
    """The frame at `time` and its step statistics; UnsoundFrame, saying what and when, if it has
    NaN or infinite colours or steps out of range."""
    r.render(time)
    img, st = r.read(), r.stats()
    # NaN in the shading reaches the 8-bit image as black (checked on lavapipe: srgb_encode of NaN
    # stores 0); the scene has no black pixel anywhere (background and fog are (0.015, 0.02, 0.035)).
    black = int(np.sum(img[..., :3].max(axis=-1) == 0))
    if black:
        raise UnsoundFrame(f"T = {time}: {black} black pixels, NaN in the shading")
    if st.non_finite:
        raise UnsoundFrame(f"T = {time}: the march pass counted {st.non_finite} NaN or infinite colours")
    if not (1.0 <= st.mean <= MAX_STEPS and st.max <= MAX_STEPS):
        raise UnsoundFrame(f"T = {time}: steps out of 1..{MAX_STEPS}: {st}")
    return img, st


def wrap(x):
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def same_phase_z(base: float) -> float:
    """An integer z near base where the scene's z phases are those of z = 0: the twist
    TWIST_FREQ z = 0 mod 2 pi and the colour drift DRIFT_Z z = 0 mod 2 pi (found to about 1e-5 rad).
    Only the hashed frame sizes differ there, so the statistics should agree closely."""
    n = np.arange(int(base), int(base) + 200_000, dtype=np.float64)
    return float(n[np.argmin(np.abs(wrap(TWIST_FREQ * n)) + np.abs(wrap(DRIFT_Z * n)))])


# 40 pi m seconds turn every time phase (0.25 T, 3 T, 0.1 T) by whole turns; m = 9120 also flies the
# camera (speed 1) 1146053.00003 units: a whole number of cells, and TWIST_FREQ z and DRIFT_Z z by
# whole turns to 5e-6 rad, so a frame at T + LATE is the frame at T in new (hashed) cells.
LATE = 40 * math.pi * 9120
TIMES = (0.0, 1.0, 2.5, 4.0)
