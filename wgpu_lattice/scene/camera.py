"""The camera path and the phases the shader needs, computed in float64 with a floating origin.

The camera flies along +z up the tower's axis, looking along it:

    position(T) = (0, 0, z0 + speed * T),   forward = +z, right = +x, up = +y

with z0 and speed from the scene's [camera] table. The window can take the camera off that path
(a Pose): along it faster or slower, and turned by a yaw and a pitch about the flight direction;
or anywhere, as its free camera does (a Pose with a position: x, y and z in float64).

Float32 cannot hold z = 1e6 to better than 0.06 or T = 1e6 s to better than 0.06 s, so nothing
large reaches the shader: the origin is moved to the integer cell z_cell = floor(z), the shader
sees positions relative to it, and every phase that grows with z or T (the twist, the pulse, the
colour drift) is reduced mod 2 pi here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .fields import TWIST_FREQ
from .limits import POSE_XY_LIMIT, POSE_Z_LIMIT, TIME_LIMIT, check_time
from .model import DRIFT_Z

TAU = 2.0 * math.pi
PULSE_FREQ = 3.0  # frame size pulses with sin(3 T + h2)
DRIFT_T = 0.1  # colour phase = dot(p, (0.11, 0.07, DRIFT_Z)) + 0.1 T; see shade.wgsl
LIGHT_OFFSET = (0.35, 0.5, 1.2)  # the point light rides ahead of the camera


def phase(x):
    """x mod 2 pi, in [0, 2 pi); x a float or a numpy array."""
    return np.fmod(np.fmod(x, TAU) + TAU, TAU)


def z_phase(z_cell):
    """TWIST_FREQ * z_cell mod 2 pi, reduced before it is multiplied so it stays exact for large z;
    z_cell an integer or an array of integral floats."""
    return phase(TWIST_FREQ * np.fmod(np.asarray(z_cell, dtype=np.float64), TAU / TWIST_FREQ))


AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))  # right, up, forward of the flight path
FLIGHT_LIMIT = 16.0 * TIME_LIMIT  # |flight time|: the window's fastest flight speed over the whole time range


def check_angle(value, name: str) -> float:
    """`value` as a float, or a ValueError naming `name` where it is not a finite number."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a finite number of radians, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number of radians, got {value!r}")
    return float(value)


def check_flight(value) -> float | None:
    """`value` as a float (None as it is), or a ValueError naming the flight where it is not a
    finite number within +-FLIGHT_LIMIT seconds."""
    if value is None:
        return None
    rule = f"Pose flight must be None or a finite number of seconds within +-{FLIGHT_LIMIT:g}"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{rule}, got {value!r}")
    if not (math.isfinite(value) and abs(value) <= FLIGHT_LIMIT):
        raise ValueError(f"{rule}, got {value!r}")
    return float(value)


def check_position(value) -> tuple[float, float, float] | None:
    """`value` as a tuple of three floats (None as it is), or a ValueError where it is not three
    finite numbers with x and y within +-POSE_XY_LIMIT and z within +-POSE_Z_LIMIT."""
    if value is None:
        return None
    rule = (
        f"Pose position must be None or (x, y, z): finite numbers, x and y within +-{POSE_XY_LIMIT:g}, "
        f"z within +-{POSE_Z_LIMIT:g}"
    )
    if not isinstance(value, (tuple, list)) or len(value) != 3:
        raise ValueError(f"{rule}, got {value!r}")
    numeric = (int, float, np.integer, np.floating)
    if any(isinstance(v, bool) or not isinstance(v, numeric) or not math.isfinite(v) for v in value):
        raise ValueError(f"{rule}, got {value!r}")
    x, y, z = (float(v) for v in value)
    if max(abs(x), abs(y)) > POSE_XY_LIMIT or abs(z) > POSE_Z_LIMIT:
        raise ValueError(f"{rule}, got {value!r}")
    return (x, y, z)


