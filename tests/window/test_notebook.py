"""wgpu_lattice.show(): rendercanvas' notebook canvas, drawn by the same Renderer: driven as
jupyter_rfb's front end would drive it, drawn with no front end at all, and in a notebook that
nbclient executes headless (a real kernel, no browser)."""

import asyncio
import base64
import io
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import wgpu_lattice
from wgpu_lattice.errors import MissingExtra

SIZE = (64, 36)


def differs(a: np.ndarray, b: np.ndarray) -> float:
    """The share of pixels that differ by more than 2 in some channel."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > 2).mean())


def rendered(time: float, size=SIZE) -> np.ndarray:
    renderer = wgpu_lattice.Renderer("lattice", size)
    renderer.render(time)
    return renderer.read()


def png_image(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as image:
        assert image.format == "PNG"
        return np.asarray(image.convert("RGBA"))


def test_show_returns_the_notebook_canvas_drawn_by_the_renderer():
    jupyter = pytest.importorskip("rendercanvas.jupyter", reason="jupyter_rfb is not installed")
    canvas = wgpu_lattice.show("lattice", size=SIZE)
    assert isinstance(canvas, jupyter.JupyterRenderCanvas)
    sent = []
    canvas.send_frame = sent.append  # what would go to the browser
    # what the browser would send: that it shows the canvas, its size, then Space (pause)
    canvas._has_visible_views = True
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


def test_show_draws_with_no_front_end():
    """No browser: the first frame is drawn at the size asked for before show() returns, the
    cell's output carries it as a PNG, and a snapshot after a resize and a pause is that frame."""
    pytest.importorskip("rendercanvas.jupyter", reason="jupyter_rfb is not installed")
    canvas = wgpu_lattice.show("lattice", size=SIZE)
    bundle = canvas._repr_mimebundle_()
    data = bundle[0] if isinstance(bundle, tuple) else bundle
    assert "application/vnd.jupyter.widget-view+json" in data  # the live widget, for a browser
    first = png_image(data["image/png"])
    assert first.shape == (36, 64, 4) and first.reshape(-1, 4).std(axis=0).max() > 5  # not one flat colour
    canvas.handle_event({"event_type": "resize", "width": 96, "height": 54, "pixel_ratio": 1.0})
    canvas.submit_event({"event_type": "key_down", "key": " ", "modifiers": ()})
    snapshot = canvas.snapshot()
    assert canvas.lattice_window.playback.paused
    image = png_image(snapshot._repr_png_())
    assert image.shape == (54, 96, 4)
    assert np.array_equal(image, snapshot.data)
    renderer = wgpu_lattice.Renderer("lattice", (96, 54))
    renderer.render(canvas.lattice_window.playback.time, accumulate=0)  # paused: the accumulation's first
    assert differs(image, renderer.read()) < 0.002
    canvas.close()


@pytest.mark.parametrize("given", ["file", "text"])
def test_show_draws_a_scene_s_own_field(tmp_path, monkeypatch, given):
    """examples/gyroid.toml, by its path or as a Scene of its WGSL text: the cell's output is its
    first frame, and a paused snapshot is what a Renderer of the scene draws at that time."""
    pytest.importorskip("rendercanvas.jupyter", reason="jupyter_rfb is not installed")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    toml = Path(__file__).resolve().parents[2] / "examples" / "gyroid.toml"
    scene = wgpu_lattice.load_scene(str(toml))
    if given == "text":
        text = Path(scene.geometry["wgsl"]).read_text()
        scene = wgpu_lattice.Scene.from_wgsl(text, scene.geometry["lipschitz"], effects=dict(scene.effects))
    canvas = wgpu_lattice.show(str(toml) if given == "file" else scene, size=SIZE)
    bundle = canvas._repr_mimebundle_()
    first = png_image((bundle[0] if isinstance(bundle, tuple) else bundle)["image/png"])
    assert first.shape == (36, 64, 4) and first.reshape(-1, 4).std(axis=0).max() > 5  # not one flat colour
    canvas.submit_event({"event_type": "key_down", "key": " ", "modifiers": ()})
    snapshot = canvas.snapshot()
    renderer = wgpu_lattice.Renderer(scene, SIZE)
    renderer.render(canvas.lattice_window.playback.time, accumulate=0)  # paused: the accumulation's first
    assert differs(snapshot.data, renderer.read()) < 0.002
    canvas.close()


