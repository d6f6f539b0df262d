"""Which timestamps the pass times believe (render/timing.py): zero, empty and reversed spans, spans
longer than their frame and ticks too small are each rejected with a reason, pass by pass;
honest spans pass; lavapipe's compute timestamps, which miss the work, stay caught. And the
queue's timestamp period is read and recorded."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.render import gpu
from wgpu_lattice.render.timing import NOISE_MS, durations_ms, rejections, span_faults, trusted
from wgpu_lattice.scene.model import load as load_scene

# A frame as a GPU would time it: each pass's true GPU time, in ms, and each pass submitted alone
# on the wall clock (its GPU time plus a little launch and wait cost).
TRUE_MS = {"march": 0.9, "post": 0.15}
ISOLATED_MS = {"march": 0.95, "post": 0.2}
WALL_MS = 1.3  # the whole frame, encode to readable


def spans_of(durations_ms: dict[str, float], start_ns: int = 5_000_000_000, gap_ns: int = 20_000) -> dict:
    """(begin, end) ns of passes run one after the other from `start_ns`."""
    spans, t = {}, start_ns
    for name, ms in durations_ms.items():
        spans[name] = (t, t + round(ms * 1e6))
        t = spans[name][1] + gap_ns
    return spans


def check(spans: dict, isolated: dict = ISOLATED_MS, wall_ms: float = WALL_MS) -> dict[str, str]:
    """The reasons, as the profiler asks: the medians of one frame's durations, and the frame."""
    return rejections(durations_ms(spans), isolated, [(spans, wall_ms)])


def test_honest_spans_pass():
    spans = spans_of(TRUE_MS)
    assert check(spans) == {}
    assert trusted(durations_ms(spans), ISOLATED_MS, [(spans, WALL_MS)]) == (durations_ms(spans), "timestamp-query")
    # a pass far shorter than the wall clock's noise is let through, not judged on that noise
    assert rejections({"march": 0.9, "tiny": 0.002}, {"march": 0.95, "tiny": 0.002 + NOISE_MS / 2}) == {}


def test_all_zero_timestamps_are_rejected_with_a_reason():
    """All-zero compute timestamps: an open wgpu bug on Metal (gfx-rs/wgpu#9414)."""
    spans = dict.fromkeys(TRUE_MS, (0, 0))
    assert check(spans) == dict.fromkeys(TRUE_MS, "both timestamps are 0")
    assert trusted(durations_ms(spans), ISOLATED_MS, [(spans, WALL_MS)]) == (ISOLATED_MS, "isolated-wall-clock")
    # without the raw spans (the window's title has only medians) a 0 ms figure is caught too
    assert rejections(durations_ms(spans), ISOLATED_MS) == dict.fromkeys(TRUE_MS, "its timestamps span 0 ms")
    assert trusted(durations_ms(spans), ISOLATED_MS)[1] == "isolated-wall-clock"


def test_empty_and_reversed_spans_are_rejected_with_a_reason():
    spans = spans_of(TRUE_MS)
    begin = spans["post"][0]
    assert check({**spans, "post": (begin, begin)}) == {"post": "empty: it begins and ends on the same tick"}
    assert check({**spans, "post": (begin, begin - 250_000)}) == {"post": "it ends 0.250 ms before it begins"}
    assert check({**spans, "march": (0, spans["march"][1])}) == {"march": "a timestamp is 0"}


def test_ticks_ten_times_too_small_are_rejected_with_a_reason():
    """A period read wrong by 10: every span a tenth of the truth."""
    tenth = spans_of({name: ms / 10 for name, ms in TRUE_MS.items()})
    reasons = check(tenth)
    assert reasons == {
        "march": "its timestamps span 0.090 ms, under 20% of the 0.950 ms it takes alone",
        "post": "its timestamps span 0.015 ms, under 20% of the 0.200 ms it takes alone",
    }
    assert rejections(durations_ms(tenth), ISOLATED_MS)  # without the raw spans too
    assert trusted(durations_ms(tenth), ISOLATED_MS, [(tenth, WALL_MS)])[1] == "isolated-wall-clock"


def test_ticks_too_small_on_many_short_passes_show_in_their_sum():
    """Eight passes each too short for the wall clock to judge alone, read 10 times too small:
    their sum is judged by the same rule."""
    names = [f"bloom{k}" for k in range(8)]
    isolated = dict.fromkeys(names, 0.05)
    stamped = dict.fromkeys(names, 0.004)
    assert rejections({"bloom0": 0.004}, {"bloom0": 0.05}) == {}  # alone, within the noise
    assert rejections(stamped, isolated) == {
        "all passes": "their timestamps span 0.032 ms, under 20% of their 0.400 ms alone"
    }


def test_ticks_ten_times_too_large_outlast_the_frame():
    """A pass's GPU time cannot exceed its frame's wall time."""
    tenfold = spans_of({name: ms * 10 for name, ms in TRUE_MS.items()})
    assert check(tenfold) == {
        "march": "it spans 9.000 ms, more than its frame's 1.300 ms on the wall clock",
        "post": "it spans 1.500 ms, more than its frame's 1.300 ms on the wall clock",
    }
    # each pass inside the frame, but the passes from first to last outlast it
    apart = spans_of(TRUE_MS, gap_ns=2_000_000)
    faults = span_faults(apart, WALL_MS)
    assert faults == {"frame": "the passes span 3.050 ms, more than the frame's 1.300 ms wall time"}


