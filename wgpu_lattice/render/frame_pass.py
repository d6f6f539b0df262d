"""The one protocol of a frame's passes: what the Renderer asks of each pass it iterates.

A frame is an ordered list of passes (frames.py builds it from the frame plan, per size). The
Renderer walks the list and, for each pass the frame dispatches:

    prepare(encoder)          work encoded before the pass's compute pass (buffers cleared, an
                              indirect dispatch copied into place)
    begin_band(queue, band)   where the pass is split into submissions (bands > 1), what the
                              band's dispatches need set (the march pass: the Frame's band_origin)
    encode(cpass, band)       its dispatches, into a compute pass the Renderer begins and ends
                              (with the pass's timestamps)

and reads of it:

    name        what timestamps, profile rows, describe() and `passes=` call it
    chain       the WGSL module its pipelines come from (shaders.MODULES)
    constants   the override constants its pipelines are compiled with (cached by them)
    bands       the submissions it is split into (1 but for a heavy frame's march pass)
    counts      the statistics buffer it writes (readback copies it), or None
    cost()      the map() evaluations a frame of it is estimated to need, erring high
    loops()     the most loop iterations one of its invocations may run (limits.check_loops)

A pass is made for one size: its textures and buffers are its resources at that size.
"""

from __future__ import annotations

from abc import ABC, abstractmethod


class FramePass(ABC):
    """A pass of a frame (see the module docstring); subclasses set name, chain and constants."""

    name: str = ""
    chain: str = ""
    constants: dict
    bands: int = 1
    counts = None

    def prepare(self, encoder) -> None:  # noqa: B027  most passes need nothing first
        """Work encoded before the pass's compute pass; nothing by default."""

    def begin_band(self, queue, band: int) -> None:  # noqa: B027  one band, nothing to set
        """Set what band `band`'s dispatches need, before it is encoded; nothing by default."""

    @abstractmethod
    def encode(self, cpass, band: int = 0) -> None:
        """The pass's dispatches (those of band `band`) into the compute pass `cpass`."""

    def cost(self) -> float:
        """Estimated map() evaluations of one frame of this pass: none by default."""
        return 0.0

    def loops(self) -> int:
        """The most loop iterations one invocation of this pass may run: none by default."""
        return 0
