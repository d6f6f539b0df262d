"""The frame plan: which passes a scene's frames run and which images they write, decided once.

    march    (march_pass.wgsl)   traces and shades; writes the HDR image, or the 8-bit output
                                 itself when nothing runs after it
    refine   (refine_pass.wgsl)  with adaptive anti-aliasing: more samples for the pixels the march
                                 pass found an edge in, dispatched indirectly; with fill, a ray
                                 for each pixel the fill pass could not fill in
    upscale  (upscale.wgsl)      at a render scale with no post pass: the small image resampled
                                 to the full-size 8-bit output
    accumulate (accumulate.wgsl) accumulating frames only (a paused window's): the full-size HDR
                                 image added to a running mean, which the post pass reads (or
                                 which it writes as the 8-bit output where no post pass runs)
    post     (post.wgsl)         bloom and vignette: the bloom pyramid and the composite into the
                                 8-bit output (post_pass.py); at a render scale it samples the
                                 march pass's small image itself

The Renderer builds what the plan names and nothing else; the size-dependent part (the traced
size) is the plan's too, so every consumer reads one answer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..scene.fields import of_scene as scene_field
from ..scene.model import Scene

HDR_FORMAT = "rgba16float"
OUTPUT_FORMAT = "rgba8unorm"  # the displayable image a frame ends in by default (sRGB-encoded values)
# What a frame may end in (Renderer(pixels=...)): the output texture's format, and whether the pass
# that writes it applies the display curve (tone map, sRGB; the ENCODE_SRGB overrides):
#   display        8-bit sRGB, the window's and the 8-bit files' image
#   display-float  the same display image in float32 (a 16-bit PNG's, with no 8-bit rounding)
#   linear         the pre-display HDR image, linear light, above 1 where bright (an EXR's)
PIXELS = {
    "display": (OUTPUT_FORMAT, True),
    "display-float": ("rgba32float", True),
    "linear": (HDR_FORMAT, False),
}


def check_pixels(pixels: str) -> str:
    if pixels not in PIXELS:
        raise ValueError(f"pixels must be one of {', '.join(PIXELS)}, got {pixels!r}")
    return pixels


@dataclass(frozen=True)
class FramePlan:
    """The passes of one scene's frames and the images between them."""

    passes: tuple[str, ...]
    scaled: bool  # the march pass traces fewer pixels than the output has
    adaptive: bool  # the refine pass supersamples the edges the march pass lists
    post: bool  # bloom or vignette: the post pass makes the output
    accumulate: bool = False  # frames added to a running mean (accumulating(): full size, HDR)
    fill: bool = False  # the march pass traces one pixel of each 2x2, its fill pass the rest
    edges: int = 1  # with fill: a pixel at an edge is traced as an edges x edges grid (edge_samples)
    contrast: float = 0.0  # with fill: the tone spread that finds an edge (fill_contrast, or the grid's)
    pixels: str = "display"  # what the output holds (PIXELS)
    stats: bool = True  # the march and refine passes count their statistics (COUNT_STATS)

    @property
    def output_format(self) -> str:
        """The output texture's format."""
        return PIXELS[self.pixels][0]

    @property
    def linear(self) -> bool:
        """The output is the linear HDR image: the pass that writes it applies no display curve."""
        return not PIXELS[self.pixels][1]

    @property
    def refines(self) -> bool:
        """The refine pass runs: supersampling adaptive AA's edges, or tracing what fill left."""
        return "refine" in self.passes

    @classmethod
    def of(
        cls, scene: Scene, size: tuple[int, int] | None = None, pixels: str = "display", stats: bool = True
    ) -> FramePlan:
        """The plan of a scene's frames: at any size (the passes any size may run), or at a
        `size`, where the least rows the first tracing may trace (min_height) may leave every pixel
        traced: no render scale (no upscale pass: the image is the output's own size), and no
        fill where its first pass would trace fewer rows; but on an image of fewer rows than
        edge_below at its own size (no render scale) fill runs at any height, its edges traced as
        grids, found at edge_contrast (at a contrast of 0 below edge_all_below rows). `pixels`:
        what the output holds (PIXELS); `stats`: whether the statistics are counted (compiled out
        of frames that show none)."""
        q = scene.quality
        scaled = q["render_scale"] < 1.0
        # the debug views show every pixel's own value (and the field must allow it: scene/fields.py)
        fill = q["fill"] and q["antialias"] == "off" and scene.view["mode"] == "shaded" and scene_field(scene).fill
        gridded = fill and q["edge_samples"] > 1  # the edge grid, at any size: where it may run
        if size is not None:
            traced = march_size(tuple(size), q["render_scale"], q["min_height"])
            scaled = traced != tuple(size)
            # at a size: an image of fewer rows than edge_below, traced at its own size (a render
            # scale, as the window governor's cheaper rungs set, asks for speed instead)
            gridded = gridded and not scaled and (q["edge_below"] == 0 or size[1] < q["edge_below"])
            # fill's first pass keeps min_height rows, but for the grid's: it fills at any size
            fill = fill and (gridded or -(-traced[1] // 2) >= q["min_height"])
        edges = math.isqrt(q["edge_samples"]) if fill and gridded else 1
        every = edges > 1 and size is not None and size[1] < q["edge_all_below"]
        contrast = 0.0 if every else q["edge_contrast"] if edges > 1 else q["fill_contrast"]
        adaptive = q["antialias"] == "adaptive" and q["samples"] > 1
        post = bool(scene.post_effects)
        passes = (
            ("march",)
            + (("refine",) if adaptive or fill else ())
            + (("upscale",) if scaled and not post else ())
            + (("post",) if post else ())
        )
        return cls(
            passes,
            scaled,
            adaptive,
            post,
            fill=fill,
            edges=edges,
            contrast=contrast,
            pixels=check_pixels(pixels),
            stats=bool(stats),
        )

    def accumulating(self) -> FramePlan:
        """The plan of accumulating frames: every pixel traced (no render scale: each frame's
        samples land at their own sub-pixel place), into a full-size HDR image that the accumulate
        pass adds to the running mean before the post pass, where one runs, makes the output. No
        pixel is filled in: each frame's samples are traced. Nothing is counted: an accumulating
        frame's statistics are not read."""
        refine, post = ("refine",) if self.adaptive else (), ("post",) if self.post else ()
        passes = ("march", *refine, "accumulate", *post)
        return replace(
            self, passes=passes, scaled=False, accumulate=True, fill=False, edges=1, contrast=0.0, stats=False
        )  # the fill's constants one value at every size: one pipeline

    @property
    def march_writes_output(self) -> bool:
        """The march pass writes the final image: nothing runs after it."""
        return not self.post and not self.scaled and not self.accumulate

    @property
    def march_format(self) -> str:
        return self.output_format if self.march_writes_output else HDR_FORMAT

    @property
    def full_size_hdr(self) -> bool:
        """A full-size HDR image between the march and the post pass (a scaled one is the small image)."""
        return self.post and not self.scaled


FILL_KNOBS = ("fill_contrast", "fill_seams", "fill_grazes", "edge_samples", "edge_contrast", "edge_all_below")


def idle_knobs(scene: Scene, size: tuple[int, int]) -> list[str]:
    """A line for each fill or edge knob the scene sets itself (quality_overrides) that does
    nothing in its frames at `size`: fill is off there, the edge grid does not run, or it runs and
    finds its edges at edge_contrast, not fill_contrast (or at 0, below edge_all_below rows).
    Empty where every such knob does something."""
    own, q = scene.quality_overrides, scene.quality
    plan, at = FramePlan.of(scene, size), f"{size[0]}x{size[1]}"
    lines = []
    for knob in (k for k in FILL_KNOBS if k in own):
        value = f"quality.{knob} = {_text(own[knob])}"
        if not plan.fill:
            lines.append(f"{value} does nothing at {at}: fill is off there (quality.fill false, a first pass "
                         f"of fewer than quality.min_height = {q['min_height']} rows, anti-aliasing on, a debug "
                         "view, or a field that does not allow it)")  # fmt: skip
        elif knob == "edge_samples" and own[knob] > 1 and plan.edges == 1 and plan.scaled:
            lines.append(f"{value} does nothing at {at}: the grid runs only at render scale 1")
        elif knob == "edge_samples" and own[knob] > 1 and plan.edges == 1:
            lines.append(f"{value} does nothing at {at}: the grid runs below quality.edge_below = "
                         f"{q['edge_below']} rows (0: at every size)")  # fmt: skip
        elif knob in ("edge_contrast", "edge_all_below") and plan.edges == 1:
            why = ("quality.edge_samples is 1" if q["edge_samples"] == 1 else "a render scale below 1"
                   if plan.scaled else f"quality.edge_below = {q['edge_below']}")  # fmt: skip
            lines.append(f"{value} does nothing at {at}: no edge grid runs there ({why})")
        elif knob == "edge_contrast" and size[1] < q["edge_all_below"]:
            lines.append(f"{value} does nothing at {at}: below quality.edge_all_below = {q['edge_all_below']} rows "
                         "the grid takes every pixel whose neighbours differ at all")  # fmt: skip
        elif knob == "edge_all_below" and size[1] >= q["edge_all_below"]:
            lines.append(f"{value} does nothing at {at}: from that many rows up the grid finds its edges at "
                         f"quality.edge_contrast = {_text(q['edge_contrast'])}")  # fmt: skip
        elif knob == "fill_contrast" and plan.edges > 1:
            lines.append(f"{value} does nothing at {at}: with the edge grid the fill takes quality.edge_contrast")
    return lines


def _text(value) -> str:
    return str(value).lower() if isinstance(value, bool) else f"{value:g}" if isinstance(value, float) else str(value)


def march_size(size: tuple[int, int], scale: float, min_height: int = 1) -> tuple[int, int]:
    """The size the march pass traces for an output of `size` at a render scale, and at least
    `min_height` rows (every row of an image shorter than that): the width keeps the aspect."""
    width, height = size
    if scale >= 1.0:
        return width, height
    scaled = max(1, round(width * scale)), max(1, round(height * scale))
    rows = min(height, min_height)
    if scaled[1] >= rows:
        return scaled
    return (width, height) if rows == height else (max(1, round(width * rows / height)), rows)
