"""wgpu-lattice: flies through an infinite lattice of wireframe cube frames, drawn by sphere tracing
signed distance functions on WGSL compute shaders (wgpu), in a window, to PNG/MP4/GIF files, or
into numpy arrays as here:

>>> import wgpu_lattice
>>> scene = wgpu_lattice.load_scene("lattice").with_quality("low")
>>> renderer = wgpu_lattice.Renderer(scene, size=(320, 180))
>>> frame = renderer.render(time=2.0)
>>> renderer.read(frame).shape               # (height, width, RGBA) uint8, sRGB
(180, 320, 4)

Renderer      renders a scene at a size: render(time), read(), stats(), frames(times)
Scene         a scene as checked data: load_scene(name or .toml path), Scene.from_dict(...),
              Scene.from_wgsl(text) (a distance field of your own), .with_quality(preset),
              .with_knobs(...); SceneError names a wrong key or value
MarchStats    what a frame's march counted (steps per ray, map() evaluations)
sdf, march    the distance field at points you give, and rays traced through it (MarchResult)
show          the window in a Jupyter notebook (pip install 'wgpu-lattice[notebook]')

From a shell: `wgpu-lattice run` opens the window, `wgpu-lattice render -o lattice.mp4` writes a
clip, `wgpu-lattice --help` lists the rest.
"""

from __future__ import annotations

import sys

# `python -m wgpu_lattice ARGS` (sys.argv is ["-m", ARGS] while its package loads) or the script
if sys.argv[0].endswith("wgpu-lattice") or (sys.argv[:1] == ["-m"] and sys.orig_argv[-len(sys.argv)] == __name__):
    from . import signals  # the command line's handlers before anything else loads (signals.early)

    signals.early()

import importlib
from typing import TYPE_CHECKING

# name -> (module, attribute): each public name loads its layer when first used, so that the
# command line starts without numpy or wgpu. The layers, each importing only those below it:
# scene, render, output, window and measure, cli.
_LAZY = {
    "Renderer": (".render.renderer", "Renderer"),
    "MarchStats": (".render.stats", "MarchStats"),
    "StepStats": (".render.stats", "MarchStats"),  # the name it had
    "Scene": (".scene.model", "Scene"),
    "SceneError": (".scene.model", "SceneError"),
    "load_scene": (".scene.model", "load"),
    "sdf": (".render.probes", "sdf"),
    "march": (".render.probes", "march"),
    "MarchResult": (".render.probes", "MarchResult"),
    "show": (".window.notebook", "show"),
}
__all__ = [
    "Renderer", "MarchStats", "StepStats", "Scene", "SceneError", "load_scene", "sdf", "march", "MarchResult", "show",
]  # fmt: skip

if TYPE_CHECKING:  # pragma: no cover
    from .render.probes import MarchResult, march, sdf
    from .render.renderer import Renderer
    from .render.stats import MarchStats
    from .render.stats import MarchStats as StepStats
    from .scene.model import Scene, SceneError
    from .scene.model import load as load_scene
    from .window.notebook import show


def __getattr__(name: str):
    if name == "__version__":
        from ._version import __version__ as value
    elif name in _LAZY:
        module, attribute = _LAZY[name]
        value = getattr(importlib.import_module(module, __name__), attribute)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY, "__version__"])
