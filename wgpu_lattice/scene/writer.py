"""A Scene as the TOML text of a scene file, which model.load reads back to an equal Scene.

    Path("view.toml").write_text(to_toml(scene, pose=Pose(flight=12.0, yaw=0.3), time=10.0))

Every table model.py reads is written whole, each key at its resolved value, floats as repr (the
shortest text that reads back to the same float, so the file holds the scene to the bit). The
[quality] table holds the preset and the knobs the scene set over it; the knobs the preset gives
follow as comments, so the file shows every value it renders with and a preset chosen later (the
window's quality keys, --quality) still changes them, as it does for the scene written.

With a time, and a pose (camera.Pose: where the window's user took the camera), the file also
holds that view: `time` at the top and a [pose] table (model.POSE), so `render --scene FILE`
renders that frame (its --time defaults to the file's).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib

from . import quality as quality_model
from .camera import Pose, scene_pose
from .limits import check_time
from .model import SCHEMA, Scene, from_dict
from .rules import SceneError

# TOML basic strings: these must be escaped (control characters other than tab, and DEL).
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\f": "\\f", "\n": "\\n", "\r": "\\r"}


def toml_string(text: str) -> str:
    """`text` as a TOML basic string."""
    out = []
    for c in text:
        if c in _ESCAPES:
            out.append(_ESCAPES[c])
        elif (ord(c) < 0x20 and c != "\t") or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def toml_value(value) -> str:
    """A scene value (bool, int, float, str) as TOML; a float as its repr, which reads back exactly."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise SceneError(f"{value!r} cannot be written to a scene file: scene values are finite")
        return repr(value)
    if isinstance(value, str):
        return toml_string(value)
    raise SceneError(f"{value!r} cannot be written to a scene file: expected a number, a string or true/false")


def _table(name: str, values: dict, comments: dict | None = None) -> list[str]:
    lines = [f"[{name}]", *(f"{key} = {toml_value(value)}" for key, value in values.items())]
    if comments:
        lines.append(f"# from the preset {values['preset']!r} (a knob set above, uncommented, wins over it):")
        lines += [f"# {key} = {toml_value(value)}" for key, value in comments.items()]
    return [*lines, ""]


def to_toml(scene: Scene, pose: Pose | None = None, time: float | None = None) -> str:
    """The scene file of `scene`; with `time` (and `pose`), of its view at that scene time. Without
    them, the scene's own view where it holds one (Scene.time, Scene.pose). A pose with a flight
    needs the time it was at (a SceneError otherwise)."""
    if time is None and pose is None:
        time, pose_table = scene.time, scene.pose
    else:
        time = None if time is None else check_time(time)
        if pose is not None:
            pose_table = pose.as_dict()
        elif scene.pose is not None and time is not None:  # the scene's own view, at that time
            pose_table = scene_pose(scene, time).as_dict()
        else:
            pose_table = None
    if pose_table is not None and "flight" in pose_table and time is None:
        raise SceneError("a pose with a flight is the camera's place at a time: give the time too")
    lines = [f"description = {toml_string(scene.description)}"]
    if time is not None:
        lines.append(f"time = {toml_value(float(time))}")
    if scene.accumulate is not None:
        lines.append(f"accumulate = {scene.accumulate}  # jittered frames averaged into the picture")
    lines.append("")
    for section in SCHEMA:
        values = dict(getattr(scene, section))
        if section != "quality":
            lines += _table(section, values)
            continue
        preset = values["preset"]
        overrides = {key: values[key] for key in quality_model.KNOBS if key in scene.quality_overrides}
        given = {key: values[key] for key in quality_model.KNOBS if key not in overrides}
        lines += _table("quality", {"preset": preset, **overrides}, given)
    if pose_table is not None:
        lines += _table("pose", dict(pose_table))
    text = "\n".join(lines)
    _check_round_trip(scene, text, time, pose_table)
    return text


def _check_round_trip(scene: Scene, text: str, time, pose_table) -> None:
    """The text reads back to the scene (with the view written): a value of a Scene made in Python
    that no file could hold (outside its rule) is a SceneError here, not a file that fails to load."""
    back = from_dict(tomllib.loads(text), scene.name)
    expected = dataclasses.replace(scene, time=time, pose=pose_table)
    if back != expected:
        raise SceneError(f"scene {scene.name!r} does not read back from its TOML text; this is a bug")
