"""`wgpu-lattice accuracy` and the quality model: error against a converged reference, next to time."""

import dataclasses
import json

import imageio.v3 as iio
import numpy as np
import pytest

from wgpu_lattice import Renderer, load_scene
from wgpu_lattice.cli import main
from wgpu_lattice.measure import image_error
from wgpu_lattice.measure.accuracy import FLIP_NOISE, measure, run_accuracy, variants
from wgpu_lattice.measure.accuracy_report import format_table
from wgpu_lattice.measure.rounds import Settings
from wgpu_lattice.scene.model import builtin_names
from wgpu_lattice.scene.quality import KNOBS, PRESETS

SIZE = (48, 27)
TIMES = (2.0,)
ROUNDS = Settings(max_rounds=6)  # the fewest with a 95% interval: the tests check what the rounds give, not times


@pytest.fixture(scope="module")
def report():
    sweeps = {"max_steps": (4,), "epsilon": (40.0,), "samples": (4,)}
    return run_accuracy(load_scene("lattice"), SIZE, TIMES, sweeps=sweeps, settings=ROUNDS, progress=False)


def rows_by_name(report):
    return {r["name"]: r for r in report["rows"]}


def test_reference_against_itself_has_zero_error(report):
    ref = rows_by_name(report)["reference"]
    assert ref["flip"] == 0.0 and ref["psnr_db"] == float("inf")
    assert ref["p99_error"] == 0.0 and ref["share_over_2"] == 0.0


def test_cutting_steps_or_loosening_epsilon_raises_the_error(report):
    rows = rows_by_name(report)
    medium = rows["medium"]
    for name in ("max_steps=4", "epsilon=40"):
        assert rows[name]["flip"] > medium["flip"], name
        assert rows[name]["psnr_db"] < medium["psnr_db"], name
    assert rows["samples=4"]["flip"] < medium["flip"]  # supersampling gets closer to the reference


def test_error_figures_equal_ones_recomputed_from_two_renders(report):
    frames = []
    for preset in ("reference", "medium"):
        r = Renderer(load_scene("lattice").with_quality(preset), SIZE)
        r.render(TIMES[0])
        frames.append(r.read())
    want = image_error.errors(*frames)
    got = rows_by_name(report)["medium"]
    for key in ("flip", "psnr_db", "p99_error", "share_over_2"):
        assert got[key] == pytest.approx(want[key], rel=1e-9), key
    diff = np.abs(frames[0][..., :3].astype(int) - frames[1][..., :3].astype(int)).max(axis=-1)
    assert got["share_over_2"] == pytest.approx(np.mean(diff > 2))


def test_rows_are_sorted_by_time_and_the_front_is_where_intervals_separate(report):
    """A row is off the front only where a row as close or closer (FLIP within 1%) has a time
    interval wholly below its own; each row's interval holds its median and is that of its
    round times (rounds.median_interval)."""
    from wgpu_lattice.measure.rounds import median_interval

    rows = report["rows"]
    ms = [r["ms"]["median"] for r in rows]
    assert ms == sorted(ms)
    for r in rows:
        want = median_interval(r["round_ms"])
        assert (r["ms"]["low"], r["ms"]["median"], r["ms"]["high"]) == (want.low, want.median, want.high)
        assert r["front_low"] <= r["front_ms"] <= r["front_high"]
        beaten = any(o["front_high"] < r["front_low"] and o["flip"] <= r["flip"] * (1 + FLIP_NOISE) for o in rows)
        assert r["pareto"] == (not beaten), r["name"]
        closer = {o["name"] for o in rows if o["flip"] < r["flip"] * (1 - FLIP_NOISE)}
        level = {o["name"] for o in closer_rows(rows, r)}
        assert set(r["level_with"]) == level and level <= closer
    assert rows_by_name(report)["reference"]["pareto"]  # nothing is closer


def closer_rows(rows, r):
    """The rows closer than r whose front intervals overlap its own."""
    return [
        o
        for o in rows
        if o["flip"] < r["flip"] * (1 - FLIP_NOISE)
        and o["front_low"] <= r["front_high"]
        and r["front_low"] <= o["front_high"]
    ]


