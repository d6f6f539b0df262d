"""benchmarks/common.py, the helper every benchmark script shares: the rounds take turns, a
variant's figure is the median of its rounds' least times, and the JSON opens as the scripts' do."""

import json

from benchmarks import common


def test_rounds_take_turns_between_the_variants():
    assert common.turn_order(["a", "b", "c"], 2) == [(0, "a"), (0, "b"), (0, "c"), (1, "a"), (1, "b"), (1, "c")]
    ran = []
    common.take_turns({name: (lambda name=name: ran.append(name) or 1.0) for name in "ab"}, rounds=3, tries=2)
    assert ran == ["a", "a", "b", "b"] * 3


def test_the_figure_is_the_median_over_rounds_of_each_rounds_least_time():
    # made-up timings, in the order they are taken: per round, a's two tries, then b's two
    times = iter([5.0, 3.0, 9.0, 8.0,  # round 0: least 3 and 8
                  4.0, 7.0, 2.0, 6.0,  # round 1: least 4 and 2 (b was lucky once)
                  9.0, 6.0, 7.0, 9.5])  # round 2: least 6 and 7  # fmt: skip
    variants = {"a": lambda: next(times), "b": lambda: next(times)}
    assert common.take_turns(dict(variants), rounds=3, tries=2) == {"a": [3.0, 4.0, 6.0], "b": [8.0, 2.0, 7.0]}
    times = iter([5.0, 3.0, 9.0, 8.0, 4.0, 7.0, 2.0, 6.0, 9.0, 6.0, 7.0, 9.5])
    assert common.timed_in_turns(variants, rounds=3, tries=2) == {"a": 4.0, "b": 7.0}
    assert common.median_of_least([10.0, 1.0, 2.0, 30.0]) == 6.0  # an even count: the middle two's mean


def test_the_json_opens_with_the_adapter_then_the_machine(tmp_path):
    adapter = {"name": "llvmpipe", "backend": "Vulkan", "type": "CPU"}
    report = common.report(adapter, size=[32, 18], rows=[{"ms": float("nan")}])
    out = common.write_json(tmp_path / "deep" / "x.json", report, say=False)
    data = json.loads(out.read_text())
    assert list(data) == ["adapter", "machine", "size", "rows"]
    assert data["adapter"] == adapter and data["machine"]["cpus"] > 0 and len(data["machine"]["load_average"]) == 3
    assert data["rows"] == [{"ms": None}]  # NaN is not JSON: null


def test_the_table_lines_up_its_columns_and_marks_a_missing_value():
    text = common.table([("row", "<6"), ("ms", "8.2f"), ("FLIP", "8.4f")], [("seed", 12.345, 0.1), ("high", 3.0, None)])
    assert text.splitlines() == ["row         ms    FLIP", "seed     12.35  0.1000", "high      3.00       -"]
    assert common.markdown(["a", "b"], [["1", "2"]]).splitlines() == ["| a | b |", "|---|---|", "| 1 | 2 |"]


def test_the_shared_arguments_parse_as_the_scripts_take_them(tmp_path):
    p = common.parser("A benchmark.\n\nMore.", "x.json")
    common.add_sizes(p, ["640x360"])
    common.add_rounds(p, 5)
    common.add_times(p)
    common.add_quiet(p)
    args = p.parse_args([])
    assert args.out == common.RESULTS / "x.json" and args.sizes == [(640, 360)] and args.rounds == 5
    assert args.times == [2.0, 30.0] and not args.quiet
    args = p.parse_args(["--sizes", "32x18", "64x36", "--rounds", "1", "-q", "--out", str(tmp_path / "y.json")])
    assert args.sizes == [(32, 18), (64, 36)] and args.rounds == 1 and args.quiet and args.out == tmp_path / "y.json"