@dataclass(frozen=True)
class Pose:
    """Where the window's user has taken the camera: `flight`, the time along the scene's camera
    path it has reached (None: the scene time itself; it differs once the flight speed changed),
    and `yaw` (positive: to the right) and `pitch` (positive: up) about the flight direction, in
    radians; or, for the free camera, `position`: (x, y, z) anywhere (float64; no flight then,
    and the camera stays there as time runs). The default pose is the scene's own camera."""

    flight: float | None = None
    yaw: float = 0.0
    pitch: float = 0.0
    position: tuple[float, float, float] | None = None

    def __post_init__(self):
        """Checked: a flight, yaw, pitch or position that is not finite numbers is a ValueError
        naming it, and so is a flight with a position."""
        object.__setattr__(self, "flight", check_flight(self.flight))
        object.__setattr__(self, "yaw", check_angle(self.yaw, "Pose yaw"))
        object.__setattr__(self, "pitch", check_angle(self.pitch, "Pose pitch"))
        object.__setattr__(self, "position", check_position(self.position))
        if self.flight is not None and self.position is not None:
            raise ValueError("a Pose has a flight (a place on the camera path) or a position, not both")

    def as_dict(self) -> dict:
        """The pose as a scene file's [pose] table holds it (model.POSE): no flight where it is
        None; x, y and z where it has a position."""
        flight = {} if self.flight is None else {"flight": float(self.flight)}
        place = {} if self.position is None else dict(zip("xyz", self.position, strict=True))
        return {**flight, **place, "yaw": float(self.yaw), "pitch": float(self.pitch)}

    @classmethod
    def from_dict(cls, values: dict) -> Pose:
        """The pose that as_dict() gave `values`."""
        position = tuple(values[k] for k in "xyz") if "z" in values else None
        return cls(values.get("flight"), values.get("yaw", 0.0), values.get("pitch", 0.0), position)


def scene_pose(scene, time: float) -> Pose:
    """The pose the view in a scene file (Scene.pose, Scene.time) gives the frame at scene time
    `time`: its yaw and pitch, and its flight moved on by time - scene.time, so at the view's own
    time it is the view exactly and later the camera flies on from there at its path's speed; the
    default pose where the scene holds none."""
    if scene.pose is None:
        return Pose()
    pose = Pose.from_dict(scene.pose)
    if pose.flight is not None and time != scene.time:
        pose = Pose(pose.flight + (time - scene.time), pose.yaw, pose.pitch)
    return pose


def path_position(scene, flight: float) -> tuple[float, float, float]:
    """The camera's place on the scene's camera path at flight time `flight`, in float64."""
    cam = scene.camera
    return (0.0, 0.0, float(cam["z"]) + float(cam["speed"]) * float(flight))


def camera_position(scene, time: float, pose: Pose) -> tuple[float, float, float]:
    """Where the camera is at scene time `time` from `pose`: the pose's own position (the free
    camera), else its place on the path at the pose's flight time (or at `time`)."""
    if pose.position is not None:
        return pose.position
    return path_position(scene, time if pose.flight is None else pose.flight)


def look_axes(yaw: float, pitch: float) -> tuple:
    """(right, up, forward) of a camera turned by yaw about +y, then pitched up by pitch; exactly
    AXES at (0, 0)."""
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    forward = (sy * cp, sp, cy * cp)
    right = (cy, 0.0, -sy)
    up = (-sp * sy, cp, -sp * cy)  # forward x right
    # + 0.0 turns the -0.0 of a zero angle into 0.0, so the default frame is AXES to the bit
    return tuple(tuple(v + 0.0 for v in axis) for axis in (right, up, forward))


@dataclass(frozen=True)
class View:
    """One frame's camera and time, ready for the shader."""

    z_cell: int  # the origin cell, an integer z
    eye: tuple  # camera position relative to (0, 0, z_cell): x and y as they are, z - z_cell
    tan_half_fov: float
    twist: float
    pulse: float
    drift: float
    slice_z: float
    axes: tuple = AXES  # right, up, forward
    time: float = 0.0  # the scene time, seconds (a scene's own field may move with it)


def view_at(scene, time: float, pose: Pose | None = None) -> View:
    """The view of a Scene at scene time `time` (seconds): its [camera] path, its twist spin
    (rad/s) and the z of its SDF-slice plane; a Pose moves the camera along the path and turns it,
    or puts it anywhere (a position; without one, the scene file's own view, scene_pose). A time
    that is not finite, or beyond limits.TIME_LIMIT, is a ValueError naming it."""
    time = check_time(time)
    pose = scene_pose(scene, time) if pose is None else pose
    x, y, z = camera_position(scene, time, pose)
    z_cell = math.floor(z)
    cam = scene.camera
    return View(
        z_cell=z_cell,
        eye=(x, y, z - z_cell),
        tan_half_fov=math.tan(math.radians(cam["fov"]) / 2.0),
        twist=float(phase(scene.geometry["twist_spin"] * time)),
        pulse=float(phase(PULSE_FREQ * time)),
        drift=float(phase(DRIFT_Z * math.fmod(z_cell, TAU / DRIFT_Z) + DRIFT_T * time)),
        slice_z=scene.view["slice_z"] - z_cell,
        axes=look_axes(pose.yaw, pose.pitch),
        time=float(time),
    )