def test_rows_of_the_same_picture_share_their_place_on_the_front(report):
    """`samples=4` around medium is `high` at this size (every row traced, the same 2x2 grid): the
    same pixels in the same steps, marked as such and placed by one interval, that of the mean of
    their times in each round, so both are on the front or neither; a row that draws something
    else is nobody's twin and is placed by its own times."""
    from wgpu_lattice.measure.rounds import median_interval

    rows = rows_by_name(report)
    twin, high = rows["samples=4"], rows["high"]
    assert twin["same_as"] == "high" and high["same_as"] is None and twin["picture"] == high["picture"]
    pooled = median_interval((np.array(twin["round_ms"]) + high["round_ms"]) / 2)
    for r in (twin, high):
        assert (r["front_low"], r["front_ms"], r["front_high"]) == pytest.approx(
            (pooled.low, pooled.median, pooled.high)
        )
    assert twin["pareto"] == high["pareto"]
    steps = rows["max_steps=4"]
    assert steps["same_as"] is None and steps["picture"] != rows["medium"]["picture"]
    assert (steps["front_low"], steps["front_ms"], steps["front_high"]) == pytest.approx(
        (steps["ms"]["low"], steps["ms"]["median"], steps["ms"]["high"])
    )


def test_twins_need_the_same_pixels_and_the_same_steps():
    from wgpu_lattice.measure.accuracy import picture_digest, pool_twins

    a = [np.zeros((2, 2, 4), np.uint8)]
    b = [np.ones((2, 2, 4), np.uint8)]
    assert picture_digest(a) == picture_digest([a[0].copy()]) != picture_digest(b)
    times = [[10.0, 11.0, 12.0], [20.0, 21.0, 22.0], [30.0, 31.0, 32.0], [40.0, 41.0, 42.0]]
    rows = [
        {"name": "p", "picture": picture_digest(a), "mean_steps": 10.0},
        {"name": "q", "picture": picture_digest(a), "mean_steps": 10.0},
        {"name": "r", "picture": picture_digest(a), "mean_steps": 12.0},  # more work
        {"name": "s", "picture": picture_digest(b), "mean_steps": 10.0},
    ]
    for row, ms in zip(rows, times, strict=True):
        row["round_ms"] = ms
    pool_twins(rows)
    assert [r["same_as"] for r in rows] == [None, "p", None, None]
    assert [r["front_ms"] for r in rows] == [16.0, 16.0, 31.0, 41.0]  # p and q: the mean of each round's two
    assert [(r["front_low"], r["front_high"]) for r in rows[:2]] == [(15.0, 17.0)] * 2  # 3 rounds: the range


