"""A scene's clip rendered to files, in this process (export.py) or on Dask (dask_client.py): what
`wgpu-lattice render` runs, with what it reports of the run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ExportError
from ..plural import counted
from ..scene.clip import Clip
from ..scene.limits import CRF, GOP
from ..scene.model import Scene
from .export import Target, check_target
from .formats import format_of

if TYPE_CHECKING:  # annotations only: the GPU and Dask load when a render starts
    from ..render.renderer import StepStats


@dataclass(frozen=True)
class Rendered:
    files: list[Path]
    steps: StepStats | None  # of the last frame (None for accumulated pictures, or where none were counted)
    how: str  # one line on how the frames were rendered: the passes, or the Dask run


def render_files(
    scene: Scene,
    size: tuple[int, int],
    out: str | Path | Target,
    clip: Clip,
    *,
    gop: int = GOP,
    crf: int = CRF,
    workers: int | None = None,
    address: str | None = None,
    chunk: int | None = None,
    shared_dir: str | Path | None = None,
    progress: bool | None = None,
    stats: bool = True,
) -> Rendered:
    """Render `clip` of `scene` at `size` to `out` (a file name, or a Target checked already, which
    brings its clip): on Dask with `workers` (a local cluster) or `address` (a scheduler), where
    `chunk` and `shared_dir` apply (dask_client.render), else in this process (export). An MP4 has
    closed GOPs of `gop` frames at x264's CRF `crf`. Without `stats`, the frames count no statistics
    (compiled out: Renderer(stats=False)) and Rendered.steps is None."""
    on_dask = workers is not None or address is not None
    if not on_dask and (chunk is not None or shared_dir is not None):
        raise ExportError(
            f"{'chunk' if chunk is not None else 'shared_dir'} is for a render on Dask: give workers or an address"
        )
    target = check_target(out, clip, size)
    if on_dask and format_of(target.path) is not target.format:
        raise ExportError(
            f"a render on Dask names its format by the output's name: {target.path.name!r} ends in none "
            f"(write to a file such as out{target.format.suffix}, or render in this process)"
        )
    if on_dask:
        return _on_dask(scene, size, target, gop, crf, workers, address, chunk, shared_dir, progress, stats)
    return _here(scene, size, target, gop, crf, progress, stats)


def _here(scene, size, target: Target, gop: int, crf: int, progress: bool | None, stats: bool) -> Rendered:
    from ..render.renderer import Renderer
    from .export import export

    renderer = Renderer(scene, size, pixels=target.format.pixels, stats=stats)
    files = export(renderer, target, gop=gop, crf=crf, progress=progress)
    d = renderer.describe()
    effects = ", ".join(d["march_effects"] + d["post_effects"]) or "none"
    counted = stats and scene.accumulate is None  # an accumulated picture keeps none
    how = f"passes dispatched: {', '.join(d['passes'])}; effects compiled in: {effects}"
    return Rendered(files, renderer.stats() if counted else None, how)


def _on_dask(scene, size, target: Target, gop, crf, workers, address, chunk, shared_dir, progress, stats) -> Rendered:
    from .dask_client import render

    result = render(
        scene, size, target, workers=workers, address=address, gop=gop, crf=crf, chunk=chunk,
        shared_dir=shared_dir,
        progress=progress, stats=stats,
    )  # fmt: skip
    s = result.seconds
    how = (
        f"on {counted(result.workers, 'Dask worker')}: {counted(result.chunks, 'chunk')} of up to "
        f"{counted(result.chunk, 'frame')}, {counted(sum(result.builds.values()), 'Renderer')} built; "
        f"connecting {s['connect']:.1f} s, "
        f"collecting chunks {s['collect']:.1f} s, {'joining' if target.format.joins else 'moving'} "
        f"{s['join']:.1f} s"
    )
    return Rendered(result.files, result.steps, how)
