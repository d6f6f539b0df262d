"""Compare a rendered frame with its reference PNG; on failure write the frame and a diff image.

References are only meaningful on Mesa's llvmpipe, where they were made (through Vulkan, as
lavapipe; through OpenGL the same LLVM code gives the same pictures within 1/255); regenerate them
on purpose with `pytest --regen-reference` and look at them before committing.
"""

from pathlib import Path

import imageio.v3 as iio
import numpy as np

from wgpu_lattice.render import gpu

REFERENCE = Path(__file__).parent / "reference"
OUTPUT = Path(__file__).parent / "failures"  # frames and diffs of failed comparisons (git ignores it)

# Per-channel tolerance: 2/255 for a few pixels of float differences, but almost all must match.
ATOL = 2
MAX_BAD_FRACTION = 0.002


def is_lavapipe() -> bool:
    """Whether the adapter is llvmpipe, the CPU rasteriser the references were made with, through
    either of its backends (Vulkan, OpenGL: the CI's GL tier)."""
    info = gpu.describe()
    return info["software"] and "llvmpipe" in info["name"]


def check(name: str, image: np.ndarray, regen: bool) -> None:
    ref_path = REFERENCE / f"{name}.png"
    if regen:
        REFERENCE.mkdir(exist_ok=True)
        iio.imwrite(ref_path, image)
        return
    assert ref_path.exists(), f"no reference {ref_path}: run pytest --regen-reference and look at it"
    ref = iio.imread(ref_path)
    assert ref.shape == image.shape, f"{name}: shape {image.shape}, reference {ref.shape}"
    diff = np.abs(image.astype(np.int16) - ref.astype(np.int16))
    bad = np.any(diff > ATOL, axis=-1)
    if bad.mean() > MAX_BAD_FRACTION:
        OUTPUT.mkdir(exist_ok=True)
        iio.imwrite(OUTPUT / f"{name}.png", image)
        heat = np.zeros_like(image)
        heat[..., 0] = np.clip(diff[..., :3].max(axis=-1) * 8, 0, 255)
        heat[..., 3] = 255
        iio.imwrite(OUTPUT / f"{name}-diff.png", heat)
        raise AssertionError(
            f"{name}: {bad.mean():.2%} of pixels differ by more than {ATOL}/255 "
            f"(max {diff.max()}); see {OUTPUT}/{name}.png and {name}-diff.png"
        )
