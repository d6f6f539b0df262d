"""Hot reload for the window (`watch`): watch the WGSL folder, the scene file and the WGSL files
beside it (a field file, docs/fields.md).

A thread runs watchfiles over the folders that hold them and keeps the paths that changed; the
window takes them (take()) when it next draws, and the callback wakes it, since a paused window
draws only on request. Taking a changed WGSL file clears the shader caches, so the next build
reads it again; the window then loads the scene again and builds new pipelines, or keeps the last
good ones and shows the error (failure()).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import wgpu

from ..errors import LatticeError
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
    """Why a reload failed: one line (str()), and for a WGSL error the file, line and that
    line's source (lines() gives both, for the overlay)."""

    text: str
    file: str | None = None
    line: int | None = None
    source: str | None = None

    def __str__(self) -> str:
        return self.text

    def lines(self) -> list[str]:
        shown = [f"reload failed: {self.text}"]
        if self.source is not None:
            shown.append(f"  {self.line} | {self.source.strip()}")
        return shown


def failure(err: Exception, scene: Path | None = None) -> Failure:
    """A reload that failed: a LatticeError's message (a ShaderError names the file, line and
    column, moved to the broken line by broken_line; a SceneError gets the name of the scene file,
    where there is one), or what wgpu said (gpu.error_text)."""
    if isinstance(err, scene_mod.SceneError) and scene is not None:
        message = str(err).removeprefix(f"{scene.stem}: ")
        return Failure(f"{scene.name}: {message}", scene.name)
    if isinstance(err, shaders.ShaderError) and err.line is not None:
        return shader_failure(err)
    if isinstance(err, LatticeError):
        return Failure(str(err))
    return Failure(gpu.error_text(err))


def broken_line(text: str, line: int, column: int, message: str) -> tuple[int, int]:
    """The (line, column) to report for naga's error at (line, column) of source `text`. naga
    reports where it found the token it did not expect, so a missing `;` at the end of line 24
    is reported at the next token, 26:1. Where the message is an "expected ..." and nothing but
    blanks and comments lies between the token before and the reported place, the broken line is
    that token's: the place just after it."""
    lines = text.split("\n")
    if not message.startswith("expected") or not 1 <= line <= len(lines):
        return line, column
    if lines[line - 1][: column - 1].split("//")[0].strip():
        return line, column  # a token before it on the same line: the place is right
    for n in range(line - 1, 0, -1):
        code = lines[n - 1].split("//")[0].rstrip()
        if code.strip():
            return n, len(code) + 1
    return line, column


def shader_failure(err) -> Failure:
    """A ShaderError's Failure, at the broken line, with that line of the file on disk (a field
    file's error names its path, and brings its source line)."""
    path = Path(err.file) if err.text else shaders.wgsl_dir() / err.file
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError):  # the generated codes, or a file gone since
        return Failure(str(err), err.file, err.line)
    line, column = broken_line(text, err.line, err.column or 1, err.message)
    source = text.split("\n")[line - 1]
    return Failure(f"{err.file}:{line}:{column}: {err.message}", err.file, line, source)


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