def test_a_renderer_shows_itself_as_the_png_of_its_latest_frame():
    """A Renderer at the end of a cell: IPython shows the PNG of its latest frame, a frame at time
    0 rendered first where none was; the PNG holds exactly what read() gives."""
    renderer = wgpu_lattice.Renderer("lattice", SIZE)
    first = png_image(renderer._repr_png_())
    assert renderer.frame_count == 1
    assert first.shape == (36, 64, 4) and np.array_equal(first, renderer.read())
    assert np.array_equal(first, rendered(0.0))  # time 0
    renderer.render(2.0)
    later = png_image(renderer._repr_png_())
    assert renderer.frame_count == 2 and np.array_equal(later, renderer.read())
    assert differs(later, first) > 0.1  # the frame at 2 s, not the first again
    formatters = pytest.importorskip("IPython.core.formatters")
    data, _ = formatters.DisplayFormatter().format(renderer)
    assert np.array_equal(png_image(data["image/png"]), later)
    renderer.render(3.0, image=False)  # no image to show: IPython falls back to the repr
    assert renderer._repr_png_() is None


NOTEBOOK_CELLS = [
    "import sys\nsys.path.insert(0, {root!r})\nimport wgpu_lattice",
    "canvas = wgpu_lattice.show('lattice', size=(64, 36))\ncanvas",
    "canvas.submit_event({{'event_type': 'key_down', 'key': ' ', 'modifiers': ()}})  # Space: pause\n"
    "snapshot = canvas.snapshot()\nprint(canvas.lattice_window.playback.time)\nsnapshot",
]


@pytest.mark.slow
def test_a_notebook_executed_headless_shows_the_lattice(tmp_path):
    """nbclient runs a notebook in a real kernel with no browser: show()'s output and its
    snapshot are PNGs of the lattice at 64x36, the snapshot (paused) the Renderer's first
    accumulating frame at its time."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    root = str(Path(wgpu_lattice.__file__).resolve().parents[1])
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [nbformat.v4.new_code_cell(cell.format(root=root)) for cell in NOTEBOOK_CELLS]
    resources = {"metadata": {"path": str(tmp_path)}}  # the kernel's working folder
    nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3", resources=resources).execute()
    nbformat.write(notebook, tmp_path / "show.ipynb")  # a file that opens, as a user would save it
    json.loads((tmp_path / "show.ipynb").read_text())

    def images(cell) -> list[np.ndarray]:
        pngs = [o["data"]["image/png"] for o in cell.outputs if "image/png" in o.get("data", {})]
        return [png_image(base64.b64decode(png)) for png in pngs]

    shown, snapped = images(notebook.cells[1]), images(notebook.cells[2])
    assert len(shown) == 1 and len(snapped) == 1, [cell.outputs for cell in notebook.cells]
    for image in (shown[0], snapped[0]):
        assert image.shape == (36, 64, 4) and image.reshape(-1, 4).std(axis=0).max() > 5
    printed = "".join(o.get("text", "") for o in notebook.cells[2].outputs if o["output_type"] == "stream")
    time = float(printed.split()[0])
    renderer = wgpu_lattice.Renderer("lattice", SIZE)
    renderer.render(time, accumulate=0)  # paused: the accumulation's first frame
    assert differs(snapped[0], renderer.read()) < 0.002


def test_show_without_jupyter_rfb_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "jupyter_rfb", None)
    monkeypatch.delitem(sys.modules, "rendercanvas.jupyter", raising=False)
    with pytest.raises(MissingExtra, match=r"needs jupyter_rfb .*pip install 'wgpu-lattice\[notebook\]'"):
        wgpu_lattice.show("lattice")
