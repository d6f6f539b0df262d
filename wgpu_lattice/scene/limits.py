"""The ranges and shared defaults the library accepts, in one place: the command line checks its
arguments against them (cli.py) and the library raises when called outside them."""

from __future__ import annotations

import argparse
import math
import re

from ..errors import LatticeError

TIME_LIMIT = 1e12  # |scene time| in seconds; camera.py reduces phases in float64 up to here
ACCUMULATE_LIMIT = 4096  # jittered frames averaged into one picture (a scene's accumulate, render --accumulate)
FPS_RANGE = (0.01, 1000.0)  # frames per second of an export
GOP = 60  # frames per closed GOP of an MP4 (2 s at 30 fps); chunks that join are whole GOPs
GOP_MOST = 2**31 - 1  # x264's keyint is a C int: ffmpeg refuses more, and only once the first frame is in
CRF = 10  # an MP4's x264 constant rate factor; imageio's ffmpeg writer at quality 8 of 10: int((1 - 0.8) * 51)
CRF_RANGE = (0, 51)  # x264's, 8-bit: 0 closest to the frames (the largest file), 51 the smallest file

# Probe positions (probes.py). z is split in float64 into an integer cell and an offset, so it is
# exact as far as the camera may fly (the scene's camera.z range). x and y reach the shader as
# float32 and are turned by the twist there: against the float64 reference the distance is off by
# up to 0.0005 at |x|, |y| = 1e3, 0.005 at 1e4 (a third of the thinnest frame, 0.016) and 0.05 at
# 1e5 (more than any frame is thick), measured on lavapipe; beyond 1e4 an answer would describe
# some other point.
PROBE_Z_LIMIT = 1e12
PROBE_XY_LIMIT = 1e4

# A free camera's place (camera.Pose.position): z split as the probes' is, so exact as far out as
# the camera path goes; x and y within 1e3 of the axis, where float32 holds them to 6e-5 (a few
# hundredths of a pixel's footprint one unit away in a 540-row window) and the probes'
# measurement above puts the field within 0.0005 of the float64 reference.
POSE_Z_LIMIT = PROBE_Z_LIMIT
POSE_XY_LIMIT = 1e3

TIME_RULE = f"a finite number of seconds within +-{TIME_LIMIT:g}"


def time_ok(value: float) -> bool:
    """Whether `value` is a scene time the renderer and the probes accept."""
    return math.isfinite(value) and abs(value) <= TIME_LIMIT


class TimeError(LatticeError, ValueError):
    """A scene time the renderer and the probes cannot use (time_ok)."""


def check_time(value, name: str = "time") -> float:
    """`value` as a float, or a TimeError (a ValueError) naming `name` where it is not a scene
    time (time_ok)."""
    try:
        if isinstance(value, bool):  # True is no time
            raise TypeError
        t = float(value)
    except (TypeError, ValueError):
        raise TimeError(f"{name} must be {TIME_RULE}, got {value!r}") from None
    if not time_ok(t):
        raise TimeError(f"{name} must be {TIME_RULE}, got {value!r}")
    return t


class SizeTextError(argparse.ArgumentTypeError, ValueError):
    """A size text that is not WIDTHxHEIGHT: a ValueError, which argparse shows as it is."""


SIZE_TEXT = re.compile(r"(-?[0-9]+)x(-?[0-9]+)")  # decimal digits only: no "1_600", no "+640"


def parse_size(text: str) -> tuple[int, int]:
    """(width, height) of a size written WIDTHxHEIGHT ("640x360") in decimal digits; an argparse
    type."""
    found = SIZE_TEXT.fullmatch(text.strip().lower())
    if found is None:
        raise SizeTextError(f"size must look like 640x360, got {text!r} (WIDTHxHEIGHT in decimal digits)")
    size = int(found.group(1)), int(found.group(2))
    if min(size) < 1:
        raise SizeTextError(f"size must be positive, got {text!r}")
    return size
