"""The rules a value in a scene file (or a knob on the command line) must follow, and the one-line
errors that say which rule it broke."""

from __future__ import annotations

import difflib
import reprlib
from dataclasses import dataclass

from ..errors import LatticeError


class SceneError(LatticeError, ValueError):
    """A scene that cannot be loaded; the message is meant for the user as it is. One about a
    key holds it (`key`: "geometry.twist", "pose.yaw", a top-level "time" or a table "geometry"),
    whether it is the key's value that is wrong (`value`) or the key itself, and what is wrong
    (`detail`: the message less the scene's name before it), so that load can say where in the
    file the key is (scene/places.py) and a --set where it was given (scene/settings.py)."""

    def __init__(self, message: str = "", place=None, *, key: str | None = None, value: bool = True, detail=None):
        super().__init__(message, place)
        self.key, self.value, self.detail = key, value, message if detail is None else detail


def key_error(scene: str, key: str, detail: str) -> SceneError:
    """A SceneError about the key `key` itself (unknown, moved) of the scene `scene`."""
    return SceneError(f"{scene}: {detail}", key=key, value=False, detail=detail)


@dataclass(frozen=True)
class Choice:
    options: tuple[str, ...]


@dataclass(frozen=True)
class Number:
    low: float
    high: float
    integer: bool = False


_SHOWN = reprlib.Repr()  # attributes, not keywords: Python 3.10 and 3.11 take none
_SHOWN.maxlevel, _SHOWN.maxlist, _SHOWN.maxdict, _SHOWN.maxstring, _SHOWN.maxother = 3, 6, 6, 60, 60


def shown(value) -> str:
    """repr(value) cut short: a hostile scene file's value (a string of a megabyte, arrays nested
    hundreds deep) still makes a one-line message of readable length."""
    return _SHOWN.repr(value)


def closest(key: str, options) -> str:
    """' (did you mean ...?)' for the nearest option, or the list of valid ones."""
    near = difflib.get_close_matches(key, list(options), n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else f" (valid: {', '.join(options)})"


def check(name: str, value, rule):
    """`value` if it follows `rule` (bool, str, a Choice or a Number), converted (an integer Number
    to int, a Number to float); else a SceneError naming `name`, the value and what is allowed."""
    if rule is bool:
        if not isinstance(value, bool):
            raise SceneError(f"{name} = {shown(value)}: expected true or false", key=name)
        return value
    if rule is str:
        if not isinstance(value, str):
            raise SceneError(f"{name} = {shown(value)}: expected a string", key=name)
        return value
    if isinstance(rule, Choice):
        if value not in rule.options:
            raise SceneError(f"{name} = {shown(value)}: expected one of {', '.join(map(repr, rule.options))}", key=name)
        return value
    if isinstance(rule, Number):
        ok_type = isinstance(value, int) if rule.integer else isinstance(value, (int, float))
        if isinstance(value, bool) or not ok_type:
            kind = "an integer" if rule.integer else "a number"
            raise SceneError(f"{name} = {shown(value)}: expected {kind} in [{rule.low:g}, {rule.high:g}]", key=name)
        if not (rule.low <= value <= rule.high):
            raise SceneError(f"{name} = {shown(value)}: out of range, allowed [{rule.low:g}, {rule.high:g}]", key=name)
        return int(value) if rule.integer else float(value)
    raise AssertionError(rule)  # pragma: no cover
