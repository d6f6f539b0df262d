"""The window's keys: one table (KEYS) that the window dispatches key presses through and H prints,
and the free camera's own (FREE_KEYS), which comes first while the free camera is on (C).

Each entry names its key or keys as the help and the README show them, the key names rendercanvas
sends for them, what it does, and its action: a function of the window and the press. An entry
with no key names is a pointer gesture (drag), handled by the window's pointer handler and listed
here so that H prints it with the keys. A key name is in a table once (a second is refused); the
free camera's table takes over some of KEYS' names (S, the arrows) while it is on: dispatch
picks the table.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

from ..scene.model import in_figure_order
from .backend import toggle_fullscreen
from .free_camera import FreeCamera
from .quality_keys import KEY_PRESETS
from .timeline import seamless


@dataclass(frozen=True)
class Press:
    """A key press: the key's name (a letter in lower case) and whether Shift or Control was held."""

    name: str
    shift: bool = False
    ctrl: bool = False

    @classmethod
    def of(cls, event: dict) -> Press:
        key, held = event.get("key", ""), event.get("modifiers", ())
        return cls(key.lower() if len(key) == 1 else key, "Shift" in held, "Control" in held)


@dataclass(frozen=True)
class Key:
    """One line of the help and what its keys do. `what` may name the window's settings in
    braces ({record_fps}), filled in by KeyTable.help. `redraw`: the window draws again after it."""

    label: str
    names: tuple[str, ...]
    what: str
    action: Callable[..., None] | None = None
    redraw: bool = True


class KeyTable:
    """Key entries, looked up by the key names rendercanvas sends."""

    def __init__(self, *keys: Key):
        self.keys = keys
        self.by_name: dict[str, Key] = {}
        for key in keys:
            for name in key.names:
                if name in self.by_name:
                    raise ValueError(f"{name!r} is both {self.by_name[name].label} and {key.label}")
                self.by_name[name] = key

    def __iter__(self) -> Iterator[Key]:
        return iter(self.keys)

    def dispatch(self, window, event: dict) -> bool:
        """Run the action of the key pressed in `event` (a rendercanvas key_down event); returns
        whether the window should draw again (False for a key the table does not have, and
        window.unknown_key() is told of it unless it is a modifier)."""
        press = Press.of(event)
        key = self.by_name.get(press.name)
        if key is None:
            if press.name not in MODIFIERS and hasattr(window, "unknown_key"):
                window.unknown_key(press.name)
            return False
        key.action(window, press)
        return key.redraw

    def help(self, **settings) -> str:
        """The table as lines of text, a key and what it does on each; `settings` fill in the
        braces of the descriptions."""
        width = max(len(key.label) for key in self.keys)
        return "\n".join(f"  {key.label:<{width}}  {key.what.format(**settings)}" for key in self.keys)


# --- the actions: each takes the window (window.py) and the Press ------------------------------


def pause(window, _press: Press) -> None:
    window.toggle_pause()


def step(window, press: Press) -> None:
    window.playback.step(1 if press.name in ("ArrowRight", ".") else -1, press.shift)


def reset(window, _press: Press) -> None:
    window.playback.reset()


def speed(window, press: Press) -> None:
    window.playback.change_speed(1 if press.name == "ArrowUp" else -1)


def scene(window, press: Press) -> None:
    """A built-in scene, with its settings edits where it had some; with Shift, its file's."""
    scenes = in_figure_order()
    if int(press.name) <= len(scenes):
        name = window.scenes.built_in(scenes[int(press.name) - 1][1])
        if press.shift:
            window.scenes.forget(name)
        window.switch(source=name)


def loop_in(window, _press: Press) -> None:
    window.report(window.playback.mark_in())


def loop_out(window, _press: Press) -> None:
    window.report(window.playback.mark_out())


def loop_seamless(window, _press: Press) -> None:
    """The loop range from the in point (or the time now) over the scene's seamless period, or
    the line that says why there is none."""
    play = window.playback
    found = seamless(window.renderer.scene, play.speed)
    if not found.period:
        window.report(found.line)
        return
    start = play.time if play.loop_in is None else play.loop_in
    play.set_loop(start, start + found.period)
    window.report(f"loop range T = {start:.3f} .. {start + found.period:.3f} s: {found.line}")


def loop_clear(window, _press: Press) -> None:
    window.playback.clear_loop()
    window.report("loop range cleared")


def quality(window, press: Press) -> None:
    """Within the governor, or a pinned window's presets by cost (quality_keys.py)."""
    window.scenes.keys.step(press.name == "]")


def auto(window, _press: Press) -> None:
    window.scenes.keys.auto()


def save(window, _press: Press) -> None:
    window.captures.save_next = True


def record(window, _press: Press) -> None:
    window.captures.toggle_recording(window.renderer.scene.name, window.renderer.size)


def free_camera(window, _press: Press) -> None:
    """The free camera on, where the camera is now and looking as it looks; or off, back on the
    flight path."""
    play = window.playback
    if play.free is not None:
        play.free = None
        window.report("free camera off: back on the flight path")
        return
    scene = window.renderer.scene
    speed = scene.camera["speed"] * play.speed
    play.free = FreeCamera.from_view(scene, play.time, play.pose(), speed, play.motion_clock)
    window.report("free camera on: W A S D / arrows fly, PageUp / PageDown rise and sink, P saves, C leaves")


def home(window, _press: Press) -> None:
    """Back on the flight path, looking along it (the free camera off)."""
    play = window.playback
    play.free = None
    play.yaw = play.pitch = 0.0


