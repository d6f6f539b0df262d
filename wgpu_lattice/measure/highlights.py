"""Thin highlights and fireflies: what a reference's glints keep in a tested image, and its stray dots.

No GPU here: images are (H, W, 3 or 4) uint8 sRGB arrays as the renderer reads them back (alpha
ignored), and brightness is Rec. 709 luma of the sRGB values in 0..1.

- A pixel's **contrast** is its luma less the median of its 5x5 neighbourhood (edges repeated). A
  bright line at most 2 pixels wide covers at most 10 of the 25, so the median is the background
  beside it and the line keeps its contrast; a wider bright area is its own median, contrast 0.
- The **thin highlights** of an image are its pixels of contrast at least LINE (0.1) that lie in
  a line: an 8-connected group of such pixels reaching at least LINE_LENGTH (5) pixels along x or
  y. A lone dot, or a pair, is no line.
- **Recall** is the share of the reference's thin-highlight pixels where the tested image has a
  contrast of at least KEPT (0.05) at that pixel or one of its 8 neighbours (a line drawn a pixel
  to one side is kept). A line dropped scores 0; one broken into dots keeps only the pixels within
  a pixel of a dot, so dots 4 pixels apart score 3/4 and dots 8 apart 3/8.
- A **firefly** is a pixel of contrast above FIREFLY (0.35): isolated, since a 5x5 window with more
  than 12 such pixels has one for its median. Counted, and held against the same preset rendered
  at 4x the size each way and box-filtered (`downsample`), which resolves what each pixel covers.
- The **mean error** against that 4x render is the mean absolute difference over R, G and B, in
  8-bit levels.

`downsample` averages each 4x4 block in linear light (sRGB decoded, averaged, encoded again), which
is what a pixel of the small image would show if it averaged the light over its area.
"""

from __future__ import annotations

import numpy as np

LUMA = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709 luma weights
LINE = 0.1  # contrast of a reference's thin-highlight pixel, luma in 0..1
LINE_LENGTH = 5  # pixels a group of them reaches along x or y to be a line
KEPT = 0.05  # contrast at which a tested image keeps a highlight pixel
FIREFLY = 0.35  # contrast of a firefly
WINDOW = 5  # the median's neighbourhood, pixels each way


def luma(image: np.ndarray) -> np.ndarray:
    """(H, W) float64 luma of an (H, W, 3 or 4) uint8 sRGB image, in 0..1."""
    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] not in (3, 4) or image.dtype != np.uint8:
        raise ValueError(f"expected an (H, W, 3 or 4) uint8 image, got {image.shape} {image.dtype}")
    return (image[..., :3].astype(np.float64) / 255.0) @ LUMA


def contrast(image: np.ndarray) -> np.ndarray:
    """Each pixel's luma less the median of its 5x5 neighbourhood (edges repeated)."""
    y = luma(image)
    half = WINDOW // 2
    windows = np.lib.stride_tricks.sliding_window_view(np.pad(y, half, mode="edge"), (WINDOW, WINDOW))
    return y - np.median(windows.reshape(*y.shape, WINDOW * WINDOW), axis=-1)


def _groups(mask: np.ndarray) -> list[np.ndarray]:
    """The 8-connected groups of True pixels, each as an (N, 2) array of (row, column)."""
    left = {tuple(p) for p in np.argwhere(mask)}
    groups = []
    while left:
        stack, group = [left.pop()], []
        while stack:
            r, c = stack.pop()
            group.append((r, c))
            for dr in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    q = (r + dr, c + dc)
                    if q in left:
                        left.remove(q)
                        stack.append(q)
        groups.append(np.array(group))
    return groups


def thin_highlights(image: np.ndarray) -> np.ndarray:
    """(H, W) bool: the image's thin-highlight pixels (the module docstring's definition)."""
    bright = contrast(image) >= LINE
    lines = np.zeros_like(bright)
    for group in _groups(bright):
        reach = group.max(axis=0) - group.min(axis=0) + 1
        if reach.max() >= LINE_LENGTH:
            lines[group[:, 0], group[:, 1]] = True
    return lines


def _max3x3(values: np.ndarray) -> np.ndarray:
    windows = np.lib.stride_tricks.sliding_window_view(np.pad(values, 1, mode="edge"), (3, 3))
    return windows.max(axis=(-2, -1))


def recall(reference: np.ndarray, test: np.ndarray) -> float | None:
    """The share of the reference's thin-highlight pixels the test image keeps (None where the
    reference has none)."""
    lines = thin_highlights(reference)
    if not lines.any():
        return None
    kept = _max3x3(contrast(test)) >= KEPT
    return float(kept[lines].mean())


def fireflies(image: np.ndarray) -> int:
    """How many pixels are more than FIREFLY brighter than their 5x5 median."""
    return int((contrast(image) > FIREFLY).sum())


def _decode(srgb: np.ndarray) -> np.ndarray:
    c = srgb.astype(np.float64) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _encode(linear: np.ndarray) -> np.ndarray:
    c = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1.0 / 2.4) - 0.055)
    return np.clip(np.round(c * 255.0), 0, 255).astype(np.uint8)


def downsample(image: np.ndarray, factor: int = 4) -> np.ndarray:
    """An (H, W, 3) uint8 image `factor` times smaller each way: each block averaged in linear light."""
    image = np.asarray(image)[..., :3]
    h, w = image.shape[0] // factor, image.shape[1] // factor
    if h * factor != image.shape[0] or w * factor != image.shape[1]:
        raise ValueError(f"a {image.shape[1]}x{image.shape[0]} image does not divide by {factor}")
    blocks = _decode(image).reshape(h, factor, w, factor, 3)
    return _encode(blocks.mean(axis=(1, 3)))


def mean_error(a: np.ndarray, b: np.ndarray) -> float:
    """Mean absolute difference over R, G and B, in 8-bit levels."""
    a, b = np.asarray(a)[..., :3], np.asarray(b)[..., :3]
    if a.shape != b.shape:
        raise ValueError(f"images differ in shape: {a.shape} and {b.shape}")
    return float(np.abs(a.astype(np.int16) - b.astype(np.int16)).mean())


def figures(image: np.ndarray, reference: np.ndarray, fine: np.ndarray) -> dict:
    """A tested image's figures: recall of the reference's thin highlights, its fireflies and
    those of `fine` (the same preset at 4x, downsampled), their ratio (None where `fine` has none)
    and the mean error against `fine`."""
    count, fine_count = fireflies(image), fireflies(fine)
    return {
        "recall": recall(reference, image),
        "fireflies": count,
        "fine_fireflies": fine_count,
        "firefly_ratio": count / fine_count if fine_count else None,
        "mean_error": mean_error(image, fine),
    }
