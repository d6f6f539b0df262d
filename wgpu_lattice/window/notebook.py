"""The window in a Jupyter notebook: rendercanvas' notebook canvas (jupyter_rfb), driven by the
same LatticeWindow and so the same Renderer, keys included.

    import wgpu_lattice
    canvas = wgpu_lattice.show("lattice", size=(640, 360))
    canvas                    # the cell's output: the live canvas, or a PNG of its frame
    canvas.snapshot()         # a still of it now, shown as a PNG; .data is the (H, W, 4) array

jupyter_rfb's canvas learns its size from the browser and draws only while the browser shows it,
so a notebook executed with no browser (nbclient, nbconvert, papermill) would get nothing but
jupyter_rfb's 1x1 grey placeholder. This canvas takes the size asked for at creation, draws its
first frame at once, draws afresh for snapshot() while no browser shows it, and puts the PNG of
its latest frame in its output beside the widget, so a notebook saved or executed headless shows
the lattice. While a browser shows it, the browser's size and frame requests drive it as before.
"""

from __future__ import annotations

import functools
import io

import numpy as np

from ..errors import MissingExtra


def png_bytes(image: np.ndarray) -> bytes:
    """An (H, W, 4) uint8 image as the bytes of a PNG."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format="PNG")
    return buffer.getvalue()


class Snapshot:
    """A still of the notebook canvas, shown as a PNG; `data` is its (H, W, 4) uint8 array."""

    def __init__(self, data: np.ndarray):
        self.data = data

    def _repr_png_(self) -> bytes:
        return png_bytes(self.data)

    def __repr__(self) -> str:
        height, width = self.data.shape[:2]
        return f"<wgpu-lattice snapshot {width}x{height}>"


@functools.cache
def canvas_class():
    """The notebook canvas class (made on first use: it needs jupyter_rfb)."""
    from rendercanvas.jupyter import JupyterRenderCanvas

    class NotebookCanvas(JupyterRenderCanvas):
        """rendercanvas' notebook canvas that also draws with no browser showing it (the module
        docstring)."""

        def __init__(self, *args, size=(640, 360), **kwargs):
            super().__init__(*args, size=size, **kwargs)
            self.frame = None  # the latest frame drawn, (H, W, 4) uint8
            # the size a browser would report on showing the canvas, until one does
            self.handle_event({"event_type": "resize", "width": size[0], "height": size[1], "pixel_ratio": 1.0})

        def shown(self) -> bool:
            """Whether a browser shows the canvas now (and so asks for its frames)."""
            return bool(getattr(self, "_has_visible_views", True))

        def _rc_present_bitmap(self, *, data, format, **kwargs):
            self.frame = np.asarray(data)
            if self.shown():  # nobody to send it to otherwise, nor to confirm it
                super()._rc_present_bitmap(data=data, format=format, **kwargs)

        def draw_now(self) -> np.ndarray:
            """Draw a frame at once, without waiting for a browser to ask, after the events
            submitted so far (keys, a resize); returns it."""
            self._process_events()
            self.force_draw()
            return self.frame

        def snapshot(self, pixel_ratio=None) -> Snapshot:  # noqa: ARG002  (jupyter_rfb's, ignored there too)
            """A still of the canvas as it is now: drawn afresh where no browser shows it."""
            if self.frame is None or not self.shown():
                self.draw_now()
            return Snapshot(self.frame)

        def _repr_mimebundle_(self, **kwargs):
            bundle = super()._repr_mimebundle_(**kwargs)
            data = bundle[0] if isinstance(bundle, tuple) else bundle
            if isinstance(data, dict) and self.frame is not None:
                data["image/png"] = png_bytes(self.frame)  # what a notebook shows with no widget
            return bundle

    NotebookCanvas.__qualname__ = "NotebookCanvas"
    return NotebookCanvas


def show(scene="lattice", size=(640, 360), *, quality: str | None = None, max_fps: float = 30.0, overlay: bool = False):
    """A notebook canvas showing `scene` (a built-in name, a .toml path or a Scene) at `size`
    (width, height), flying in real time; it is the cell's output when it is the cell's last
    value. Its first frame is drawn before it returns, and canvas.snapshot() is a still of it
    as a PNG, in a browser or in a notebook executed with none (nbclient). The window's ImGui
    overlay is off by default here (`overlay=True` draws it, and O toggles it): a notebook's
    picture is usually kept, and the overlay would be in it. Its quality does not adapt to the
    frame rate (the scene's own, or `quality`), so a notebook's pictures are the same anywhere."""
    try:
        import rendercanvas.jupyter  # noqa: F401  (jupyter_rfb's canvas)
    except ImportError as err:
        raise MissingExtra(
            f"wgpu_lattice.show() needs jupyter_rfb ({err.name or err}): pip install 'wgpu-lattice[notebook]'"
        ) from None
    from ..render.renderer import check_size
    from .backend import WindowError, check_max_fps, pacing
    from .window import LatticeWindow

    size = check_size(size)
    try:
        max_fps = check_max_fps(max_fps)
    except WindowError as err:  # an argument, not the display
        raise ValueError(str(err)) from None
    canvas = canvas_class()(size=size, title="wgpu-lattice", **pacing(max_fps))
    canvas.lattice_window = LatticeWindow(
        scene, size, canvas=canvas, quality=quality, max_fps=max_fps, overlay=overlay, adapt=False
    )
    canvas.draw_now()
    return canvas