def test_the_report_orders_rows_only_where_intervals_separate_and_says_the_load(monkeypatch):
    """Each row's frames given a made-up cost (no clock read), 5% either way at random, and the
    machine said to be busy with other processes: `max_steps=4` costs about what `medium` does,
    their intervals overlap, so though it is farther it stays on the front, level with `medium`;
    `epsilon=40`, farther too, costs twice as much, its interval wholly above, and is off it;
    `high` slows to twice its cost halfway through: a drift, said; and so is the load."""
    from wgpu_lattice.measure import load, row_times

    # low is medium's tracing at this size (45 rows or more): the same work, pooled with it
    costs = {("medium", 200): 20.0, ("medium", 4): 20.5, ("low", 200): 20.0, ("seed", 100): 45.0}
    calls, rng = {}, np.random.default_rng(3)

    def frame_ms(renderer, times, frames=1):
        q = renderer.scene.quality
        key = (q["preset"], q["max_steps"], q["epsilon"], q["samples"])
        calls[key] = calls.get(key, 0) + 1
        if q["epsilon"] == 40.0:
            cost = 40.0
        elif q["preset"] == "high" or q["samples"] == 4:
            cost = 80.0 if calls[key] <= 5 else 160.0
        else:
            cost = costs.get((q["preset"], q["max_steps"]), 400.0)  # the reference
        return cost * rng.uniform(0.95, 1.05)

    def machine():  # a second a frame: the machine busy on 1.5 CPUs in it, this process on 0.25
        n = float(sum(calls.values()))
        return load.Sample(n, 2.0, 1.5 * n, 0.25 * n)

    monkeypatch.setattr(row_times, "frame_ms", frame_ms)
    monkeypatch.setattr(load, "read", machine)
    sweeps = {"max_steps": (4,), "epsilon": (40.0,), "samples": (4,)}
    report = run_accuracy(
        load_scene("lattice"), SIZE, TIMES, sweeps=sweeps, settings=Settings(max_rounds=10), progress=False
    )
    rows = rows_by_name(report)
    near, far, medium = rows["max_steps=4"], rows["epsilon=40"], rows["medium"]
    assert near["flip"] > medium["flip"] and far["flip"] > medium["flip"]
    assert near["ms"]["low"] <= medium["ms"]["high"] and far["ms"]["low"] > medium["ms"]["high"]
    assert near["pareto"] and "medium" in near["level_with"] and not far["pareto"]
    assert rows["high"]["drifted"] and rows["high"]["drift"] > 0.5 and not medium["drifted"]
    assert report["timing"]["stop"] == "the cap of 10 rounds"  # high's interval, over both halves, stays wide
    table = format_table(report)
    first = medium["same_as"] or "medium"  # a twin group is named by its first row
    level = next(line for line in table.splitlines() if line.startswith("level    max_steps=4: with the closer "))
    assert first in level.split(":", 1)[1]
    assert "warning: other processes kept 1.2 of the 2 CPUs busy: times are from a loaded machine" in table
    assert "drifted over the rounds (high +" in table
    lines = {line.split()[1] if line.startswith("*") else line.split()[0]: line for line in table.splitlines() if line}
    assert lines["max_steps=4"].startswith("* ") and not lines["epsilon=40"].startswith("*")


def test_every_preset_and_sweep_row_is_measured(report):
    names = [r["name"] for r in report["rows"]]
    assert set(PRESETS) <= set(names) and {"max_steps=4", "epsilon=40", "samples=4"} <= set(names)
    for r in report["rows"]:
        assert 0 < r["ms"]["low"] <= r["ms"]["median"] <= r["ms"]["high"] and len(r["round_ms"]) == 6
        assert r["mean_steps"] > 0 and r["non_finite"] == 0
        assert set(r["settings"]) == {"preset", *KNOBS}


def test_variants_leave_out_the_base_presets_own_value():
    names = [
        v.name
        for v in variants(
            load_scene("lattice"), "medium", {"max_steps": (100, 200), "normals": ("central", "analytic")}
        )
    ]
    assert "max_steps=100" in names and "max_steps=200" not in names  # 200 is medium's own
    assert "normals=central" in names and "normals=analytic" not in names  # analytic is medium's own


def test_json_schema_and_plot_through_the_command(tmp_path, capsys):
    out, png = tmp_path / "a.json", tmp_path / "a.png"
    args = ["accuracy", "--size", "32x18", "--time", "2", "--knob", "max_steps=8", "--rounds", "7", "-q"]
    assert main([*args, "--width", "0.001", "--json", str(out), "--plot", str(png)]) == 0
    table = capsys.readouterr().out
    assert "reference" in table and "max_steps=8" in table and "on the front" in table
    assert "timing   7 rounds in " in table and "stopped: the cap of 7 rounds" in table
    assert "load     load average " in table and "interval" in table
    data = json.loads(out.read_text())
    assert set(data) >= {"adapter", "scene", "size", "times", "timing", "rows"}
    assert data["size"] == [32, 18] and data["times"] == [2.0] and data["scene"] == "lattice"
    timing = data["timing"]
    assert timing["rounds"] == 7 and timing["stop"] == "the cap of 7 rounds" and timing["width"] == 0.001
    assert (
        len(timing["load"]["load_average"]) == 8 and timing["load"]["cpus"] >= 1
    )  # before the first round, after each
    keys = {"name", "settings", "ms", "round_ms", "drift", "mean_steps", "flip", "psnr_db", "p99_error", "pareto"}
    for row in data["rows"]:
        assert keys <= set(row) and set(row["ms"]) == {"median", "low", "high", "coverage", "width"}
        assert row["ms"]["low"] <= row["ms"]["median"] <= row["ms"]["high"] and len(row["round_ms"]) == 7
        assert row["ms"]["coverage"] >= 0.95 and f"{row['ms']['low']:.1f}-{row['ms']['high']:.1f}" in table
    names = {r["name"] for r in data["rows"]}
    assert names == {*PRESETS, "max_steps=8"}
    assert next(r for r in data["rows"] if r["name"] == "reference")["psnr_db"] is None  # inf: identical
    image = iio.imread(png)
    assert image.shape[0] > 200 and image.shape[1] > 300 and image[..., :3].std() > 10


