"""A field file made from WGSL text (Scene.from_wgsl, and a render on Dask's worker): the text kept
in a cache folder under the sha256 of its UTF-8 bytes, so that everything that takes a field file
takes it, and errors name it as the user knows it.

    path = store("fn sdf(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }")
    shown(path)  # "<wgsl string>"

The folder is the user's cache folder (`$XDG_CACHE_HOME/wgpu-lattice/fields`, or `~/.cache/...`),
or a private folder in the temporary folder where that cannot be made. A file there is named for
its text and only ever holds that text: one found with other bytes (cut short, edited) is written
again, and the same text is one file however often it is stored.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
import tempfile
from pathlib import Path

STRING = "<wgsl string>"  # what errors call a field given as text (Scene.from_wgsl)
_NAME = re.compile(r"[0-9a-f]{64}\.wgsl")
_shown: dict[Path, str] = {}  # a stored file -> what errors call it, where the storer said


def sha256(text: str) -> str:
    """The hex sha256 of the text's UTF-8 bytes: its file's name in the cache folder."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _places() -> tuple[Path, Path]:
    """The user's cache folder for field texts, and the private temporary one in its stead."""
    home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    user = getattr(os, "getuid", lambda: "user")()
    return Path(home) / "wgpu-lattice" / "fields", Path(tempfile.gettempdir()) / f"wgpu-lattice-fields-{user}"


def _private(path: Path) -> bool:
    """Whether `path` is a folder of this user's that no one else may write in."""
    info = path.lstat()
    mine = not hasattr(os, "getuid") or info.st_uid == os.getuid()
    return stat.S_ISDIR(info.st_mode) and mine and not info.st_mode & 0o022


def folder() -> Path:
    """The cache folder, made where it is not there yet (see the module docstring)."""
    for place in _places():
        try:
            place.mkdir(mode=0o700, parents=True, exist_ok=True)
            if _private(place):
                return place.resolve()  # as the scene names its field file (model._field_file)
        except OSError:
            continue
    raise OSError(f"cannot make a folder for WGSL field texts at {' or '.join(map(str, _places()))}")


def store(text: str, shown: str = STRING) -> Path:
    """The cache file of `text`, written unless it is there already with these bytes; errors in
    it name it `shown`."""
    data = text.encode("utf-8")
    path = folder() / f"{sha256(text)}.wgsl"
    try:
        same = path.read_bytes() == data
    except OSError:
        same = False
    if not same:
        fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)  # whole or not at all, for another process storing it too
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    _shown[path] = shown
    return path


def shown(path: str | Path) -> str | None:
    """What errors call the cache file `path`: what its storer said, or STRING; None where `path`
    is no cache file (a field file of the user's own)."""
    path = Path(path)
    if path in _shown:
        return _shown[path]
    if _NAME.fullmatch(path.name) and path.parent in {p.resolve() for p in _places()}:
        return STRING
    return None