def test_lavapipes_compute_timestamps_stay_caught():
    """What lavapipe shows, from 32x18 to 320x180: its compute pass's timestamps cover a few
    microseconds of work the wall clock sees take 0.3 to 22 ms; its raster pass is right."""
    seen = [
        ({"march": 0.004, "upscale": 0.053}, {"march": 0.31, "upscale": 0.119}),  # lattice-lambert 32x18
        ({"march": 0.026, "post": 0.341}, {"march": 1.122, "post": 0.439}),  # lattice 64x36
        ({"march": 0.027, "post": 5.39}, {"march": 21.63, "post": 3.74}),  # lattice 320x180
    ]
    for stamped, isolated in seen:
        assert list(rejections(stamped, isolated)) == ["march"], (stamped, isolated)


def test_the_timestamp_period_is_read_and_recorded(capsys, tmp_path):
    period = gpu.timestamp_period()
    assert period > 0
    if gpu.describe()["name"].startswith("llvmpipe"):
        assert period == 1.0  # lavapipe counts nanoseconds; wgpu's normaliser has nothing to do
    assert gpu.describe()["timestamp_period_ns"] == period
    assert main(["info"]) == 0
    assert f"period    {period:g} ns per resolved timestamp tick" in capsys.readouterr().out
    out = tmp_path / "p.json"
    assert main(["profile", "--size", "32x18", "--frames", "2", "--warmup", "0", "-q", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["adapter"]["timestamp_period_ns"] == period


def test_the_pass_timer_counts_in_the_queues_period():
    """Where the normaliser does not run, spans are ticks of the queue's period: the timer scales
    them to nanoseconds (a period of 2 ns reads spans twice as long), and the Renderer's spans
    come through it."""
    from wgpu_lattice.render.renderer import Renderer

    if not gpu.has_feature("timestamp-query"):
        pytest.skip("no timestamp-query")
    r = Renderer("lattice", (32, 18), timestamps=True)
    assert r.timer.period == gpu.timestamp_period()
    ticks = (np.arange(r.timer.count, dtype=np.uint64) * 1000 + 5).tobytes()
    ns = r.timer.spans(ticks)
    r.timer.period *= 2.0
    twice = r.timer.spans(ticks)
    for name, (begin, end) in ns.items():
        assert twice[name] == (2 * begin, 2 * end)
    frame = r.render(0.5, image=False)
    begin, end = r.pass_spans(frame)["march"]
    assert begin > 0 and end >= begin


def test_an_untrusted_pass_is_marked_in_the_table_the_json_and_the_trace():
    """A real profile whose march timestamps then read 0, as Metal's compute timestamps do: its
    (GPU) row says "untrusted" and why, with none of its figures; the shares are the wall rows';
    its trace spans carry trusted: false and the reason, the other pass's trusted: true."""
    from wgpu_lattice.measure.profile import format_table, run_profile

    if not gpu.has_feature("timestamp-query"):
        pytest.skip("no timestamp-query")
    filled = load_scene("lattice-lambert").with_knobs(min_height=1)  # two passes: march, refine
    # at 160x90 the march pass's wall time is well above an empty frame's, loaded or not (at 32x18 a
    # loaded machine's noise could take its share, which this test reads, to 0)
    prof = run_profile(filled, (160, 90), frames=3, warmup=1, progress=False, isolated_frames=1)
    for f in prof.frames:
        f.spans["march"] = (0, 0)
    data = prof.to_json()
    assert data["untrusted"]["march"] == "both timestamps are 0"
    assert data["timing"] == "isolated-wall-clock" and data["shares_of"] == "isolated wall times"
    rows = {line[:16].rstrip(): line[16:] for line in format_table(prof).splitlines()}
    assert rows["march (GPU)"] == "untrusted: both timestamps are 0"
    assert rows["march (wall)"].endswith("%") and not rows.get("refine (GPU)", "").endswith("%")
    spans = [e for e in prof.trace_events() if e.get("cat") == "gpu"]
    assert {e["name"] for e in spans} == {"march", "refine"}
    for e in spans:
        if e["name"] == "march":
            assert e["args"]["trusted"] is False and e["args"]["untrusted"] == "both timestamps are 0"
        else:
            assert e["args"]["trusted"] is ("refine" not in data["untrusted"])


def test_an_isolated_time_clamped_to_zero_vouches_for_nothing():
    """A pass alone that took no longer than the empty frame reads 0 ms: stamps a tenth of the
    truth (or a hundredth) were let through by it; now they are not believed."""
    stamped = {"march": 0.9, "post": 0.0015}
    isolated = {"march": 0.95, "post": 0.0}
    assert rejections(stamped, isolated) == {
        "post": "the wall clock cannot confirm its timestamps: alone it took no longer than an empty frame"
    }
    assert trusted(stamped, isolated) == (isolated, "isolated-wall-clock")