def test_clip_json_table_and_plot_through_the_command(tmp_path, capsys):
    """--clip: every row has the clip's figures, finite; the reference's clip FLIP and flicker excess
    are 0 (its clip against itself, through the same flows); frame 0 of each clip is the still."""
    out, png = tmp_path / "c.json", tmp_path / "c.png"
    args = ["accuracy", "--size", "80x45", "--time", "2", "--knob", "max_steps=8", "--rounds", "2", "--clip", "3"]
    assert main([*args, "--fps", "24", "-q", "--json", str(out), "--plot", str(png)]) == 0
    table = capsys.readouterr().out
    assert "3 frames at 24 fps" in table and "flicker" in table and "excess" in table
    data = json.loads(out.read_text())
    assert data["clip"]["frames"] == 3 and data["clip"]["fps"] == 24.0 and 0 < data["clip"]["mask_share"] <= 1
    rows = {r["name"]: r for r in data["rows"]}
    assert set(rows) == {*PRESETS, "max_steps=8"}
    for r in rows.values():
        for key in ("clip_flip", "clip_flip_p95", "flicker", "flicker_excess"):
            assert isinstance(r[key], float) and np.isfinite(r[key]), (r["name"], key)
        assert r["clip_flip_p95"] >= r["clip_flip"] * 0.999 or r["name"] == "reference"
        assert r["flicker"] == pytest.approx(rows["reference"]["flicker"] + r["flicker_excess"])
    ref = rows["reference"]
    assert ref["clip_flip"] == 0.0 and ref["clip_flip_p95"] == 0.0 and ref["flicker_excess"] == 0.0
    assert ref["flicker"] > 0  # the scene's own motion: the light rides with the camera
    assert rows["max_steps=8"]["clip_flip"] > rows["high"]["clip_flip"]
    image = iio.imread(png)
    assert image.shape[1] > 1.5 * image.shape[0] and image[..., :3].std() > 10  # two panels side by side


def test_clip_rows_match_the_clip_recomputed_from_renders():
    """A row's clip figures equal those recomputed here from the renders, with the flows of motion.py
    (the still FLIP is the clip's frame 0)."""
    from wgpu_lattice.measure import motion
    from wgpu_lattice.measure.accuracy import Clip, measure_rows

    scene = load_scene("lattice")
    size, times = (80, 45), (2.0,)
    clip = Clip.of(scene, size, times, 3, 30.0, progress=False)
    todo = [v for v in variants(scene, "medium", {}) if v.name in ("reference", "low")]
    got, _ = measure_rows(todo, size, times, settings=Settings(max_rounds=2), clip=clip, progress=False)
    rows = {r["name"]: r for r in got}
    frames = {}
    for preset in ("reference", "low"):
        r = Renderer(scene.with_quality(preset), size)
        frames[preset] = []
        for t in clip.times(2.0):
            r.render(t)
            frames[preset].append(r.read())
    flips = [image_error.flip_error(a, b) for a, b in zip(frames["reference"], frames["low"], strict=True)]
    low = rows["low"]
    assert low["flip"] == pytest.approx(flips[0], rel=1e-9)
    assert low["clip_flip"] == pytest.approx(np.mean(flips), rel=1e-9)
    assert low["clip_flip_p95"] == pytest.approx(np.percentile(flips, 95), rel=1e-9)
    want = motion.flicker(frames["low"], clip.flows[0]) - motion.flicker(frames["reference"], clip.flows[0])
    assert low["flicker_excess"] == pytest.approx(want, rel=1e-9)


