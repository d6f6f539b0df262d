"""The adapter and device: one device per process, shared by every Renderer and probe.

Choice of adapter: a discrete GPU before an integrated one before the CPU, and among adapters
of one kind Vulkan first; so on a machine without a GPU, Vulkan on the CPU (Mesa lavapipe) before
OpenGL llvmpipe. WGPU_LATTICE_ADAPTER=text picks the first adapter whose description holds text
(`wgpu-lattice info` shows them); the command line's --adapter TEXT sets it (ASKED_BY then names
the option in the error).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import os
import stat
import sys
import tempfile
from collections.abc import Iterator

import wgpu
from wgpu.backends.wgpu_native import extras

from ..errors import LatticeError
from . import ffi_types
from .limits import loop_limit

ADAPTER_ENV = "WGPU_LATTICE_ADAPTER"
SUBGROUPS_ENV = "WGPU_LATTICE_SUBGROUPS"  # "off": no subgroup operations, where the device has them
ASKED_BY = {"name": ADAPTER_ENV}  # what set the text: the variable, or the command line's --adapter
# Features this project uses when the adapter has them: the passes' timestamps, and the march
# pass's statistics and refine list summed over subgroups (subgroups()).
OPTIONAL_FEATURES = ("timestamp-query", "subgroup")


class NoAdapterError(LatticeError, RuntimeError):
    """No adapter wgpu can use, or no device it can make on the one there is."""


NO_ADAPTER = (
    "no GPU adapter found: install a GPU driver, or Mesa's lavapipe "
    "(Debian/Ubuntu: apt-get install mesa-vulkan-drivers)"
)


# Discrete before integrated before anything unnamed (OpenGL reports "Unknown") before the CPU.
KIND_ORDER = {"DiscreteGPU": 4, "IntegratedGPU": 3, "VirtualGPU": 2, "CPU": 0}


def _rank(adapter) -> tuple:
    info = adapter.info
    return (KIND_ORDER.get(info.get("adapter_type", ""), 1), info.get("backend_type", "") == "Vulkan")


def _runtime_dir() -> str:
    """One private folder per user, made once and reused; a fresh one if that name is taken."""
    path = os.path.join(tempfile.gettempdir(), f"wgpu-lattice-runtime-{os.getuid()}")
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        st = os.lstat(path)
        if stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid() and not st.st_mode & 0o077:
            return path
    except OSError:
        pass
    return tempfile.mkdtemp(prefix="wgpu-lattice-")


@functools.cache
def _instance() -> None:
    """wgpu's instance, made once per process with this project's settings (wgpu refuses them
    once an instance exists, so a second try after a failed adapter() must not set them again)."""
    if sys.platform.startswith("linux") and not os.environ.get("XDG_RUNTIME_DIR"):
        # Mesa's window-system probe prints an error per adapter without one; give it a private dir.
        os.environ["XDG_RUNTIME_DIR"] = _runtime_dir()
    ffi_types.warm()  # wgpu-py's C types parsed at once, not one by one as the first frame needs them
    # Timestamps in nanoseconds on every backend (see timing.py); must precede the instance.
    extras.set_instance_extras(flags=["Default", "AutomaticTimestampNormalization"])


@contextlib.contextmanager
def _driver_log() -> Iterator[list[str]]:
    """What wgpu-native logs while the adapters are enumerated ("enumerate_adapters: Initialization
    of an object has failed", once per backend that fails), kept for the one line that says no
    adapter was found instead of printed; passed on as it was when one is found."""
    said: list[str] = []
    records: list[logging.LogRecord] = []
    log = logging.getLogger("wgpu")

    class Keep(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            records.append(record)
            if record.levelno >= logging.ERROR and record.getMessage() not in said:
                said.append(record.getMessage())

    keep, propagate = Keep(), log.propagate
    log.addHandler(keep)
    log.propagate = False
    try:
        yield said
    except NoAdapterError:
        records.clear()
        raise
    finally:
        log.removeHandler(keep)
        log.propagate = propagate
        for record in records:
            log.handle(record)


@functools.cache
def adapter():
    """The best adapter wgpu can see (see the module docstring for the order). A failure is not
    kept: a later call looks again (after WGPU_LATTICE_ADAPTER is changed, say)."""
    _instance()
    with _driver_log() as said:
        adapters = wgpu.gpu.enumerate_adapters_sync()
        if not adapters:
            try:
                found = wgpu.gpu.request_adapter_sync(power_preference="high-performance")
            except RuntimeError:  # wgpu-native's "Request adapter failed": what None once said
                found = None
            if found is None:
                raise NoAdapterError(NO_ADAPTER + (f" (wgpu said: {said[0]})" if said else ""))
            return found
    wanted = os.environ.get(ADAPTER_ENV, "").strip().lower()
    if wanted:
        for a in adapters:
            if wanted in a.summary.lower():
                return a
        asked = f"{ADAPTER_ENV}={wanted!r}" if ASKED_BY["name"] == ADAPTER_ENV else f"{ASKED_BY['name']} {wanted!r}"
        raise NoAdapterError(f"no adapter matches {asked}; there are: " + "; ".join(a.summary for a in adapters))
    return max(adapters, key=_rank)


@functools.cache
def device():
    """The shared device, with the optional features the adapter has."""
    a = adapter()
    features = [f for f in OPTIONAL_FEATURES if f in a.features]
    try:
        return a.request_device_sync(required_features=features, label="wgpu-lattice")
    except (RuntimeError, MemoryError, wgpu.GPUError) as err:  # out of memory, a driver that fails
        raise NoAdapterError(f"cannot make a device on {a.summary}: {error_text(err)}") from None


def has_feature(name: str) -> bool:
    return name in device().features


def subgroups() -> bool:
    """Whether the march and refine passes sum their statistics and list their pixels a subgroup
    at a time (shaders.with_subgroups): where the device has the "subgroup" feature, unless
    WGPU_LATTICE_SUBGROUPS=off (read when a Renderer is made)."""
    return has_feature("subgroup") and os.environ.get(SUBGROUPS_ENV, "").strip().lower() != "off"


def timestamp_period(dev=None) -> float:
    """Nanoseconds per unit of a resolved timestamp on `dev`'s queue (the shared device by
    default), from wgpu-native's wgpuQueueGetTimestampPeriod. With the instance's
    AutomaticTimestampNormalization flag, wgpu-core answers 1.0 wherever its normaliser runs (the
    resolved values are then nanoseconds); the normaliser does nothing where the driver's own
    period is already 1.0 (lavapipe, NVIDIA, and so this answers 1.0 there too) or where the
    device has no compute shaders, and then this answers the driver's period, by which the
    resolved ticks must be multiplied (timing.PassTimer does)."""
    from wgpu.backends.wgpu_native._api import libf

    dev = device() if dev is None else dev
    return float(libf.wgpuQueueGetTimestampPeriod(dev.queue._internal))


def describe() -> dict:
    """The adapter, the features the project uses, the timestamp period (timestamp_period) and
    the limits that bound it (wgpu's, and the loop iterations per invocation limits.py knows of,
    "none known" elsewhere), for `info` and the reports."""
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
        "timestamp_period_ns": timestamp_period(),
        "limits": {
            "max-texture-dimension-2d": a.limits["max-texture-dimension-2d"],
            "max-buffer-size": a.limits["max-buffer-size"],
            "max-storage-buffer-binding-size": a.limits["max-storage-buffer-binding-size"],
            "max-compute-workgroup-storage-size": a.limits["max-compute-workgroup-storage-size"],
            # not one of wgpu's: what the driver is known to cut short (limits.py)
            "loop-iterations-per-invocation": loop_limit(info) or "none known",
        },
    }


# wgpu's framing of an error, which says nothing of what went wrong (error_text drops it)
ERROR_FRAMING = ("Validation Error", "Out of Memory", "Internal Error", "Caused by:")


def error_text(err: Exception) -> str:
    """What a wgpu error says, on one line: its informative lines (not its framing, ERROR_FRAMING,
    nor the "In wgpuDeviceCreate..." line naming the call) joined by ": ", in the order wgpu gives
    them, from the outer context to the cause ("Error matching shader requirements against the
    pipeline: Unable to find entry point 'main'")."""
    lines = [line.strip() for line in str(err).strip().splitlines() if line.strip()]
    useful = [line for line in lines if line not in ERROR_FRAMING and not line.startswith("In ")]
    return ": ".join(useful or lines) or type(err).__name__
