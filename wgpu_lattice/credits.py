"""The work this project draws on, each with its source: the one list `wgpu-lattice info --credits` prints.

The README's Credits section says the same in prose; a test keeps the two in step. A URL is given only
where the source itself is known at that address; otherwise the author, title and venue identify it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Credit:
    what: str  # what this project takes from the source
    author: str
    source: str  # title, venue, year
    used: str  # where it lives in this project
    url: str | None = None


STATEMENT = (
    "The WGSL and the Python of wgpu-lattice were written for this project from the description in "
    "Jaden Halevi's write-up of the original shader and the GLSL snippets the write-up quotes (Quilez's "
    "sdBoxFrame and the lattice's map()); they are not a translation of the shader's full source. "
    "wgpu-lattice is released under the BSD-2-Clause licence; the works below belong to their authors."
)

CREDITS: tuple[Credit, ...] = (
    Credit(
        what="the original shader: the lattice, its twist, the shading and post-processing, and the "
        "figures that the built-in scenes reproduce",
        author="Jaden Halevi",
        source='"WebGL Infinite Lattice", a Shadertoy shader and its write-up, 2026',
        used="the whole design; wgpu_lattice/scene/scenes/*.toml follow its figures 1 and 3-10",
    ),
    Credit(
        what="sdBoxFrame, the box frame distance function, and domain repetition",
        author="Inigo Quilez",
        source='"distance functions" article, iquilezles.org',
        used="wgsl/sdf.wgsl, wgsl/field_lattice.wgsl",
        url="https://iquilezles.org/articles/distfunctions/",
    ),
    Credit(
        what="tetrahedral finite-difference normals (four taps instead of six)",
        author="Inigo Quilez",
        source='"Normals for an SDF" (article "normalsSDF"), iquilezles.org, 2015',
        used="wgsl/march.wgsl",
    ),
    Credit(
        what="ambient occlusion from a few taps of the distance field along the normal, each "
        "height's shortfall weighed down with height (here normalised so that full occlusion is 1)",
        author="Inigo Quilez",
        source='"Rendering Worlds with Two Triangles with raytracing on the GPU in 4096 bytes", NVScene 2008',
        used="wgsl/occlusion.wgsl",
    ),
    Credit(
        what="sphere tracing: stepping by the distance bound",
        author="John C. Hart",
        source='"Sphere Tracing: A Geometric Method for the Antialiased Ray Tracing of Implicit Surfaces", '
        "The Visual Computer 12(10), 1996",
        used="wgsl/march.wgsl",
    ),
    Credit(
        what="GGX specular in the optimised form that needs only dot(L, H) for Fresnel and visibility",
        author="John Hable",
        source='"Optimizing GGX Shaders with dot(L,H)", Filmic Worlds',
        used="wgsl/shade.wgsl",
        url="http://filmicworlds.com/blog/optimizing-ggx-shaders-with-dotlh/",
    ),
    Credit(
        what="the GGX microfacet distribution",
        author="Bruce Walter, Stephen R. Marschner, Hongsong Li and Kenneth E. Torrance",
        source='"Microfacet Models for Refraction through Rough Surfaces", EGSR 2007',
        used="wgsl/shade.wgsl",
    ),
    Credit(
        what="the Fresnel approximation in the GGX term",
        author="Christophe Schlick",
        source='"An Inexpensive BRDF Model for Physically-based Rendering", Computer Graphics Forum 13(3), 1994',
        used="wgsl/shade.wgsl",
    ),
    Credit(
        what="the PCG hash of integer cell ids",
        author="Mark Jarzynski and Marc Olano",
        source='"Hash Functions for GPU Rendering", Journal of Computer Graphics Techniques (JCGT) 9(3), 2020',
        used="wgsl/common.wgsl",
        url="http://jcgt.org/published/0009/03/02/",
    ),
    Credit(
        what="the PCG family of generators that hash derives from",
        author="Melissa E. O'Neill",
        source='"PCG: A Family of Simple Fast Space-Efficient Statistically Good Algorithms for Random Number '
        'Generation", Harvey Mudd College, HMC-CS-2014-0905, 2014',
        used="wgsl/common.wgsl",
    ),
    Credit(
        what="bloom and vignette: the seed's bright pass (cut below a threshold, square, scale, add back; "
        "here on display-range values with a soft knee) and its edge mask that darkens and desaturates",
        author="Jaden Halevi",
        source='"WebGL Infinite Lattice" write-up, "Color + Post Processing"',
        used="wgsl/post.wgsl",
    ),
    Credit(
        what="the bloom pyramid: a 13-tap downsample with a Karis average on its first level, and a 3x3 "
        "tent upsample, each level added to the one above",
        author="Jorge Jimenez",
        source='"Next Generation Post Processing in Call of Duty: Advanced Warfare", SIGGRAPH 2014 course '
        "Advances in Real-Time Rendering in Games",
        used="wgsl/post.wgsl",
    ),
    Credit(
        what="the Karis average, which keeps one hot pixel from becoming a bead of bloom",
        author="Brian Karis",
        source='"Real Shading in Unreal Engine 4" and his notes on high-quality temporal supersampling, '
        "SIGGRAPH 2013-2014",
        used="wgsl/post.wgsl",
    ),
    Credit(
        what="the tone curve: extended Reinhard with a white point",
        author="Erik Reinhard, Michael Stark, Peter Shirley and James Ferwerda",
        source='"Photographic Tone Reproduction for Digital Images", SIGGRAPH 2002 (equation 4)',
        used="wgsl/common.wgsl",
    ),
    Credit(
        what="geometric specular anti-aliasing: widening GGX's alpha^2 by the normal's variance over "
        "the pixel (here estimated from the distance field's Laplacian at the hit)",
        author="Yusuke Tokuyoshi and Anton S. Kaplanyan",
        source='"Improved Geometric Specular Antialiasing", I3D 2019',
        used="wgsl/shade.wgsl",
    ),
    Credit(
        what="GGX filtered over the pixel's footprint: the normal distribution convolved with the "
        "footprint's normals (here a mixture of the lobes of five normals, from the analytic gradient)",
        author="Anton S. Kaplanyan, Stephen Hill, Anjul Patney and Aaron Lefohn",
        source='"Filtering Distributions of Normals for Shading Antialiasing", High-Performance Graphics 2016',
        used="wgsl/shade.wgsl",
    ),
    Credit(
        what="FLIP, the perceptual image difference the accuracy tool reports (through the flip-evaluator package)",
        author="Pontus Andersson, Jim Nilsson, Tomas Akenine-Möller, Magnus Oskarsson, Kalle Åström and "
        "Mark D. Fairchild",
        source='"FLIP: A Difference Evaluator for Alternating Images", Proceedings of the ACM on Computer '
        "Graphics and Interactive Techniques 3(2), 2020",
        used="wgpu_lattice/image_error.py",
    ),
    Credit(
        what="the sRGB transfer curve of the 8-bit output",
        author="IEC",
        source="IEC 61966-2-1:1999, the sRGB colour space",
        used="wgsl/common.wgsl, wgsl/blit.wgsl",
    ),
)

# Techniques the renderer does not use (yet): a credit belongs above when one is adopted.
NOT_USED = (
    "Anti-aliasing is supersampling on a rotated grid, everywhere or only where an edge crosses the "
    "pixel (the quality knobs antialias and samples): textbook techniques, credited to no one source."
)


def text() -> str:
    """The credits as plain text, one block per work, wrapped for a terminal."""
    import textwrap

    def wrap(line: str, first: str = "", rest: str = "") -> str:
        return textwrap.fill(line, width=100, initial_indent=first, subsequent_indent=rest, break_on_hyphens=False)

    blocks = ["wgpu-lattice credits", wrap(STATEMENT)]
    for c in CREDITS:
        lines = [wrap(f"- {c.author}, {c.source}", "", "  "), wrap(f"what: {c.what}", "  ", "        ")]
        lines.append(wrap(f"where: {c.used}", "  ", "         "))
        if c.url:
            lines.append(f"  {c.url}")
        blocks.append("\n".join(lines))
    blocks.append(wrap(NOT_USED))
    return "\n\n".join(blocks)
