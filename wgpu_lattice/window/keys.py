"""The window's keys: one table (KEYS) that the window dispatches key presses through and H prints.

Each entry names its key(s) as the help and the README show them, the key names rendercanvas
sends for them, what it does, and its action: a function of the window and the press. An entry
with no key names is a pointer gesture (drag), handled by the window's pointer handler and listed
here so that H prints it with the keys.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

from ..scene.model import in_figure_order
from ..scene.quality import PRESETS
from .backend import toggle_fullscreen
from .timeline import seamless


@dataclass(frozen=True)
class Press:
    """A key press: the key's name (a letter in lower case) and whether Shift was held."""

    name: str
    shift: bool = False

    @classmethod
    def of(cls, event: dict) -> Press:
        key = event.get("key", "")
        return cls(key.lower() if len(key) == 1 else key, "Shift" in event.get("modifiers", ()))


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
    scenes = in_figure_order()
    if int(press.name) <= len(scenes):
        window.switch(source=scenes[int(press.name) - 1][1])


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
    """One preset up (]) or down ([), stopping at either end rather than wrapping round."""
    names = list(PRESETS)
    i = names.index(window.coming().quality["preset"]) + (1 if press.name == "]" else -1)
    if 0 <= i < len(names):
        window.switch(quality=names[i])


def save(window, _press: Press) -> None:
    window.captures.save_next = True


def record(window, _press: Press) -> None:
    window.captures.toggle_recording(window.renderer.scene.name, window.renderer.size)


def fullscreen(window, _press: Press) -> None:
    if not toggle_fullscreen(window.canvas):
        window.report("fullscreen is not available with this backend")


def show_help(window, _press: Press) -> None:
    """The keys panel on or off (the overlay shown with it); the keys printed as it opens."""
    if window.toggle_help():
        window.report("keys:\n" + KEYS.help(record_fps=f"{window.captures.fps:g}"))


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
    Key("R", ("r",), "reset time, flight speed and view to the start", reset),
    Key("Up / Down", ("ArrowUp", "ArrowDown"), "flight speed x2 / x0.5 (1/16x to 16x)", speed),
    Key("I", ("i",), "loop range: in point at the time now; the window plays round it, L records it", loop_in),
    Key("K", ("k",), "loop range: out point at the time now", loop_out),
    Key("J", ("j",), "loop range of the scene's seamless period from the in point (or why none)", loop_seamless),
    Key("Backspace", ("Backspace",), "clear the loop range", loop_clear),
    Key(
        "1 - 9",
        tuple("123456789"),
        "the built-in scenes in the seed's figure order (1 lattice, 2 sdf-slice, ...)",
        scene,
    ),
    Key("[ / ]", ("[", "]"), "quality preset down / up (" + ", ".join(PRESETS) + ")", quality),
    Key("S", ("s",), "save the view as a PNG (at --shot-size) and its scene file, in the working folder", save),
    Key("L", ("l",), "start / stop recording an MP4 in the working folder, at {record_fps} fps", record),
    Key("F / F11", ("f", "F11"), "fullscreen on / off (glfw, Qt)", fullscreen),
    Key("H", ("h",), "this list of keys on / off (also printed)", show_help),
    Key("O / F1", ("o", "F1"), "the overlay on / off (never in S or L captures)", overlay),
    Key("Esc / Q / Ctrl+Q", ("Escape", "q"), "quit", quit_window, redraw=False),
    Key("scroll", (), "flight speed, as Up / Down"),
    Key("drag", (), "look around: yaw and pitch about the flight direction"),
)

# Keys that say nothing on their own: no hint for them (rendercanvas' names).
MODIFIERS = frozenset({"Shift", "Control", "Alt", "Meta", "CapsLock", "NumLock", "ScrollLock", ""})
