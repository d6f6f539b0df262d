"""Render every built-in scene and every example into one labelled contact sheet, docs/gallery.png.

    python docs/make_gallery.py                 # 320x180 tiles at T = 2 s -> docs/gallery.png
    python docs/make_gallery.py --size 64x36 -o /tmp/sheet.png

Each tile is one frame from wgpu_lattice.Renderer, the same pipeline the exporter and the window
use, labelled "fig N: scene" with the seed's figure number, which each scene's description names.
Tiles run in figure order, three to a row, then the scenes of examples/ with fields of their own,
labelled "example: name" (EXAMPLES gives their order). Rerun it whenever the pictures change
(shaders, scenes, camera) and look at the result before committing it; README.md shows it in its
Scenes section. The sheet is saved as an optimised PNG; where that is larger than --max-kb it is
reduced to 256 colours, which the dark, mostly smooth images survive fairly well (a few per cent
of the pixels of twelve tiles then differ by more than the gallery test allows).
"""

from __future__ import annotations

import argparse
import io
import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

import wgpu_lattice
from wgpu_lattice.render import gpu
from wgpu_lattice.scene.model import in_figure_order, load

HERE = Path(__file__).resolve().parent
EXAMPLES = ("gyroid", "blobs", "fractal")  # examples/NAME.toml, in the sheet's order
COLUMNS = 3
GAP = 4  # pixels between tiles and around the sheet
LABEL_HEIGHT = 20
FONT_SIZE = 13
BACKGROUND = (12, 14, 20)
INK = (230, 232, 240)


def scenes_in_figure_order() -> list[tuple[int, str]]:
    return in_figure_order()


def tile_scenes() -> list[tuple[str, str | wgpu_lattice.Scene]]:
    """Each tile's label and scene: the built-in scenes by name, then the examples' scenes."""
    built_in = [(f"fig {fig}: {name}", name) for fig, name in scenes_in_figure_order()]
    examples = [(f"example: {name}", load(str(HERE.parent / "examples" / f"{name}.toml"))) for name in EXAMPLES]
    return built_in + examples


def render_tiles(size: tuple[int, int], time_s: float, progress=print) -> list[tuple[str, np.ndarray]]:
    tiles = []
    for label, scene in tile_scenes():
        start = time.perf_counter()
        renderer = wgpu_lattice.Renderer(scene, size=size)
        renderer.render(time=time_s)
        image = renderer.read()
        if progress:
            progress(f"{label:<26} {time.perf_counter() - start:5.1f} s")
        tiles.append((label, image))
    return tiles


def contact_sheet(tiles: list[tuple[str, np.ndarray]], columns: int = COLUMNS) -> Image.Image:
    h, w = tiles[0][1].shape[:2]
    rows = -(-len(tiles) // columns)
    cell_w, cell_h = w + GAP, h + LABEL_HEIGHT + GAP
    sheet = Image.new("RGB", (GAP + columns * cell_w, GAP + rows * cell_h), BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    try:
        font = ImageFont.load_default(size=FONT_SIZE)
    except (TypeError, ValueError, OSError):  # Pillow without FreeType: its fixed bitmap font
        font = ImageFont.load_default()
    for i, (label, image) in enumerate(tiles):
        x = GAP + (i % columns) * cell_w
        y = GAP + (i // columns) * cell_h
        sheet.paste(Image.fromarray(image[..., :3]), (x, y))
        draw.text((x + 2, y + h + 2), label, fill=INK, font=font)
    return sheet


def png_bytes(sheet: Image.Image, max_kb: float) -> bytes:
    """The optimised PNG, reduced to a 256-colour palette only if it would be larger than max_kb."""
    out = io.BytesIO()
    sheet.save(out, format="PNG", optimize=True)
    if out.tell() > max_kb * 1024:
        out = io.BytesIO()
        sheet.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
            out, format="PNG", optimize=True
        )
    return out.getvalue()


def make_gallery(
    output: Path, size: tuple[int, int] = (320, 180), time_s: float = 2.0, max_kb: float = 500, progress=print
) -> Path:
    sheet = contact_sheet(render_tiles(size, time_s, progress))
    data = png_bytes(sheet, max_kb)
    output = Path(output)
    output.write_bytes(data)
    if progress:
        info = gpu.describe()
        progress(f"wrote {output}: {sheet.width}x{sheet.height}, {len(data) / 1024:.0f} KB, on {info['name']}")
    return output


def main(argv=None) -> int:
    from wgpu_lattice.scene.limits import parse_size

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=parse_size, default=(320, 180), help="WxH of each tile (default 320x180)")
    p.add_argument("--time", type=float, default=2.0, help="scene time of every tile, seconds (default 2)")
    p.add_argument("--max-kb", type=float, default=500, help="reduce to 256 colours above this size (default 500)")
    p.add_argument("-o", "--output", type=Path, default=HERE / "gallery.png")
    args = p.parse_args(argv)
    make_gallery(args.output, args.size, args.time, args.max_kb)
    return 0


if __name__ == "__main__":
    sys.exit(main())
