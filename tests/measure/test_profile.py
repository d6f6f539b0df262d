"""The profiler (`wgpu-lattice profile`, measure/profile.py): its JSON, table and trace, timings that fit
inside the wall time, and the fallback to the wall clock where timestamps cannot be trusted."""

import json
import re

import pytest

from wgpu_lattice import load_scene
from wgpu_lattice.cli import main
from wgpu_lattice.measure.profile import run_profile
from wgpu_lattice.render import gpu

SIZE = (64, 36)
SUMMARY_KEYS = {"min_ms", "median_ms", "p95_ms", "max_ms"}


@pytest.fixture(scope="module")
def profile_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("profile")
    code = main(
        [
            "profile",
            "--size",
            "64x36",
            "--frames",
            "6",
            "--warmup",
            "1",
            "-q",
            "--json",
            str(d / "p.json"),
            "--trace",
            str(d / "t.json"),
        ]
    )
    assert code == 0
    return json.loads((d / "p.json").read_text()), json.loads((d / "t.json").read_text())


def test_json_schema(profile_files):
    data, _ = profile_files
    assert {"adapter", "scene", "size", "quality", "frames", "passes", "frame_wall_ms", "mean_steps"} <= set(data)
    assert data["scene"] == "lattice" and data["size"] == list(SIZE) and data["frames"] == 6
    assert isinstance(data["quality"], str) and data["adapter"]["name"]
    assert set(data["frame_wall_ms"]) == SUMMARY_KEYS
    assert set(data["passes"]) == {"march", "refine", "post"}  # below 360 rows the default refines edges
    for s in data["passes"].values():
        assert set(s) == SUMMARY_KEYS
    if gpu.has_feature("timestamp-query"):
        assert data["timing"] in ("timestamp-query", "isolated-wall-clock")
        assert set(data["timestamp_passes"]) == {"march", "refine", "post"}
    assert data["mean_steps"] > 1


def test_timings_positive_and_within_wall_time(profile_files):
    data, _ = profile_files
    wall = data["frame_wall_ms"]
    assert 0 < wall["min_ms"] <= wall["median_ms"] <= wall["p95_ms"] <= wall["max_ms"]
    # a pass timed alone on the wall clock is its frame less an empty frame's time: one far below
    # the clock's noise (the post pass at 64x36 on a loaded machine) can read 0, never less; the
    # march pass, the frame's work, is always there
    for s in data["passes"].values():
        assert 0 <= s["min_ms"] <= s["median_ms"] <= s["p95_ms"] <= s["max_ms"]
    assert data["passes"]["march"]["median_ms"] > 0
    # the timed passes of a frame cannot add up to more than its wall time
    assert sum(s["median_ms"] for s in data["timestamp_passes"].values()) <= wall["max_ms"]
    for s in data["isolated_wall_ms"].values():
        assert s["min_ms"] >= 0 and s["median_ms"] <= wall["max_ms"] * 1.5
    assert data["isolated_wall_ms"]["march"]["median_ms"] > 0


def test_each_frame_passes_fit_inside_its_wall_time():
    prof = run_profile("lattice", SIZE, frames=4, warmup=1, progress=False, isolated_frames=1)
    assert prof.inconsistent_frames() == 0
    for f in prof.frames:
        assert f.wall_ns >= f.encode_ns > 0


def test_trace_parses_and_has_both_tracks(profile_files):
    data, trace = profile_files
    events = trace["traceEvents"]
    names = {(e["pid"], e["name"]) for e in events if e["ph"] == "X"}
    assert (2, "encode+submit") in names and (2, "wait") in names
    if data["timestamp_passes"]:
        assert (1, "march") in names and (1, "post") in names
    for e in events:
        if e["ph"] == "X":
            assert e["dur"] >= 0 and e["ts"] >= 0
    tracks = {e["args"]["name"] for e in events if e["ph"] == "M" and e["name"] == "process_name"}
    assert tracks == {"GPU", "CPU"}


