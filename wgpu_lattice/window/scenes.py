"""The scene a window shows and its builds: switching scenes and quality, the settings panel's
edits, hot reload and the governor's moves, each a new Renderer (and blit) or the last good one
kept with the error shown.

Pipelines are built between frames: a scene or quality not built before in this window (the first
one too, in a window of its own) is built at the frame after one that shows "compiling ..."
(switch: the window's FrameStates moves to COMPILING), so the window never sits black or frozen
without saying why. The scene file is read when a scene is chosen (at the start, 1 - 9) and when
--watch sees it saved; a quality key, the governor and the panel build from the scene as read.

The settings panel's edits are kept per scene (edits.py): a switch to another scene and back
restores them (Shift and the number key: the file's scene, the edits dropped), and a reload
after the file was saved drops them (the saved file wins).

The quality keys' rules (the governor's floor and ceiling, the presets by cost) are
quality_keys.py's.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..render.renderer import Renderer, SizeError
from ..scene.model import builtin_dir, load
from ..scene.settings import Settled
from .blit import Blit
from .edits import Edits, described, snapped
from .governor import Governor
from .quality_keys import QualityKeys
from .reload import RELOAD_ERRORS, failure, scene_file


def scene_key(scene) -> str:
    """What a built pipeline depends on, to tell a scene already built in this window."""
    return json.dumps(scene.__dict__, sort_keys=True, default=str)


class Scenes:
    """What `window` (a LatticeWindow) shows: `source` (a built-in name, a .toml path or a Scene)
    at `quality` (a preset, pinned; None: the scene's own, adapted by `governor` where there is
    one), as `renderer` and `blit` once built; `error` is why the last build failed. `keys` are
    the quality keys ([ ] G); `budget_fps` the budget of a governor G starts in a pinned window."""

    def __init__(self, window, source, quality: str | None, governor: Governor | None, budget_fps: float = 60.0):
        self.window, self.source, self.quality, self.governor = window, source, quality, governor
        self.started = source  # what the window was started with (`run --set` settings over a file, say)
        self.budget_fps = budget_fps
        self.keys = QualityKeys(window)
        self.live = None  # the scene as the settings panel edited it, over the file's
        self.edits = Edits()  # every scene's edits, this one's among them: what a switch back restores
        self.read = None  # the scene file of `source` as last read (the governor's moves read no file)
        self.renderer = self.blit = None
        self.error = None  # why the last build failed; the last good pipeline keeps running
        self.failed_with: Exception | None = None  # and what it raised (a size limit, or a file)
        self.seen: set[str] = set()  # the scenes built in this window (scene_key)
        self.pending = None  # a switch waiting for its "compiling" frame (switch)

    def load(self, source=None, quality=None):
        """The scene of `source` (None: the one shown, as the settings panel left it) at `quality`."""
        if source is not None:
            scene = self.edits.get(source) or load(source)
        elif self.live is not None:
            scene = self.live
        else:
            if self.read is None:
                self.read = load(self.source)
            scene = self.read
        quality = quality or self.quality
        scene = scene.with_quality(quality) if quality else scene
        if self.governor is not None:  # adapting: the governor's rung over the scene's quality
            scene = scene.with_knobs(**self.governor.knobs())
        return scene

    def build(self, scene, size) -> tuple[Renderer, Blit]:
        """A Renderer and the blit for `scene`; raises (and changes nothing) where the WGSL or
        the scene is broken."""
        size = tuple(max(1, int(v)) for v in size)
        window = self.window
        renderer = Renderer(scene, size, timestamps=True, extra_passes=("blit",), stats=False)  # the overlay shows none
        return renderer, Blit(window.device, window.format)

    def rebuild(self, source=None, quality=None, scene=None) -> bool:
        """Switch to another scene (`source`, or a Scene as the settings panel edited it) or
        quality, or reload, now: new pipelines, or the old ones kept and the error shown. Time,
        pause and view carry on either way."""
        given, source = source, self.source if source is None else source
        size = self.renderer.size if self.renderer is not None else self.window.canvas.get_physical_size()
        if quality:  # a preset chosen pins the quality: no more adapting (G adapts again)
            self.governor = None
        try:
            new = scene if scene is not None else self.load(given, quality)
            self.renderer, self.blit = self.build(new, size)
        except RELOAD_ERRORS as err:
            self.failed(err, source)
            return False
        self.seen.add(scene_key(new))
        left = self.live if given is not None and self.edits.key(given) != self.edits.key(self.source) else None
        if scene is not None and self.governor is not None:
            self.governor.forget_costs()  # an edit may change what builds at this size, and the costs
        if scene is not None or (given is None and self.live is not None):
            self.live = new
        elif given is not None:
            self.live = self.edits.get(given)  # its edits, where it had some
        if given is not None:
            self.read = None  # read again from the new source when next needed
            if self.governor is not None:
                self.governor.forget_costs()
        self.source, self.quality, self.error = source, quality or self.quality, None
        if self.live is not None:
            self.edits.keep(source, self.live)
        self.window.rebuilt()
        self.say_kept(left, self.live if given is not None and scene is None else None)
        return True

    def built_in(self, name: str):
        """The source a number key's built-in scene `name` is: the scene the window started with,
        where that is this built-in with `--set` settings over it (so they hold after a switch
        back), else the name."""
        started = self.started
        if isinstance(started, Settled) and started.path.resolve() == Path(builtin_dir() / f"{name}.toml").resolve():
            return started
        return name

    def say_kept(self, left, restored) -> None:
        """After a switch: the edits of the scene left (`left`, where it had some) are kept, and
        the scene shown now has its own back (`restored`)."""
        if left is not None:
            self.window.report(f"kept the settings edits of {left.name}: its number key brings them back")
        if restored is not None:
            self.window.report(f"{restored.name} with its settings edits (Shift and its number key: its file's)")

    def prepared(self, edit):
        """A settings panel's edit of the scene shown: its floats as meant (edits.snapped), its
        description saying what it changed from which scene's file."""
        if self.renderer is None:
            return edit
        base = self.read if self.read is not None else load(self.source)
        ignore = tuple(self.governor.knobs()) if self.governor is not None else ()
        return described(snapped(edit, self.renderer.scene), base, ignore)

    def forget(self, source) -> None:
        """Drop the edits of `source` (Shift and a number key): its file's scene is what a switch
        to it builds."""
        self.edits.drop(source)
        if self.edits.key(source) == self.edits.key(self.source):
            self.live = None

    def failed(self, err, source) -> None:
        """A build that failed: the error kept for the overlay and the title, and reported."""
        self.error, self.failed_with = failure(err, scene_file(source)), err
        shown = "".join(f"\n  {line}" for line in self.error.lines()[1:])
        if self.renderer is None:  # nothing built yet: no last good pipeline to keep
            raise err
        self.window.report(f"{self.error} (the last good pipeline keeps running){shown}", error="reload failed")
        self.window.changed()

    def switch(self, source=None, quality=None, scene=None, then=None) -> None:
        """rebuild(), at once where this window has built that scene before, else at the frame
        after one that shows "compiling ..."; then(ok) after it."""
        if quality:  # a preset chosen pins the quality: no more adapting (G adapts again)
            self.governor = None
        try:
            scene = self.prepared(scene) if scene is not None else None
            new = scene if scene is not None else self.load(source, quality)
        except RELOAD_ERRORS as err:
            self.failed(err, self.source if source is None else source)
            if then is not None:
                then(False)
            return
        if scene_key(new) in self.seen:
            ok = self.rebuild(source, quality, scene)
            if then is not None:
                then(ok)
            return
        if self.pending is not None and self.pending[3] is not None:  # a switch it replaces: its then too
            then = chained(then, self.pending[3])
        self.pending = (source, quality, scene, then, new)
        window = self.window
        if window.overlay is not None:
            window.overlay.compiling = f"{new.name} ({new.quality['preset']})"
        window.states.switch()
        window.canvas.request_draw()

    def coming(self):
        """The scene being switched to (keys pressed while it compiles step on from it), else
        the one shown."""
        return self.pending[4] if self.pending is not None else self.renderer.scene

    def build_pending(self) -> bool:
        """The switch whose "compiling" frame is on screen, built now; False where it failed with
        nothing to fall back on (the first build), and the window is to close with `err`."""
        (source, quality, scene, then, _), self.pending = self.pending, None
        window = self.window
        if window.overlay is not None:
            window.overlay.compiling = None
        try:
            ok = self.rebuild(source, quality, scene)
        except (*RELOAD_ERRORS, SizeError) as err:  # the first build: nothing to fall back on
            window.close(err)
            return False
        window.states.built(ok)
        if then is not None:
            then(ok)
        return True

    def reload(self, watcher) -> None:
        """Rebuild where a file `watcher` watches has changed since the last frame (the saved file
        wins over the settings panel's edits)."""
        changed = watcher.take()
        if not changed:
            return
        if any(p.suffix == ".wgsl" for p in changed):
            self.seen.clear()  # the shader caches were cleared: everything compiles again
        names = ", ".join(sorted(p.name for p in changed))
        self.edits.drop(self.source)
        self.live = self.read = None
        self.switch(then=lambda ok: ok and self.reloaded(names))

    def reloaded(self, names: str) -> None:
        """A reload built: said, and the governor may try every rung again (the file may have
        changed what builds at this size, or what a rung costs)."""
        self.window.report(f"reloaded after {names} changed")
        if self.governor is not None:
            self.governor.forget_costs()


def chained(first, then):
    """then(ok) after first(ok) (first may be None): a switch's callbacks, the newer first, so a
    quality key's undo lands where the key before it started."""

    def both(ok: bool) -> None:
        if first is not None:
            first(ok)
        then(ok)

    return both
