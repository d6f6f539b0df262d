"""A field check's result file (`wgpu-lattice check`, measure/field_check.py): where it lies
beside its scene file, the hash that says which field it is of, and the one line the window's
overlay shows of it."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..scene import fields


def result_path(scene_file: str | Path) -> Path:
    """Where a scene file's last check is written by default, and where the window looks for it:
    beside it, NAME.check.json."""
    p = Path(scene_file)
    return p.with_name(p.stem + ".check.json")


def field_hash(scene) -> str | None:
    """sha256 of a field file's text (None for a built-in field): what a check result is of."""
    if scene.geometry["kind"] != fields.FILE:
        return None
    return hashlib.sha256(Path(scene.geometry["wgsl"]).read_bytes()).hexdigest()


def summary(scene_file: str | Path, scene) -> str | None:
    """The overlay's line of the last check of `scene`, from its file beside `scene_file`: passed,
    or the first fix, and whether the field file has changed since; None where there is none (or
    it cannot be read)."""
    try:
        data = json.loads(result_path(scene_file).read_text(encoding="utf-8"))
        rows = {r["name"]: r for r in data["rows"]}
        passed = bool(data["passed"])
        measured = rows["lipschitz"]["data"]["measured"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    fixes = [r["fix"] for r in data["rows"] if r.get("fix")]
    line = f"check: passed, gradient up to {measured:.3g}" if passed else f"check: failed: {fixes[0] if fixes else ''}"
    try:
        stale = data.get("sha256") != field_hash(scene)
    except OSError:
        stale = True
    return line + (" (the field has changed since: run check again)" if stale else "")
