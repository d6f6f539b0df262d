"""The settings panel's edits as the window keeps them: each value as the user meant it, the
scene's description saying what was edited from which scene, and the edits of every scene kept
while another is shown, so that switching back (a number key) restores them.

- The panel's widgets are float32 (Dear ImGui's): a twist dragged or typed to 0.3 comes back as
  0.30000001192092896. An edited float that float32 holds exactly is snapped to the shortest
  decimal that float32 reads back the same (0.3), so the picture (the shaders take float32) is
  the same and the scene file S or the panel's button writes says `twist = 0.3`. A value the edit
  left alone stays as it was, to the bit.
- The description of an edited scene names the scene it came from and every value changed from
  that scene's file (`edited from lattice: geometry.twist = 0.3; was: Figure 1: ...`), worked
  out afresh at each edit from the file as read.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..scene.writer import toml_value
from .reload import scene_file

FLOAT32_MAX = float(np.finfo(np.float32).max)
TABLES = ("geometry", "camera", "view", "marcher", "effects")  # and the quality's preset and knobs


def shortest(value, before):
    """`value` as the user meant it: an edited float that float32 holds exactly, as the shortest
    decimal float32 reads back the same (0.30000001192092896 -> 0.3); anything else, or a value
    equal to `before` (not edited), as it is."""
    if not isinstance(value, float) or value == before or not abs(value) <= FLOAT32_MAX:
        return value
    single = np.float32(value)
    if float(single) != value:
        return value
    return float(str(single))  # numpy prints a float32 as its shortest round-trip decimal


def snapped(edit, shown):
    """The scene `edit` (the settings panel's, made from `shown`) with its edited floats snapped
    (shortest)."""
    tables = {name: snap_table(getattr(edit, name), getattr(shown, name)) for name in TABLES}
    quality = snap_table(edit.quality, shown.quality)
    overrides = {key: quality[key] for key in edit.quality_overrides}
    return dataclasses.replace(edit, **tables, quality=quality, quality_overrides=overrides)


def snap_table(values: dict, before: dict) -> dict:
    return {key: shortest(value, before.get(key)) for key, value in values.items()}


def changes(base, scene, ignore=()) -> list[str]:
    """What `scene` changed from `base` (the scene file as read): `table.key = value` for each
    value of TABLES, the preset and the quality knobs set (but those in `ignore`: the governor's)."""
    lines = []
    for name in TABLES:
        old, new = getattr(base, name), getattr(scene, name)
        lines += [f"{name}.{key} = {toml_value(new[key])}" for key in new if new[key] != old.get(key)]
    if scene.quality["preset"] != base.quality["preset"]:
        lines.append(f"quality.preset = {toml_value(scene.quality['preset'])}")
    for key, value in scene.quality_overrides.items():
        if key not in ignore and base.quality_overrides.get(key) != value:
            lines.append(f"quality.{key} = {toml_value(value)}")
    return lines


def described(scene, base, ignore=()):
    """`scene` (edited from `base`, the file as read) with a description that says so: the scene
    it came from, what changed, and what the file said."""
    edits = changes(base, scene, ignore)
    was = f"; was: {base.description}" if base.description else ""
    text = f"edited from {base.name}: {', '.join(edits) or 'nothing changed'}{was}"
    return dataclasses.replace(scene, description=text)


class Edits:
    """The settings panel's edits of each scene shown in a window, by the scene's source (a
    built-in name or a file's path, as Scenes holds it): what a switch back restores."""

    def __init__(self):
        self.kept: dict[str, object] = {}

    @staticmethod
    def key(source) -> str | None:
        """A source's key (None for a Scene made in Python: nothing to switch back to)."""
        path = scene_file(source)
        return None if path is None else str(path)

    def keep(self, source, scene) -> None:
        key = self.key(source)
        if key is not None:
            self.kept[key] = scene

    def get(self, source):
        """The edited scene kept for `source`, or None."""
        key = self.key(source)
        return None if key is None else self.kept.get(key)

    def drop(self, source):
        """Forget `source`'s edits (its file wins again); returns them, or None."""
        key = self.key(source)
        return None if key is None else self.kept.pop(key, None)
