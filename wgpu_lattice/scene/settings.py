"""`--set section.key=value`: a scene file's value given on the command line, as TOML writes it (a
number, true or false, a quoted string; a bare word is a string: `view.mode=normals`), set over
the scene file's own and checked as they are (model.load), an error in one naming it as its
place: `--set geometry.twist=9: geometry.twist = 9: out of range, allowed [-2, 2]`.

A scene with settings is a Settled: the path of its file (os.PathLike, so the window watches and
reloads that file as it does any) and the settings, which each load of it applies again.
"""

from __future__ import annotations

import copy
import os
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .places import parts
from .rules import SceneError

_SETTING = re.compile(r"\s*([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)?)\s*=(.*)", re.DOTALL)


@dataclass(frozen=True)
class Setting:
    """One --set: as it was given (`text`), the key ("geometry.twist", or a top-level "time")
    and its value."""

    text: str
    key: str
    value: object


def value_of(text: str):
    """A value as TOML reads it (0.5, 64, true, "text", [1, 2]), or the text itself where it is
    none (a bare word: normals)."""
    try:
        return tomllib.loads(f"value = {text.strip()}")["value"]
    except tomllib.TOMLDecodeError:
        return text.strip()


def parse(text: str) -> Setting:
    """A --set's text, section.key=value or key=value; a SceneError where it is neither."""
    found = _SETTING.fullmatch(text)
    if found is None or not found[2].strip():
        raise SceneError(f"--set {text}: expected section.key=value, such as geometry.twist=0.5")
    return Setting(text, found[1], value_of(found[2]))


def merged(data: dict, settings) -> dict:
    """A scene file's tables (tomllib's dict) with `settings` set over them (a copy); a setting
    in a table that the file gives as no table is left for the file's own error."""
    data = copy.deepcopy(data)
    for setting in settings:
        *tables, key = parts(setting.key)
        into = data
        for name in tables:
            into = into.setdefault(name, {})
        if isinstance(into, dict):
            into[key] = setting.value
    return data


def owner(settings, key: str | None) -> Setting | None:
    """The last setting that an error about `key` is about: the key itself, or the table it is in."""
    if key is None:
        return None
    mine = [s for s in settings if s.key == key or s.key.startswith(f"{key}.")]
    return mine[-1] if mine else None


def placed(err: SceneError, settings) -> SceneError | None:
    """`err` named at the --set it is about, or None where it is about none of them."""
    setting = owner(settings, err.key)
    if setting is None:
        return None
    return SceneError(f"--set {setting.text}: {err.detail}", key=err.key, value=err.value, detail=err.detail)


class Settled(os.PathLike):
    """A scene file (`path`: a user's, or a built-in scene's own) with `settings` over it: what
    model.load loads, again at each reload."""

    def __init__(self, path: str | Path, settings):
        self.path, self.settings = Path(path), tuple(settings)

    def __fspath__(self) -> str:
        return os.fspath(self.path)

    def __repr__(self) -> str:
        return f"Settled({os.fspath(self.path)!r}, {[s.text for s in self.settings]})"
