"""The window's quality governor (window/governor.py), driven by clocks instead of a window: slow
frames take the scale down, fast ones take it up, and noisy or alternating frames do not make it
pump between rungs."""

import itertools

from wgpu_lattice.window.governor import HOLD_S, LADDER, START, Governor


def drive(governor: Governor, frame_ms, frames: int, start: float = 0.0) -> list[int]:
    """Feed `frames` frames whose wall time is frame_ms(k, rung) ms; the rung after each."""
    now, rungs = start, []
    for k in range(frames):
        now += frame_ms(k, governor.setting) / 1000.0
        governor.frame(now)
        rungs.append(governor.rung)
    return rungs


def moves(rungs: list[int]) -> list[int]:
    return [b - a for a, b in itertools.pairwise(rungs) if b != a]


def test_slow_frames_take_the_scale_down_to_the_cheapest_and_say_so_once():
    said = []
    g = Governor(60, report=said.append)
    rungs = drive(g, lambda k, rung: 250.0, 200)
    assert rungs[-1] == 0 and g.setting.scale == LADDER[0].scale
    assert all(m == -1 for m in moves(rungs)) and len(moves(rungs)) == START
    assert said == [f"at its cheapest (scale {LADDER[0].scale:g}) and still 4 fps under its 60 fps budget"]
    assert "cheapest" in g.describe() and "scale 0.25" in g.describe()


def test_fast_frames_take_it_up_to_full_scale_and_anti_aliasing():
    g = Governor(60)
    rungs = drive(g, lambda k, rung: 2.0, 2000)
    assert rungs[-1] == len(LADDER) - 1 and g.knobs() == {
        "render_scale": 1.0,
        "min_height": 1,
        "antialias": "full",
        "samples": 4,
    }
    assert all(m == 1 for m in moves(rungs))


def test_it_steps_up_only_as_far_as_the_budget_allows():
    """Frames that cost 60 ms per traced sample a pixel: at 60 fps (16.7 ms) scale 0.45 (12.2 ms)
    fits and 0.55 (18.2 ms) does not; the governor climbs from the cheapest and stops at 0.45."""
    g = Governor(60, start=0)
    rungs = drive(g, lambda k, rung: 60.0 * rung.cost, 600)
    assert LADDER[rungs[-1]].scale == 0.45 and all(m == 1 for m in moves(rungs))


def test_a_budget_between_two_rungs_with_alternating_frames_does_not_pump():
    """Frames alternating 40% above and below a cost of 40 ms per traced sample a pixel (12.1 ms at
    scale 0.55, 19.6 at 0.7, a 16.7 ms budget; every other frame over it at 0.55): from the
    cheapest it climbs to 0.55 and stays there for the rest of 3000 frames."""
    g = Governor(60, start=0)
    rungs = drive(g, lambda k, rung: 40.0 * rung.cost * (1.4 if k % 2 else 0.6), 3000)
    assert LADDER[rungs[-1]].scale == 0.55 and all(m == 1 for m in moves(rungs))


def test_a_rung_that_fails_after_a_step_up_is_tried_less_and_less_often():
    """A rung far dearer than its estimate (scale 0.7 costs 30 ms where 0.55 costs 5): each step
    up to it is undone, and the next try waits twice as long, so over 64 s of frames at most
    five tries, and nine tenths of the frames at 0.55."""
    g = Governor(60)
    rungs = drive(g, lambda k, rung: 30.0 if rung.scale >= 0.7 else 5.0, 12800)
    ups = [m for m in moves(rungs) if m == 1]
    assert 1 <= len(ups) <= 5 and max(rungs) == START + 1
    assert rungs.count(START) > 0.9 * len(rungs)


def test_a_clock_that_alternates_slow_and_fast_frames_moves_one_way():
    """Wall times that alternate 8 and 30 ms whatever the rung: the median of each window is over
    the 16.7 ms budget, so it steps down and never back up (no oscillation)."""
    g = Governor(60)
    rungs = drive(g, lambda k, rung: 30.0 if k % 2 else 8.0, 1000)
    assert moves(rungs) and all(m == -1 for m in moves(rungs))


