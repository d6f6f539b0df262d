"""The adapter and device: one device per process, shared by every Renderer and probe.

Choice of adapter: a real GPU through Vulkan first, then any other real GPU, then Vulkan on the
CPU (Mesa lavapipe), then whatever else wgpu offers (OpenGL llvmpipe, say).
"""

from __future__ import annotations

import functools
import os
import tempfile

import wgpu
from wgpu.backends.wgpu_native import extras

# Features this project uses when the adapter has them.
OPTIONAL_FEATURES = ("timestamp-query",)


class NoAdapterError(RuntimeError):
    """No adapter wgpu can use."""


def _rank(adapter) -> tuple:
    info = adapter.info
    is_vulkan = info.get("backend_type", "") == "Vulkan"
    is_cpu = info.get("adapter_type", "") == "CPU"
    return (not is_cpu, is_vulkan, info.get("adapter_type", "") == "DiscreteGPU")


@functools.cache
def adapter():
    """The best adapter wgpu can see (see the module docstring for the order)."""
    if not os.environ.get("XDG_RUNTIME_DIR"):
        # Mesa's window-system probe prints an error per adapter without one; give it a private dir.
        os.environ["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="wgpu-lattice-")
    # Timestamps in nanoseconds on every backend (see timing.py); must precede the instance.
    extras.set_instance_extras(flags=["Default", "AutomaticTimestampNormalization"])
    adapters = wgpu.gpu.enumerate_adapters_sync()
    if not adapters:
        found = wgpu.gpu.request_adapter_sync(power_preference="high-performance")
        if found is None:
            raise NoAdapterError(
                "no GPU adapter found: install a GPU driver, or Mesa's lavapipe "
                "(Debian/Ubuntu: apt-get install mesa-vulkan-drivers)"
            )
        return found
    return max(adapters, key=_rank)


@functools.cache
def device():
    """The shared device, with the optional features the adapter has."""
    a = adapter()
    features = [f for f in OPTIONAL_FEATURES if f in a.features]
    return a.request_device_sync(required_features=features, label="wgpu-lattice")


def has_feature(name: str) -> bool:
    return name in device().features


def describe() -> dict:
    """The adapter, the features the project uses and the limits that bound it, for `info`."""
    a = adapter()
    info = a.info
    return {
        "name": info.get("device", "") or a.summary,
        "description": info.get("description", ""),
        "backend": info.get("backend_type", ""),
        "type": info.get("adapter_type", ""),
        "vendor": info.get("vendor", ""),
        "software": info.get("adapter_type", "") == "CPU",
        "features": {f: f in a.features for f in OPTIONAL_FEATURES},
        "limits": {
            "max-texture-dimension-2d": a.limits["max-texture-dimension-2d"],
            "max-buffer-size": a.limits["max-buffer-size"],
            "max-storage-buffer-binding-size": a.limits["max-storage-buffer-binding-size"],
            "max-compute-workgroup-storage-size": a.limits["max-compute-workgroup-storage-size"],
        },
    }
