"""docs/make_gallery.py: its sheet opens with the right size and labels, the examples' tiles after
the built-in scenes', and the committed one is current."""

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.screenshot import is_lavapipe

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "docs" / "gallery.png"


@pytest.fixture(scope="module")
def gallery():
    spec = importlib.util.spec_from_file_location("make_gallery", ROOT / "docs" / "make_gallery.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def sheet_size(g, w, h):
    rows = 4  # nine built-in scenes and three examples, three to a row
    return g.GAP + 3 * (w + g.GAP), g.GAP + rows * (h + g.LABEL_HEIGHT + g.GAP)


def test_labels_follow_the_readme_scene_table(gallery):
    readme = (ROOT / "README.md").read_text()
    table = {name: int(fig) for name, fig in re.findall(r"^\| `([\w-]+)` \| (\d+):", readme, re.M)}
    order = gallery.scenes_in_figure_order()
    assert len(order) == 9
    assert {name: fig for fig, name in order} == table
    assert [fig for fig, _ in order] == sorted(table.values())


def test_the_examples_follow_the_built_in_scenes(gallery):
    labels = [label for label, _ in gallery.tile_scenes()]
    assert labels[9:] == ["example: gyroid", "example: blobs", "example: fractal"]
    assert {f"{name}.toml" for name in gallery.EXAMPLES} == {p.name for p in (ROOT / "examples").glob("*.toml")}


def test_small_sheet_opens_with_the_right_size(gallery, tmp_path):
    out = gallery.make_gallery(tmp_path / "sheet.png", size=(48, 27), progress=None)
    with Image.open(out) as im:
        assert im.format == "PNG"
        assert im.size == sheet_size(gallery, 48, 27)
        pixels = np.asarray(im.convert("RGB"))
    # the first tile is the lattice, not the background
    g = gallery.GAP
    assert np.abs(pixels[g : g + 27, g : g + 48].astype(int) - gallery.BACKGROUND).max() > 40


def test_committed_gallery_is_small_and_current(gallery):
    assert COMMITTED.stat().st_size < 500 * 1024
    with Image.open(COMMITTED) as im:
        assert im.size == sheet_size(gallery, 320, 180)
        committed = np.asarray(im.convert("RGB")).astype(np.int16)
    if not is_lavapipe():
        pytest.skip("the committed gallery was rendered on lavapipe; other adapters differ in the last bits")
    fresh = np.asarray(gallery.contact_sheet(gallery.render_tiles((320, 180), 2.0, progress=None)))
    bad = np.any(np.abs(fresh.astype(np.int16) - committed) > 8, axis=-1)
    assert bad.mean() < 0.005, (
        f"{bad.mean():.2%} of docs/gallery.png differs from the current pictures: "
        "run python docs/make_gallery.py and look at it before committing"
    )
