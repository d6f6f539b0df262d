"""The timeline's numbers: the period after which a scene's picture repeats, where it does (the
range that loops seamlessly), and a loop range's frames. Pure Python: no window, no GPU.

A loop range runs from its in point to its out point, out not included: at `fps` its frames are
those at in + k / fps before out (clip.range_frames), so that where the range is a seamless loop
the frame after its last is its first again, as a video played round shows it.

The picture at scene time T + P is the one at T when everything that moves in it has come round
(each a Cycle, seamless() takes the least common multiple of their periods):

- the camera flies at v = the camera's speed times the window's flight speed: the lattice looks
  the same from z + v P only where v P is a whole number of cells, and where its twist's sin(0.15 z)
  has come round too (v P a multiple of 2 pi / 0.15, which no whole number of cells is), and
  never where the cells vary in size (the per-cell hash); a sphere the camera flies away from,
  or a field file's field, never;
- the twist's spin turns the lattice by twist_spin T: a quarter turn brings the frames round, a
  whole turn where the cells vary (the hash reads the turned coordinates);
- the outer frames' pulse, sin(3 T + h2), where the cells vary (variation 0 stills it);
- the colour, world-fixed, drifts by 0.1 T + 0.045 z: it comes round when (0.1 + 0.045 v) P is a
  multiple of 2 pi;
- a field file's sdf(p, time) (or its colour(p, time)) that reads its time moves in ways the
  timeline cannot tell.

Periods combine only where their ratio is a fraction: each is held as a fraction times a power of
pi (exact), found from the scene's numbers with a small denominator; a period of 1 s and one of
2 pi s never meet. The SDF slice shows a plane fixed in the world, whatever the camera does.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from ..scene.camera import DRIFT_T, PULSE_FREQ
from ..scene.fields import TWIST_FREQ
from ..scene.model import DRIFT_Z

MAX_DENOMINATOR = 1000  # a scene's number is a fraction (or one times pi) with at most this below
MAX_PERIOD = 3600.0  # seconds: a loop longer than an hour is offered as none


@dataclass(frozen=True)
class Cycle:
    """One thing that moves in the picture, and how long it takes to come round: `seconds`, and
    exactly, `factor` * pi ** `power` (factor None: no short fraction found)."""

    what: str
    seconds: float
    factor: Fraction | None
    power: int = 0


@dataclass(frozen=True)
class Seamless:
    """A scene's seamless loop: `period` seconds (0: the picture does not change with time), or
    None with `line` saying why there is none; `line` is what the timeline shows either way."""

    period: float | None
    line: str


class NoLoop(Exception):
    """The picture never repeats: the one-line reason."""


def exact(x: float) -> tuple[Fraction, int] | None:
    """|x| as a fraction with a small denominator times pi ** power (power 0, 1 or -1), or None."""
    for power in (0, 1, -1):
        y = abs(x) / math.pi**power
        f = Fraction(y).limit_denominator(MAX_DENOMINATOR)
        if f and math.isclose(float(f), y, rel_tol=1e-12):
            return f, power
    return None


def cycle(what: str, angle: Fraction, angle_power: int, rate: float) -> Cycle:
    """The cycle of something that moves by `rate` a second and comes round after
    `angle` * pi ** `angle_power` of it (a turn: 2, 1; a cell: 1, 0)."""
    seconds = float(angle) * math.pi**angle_power / abs(rate)
    found = exact(rate)
    if found is None:
        return Cycle(what, seconds, None)
    return Cycle(what, seconds, angle / found[0], angle_power - found[1])


def uses_time(path: str | Path) -> bool:
    """Whether a field file's sdf(p, time), or its colour(p, time), reads its time (its name
    appears in the function's body, comments aside), or reads the frame's (frame.time); a file
    that cannot be read is taken to."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return True
    text = re.sub(r"//[^\n]*|/\*.*?\*/", "", text, flags=re.S)
    signature = r"fn\s+{}\s*\(\s*\w+\s*:\s*vec3f\s*,\s*(\w+)\s*:\s*f32\s*\)[^{{]*\{{"
    if re.search(signature.format("sdf"), text) is None or re.search(r"\bframe\s*\.\s*time\b", text):
        return True  # no sdf to read, or the frame's time read directly
    for name in ("sdf", "colour"):
        found = re.search(signature.format(name), text)
        if found is not None and re.search(rf"\b{re.escape(found.group(1))}\b", body(text, found.end())):
            return True
    return False


