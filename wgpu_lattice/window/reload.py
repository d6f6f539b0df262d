"""Hot reload for the window (`watch`): watch the WGSL folder, the scene file and the WGSL files
beside it (a field file, docs/fields.md).

A thread runs watchfiles over the folders that hold them and keeps the paths that changed; the
window takes them (take()) when it next draws, and the callback wakes it, since a paused window
draws only on request. Taking a changed WGSL file clears the shader caches, so the next build
reads it again; the window then loads the scene again and builds new pipelines, or keeps the last
good ones and shows the error (failure()).
"""

from __future__ import annotations

import dataclasses
import os
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import wgpu

from ..errors import LatticeError, located
from ..render import gpu, shaders
from ..scene import model as scene_mod


def scene_file(source) -> Path | None:
    """The file a scene comes from: a user's .toml, a built-in scene's own file, or None for a
    Scene made in Python."""
    if isinstance(source, scene_mod.Scene):
        return None
    return scene_mod.source_file(source).resolve()


@dataclass(frozen=True)
class Failure:
    """Why a reload failed: one line (str()), and for an error at a place in a file (a WGSL
    error, a TOML or scene value error) the file, line and that line's source; lines() gives the
    line and the source with its caret (errors.located), for the overlay and `run`."""

    text: str
    file: str | None = None
    line: int | None = None
    source: str | None = None
    excerpt: tuple[str, ...] = ()

    def __str__(self) -> str:
        return self.text

    def lines(self) -> list[str]:
        return [f"reload failed: {self.text}", *self.excerpt]


def failure(err: Exception, scene: Path | None = None) -> Failure:
    """A reload that failed: a LatticeError's lines (a ShaderError names the file, line and
    column of the broken line, render/shader_error.py; a SceneError the scene file's, or at least
    its name, where there is one; a file inside the working folder relative to it), or what wgpu
    said (gpu.error_text)."""
    if isinstance(err, LatticeError) and err.place is not None:
        place = dataclasses.replace(err.place, file=_here(err.place.file))
        first, *excerpt = located(err.message, place)
        return Failure(first, place.file, place.line, place.source or None, tuple(excerpt))
    if isinstance(err, scene_mod.SceneError) and scene is not None:
        message = str(err).removeprefix(f"{scene.stem}: ")
        return Failure(f"{scene.name}: {message}", scene.name)
    if isinstance(err, LatticeError):
        return Failure(str(err))
    return Failure(gpu.error_text(err))


def _here(file: str) -> str:
    """A file as the window names it: relative to the working folder where it is inside (the
    title and the overlay have little room), else as it was given."""
    try:
        return os.fspath(Path(file).relative_to(Path.cwd()))
    except ValueError:
        return file


RELOAD_ERRORS = (LatticeError, wgpu.GPUError)  # what a reload may raise and the window survives


class Watcher:
    """Watches the WGSL sources (*.wgsl in shaders.wgsl_dir()), one scene file, which the window
    may change (`scene`) when it switches scenes, and the *.wgsl beside it (its field file)."""

    def __init__(self, scene: Path | None, notify: Callable[[], None]):
        import watchfiles

        self.wgsl = shaders.wgsl_dir().resolve()
        self.scene = scene
        self.notify = notify
        self._changed: set[Path] = set()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        folders = {self.wgsl, Path(str(scene_mod.builtin_dir())).resolve()}
        if scene is not None:
            folders.add(scene.parent)
        self._changes = watchfiles.watch(
            *sorted(folders), watch_filter=self._wanted, stop_event=self._stop, raise_interrupt=False
        )
        self._thread = threading.Thread(target=self._run, name="watch", daemon=True)
        self._thread.start()

    def _wanted(self, _change, path: str) -> bool:
        p = Path(path)
        beside = self.scene is not None and p.parent == self.scene.parent
        return (p.suffix == ".wgsl" and (p.parent == self.wgsl or beside)) or p == self.scene

    def _run(self) -> None:
        for changes in self._changes:
            with self._lock:
                self._changed.update(Path(path) for _, path in changes)
            self.notify()

    def take(self) -> set[Path]:
        """The paths that changed since the last call (of the current scene file and the WGSL);
        where a WGSL file is among them, the shader caches are cleared."""
        with self._lock:
            changed, self._changed = self._changed, set()
        changed = {p for p in changed if self._wanted(None, str(p))}
        if any(p.suffix == ".wgsl" for p in changed):
            shaders.clear()
        return changed

    def stop(self) -> None:
        self._stop.set()