def test_wall_clock_fallback(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert (
        main(["profile", "--size", "32x18", "--frames", "3", "--warmup", "0", "-q", "--wall-clock", "--json", str(out)])
        == 0
    )
    text = capsys.readouterr().out
    assert "wall clock per submitted frame only" in text
    data = json.loads(out.read_text())
    assert data["timing"] == "wall-clock" and data["timestamp_passes"] == {}
    assert set(data["passes"]) == {"march", "refine", "post"}  # each pass alone, on the wall clock
    assert data["frame_wall_ms"]["median_ms"] > 0


def test_adapter_without_timestamps_falls_back(monkeypatch):
    """An adapter without timestamp-query: the Renderer makes no query set, profile says why."""
    from wgpu_lattice.measure import profile

    monkeypatch.setattr(gpu, "has_feature", lambda name: False)
    prof = run_profile("lattice", (32, 18), frames=2, warmup=0, progress=False, isolated_frames=1)
    assert prof.renderer.timer is None
    table = profile.format_table(prof)
    assert "this adapter has no timestamp-query" in table
    assert prof.to_json()["timing"] == "wall-clock"


def test_undercount_rule():
    from wgpu_lattice.render.timing import rejections

    assert rejections({"march": 0.05, "post": 27.0}, {"march": 135.0, "post": 27.5})  # lavapipe
    assert rejections({"march": 0.05}, {"march": 0.3})  # a sixth of a pass the wall clock can time
    assert not rejections({"march": 0.004}, {"march": 0.03})  # a pass within the wall clock's noise
    assert not rejections({"march": 13.0}, {"march": 15.9})


def test_lavapipe_compute_timestamps_are_caught_and_its_raster_pass_is_not():
    """Lavapipe at a small size, pass by pass: a compute pass of one dispatch (the march pass
    without the cone pass before it) gets timestamps that miss its work, and they are rejected,
    with the reason; the post pass's (raster, right on lavapipe) are not, and the fixed cost of a
    submit-and-wait does not make them look wrong."""
    from wgpu_lattice.measure import profile

    if not gpu.has_feature("timestamp-query") or not gpu.describe()["name"].startswith("llvmpipe"):
        pytest.skip("lavapipe's timestamps")
    scene = load_scene("lattice").with_knobs(cone=False, fill=False)  # one dispatch: no fill pass either
    prof = run_profile(scene, (160, 90), frames=6, warmup=1, progress=False, isolated_frames=3)
    reasons = prof.rejections()
    assert list(reasons) == ["march"], (reasons, prof.check_inputs()[:2])
    assert "under 20% of the" in reasons["march"]
    assert prof.timing_source() == "isolated-wall-clock"
    assert prof.to_json()["timestamp_rejections"] == reasons
    table = profile.format_table(prof)  # the known-bad row is marked, never shown as a time
    assert re.search(r"^march \(GPU\) +untrusted: its timestamps span [\d.]+ ms, under 20% of the", table, re.M)
    assert re.search(r"^post \(GPU\) +[\d.]+ ", table, re.M)


def test_trusted_says_where_the_pass_times_come_from():
    """One rule for the profiler and the window: timestamps only where the wall clock agrees."""
    from wgpu_lattice.render.timing import trusted

    isolated = {"march": 135.0, "post": 27.5}
    assert trusted({"march": 0.05, "post": 27.0}, isolated) == (isolated, "isolated-wall-clock")  # lavapipe
    assert trusted(None, isolated) == (isolated, "wall-clock")
    stamped = {"march": 130.0, "post": 27.0}
    assert trusted(stamped, isolated) == (stamped, "timestamp-query")


def test_table_names_the_real_repeat_count():
    from wgpu_lattice.measure import profile

    prof = run_profile("lattice-lambert", (32, 18), frames=2, warmup=0, progress=False, isolated_frames=1, repeats=2)
    assert "the least of 2 tries" in profile.format_table(prof)


def test_one_right_pass_does_not_vouch_for_a_wrong_one():
    """Lavapipe at render scale 0.5: the post pass is timed right, march and upscale read ~0."""
    from wgpu_lattice.render.timing import rejections

    stamped = {"march": 0.01, "upscale": 0.01, "post": 19.2}
    assert rejections(stamped, {"march": 31.4, "upscale": 2.3, "post": 17.5})


def test_a_profile_without_warmup_says_it_includes_first_frame_costs(capsys):
    """One frame and no warm-up: the figures are the first frame's, compilation and all."""
    assert main(["profile", "--size", "32x18", "--frames", "1", "--warmup", "0", "-q"]) == 0
    out = capsys.readouterr().out
    assert "no warm-up frames, so these figures include the first frame's one-off costs" in out
    assert "pipeline compilation" in out
    assert main(["profile", "--size", "32x18", "--frames", "1", "--warmup", "1", "-q"]) == 0
    assert "one-off costs" not in capsys.readouterr().out


def test_the_json_records_the_warmup(tmp_path):
    from wgpu_lattice.measure.profile import run_profile

    prof = run_profile("lattice", (32, 18), frames=1, warmup=2, progress=False, isolated_frames=1)
    assert prof.to_json()["warmup"] == 2


def test_shares_add_up_to_100_among_one_kind_of_row(profile_files):
    """The share column is each reported pass's part of the reported passes' summed medians:
    the GPU rows among themselves where the timestamps are believed, else the wall rows."""
    data, _ = profile_files
    assert set(data["shares"]) == set(data["passes"])
    assert sum(data["shares"].values()) == pytest.approx(100.0, abs=0.1)
    total = sum(s["median_ms"] for s in data["passes"].values())
    for name, share in data["shares"].items():
        assert share == pytest.approx(100.0 * data["passes"][name]["median_ms"] / total)
    assert data["shares_of"] == ("timestamps" if data["timing"] == "timestamp-query" else "isolated wall times")


def test_the_table_shares_add_up_and_say_which_rows():
    from wgpu_lattice.measure import profile

    prof = run_profile("lattice-lambert", (32, 18), frames=3, warmup=1, progress=False, isolated_frames=1)
    table = profile.format_table(prof)
    kind = "(GPU)" if prof.timing_source() == "timestamp-query" else "(wall)"
    shared = [line for line in table.splitlines() if line.endswith("%") and not line.startswith("warning")]
    assert shared and all(line[: profile.LABEL].rstrip().endswith(kind) for line in shared), table
    assert sum(float(line.rsplit(None, 1)[1][:-1]) for line in shared) == pytest.approx(100.0, abs=0.1)
    assert f"share: of the summed medians of the {kind} rows only" in table


def test_the_trace_has_one_frame_slice_per_frame_and_flags_each_gpu_span(profile_files):
    data, trace = profile_files
    events = [e for e in trace["traceEvents"] if e["ph"] == "X"]
    threads = {(e["pid"], e["tid"]): e["args"]["name"] for e in trace["traceEvents"] if e["name"] == "thread_name"}
    frames = [e for e in events if threads[(e["pid"], e["tid"])] == "frames"]
    assert [e["args"]["frame"] for e in frames] == list(range(data["frames"]))
    encodes = {e["args"]["frame"]: e for e in events if e["name"] == "encode+submit"}
    for e in frames:  # a frame's slice runs from its encoding to its results being readable
        assert e["ts"] == encodes[e["args"]["frame"]]["ts"] and e["dur"] >= encodes[e["args"]["frame"]]["dur"]
    spans = [e for e in events if e["cat"] == "gpu"]
    if gpu.has_feature("timestamp-query"):
        assert len(spans) == data["frames"] * len(data["timestamp_passes"])
    for e in spans:
        assert e["args"]["trusted"] is (e["name"] not in data["untrusted"])
        assert ("untrusted" in e["args"]) is (not e["args"]["trusted"])


def test_compile_time_is_a_figure_of_its_own():
    """A scene whose march pipeline this process has not compiled: the set-up reports it compiled,
    with the time the Renderer took and the first frame's, apart from the measured frames."""
    from wgpu_lattice.measure import profile

    gpu.device()  # opened before, as by any earlier test
    scene = load_scene("lattice-lambert").with_knobs(thick_steps=7, max_steps=97)  # constants seen nowhere else
    prof = run_profile(scene, (32, 18), frames=2, warmup=1, progress=False, isolated_frames=1)
    setup = prof.to_json()["setup"]
    assert setup["pipelines_compiled"] >= 1 and setup["pipelines_ms"] > 0 and setup["first_frame_ms"] > 0
    assert setup["device_opened"] is False and 0 <= setup["device_ms"] < setup["pipelines_ms"]
    parts = setup["device_ms"] + setup["pipelines_ms"] + setup["first_frame_ms"]
    assert setup["total_ms"] == pytest.approx(parts)
    table = profile.format_table(prof)
    assert re.search(r"^set-up   \d+ ms: device open already, Renderer \d+ ms \(\d+ pipelines? compiled", table, re.M)
    trace = prof.trace_events()
    stages = [e["name"] for e in trace if e.get("cat") == "setup"]
    assert stages == ["open device", "Renderer (pipelines)", "first frame"]
    first_frame = next(e for e in trace if e.get("cat") == "frame")
    assert all(e["ts"] + e["dur"] <= first_frame["ts"] + 1e-3 for e in trace if e.get("cat") == "setup")


def test_the_json_holds_every_isolated_try_and_the_check_can_be_applied_again(profile_files):
    data, _ = profile_files
    tries, repeats = data["isolated_tries_ms"], 3  # timing.REPEATS tries of each, per isolated frame
    assert set(tries) == {"empty frame", *data["isolated_wall_ms"]}
    count = len(tries["empty frame"])
    assert count % repeats == 0 and all(len(v) == count for v in tries.values())
    for name, s in data["isolated_wall_ms"].items():  # each isolated frame's figure, from its tries
        figures = [
            max(min(tries[name][k : k + repeats]) - min(tries["empty frame"][k : k + repeats]), 0.0)
            for k in range(0, count, repeats)
        ]
        assert min(figures) == pytest.approx(s["min_ms"]) and max(figures) == pytest.approx(s["max_ms"])
