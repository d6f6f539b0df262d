"""image_error: the figures a user would check by hand, recomputed here with numpy; no GPU."""

import json
import math
import sys

import flip_evaluator
import numpy as np
import pytest
from PIL import Image

from wgpu_lattice.measure import image_error
from wgpu_lattice.measure.image_error import (
    errors,
    interval_front,
    json_ready,
    level_rows,
    mean_errors,
    pareto_front,
    plot,
)


def scene(h=64, w=64, channels=3, seed=0):
    """A smooth gradient with some texture, kept within 8..247 so small offsets never clip."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w]
    base = np.stack([x * 200 / w, y * 200 / h, (x + y) * 100 / (w + h)], axis=2) + 20
    image = np.clip(base + rng.integers(-12, 13, (h, w, 3)), 8, 247).astype(np.uint8)
    if channels == 4:
        image = np.dstack([image, np.full((h, w), 255, np.uint8)])
    return image


def test_identical_images_have_no_error():
    ref = scene()
    result = errors(ref, ref.copy())
    assert result == {"flip": 0.0, "psnr_db": math.inf, "p99_error": 0.0, "share_over_2": 0.0}


def test_known_block_perturbation():
    ref = scene()
    test = ref.copy()
    test[20:30, 30:40, 0] += 3  # R up 3 levels on a 10x10 block
    test[20:30, 30:40, 1] -= 1  # G down 1 level on the same block: the max over channels is 3
    test[0:5, 0:5, 2] += 2  # B up 2 on 25 other pixels: exactly 2 is not over 2
    result = errors(ref, test)

    squared = (100 * 3**2 + 100 * 1**2 + 25 * 2**2) / (64 * 64 * 3)
    assert result["psnr_db"] == pytest.approx(10 * math.log10(255.0**2 / squared), rel=1e-12)
    assert result["share_over_2"] == 100 / 4096
    assert result["p99_error"] == 3.0  # 125 of 4096 pixels (over 1%) are off by 2 or 3: the top 1% is all 3
    assert 0 < result["flip"] < 0.05
    assert all(type(value) is float for value in result.values())


@pytest.mark.parametrize(("block", "p99"), [(40, 0.0), (41, 3.0)])
def test_p99_is_the_level_99_percent_of_pixels_stay_within(block, p99):
    # 1% of 4096 pixels is 40.96: with 40 off pixels 99% are exact, with 41 they are not
    ref = scene()
    test = ref.copy()
    test.reshape(-1, 3)[:block, 0] += 3
    assert errors(ref, test)["p99_error"] == p99


def test_alpha_is_ignored():
    ref, test = scene(channels=4), scene(channels=4)
    test[20:30, 30:40, 0] += 5
    see_through = test.copy()
    see_through[..., 3] = np.random.default_rng(1).integers(0, 256, see_through.shape[:2])
    assert errors(ref, see_through) == errors(ref, test) == errors(ref[..., :3], test[..., :3])


def test_flip_is_flip_evaluator_on_the_images_scaled_to_0_1():
    ref, test = scene(), scene(seed=1)
    _, expected, _ = flip_evaluator.evaluate(
        (ref / 255).astype(np.float32), (test / 255).astype(np.float32), "LDR", applyMagma=False
    )
    assert errors(ref, test)["flip"] == pytest.approx(expected, rel=1e-6)


def test_flip_grows_with_noise_amplitude():
    ref = scene()
    noise = np.random.default_rng(7).uniform(-1, 1, ref.shape)
    noisy = [np.clip(ref + amplitude * noise, 0, 255).astype(np.uint8) for amplitude in (4, 16, 48)]
    flips = [errors(ref, test)["flip"] for test in noisy]
    assert 0 < flips[0] < flips[1] < flips[2] < 1


def test_shape_mismatch_names_both_shapes():
    with pytest.raises(ValueError, match=r"\(64, 64, 3\).*\(64, 32, 3\)"):
        errors(scene(), scene(w=32))
    with pytest.raises(ValueError, match=r"\(64, 64, 3\).*\(64, 64, 4\)"):
        errors(scene(), scene(channels=4))


def test_other_layouts_and_dtypes_are_refused():
    with pytest.raises(ValueError, match="uint8"):
        errors(scene() / 255.0, scene() / 255.0)
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        errors(scene()[..., 0], scene()[..., 0])


def test_mean_errors_pools_psnr_as_squared_error():
    ref = scene()
    a, b = ref.copy(), ref.copy()
    a[0:10, 0:10, 0] += 3
    b[5:25, 5:25] += 1
    both = mean_errors([errors(ref, a), errors(ref, b)])
    # the PSNR of the two frames stacked into one image
    pooled = errors(np.concatenate([ref, ref]), np.concatenate([a, b]))
    assert both["psnr_db"] == pytest.approx(pooled["psnr_db"], rel=1e-12)
    assert both["share_over_2"] == pytest.approx((errors(ref, a)["share_over_2"] + 0.0) / 2)
    assert both["flip"] == pytest.approx((errors(ref, a)["flip"] + errors(ref, b)["flip"]) / 2)

    # one identical frame adds zero squared error: the mean MSE halves, PSNR rises by 10 log10 2
    same = errors(ref, ref)
    half = mean_errors([errors(ref, a), same])
    assert half["psnr_db"] == pytest.approx(errors(ref, a)["psnr_db"] + 10 * math.log10(2), rel=1e-12)
    assert mean_errors([same, same])["psnr_db"] == math.inf


def test_mean_errors_refuses_empty_and_mixed_keys():
    with pytest.raises(ValueError):
        mean_errors([])
    with pytest.raises(ValueError, match="different keys"):
        mean_errors([{"flip": 0.1}, {"flip": 0.1, "psnr_db": 30.0}])


def test_json_ready_writes_infinite_psnr_as_null():
    ref = scene()
    text = json.dumps(json_ready({"rows": [errors(ref, ref)], "nan": float("nan")}), allow_nan=False)
    loaded = json.loads(text)
    assert loaded["rows"][0]["psnr_db"] is None
    assert loaded["rows"][0]["flip"] == 0.0
    assert loaded["nan"] is None


PARETO_ROWS = [
    ({"name": "a", "ms": 1.0, "flip": 0.5}, True),
    ({"name": "a again", "ms": 1.0, "flip": 0.5}, True),  # a duplicate of a front row: both stay
    ({"name": "b", "ms": 2.0, "flip": 0.5}, False),  # same error as a, costs more
    ({"name": "c", "ms": 2.0, "flip": 0.3}, True),
    ({"name": "c again", "ms": 2.0, "flip": 0.3}, True),
    ({"name": "d", "ms": 3.0, "flip": 0.4}, False),  # c is cheaper and better
    ({"name": "e", "ms": 4.0, "flip": 0.2}, False),  # f costs the same and is better
    ({"name": "e again", "ms": 4.0, "flip": 0.2}, False),  # a dominated duplicate stays dominated
    ({"name": "f", "ms": 4.0, "flip": 0.1}, True),
    ({"name": "reference", "ms": 9.0, "flip": 0.0}, True),
    ({"name": "failed", "ms": 0.5, "flip": None}, False),  # no error: off, and pushes no one off
    ({"name": "broken timer", "ms": float("nan"), "flip": 0.0}, False),
]


def test_pareto_front_by_keys_and_callables():
    rows = [row for row, _ in PARETO_ROWS]
    expected = [on for _, on in PARETO_ROWS]
    assert pareto_front(rows, "ms", "flip") == expected
    nested = [{"timing": {"ms": r["ms"]}, "errors": {"flip": r["flip"]}} for r in rows]
    assert pareto_front(nested, lambda r: r["timing"]["ms"], lambda r: r["errors"]["flip"]) == expected
    assert pareto_front([], "ms", "flip") == []


def test_plot_writes_a_png_with_something_on_it(tmp_path):
    rows = [dict(row) for row, _ in PARETO_ROWS]
    rows[3]["preset"] = True
    path = plot(rows, tmp_path / "accuracy.png", "lavapipe, 64x64", presets={"reference"})
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert image.size == (960, 600)
        pixels = np.asarray(image.convert("L"), dtype=np.float64)
    assert pixels.std() > 20


def test_plot_with_only_zero_errors_uses_a_linear_axis(tmp_path):
    path = plot([{"name": "reference", "ms": 5.0, "flip": 0.0}], tmp_path / "flat.png", "one row")
    with Image.open(path) as image:
        assert np.asarray(image.convert("L")).std() > 5


def test_missing_optional_packages_name_the_extra(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "flip_evaluator", None)
    with pytest.raises(ImportError, match=r"wgpu-lattice\[accuracy\]"):
        image_error.errors(scene(), scene())
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(ImportError, match=r"wgpu-lattice\[plot\]"):
        plot([], tmp_path / "none.png", "none")


def test_pareto_front_takes_costs_within_the_noise_as_equal():
    rows = [
        {"ms": 100.0, "flip": 0.04},
        {"ms": 99.5, "flip": 0.04},
        {"ms": 90.0, "flip": 0.05},
        {"ms": 97.0, "flip": 0.06},
    ]
    assert pareto_front(rows, "ms", "flip") == [False, True, True, False]
    # 0.5% apart with the same error: a tie within 2% noise, both stay; 97 is beaten by 90 (7% cheaper)
    assert pareto_front(rows, "ms", "flip", cost_tolerance=0.02) == [True, True, True, False]


def test_pareto_front_error_tolerance_keeps_near_ties():
    rows = [{"ms": 100.0, "flip": 0.03990}, {"ms": 99.5, "flip": 0.03988}, {"ms": 101.0, "flip": 0.0358}]
    # strictly, the second beats the first by a hair; the third costs more than the second
    assert pareto_front(rows, "ms", "flip") == [False, True, True]
    # within the noise the first two tie, and the third, 10% closer at the same time, beats both
    assert pareto_front(rows, "ms", "flip", cost_tolerance=0.02, error_tolerance=0.01) == [False, False, True]
    assert pareto_front(rows[:2], "ms", "flip", cost_tolerance=0.02, error_tolerance=0.01) == [True, True]


INTERVAL_ROWS = [
    # (low, high, flip), on the front?
    ({"name": "fast", "low": 9.0, "high": 11.0, "flip": 0.10}, True),
    ({"name": "level", "low": 10.5, "high": 13.0, "flip": 0.08}, True),  # overlaps fast: level, though closer
    (
        {"name": "as close, slower", "low": 11.5, "high": 12.0, "flip": 0.0996},
        False,
    ),  # fast: wholly below, FLIP within 1%
    ({"name": "slower, closer", "low": 20.0, "high": 22.0, "flip": 0.05}, True),
    ({"name": "slower, farther", "low": 20.0, "high": 22.0, "flip": 0.09}, False),  # fast and level are wholly below
    ({"name": "no interval", "low": None, "high": 5.0, "flip": 0.01}, False),  # off, and pushes no one off
]


def test_interval_front_orders_rows_only_where_their_intervals_separate():
    rows = [row for row, _ in INTERVAL_ROWS]
    assert interval_front(rows, "low", "high", "flip", error_tolerance=0.01) == [on for _, on in INTERVAL_ROWS]
    assert interval_front(rows, "low", "high", "flip")[2] is True  # strictly closer than fast, by 0.4%
    level = level_rows(rows, "low", "high", "flip", error_tolerance=0.01)
    assert level[0] == [1] and level[1] == [] and level[2] == [1] and level[5] == []


def test_plot_draws_the_intervals_and_labels_every_row(tmp_path):
    """With cost intervals the plot has their bars (more grey), and with label_all every row's
    name: more dark text pixels than with the presets' alone."""
    rows = [dict(row, ms=(row["low"] + row["high"]) / 2, front=on) for row, on in INTERVAL_ROWS[:5]]

    def drawn(**options):
        path = plot(rows, tmp_path / "p.png", "intervals", front="front", **options)
        with Image.open(path) as image:
            assert image.format == "PNG" and image.size == (960, 600)
            return np.asarray(image.convert("RGB"), dtype=np.int16)

    bare, barred = drawn(), drawn(cost_low="low", cost_high="high")
    labelled = drawn(cost_low="low", cost_high="high", label_all=True)

    def grey(p):
        return np.count_nonzero((np.ptp(p, axis=2) < 8) & (p[..., 0] > 90) & (p[..., 0] < 160))

    def dark(p):
        return np.count_nonzero(p.max(axis=2) < 128)

    assert grey(barred) > grey(bare) + 100
    assert dark(labelled) > dark(barred) + 200