def fly(window, press: Press) -> None:
    """The free camera: a move held until its key is let go (release); Ctrl+S saves."""
    if press.name == "s" and press.ctrl:
        save(window, press)
        return
    free = window.playback.free
    if press.shift:
        free.hold("Shift", True)
    free.hold(press.name, True)


def fullscreen(window, _press: Press) -> None:
    if not toggle_fullscreen(window.canvas):
        window.report("fullscreen is not available with this backend")


def show_help(window, _press: Press) -> None:
    """The keys panel on or off (the overlay shown with it); the keys printed as it opens."""
    if window.toggle_help():
        window.report("keys:\n" + help_text(record_fps=f"{window.captures.fps:g}"))


def overlay(window, _press: Press) -> None:
    window.toggle_overlay()


def quit_window(window, _press: Press) -> None:
    window.close()


KEYS = KeyTable(
    Key("Space", (" ",), "pause / resume; paused, the picture converges (64 frames), then the GPU idles", pause),
    Key(
        "Left / Right, , / .",
        ("ArrowLeft", "ArrowRight", ",", "."),
        "step time: 1/60 s paused, 1 s playing (Shift: 10x); or type or drag T in the overlay",
        step,
    ),
    Key("R", ("r",), "reset time, flight speed and view to the start (the free camera off)", reset),
    Key("Up / Down", ("ArrowUp", "ArrowDown"), "flight speed x2 / x0.5 (1/16x to 16x)", speed),
    Key("I", ("i",), "loop range: in point at the time now; the window plays round it, L records it", loop_in),
    Key("K", ("k",), "loop range: out point at the time now", loop_out),
    Key("J", ("j",), "loop range of the scene's seamless period from the in point (or why none)", loop_seamless),
    Key("Backspace", ("Backspace",), "clear the loop range", loop_clear),
    Key(
        "1 - 9",
        tuple("123456789"),
        "the built-in scenes in the seed's figure order (1 lattice, 2 sdf-slice, ...), each with the settings "
        "edits it had (Shift: its file's)",
        scene,
    ),
    Key(
        "[ / ]",
        ("[", "]"),
        "quality down / up: the governor's ceiling / floor a rung down / up (pinned by --quality: the preset, "
        + ", ".join(KEY_PRESETS)
        + "); a step under 1 fps asks first",
        quality,
    ),
    Key("G", ("g",), "auto: the governor adapts the quality again, over its whole ladder", auto),
    Key("S", ("s",), "save the view as a PNG (at --shot-size) and its scene file, in the working folder", save),
    Key("P / Ctrl+S", ("p",), "save, as S (in the free camera, where S flies back)", save),
    Key("C", ("c",), "the free camera on / off: fly it with the keys below, off is back on the flight", free_camera),
    Key("Home", ("Home",), "back on the flight path, looking along it (the free camera off)", home),
    Key("L", ("l",), "start / stop recording an MP4 in the working folder, at {record_fps} fps", record),
    Key("F / F11", ("f", "F11"), "fullscreen on / off (glfw, Qt)", fullscreen),
    Key("H", ("h",), "this list of keys on / off (also printed)", show_help),
    Key("O / F1", ("o", "F1"), "the overlay on / off (never in S or L captures)", overlay),
    Key("Esc / Q / Ctrl+Q", ("Escape", "q"), "quit", quit_window, redraw=False),
    Key("scroll", (), "flight speed, as Up / Down (the free camera's speed while it is on)"),
    Key("drag", (), "look around: yaw and pitch about the flight direction (the free camera's look)"),
)

# While the free camera is on (C), these keys come first; the others are KEYS'.
FREE_KEYS = KeyTable(
    Key(
        "free: W A S D / arrows",
        ("w", "a", "s", "d", "ArrowUp", "ArrowLeft", "ArrowDown", "ArrowRight"),
        "fly forward, left, back, right while held (Shift: 8x); P or Ctrl+S saves",
        fly,
    ),
    Key("free: PageUp / PageDown, E / Z", ("PageUp", "PageDown", "e", "z"), "rise / sink while held", fly),
)
LISTED = (*KEYS, *FREE_KEYS)  # what H lists: the keys, then the free camera's


def dispatch(window, event: dict) -> bool:
    """A key_down event through FREE_KEYS while the free camera is on (Shift held then makes it
    fly faster), else or where that table lacks the key through KEYS; returns whether the window
    should draw again."""
    free = window.playback.free
    if free is not None:
        press = Press.of(event)
        if press.name == "Shift":
            return free.hold("Shift", True)
        if press.name in FREE_KEYS.by_name:
            return FREE_KEYS.dispatch(window, event)
    return KEYS.dispatch(window, event)


def release(window, event: dict) -> bool:
    """A key_up event: a free camera's move (or Shift) let go; returns whether it was one."""
    free = window.playback.free
    return free is not None and free.hold(Press.of(event).name, False)


def help_text(**settings) -> str:
    """What H prints: LISTED as lines of text, a key and what it does on each; `settings` fill in
    the braces of the descriptions."""
    width = max(len(key.label) for key in LISTED)
    return "\n".join(f"  {key.label:<{width}}  {key.what.format(**settings)}" for key in LISTED)


# Keys that say nothing on their own: no hint for them (rendercanvas' names).
MODIFIERS = frozenset({"Shift", "Control", "Alt", "Meta", "CapsLock", "NumLock", "ScrollLock", ""})
