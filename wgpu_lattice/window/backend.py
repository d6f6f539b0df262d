"""Where the window opens: the rendercanvas backend (glfw or Qt), the canvas with its frame
pacing, and fullscreen.

choose_backend refuses early, with a WindowError that says what is missing, where no window can
open: no display, a backend whose toolkit is not installed, a display server that does not answer.

Pacing (pacing, open_canvas). A rendercanvas canvas takes two settings that pace it. `max_fps` is
its scheduler's: in "continuous" mode it ticks, and so draws, at most max_fps times a second, on a
timer of its own that can only fire late; in "fastest" mode it draws again as soon as a frame is
done. `vsync` goes to wgpu's surface as its present mode: on, FIFO (each frame waits for the
display's vertical blank: no tearing, never above the refresh rate); off, IMMEDIATE where the
driver has it, else MAILBOX, else FIFO (no wait, and tearing). What each backend does with them:

    glfw   presents to the screen through a wgpu surface, so both apply. By default vsync is on and
           the scheduler's cap sits a quarter above the monitor's refresh rate (glfw's video mode
           of the primary monitor), so vsync paces the frames and every refresh gets a new one: a
           cap at the refresh rate itself would run a little slow, its timer firing late, and
           repeat a frame every second or so. `max_fps` N caps at N with vsync on (no tearing; a
           cap that does not divide the refresh rate shows frames for uneven numbers of
           refreshes). `max_fps` 0 draws in "fastest" mode with vsync off: it tears, and is for
           benchmarks only.
    Qt     rendercanvas presents by bitmap there (each frame read back and painted by Qt, its
           default since wgpu surfaces and Qt's compositing do not mix well), so vsync has no
           effect and the scheduler alone paces: at the primary screen's refresh rate
           (QScreen.refreshRate) by default, at N with `max_fps` N; whether a frame tears is up
           to the window system's compositor. `max_fps` 0 draws as fast as it can.
    others (offscreen, a notebook's canvas) present bitmaps too: the scheduler paces them, at
           FALLBACK_HZ by default since they know no display, and vsync does nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import importlib
import math
import os
import sys

from .. import signals
from ..errors import LatticeError

BACKENDS = ("glfw", "qt")
TOOLKITS = {"glfw": "glfw", "qt": "PySide6"}  # the package each backend needs
SCREEN_PRESENT = ("rendercanvas.glfw",)  # backends whose frames reach the screen through vsync
FALLBACK_HZ = 60.0  # the refresh rate where a backend names none
SLOWEST_FPS = 1.0  # the lowest cap rendercanvas' scheduler takes (0 is uncapped, see pacing)
HEADROOM = 1.25  # the scheduler's cap over the refresh rate where vsync paces (module docstring)

# What `run --help` says of pacing (the module docstring has the why).
PACING_HELP = """\
pacing (--max-fps):
  default  the display's refresh rate: vsync on. glfw: vsync paces the frames (the
           scheduler's own cap sits a quarter above the monitor's refresh); Qt draws
           by bitmap, where vsync has no effect: the scheduler paces at the screen's
           refresh rate, and tearing is up to the compositor
  N        at most N frames a second, vsync still on (glfw: no tearing)
  0        uncapped and vsync off: tears; for benchmarks only"""


class WindowError(LatticeError, RuntimeError):
    """No window can be opened here; the message says why, for the user."""


class NoDisplay(WindowError):
    """Neither DISPLAY nor WAYLAND_DISPLAY is set: there is no desktop session to open a window in."""

    def __init__(self):
        super().__init__("no display (DISPLAY or WAYLAND_DISPLAY): a window needs a desktop session")


class MissingToolkit(WindowError):
    """The package a backend needs (`package`, for `backend`) is not installed."""

    def __init__(self, backend: str):
        self.backend, self.package = backend, TOOLKITS[backend]
        super().__init__(
            f"the {backend} backend needs {self.package}, which is not installed: pip install {self.package}"
        )


def choose_backend(name: str = "glfw"):
    """The rendercanvas backend module (its RenderCanvas and loop) for `name`, or a WindowError.
    glfw is asked for explicitly, since rendercanvas would otherwise pick its terminal backend in
    an SSH session; RENDERCANVAS_FORCE_OFFSCREEN=1 draws offscreen."""
    if os.environ.get("RENDERCANVAS_FORCE_OFFSCREEN"):
        return importlib.import_module("rendercanvas.auto")
    if name not in BACKENDS:
        raise WindowError(f"unknown backend {name!r}: choose one of {', '.join(BACKENDS)}")
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplay()
    if name == "qt":
        try:
            import PySide6.QtWidgets  # noqa: F401
        except ImportError:
            signals.check()  # an import a Ctrl-C cut short is the Ctrl-C, as for glfw below
            raise MissingToolkit("qt") from None
        return importlib.import_module("rendercanvas.pyside6")
    try:
        import glfw
    except ImportError:
        # pyGLFW finds its library by loading it in a child Python: a Ctrl-C sent to the process
        # group kills that child, and glfw says it found no library. That is the Ctrl-C.
        signals.check()
        raise MissingToolkit("glfw") from None
    reporting, glfw.ERROR_REPORTING = glfw.ERROR_REPORTING, "ignore"
    try:
        if not glfw.init():
            where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or "the default display"
            raise WindowError(f"cannot open a window on {where}: is a display server running there?")
    finally:
        glfw.ERROR_REPORTING = reporting
    return importlib.import_module("rendercanvas.glfw")


def canvas_module(backend) -> str:
    """The rendercanvas module that defines `backend`'s canvas class ("rendercanvas.glfw",
    "rendercanvas.qt", "rendercanvas.offscreen", ...), whichever module named it."""
    return getattr(getattr(backend, "RenderCanvas", None), "__module__", "")


def refresh_rate(backend) -> float | None:
    """The primary display's refresh rate in Hz, as `backend` (a module from choose_backend)
    reports it: glfw's video mode of the primary monitor, Qt's primary screen; None where it
    names none (no monitor, an offscreen or notebook canvas)."""
    kind = canvas_module(backend)
    if kind == "rendercanvas.glfw":
        import glfw

        monitor = glfw.get_primary_monitor()
        mode = glfw.get_video_mode(monitor) if monitor else None
        return float(mode.refresh_rate) if mode and mode.refresh_rate > 0 else None
    if kind == "rendercanvas.qt":
        widgets = sys.modules[kind].QtWidgets  # the Qt library rendercanvas chose
        # the application rendercanvas' Qt loop would make; it takes this one, being there
        app = widgets.QApplication.instance() or widgets.QApplication([])
        screen = app.primaryScreen()
        return float(screen.refreshRate()) if screen and screen.refreshRate() > 0 else None
    return None


def check_max_fps(max_fps: float | None) -> float | None:
    """`max_fps` as pacing takes it: None, 0 (uncapped), or a finite number of frames a second of
    at least SLOWEST_FPS; else a WindowError saying so."""
    if max_fps is None:
        return None
    try:
        value = float(max_fps)
    except (TypeError, ValueError):
        raise WindowError(f"max_fps must be a number, got {max_fps!r}") from None
    if value != 0 and not (math.isfinite(value) and value >= SLOWEST_FPS):
        raise WindowError(
            f"max_fps must be 0 (uncapped) or at least {SLOWEST_FPS:g} frame a second "
            f"(the slowest rendercanvas paces at), got {max_fps:g}"
        )
    return value


def pacing(max_fps: float | None, refresh_hz: float | None = None, vsync_paces: bool = True) -> dict:
    """The canvas's pacing arguments (update_mode, max_fps, vsync) for `max_fps`: None, the
    display's refresh rate `refresh_hz` (FALLBACK_HZ where unknown) with vsync on, and, where
    vsync paces the frames (`vsync_paces`: glfw), the scheduler's cap HEADROOM above it; N, at
    most N fps with vsync on; 0, rendercanvas' "fastest" mode with vsync off (tearing). A paused
    window's draws on request come at most at the same max_fps (the display's rate for 0). The
    module docstring says what each backend does with these."""
    hz = refresh_hz or FALLBACK_HZ
    if max_fps == 0:
        return {"update_mode": "fastest", "max_fps": hz, "vsync": False}
    if max_fps is None:
        return {"update_mode": "continuous", "max_fps": hz * HEADROOM if vsync_paces else hz, "vsync": True}
    return {"update_mode": "continuous", "max_fps": max_fps, "vsync": True}


def open_canvas(backend, size, max_fps: float | None):
    """A canvas of `backend` (a module from choose_backend; None: rendercanvas.auto's choice),
    paced by `max_fps` (pacing: None for the display's refresh rate, N, or 0 for uncapped)."""
    max_fps = check_max_fps(max_fps)
    if backend is None:
        backend = importlib.import_module("rendercanvas.auto")
    paced = pacing(max_fps, refresh_rate(backend), vsync_paces=canvas_module(backend) in SCREEN_PRESENT)
    return backend.RenderCanvas(size=size, title="wgpu-lattice", **paced)


class _X11:
    """The few Xlib calls window_gone needs, on glfw's own connection to the X server."""

    HANDLER = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)

    def __init__(self):
        self.lib = ctypes.CDLL("libX11.so.6")
        self.lib.XSetErrorHandler.restype = ctypes.c_void_p
        self.lib.XSetErrorHandler.argtypes = [ctypes.c_void_p]
        self.lib.XGetWindowAttributes.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_void_p]
        self.lib.XSync.argtypes = [ctypes.c_void_p, ctypes.c_int]
        self.ignore = self.HANDLER(lambda _display, _event: 0)

    @contextlib.contextmanager
    def errors_ignored(self, display):
        """X errors (BadWindow) dropped rather than sent to Xlib's handler, which ends the process."""
        previous = self.lib.XSetErrorHandler(ctypes.cast(self.ignore, ctypes.c_void_p))
        try:
            yield
        finally:
            self.lib.XSync(display, 0)
            self.lib.XSetErrorHandler(previous)

    def exists(self, display, window: int) -> bool:
        attributes = ctypes.create_string_buffer(512)  # XWindowAttributes: 136 bytes on 64-bit
        with self.errors_ignored(display):
            return self.lib.XGetWindowAttributes(display, window, attributes) != 0


