"""highlights: thin lines kept, dropped or dotted, fireflies counted, the 4x render's box filter; no GPU."""

import numpy as np
import pytest

from wgpu_lattice.measure import highlights

BACKGROUND = 40
LINE = 200


def blank(h=40, w=64):
    return np.full((h, w, 3), BACKGROUND, np.uint8)


def with_line(image, row=20, columns=range(8, 56), value=LINE):
    image = image.copy()
    for c in columns:
        image[row, c] = value
    return image


def test_a_line_is_a_thin_highlight_and_a_dot_is_not():
    image = with_line(blank())
    image[5, 5] = LINE  # a lone dot
    image[30:33, 30:32] = LINE  # a blob too short for a line
    lines = highlights.thin_highlights(image)
    assert lines.sum() == 48 and lines[20, 8:56].all()


def test_a_wide_bright_band_has_no_contrast():
    image = blank()
    image[10:25] = LINE  # 15 rows: its own median
    assert not highlights.thin_highlights(image).any()
    assert highlights.fireflies(image) == 0


def test_the_line_kept_dropped_or_dotted():
    reference = with_line(blank())
    assert highlights.recall(reference, reference) == 1.0
    assert highlights.recall(reference, with_line(blank(), row=21)) == 1.0  # a pixel to one side
    assert highlights.recall(reference, blank()) == 0.0
    dotted = with_line(blank(), columns=range(9, 56, 8))  # a dot every 8 pixels: 3 of each 8 kept
    assert highlights.recall(reference, dotted) == 3 / 8
    dim = with_line(blank(), value=BACKGROUND + 10)  # luma 0.04 over the background: below KEPT
    assert highlights.recall(reference, dim) == 0.0


def test_no_lines_no_recall():
    assert highlights.recall(blank(), blank()) is None


def test_fireflies_counted_against_the_fine_render():
    image = blank()
    image[10, 10] = image[30, 50] = 255  # luma 0.84 over the background's 0.16: two fireflies
    image[20, 30] = 120  # luma 0.31 over: not one
    assert highlights.fireflies(image) == 2
    fine = blank()
    fine[10, 10] = 255
    got = highlights.figures(image, image, fine)
    assert got["fireflies"] == 2 and got["fine_fireflies"] == 1 and got["firefly_ratio"] == 2.0
    assert got["mean_error"] == pytest.approx(((255 - 40) + (120 - 40)) * 3 / (40 * 64 * 3))
    assert highlights.figures(image, image, blank())["firefly_ratio"] is None


def test_downsample_averages_light_not_levels():
    fine = np.zeros((8, 8, 3), np.uint8)
    fine[::2] = 255  # half the rows white: half the light
    small = highlights.downsample(fine)
    linear_half = 1.055 * 0.5 ** (1 / 2.4) - 0.055
    assert small.shape == (2, 2, 3) and (small == round(linear_half * 255)).all()  # 188, not 128
    with pytest.raises(ValueError, match="does not divide by 4"):
        highlights.downsample(np.zeros((6, 8, 3), np.uint8))


def test_images_are_checked():
    with pytest.raises(ValueError, match="uint8"):
        highlights.fireflies(np.zeros((4, 4, 3)))
    with pytest.raises(ValueError, match="differ in shape"):
        highlights.mean_error(blank(), blank(8, 8))
