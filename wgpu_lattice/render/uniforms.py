"""The per-frame uniforms: the camera's float64 view (scene/camera.py) packed into common.wgsl's
Frame struct (layouts.FRAME), small camera-relative float32 values only."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..scene.camera import LIGHT_OFFSET, View, view_at, z_phase
from .layouts import FRAME


def frame_uniforms(
    view: View,
    march_size: tuple[int, int],
    tracing: dict[str, float],
    output_size: tuple[int, int] | None = None,
    *,
    jitter: tuple[float, float] = (0.0, 0.0),
    accumulated: int = 0,
) -> np.ndarray:
    """The Frame struct of common.wgsl (layouts.FRAME) for a march pass of `march_size` pixels
    making an image of `output_size` (default: the same); `tracing` holds its hit-test,
    normal-step and footprint fields (Scene.tracing). `jitter` moves every sample by that much of
    a traced pixel (x right, y down) and `accumulated` is how many frames the accumulation already
    holds (accumulate.py); both are zero for a frame of its own."""
    u = np.zeros((), dtype=FRAME)
    right, up, forward = view.axes
    u["eye"], u["tan_half_fov"] = view.eye, view.tan_half_fov
    u["right"], u["z_phase"] = right, z_phase(view.z_cell)
    u["up"], u["twist"] = up, view.twist
    u["spin"] = math.cos(view.twist), math.sin(view.twist)
    u["forward"], u["pulse"] = forward, view.pulse
    u["light"], u["drift"] = np.add(view.eye, LIGHT_OFFSET), view.drift
    u["march_size"], u["slice_z"] = march_size, view.slice_z
    u["z_cell"] = view.z_cell % 2**32
    u["band_origin"] = (0, 0)  # one march dispatch over the whole image
    width, height = output_size or march_size
    u["x_stretch"] = (width / height) / (march_size[0] / march_size[1])  # 1.0 exactly where the aspects agree
    u["jitter"], u["accumulated"] = jitter, accumulated
    u["time"] = view.time
    for name, value in tracing.items():
        u[name] = value
    return u


def probe_uniforms(scene, time: float, height: int) -> np.ndarray:
    """Frame uniforms for the probes: the time phases (each probe brings its own z cell) and the
    hit test of a frame `height` pixels tall."""
    still = dataclasses.replace(scene, camera={**scene.camera, "z": 0.0, "speed": 0.0})
    return frame_uniforms(view_at(still, time), (1, 1), scene.tracing(height))