@functools.cache
def _x11() -> _X11:
    return _X11()


def _x11_window(canvas):
    """(display, window) of a glfw canvas on X11, or None (another backend, Wayland, closed)."""
    if type(canvas).__module__ != "rendercanvas.glfw":
        return None
    import glfw

    if getattr(canvas, "_window", None) is None or not hasattr(glfw, "get_x11_window"):
        return None
    if glfw.get_platform() != glfw.PLATFORM_X11:
        return None
    return glfw.get_x11_display(), glfw.get_x11_window(canvas._window)


def window_gone(canvas) -> bool:
    """Whether the canvas's window was destroyed by another X client (`xdotool windowclose`,
    xkill) while the canvas still holds it: glfw on X11; False elsewhere. Its next frame would
    reconfigure a surface whose window is gone, and wgpu-native aborts the process there."""
    native = _x11_window(canvas)
    return native is not None and not _x11().exists(*native)


def close_gone(canvas) -> None:
    """Close a canvas whose window another X client destroyed (window_gone): the canvas lets go
    of it, and the X server's BadWindow at its destruction is dropped."""
    native = _x11_window(canvas)
    if native is None:
        canvas.close()
        return
    with _x11().errors_ignored(native[0]):
        canvas.close()


def toggle_fullscreen(canvas) -> bool:
    """Fullscreen on or off where the backend can (glfw, Qt); False where it cannot."""
    if type(canvas).__module__ == "rendercanvas.glfw":
        import glfw

        window = canvas._window  # rendercanvas has no fullscreen call: ask glfw for its window
        if glfw.get_window_monitor(window):
            glfw.set_window_monitor(window, None, *canvas._lattice_windowed, 0)
        else:
            canvas._lattice_windowed = (*glfw.get_window_pos(window), *glfw.get_window_size(window))
            monitor = glfw.get_primary_monitor()
            mode = glfw.get_video_mode(monitor)
            glfw.set_window_monitor(window, monitor, 0, 0, mode.size.width, mode.size.height, mode.refresh_rate)
        return True
    if hasattr(canvas, "showFullScreen"):  # a Qt widget
        if canvas.isFullScreen():
            canvas.showNormal()
        else:
            canvas.showFullScreen()
        return True
    return False