def test_a_clip_beyond_the_time_limit_is_refused_before_rendering(capsys):
    from wgpu_lattice.scene.limits import TIME_LIMIT

    start = TIME_LIMIT - 0.03  # the clip's second frame at 30 fps fits, its third does not
    assert main(["accuracy", "--time", repr(start), "--frames", "1", "--clip", "3", "-q"]) == 2
    err = capsys.readouterr().err
    assert "the 3 frames of each clip, 1/30 s apart" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "args, message",
    [
        (["accuracy", "--knob", "max_step"], "unknown knob 'max_step' (did you mean 'max_steps'?)"),
        (["accuracy", "--knob", "max_steps=0"], "quality.max_steps = 0: out of range, allowed [1, 100000]"),
        (["accuracy", "--knob", "samples=5"], "expected a square number"),
        (["accuracy", "--knob", "normals=sobel"], "expected one of 'tetrahedral', 'central', 'analytic'"),
        (["accuracy", "--plot", "x.svg"], "must end in .png"),
    ],
)
def test_bad_knobs_are_one_clear_line(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_specular_aa_needs_finite_difference_normals():
    """The analytic normal has no curvature to widen the GGX lobe by: asking for both is a clear
    error, and the sweep of specular_aa around medium (analytic normals) takes central ones."""
    from wgpu_lattice import SceneError
    from wgpu_lattice.scene.model import from_dict

    with pytest.raises(SceneError, match="quality.specular_aa = 1 needs the curvature"):
        from_dict({"quality": {"normals": "analytic", "specular_aa": 1.0}}, "both")
    with pytest.raises(SceneError, match="normals = 'analytic'"):
        load_scene("lattice").with_knobs(specular_aa=1.0)  # over medium's analytic normals
    row = variants(load_scene("lattice"), "medium", {"specular_aa": (0.5,)})[-1]
    assert row.scene.quality["normals"] == "central" and row.scene.quality["specular_aa"] == 0.5


def test_a_clip_of_one_frame_is_refused(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["accuracy", "--clip", "1"])
    assert exit_.value.code == 2 and "argument --clip: must be at least 2, got 1" in capsys.readouterr().err


def test_unknown_preset_names_the_closest(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["render", "--quality", "medum", "-o", "x.png"])
    assert exit_.value.code == 2
    assert "unknown quality preset 'medum' (did you mean 'medium'?)" in capsys.readouterr().err


def test_scene_files_set_knobs_and_moved_keys_say_where(tmp_path):
    path = tmp_path / "k.toml"
    path.write_text('[quality]\npreset = "seed"\nsamples = 4\nnormals = "tetrahedral"\n')
    q = load_scene(str(path)).quality
    assert q["samples"] == 4 and q["normals"] == "tetrahedral" and q["epsilon_mode"] == "absolute"
    path.write_text("[marcher]\nsafe_step = false\n")
    with pytest.raises(ValueError, match="marcher.safe_step is now quality.safe_step"):
        load_scene(str(path))


def test_qualities_are_listed(capsys):
    assert main(["scenes", "--qualities"]) == 0
    out = capsys.readouterr().out
    for name in PRESETS:
        assert name in out
    assert "0.001 (absolute)" in out and "anti-aliasing full (16 samples)" in out


@pytest.mark.parametrize("preset", list(PRESETS))
def test_each_preset_renders_every_scene_without_nan(preset):
    for name in builtin_names():
        r = Renderer(load_scene(name).with_quality(preset), (32, 18))
        r.render(2.0)
        st = r.stats()
        assert st.non_finite == 0, (preset, name)
        assert r.read()[..., :3].max() > 0, (preset, name)


def srgb_to_linear(c):
    c = c / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    c = np.clip(c, 0.0, 1.0)
    return 255.0 * np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def bilinear(image, out_h, out_w):
    """Resample with pixel centres mapped to pixel centres and edges clamped, as a GPU sampler."""
    h, w = image.shape[:2]
    y = np.clip((np.arange(out_h) + 0.5) * h / out_h - 0.5, 0, h - 1)
    x = np.clip((np.arange(out_w) + 0.5) * w / out_w - 0.5, 0, w - 1)
    y0, x0 = np.floor(y).astype(int), np.floor(x).astype(int)
    y1, x1 = np.minimum(y0 + 1, h - 1), np.minimum(x0 + 1, w - 1)
    fy, fx = (y - y0)[:, None, None], (x - x0)[None, :, None]
    top = image[y0][:, x0] * (1 - fx) + image[y0][:, x1] * fx
    bottom = image[y1][:, x0] * (1 - fx) + image[y1][:, x1] * fx
    return top * (1 - fy) + bottom * fy


def test_render_scale_renders_smaller_and_upscales_in_linear_light():
    """Half the render scale is the half-size render (same hit epsilon per pixel), resampled
    bilinearly in linear light before the sRGB encode (the tone curve is off here, so the 8-bit
    image decodes back to linear light)."""
    plain = load_scene("lattice-lambert")
    plain = dataclasses.replace(plain, effects={**plain.effects, "tone_map": False})
    half = Renderer(plain.with_knobs(render_scale=0.5, min_height=1, fill=False), (64, 36))
    small = Renderer(plain.with_knobs(render_scale=1.0, fill=False), (32, 18))  # a ray a pixel too
    assert half.passes == ["march", "upscale"] and half.march_size == (32, 18)
    half.render(2.0)
    small.render(2.0)
    assert half.stats().rays == 32 * 18  # a ray per rendered pixel
    want = linear_to_srgb(bilinear(srgb_to_linear(small.read()[..., :3].astype(float)), 36, 64))
    got = half.read()[..., :3].astype(float)
    assert got.shape == want.shape
    assert np.abs(got - want).mean() < 1.0  # 8-bit rounding of the small render, and half floats


def test_a_post_pass_samples_the_scaled_image_as_the_upscale_pass_would():
    """With a bloom of zero strength and no vignette the post pass only encodes: a scaled render then
    matches the same scene with no post pass, whose upscale pass resamples the image. The post
    pass does it in place of an upscale pass, so none runs."""
    base = load_scene("lattice").with_knobs(render_scale=0.5, min_height=1, fill=False)
    faint = dataclasses.replace(base, effects={**base.effects, "bloom_strength": 0.0, "vignette": False})
    bare = dataclasses.replace(base, effects={**base.effects, "bloom": False, "vignette": False})
    post, upscale = Renderer(faint, (64, 36)), Renderer(bare, (64, 36))
    assert post.passes == ["march", "post"] and upscale.passes == ["march", "upscale"]
    post.render(2.0)
    upscale.render(2.0)
    diff = np.abs(post.read()[..., :3].astype(int) - upscale.read()[..., :3])
    assert diff.max() <= 1  # the upscale pass rounds nothing to half floats on the way


def test_measure_reuses_the_profiled_renderer():
    low = next(v for v in variants(load_scene("lattice-lambert")) if v.name == "low")
    row, images = measure(low, (32, 18), (1.0, 2.0), None, frames=1, warmup=0)
    assert row["name"] == "low" and len(images) == 2 and row["flip"] == 0.0  # against itself


def test_anti_aliasing_lowers_the_error_against_the_supersampled_render():
    """On a small scene, each anti-aliasing mode gets closer to a 6x6-sample render of itself
    than one sample a pixel; adaptive refines a minority of the pixels."""
    scene = load_scene("lattice")
    size = (192, 108)

    def frame(**knobs):
        r = Renderer(scene.with_knobs(**knobs), size)
        r.render(2.0)
        return r.read(), r.stats()

    truth, _ = frame(antialias="full", samples=36)
    off, _ = frame(antialias="off")
    adaptive, stats = frame(antialias="adaptive", samples=4)
    full, _ = frame(antialias="full", samples=4)
    err = {
        name: image_error.errors(truth, im)["flip"]
        for name, im in (("off", off), ("adaptive", adaptive), ("full", full))
    }
    assert err["full"] < err["adaptive"] < err["off"], err
    share = stats.refined / (size[0] * size[1])
    assert 0.02 < share < 0.5, share  # measured 0.34 here, 0.15 at 640x360
