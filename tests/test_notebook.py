"""wgpu_lattice.show(): rendercanvas' notebook canvas, drawn by the same Renderer (no notebook
server here: the canvas is asked for frames as jupyter_rfb's front end would ask)."""

import asyncio
import re
import sys

import numpy as np
import pytest

import wgpu_lattice
from wgpu_lattice.errors import MissingExtra


def test_show_returns_the_notebook_canvas_drawn_by_the_renderer():
    jupyter = pytest.importorskip("rendercanvas.jupyter", reason="jupyter_rfb is not installed")
    canvas = wgpu_lattice.show("lattice", size=(64, 36))
    assert isinstance(canvas, jupyter.JupyterRenderCanvas)
    sent = []
    canvas.send_frame = sent.append  # what would go to the browser
    # what the browser would send: the canvas's size, then Space (pause)
    canvas.handle_event({"event_type": "resize", "width": 64, "height": 36, "pixel_ratio": 1.0})
    canvas.submit_event({"event_type": "key_down", "key": " ", "modifiers": ()})

    async def frame_sent():  # a notebook runs an asyncio loop, on which the frame is downloaded
        canvas.get_frame()
        for _ in range(500):
            if sent:
                return
            await asyncio.sleep(0.01)

    asyncio.run(frame_sent())
    paused = re.search(r"^wgpu-lattice: lattice \| medium \| 64x36 \| paused at T = ([\d.]+) s", canvas.title)
    assert paused, canvas.title
    frame = np.asarray(sent[-1])
    assert frame.shape == (36, 64, 4)
    renderer = wgpu_lattice.Renderer("lattice", (64, 36))
    renderer.render(canvas.lattice_window.playback.time, accumulate=0)  # paused: the accumulation's first
    assert (np.abs(frame.astype(int) - renderer.read()).max(axis=-1) > 2).mean() < 0.002
    canvas.close()


def test_show_without_jupyter_rfb_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "jupyter_rfb", None)
    monkeypatch.delitem(sys.modules, "rendercanvas.jupyter", raising=False)
    with pytest.raises(MissingExtra, match=r"needs jupyter_rfb .*pip install 'wgpu-lattice\[notebook\]'"):
        wgpu_lattice.show("lattice")