def test_it_holds_after_each_change():
    """Between two moves at least HOLD_S seconds of frames pass."""
    g = Governor(60)
    now, changed = 0.0, []
    for _ in range(300):
        now += 0.2
        if g.frame(now):
            changed.append(now)
    assert len(changed) == START
    assert all(b - a >= HOLD_S for a, b in itertools.pairwise(changed))


def test_trusted_gpu_times_decide_the_step_up():
    """Vsync holds the wall time at the budget, where no step up can show it fits; trusted GPU
    times of 3 ms a frame take it up."""
    g = Governor(60)
    now = 0.0
    for _ in range(300):
        now += 1 / 60
        g.frame(now, gpu_ms=3.0 * g.setting.cost / LADDER[START].cost)
    assert g.rung > START
    h = Governor(60)
    drive(h, lambda k, rung: 1000 / 60, 300)
    assert h.rung == START


def test_a_floor_keeps_it_from_falling_and_a_ceiling_from_climbing_until_auto():
    g = Governor(60)
    assert g.go(START + 2, 0.0, floor=START + 2) and g.describe().startswith(f"{LADDER[START + 2].label()} (")
    rungs = drive(g, lambda k, rung: 250.0, 200, start=1.0)
    assert set(rungs) == {START + 2} and not g.cheapest
    g.auto()
    rungs = drive(g, lambda k, rung: 250.0, 200, start=100.0)
    assert rungs[-1] == 0 and g.describe().startswith("auto ")
    g.go(1, 200.0, ceiling=1)
    rungs = drive(g, lambda k, rung: 2.0, 2000, start=201.0)
    assert set(rungs) == {1} and "up to scale" in g.describe()


def test_it_keeps_each_rungs_time_until_told_to_forget_them():
    g = Governor(60)
    drive(g, lambda k, rung: 250.0, 200)
    assert g.measured and all(ms == 250.0 for ms in g.measured.values()) and g.estimate_ms(START) == 250.0
    g.forget_costs()
    assert g.measured == {} and g.estimate_ms(START) is None


def test_a_rung_that_does_not_build_sends_it_back_and_no_higher_until_the_size_changes():
    """A window too small for the grid's loops at scale 1 (edge_samples 4 of max_steps 20,000):
    the rung it moved up to failed to build, so it is back where it was and stays there while
    frames are fast; another size or scene (forget_costs) lets it try again."""
    g = Governor(60)
    drive(g, lambda k, rung: 2.0, 200)  # fast: up a rung at least
    before = g.rung - 1
    g.refused(before)
    assert g.rung == before
    rungs = drive(g, lambda k, rung: 2.0, 400, start=100.0)
    assert set(rungs) == {before}
    g.forget_costs()
    assert max(drive(g, lambda k, rung: 2.0, 400, start=200.0)) > before


def test_a_broken_file_holds_the_rung_until_it_is_reloaded_and_a_key_lifts_a_cap():
    """A move a broken file refused (not a size's limit): back, and no move either way while
    the file is broken (each try would say the same error again); a reload lets it move. A
    quality key asks for a rung above the cap: tried again."""
    g = Governor(60)
    drive(g, lambda k, rung: 2.0, 200)
    before = g.rung - 1
    g.refused(before, limit=False)
    assert g.stuck and set(drive(g, lambda k, rung: 250.0, 400, start=100.0)) == {before}
    g.forget_costs()
    assert not g.stuck and min(drive(g, lambda k, rung: 250.0, 400, start=200.0)) < before
    r = g.rung
    g.go(r + 1, 300.0)
    g.refused(r)  # a rung up that does not build at this size: capped below it
    assert g.buildable == r == g.rung
    g.go(r + 1, 301.0)  # a quality key asks for it: tried again
    assert g.rung == r + 1 and g.buildable >= r + 1 and not g.stuck