def body(text: str, start: int) -> str:
    """The text of a function's body from just after its opening brace at `start` to its closing one."""
    depth = 1
    for i in range(start, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return text[start:i]
    return text[start:]


def lattice_cycles(geometry: dict, v: float) -> list[Cycle]:
    """The lattice's cycles for a camera flying at v units of z a second (NoLoop: none)."""
    varies = geometry["variation"] > 0
    cycles = []
    if v != 0:
        if varies:
            raise NoLoop(f"the cells vary in size (variation {geometry['variation']:g}): a flight never repeats")
        cycles.append(cycle("the flight through a cell", Fraction(1), 0, v))
        if geometry["twist"] != 0:
            cycles.append(cycle("the twist along z", Fraction(2), 1, TWIST_FREQ * v))
    if geometry["twist_spin"] != 0:
        turn = ("a turn of the twist's spin", Fraction(2)) if varies else ("a quarter turn of the spin", Fraction(1, 2))
        cycles.append(cycle(turn[0], turn[1], 1, geometry["twist_spin"]))
    if varies:
        cycles.append(cycle("the frames' pulse", Fraction(2), 1, PULSE_FREQ))
    return cycles


def field_cycles(scene, v: float) -> list[Cycle]:
    """The cycles of the scene's distance field, seen from a camera flying at v (NoLoop: none)."""
    geometry = scene.geometry
    if scene.view["mode"] == "sdf-slice":
        v = 0.0  # a plane fixed in the world
    if geometry["kind"] == "lattice":
        return lattice_cycles(geometry, v)
    if geometry["kind"] == "sphere":
        if v != 0:
            raise NoLoop("the camera flies away from the sphere: its picture never repeats")
        return []
    if uses_time(geometry["wgsl"]):
        raise NoLoop(f"the field file {Path(geometry['wgsl']).name} moves with time: its period is unknown")
    if v != 0:
        raise NoLoop(f"the camera flies through {Path(geometry['wgsl']).name}, whose repeat along z is unknown")
    return []


def cycles_of(scene, flight_speed: float = 1.0) -> list[Cycle]:
    """Everything that moves in the picture of `scene` with the camera flown at `flight_speed`
    times its path's speed (the window's Up/Down), each with its period (NoLoop: it never repeats)."""
    v = float(scene.camera["speed"]) * float(flight_speed)
    cycles = field_cycles(scene, v)
    if scene.view["mode"] == "shaded" and scene.effects["colour"]:
        rate = DRIFT_T + DRIFT_Z * v
        if rate != 0:
            cycles.append(cycle("the colour's drift", Fraction(2), 1, rate))
    return cycles


def lcm(a: Fraction, b: Fraction) -> Fraction:
    """The least common multiple of two positive fractions."""
    return Fraction(math.lcm(a.numerator, b.numerator), math.gcd(a.denominator, b.denominator))


def common_period(cycles: list[Cycle]) -> float:
    """The least period that is a whole number of each cycle's (NoLoop where none is, or where
    it is over MAX_PERIOD)."""
    if len(cycles) == 1:
        period = cycles[0].seconds
    else:
        for c in cycles:
            if c.factor is None:
                raise NoLoop(f"{c.what} (every {c.seconds:.4g} s) never comes round with {other(cycles, c).what}")
        first = cycles[0]
        for c in cycles[1:]:
            if c.power != first.power:
                raise NoLoop(
                    f"{first.what} (every {first.seconds:.4g} s) and {c.what} "
                    f"(every {c.seconds:.4g} s) never come round together"
                )
        factor = first.factor
        for c in cycles[1:]:
            factor = lcm(factor, c.factor)
        period = float(factor) * math.pi**first.power
    if period > MAX_PERIOD:
        raise NoLoop(f"the picture repeats only every {period:.4g} s, over an hour")
    return period


def other(cycles: list[Cycle], this: Cycle) -> Cycle:
    return next(c for c in cycles if c is not this)


def seamless(scene, flight_speed: float = 1.0) -> Seamless:
    """The seamless loop of `scene` (its picture repeats after `period`), or why there is none."""
    try:
        cycles = cycles_of(scene, flight_speed)
        if not cycles:
            return Seamless(0.0, "the picture does not change with time: any range loops")
        period = common_period(cycles)
    except NoLoop as why:
        return Seamless(None, f"no seamless loop: {why}")
    return Seamless(period, f"seamless loop every {period:.3f} s (J)")
