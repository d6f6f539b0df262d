"""The overlay and the keys people expect, in a real window under Xvfb (tests/xwindow.py): `run`
says what it opened, the overlay is on screen where it is drawn (O hides it), [ and ] step the
pinned quality both ways, G adapts and ] then G returns to auto, an unknown key hints at H, a time
typed into T past the range is set at its end with one line, and Q quits with status 0 after it.
One window for all."""

import numpy as np
import pytest

from tests.xwindow import Window

SIZE = (320, 180)  # room for the status panel and a corner it leaves alone


@pytest.fixture(scope="module")
def window(display, tmp_path_factory):
    folder = tmp_path_factory.mktemp("overlay")
    w = Window(display, "--size", f"{SIZE[0]}x{SIZE[1]}", cwd=folder, overlay=True)
    yield w
    w.close()


def test_run_says_what_it_opened(window):
    window.wait_line(rf"^wgpu-lattice: opened lattice at {SIZE[0]}x{SIZE[1]} on \S.*: H for help$")


def test_the_overlay_is_on_screen_and_o_hides_it(window):
    window.toggle("space", r"paused at T = ")
    shown = window.still()
    window.key("o")
    window.wait(lambda: not np.array_equal(window.shot(), shown), 10, "the overlay to go")
    hidden = window.still()
    assert overlaid(shown, hidden) > 0.2, "no overlay in the top left corner"
    assert not moved(shown, hidden)[-20:, -40:].any(), "the overlay reached the bottom right corner"
    window.key("o")
    window.wait(lambda: overlaid(window.shot(), hidden) > 0.2, 10, "the overlay back")


def moved(a, b):
    return np.abs(a.astype(int) - b.astype(int)).max(axis=-1) > 8


def overlaid(a, b) -> float:
    """Share of the top left corner (where the status panel opens) that differs."""
    return float(moved(a, b)[:40, :120].mean())


def test_brackets_step_the_quality_both_ways(window):
    window.key("bracketleft")  # pinned at medium: the presets by cost
    window.wait_title(r"^wgpu-lattice: lattice \| low \|", 60)
    window.key("bracketright")
    window.wait_title(r"^wgpu-lattice: lattice \| medium \|", 60)
    window.key("bracketleft", "bracketleft")  # low, then it stays there: seed, slower, is off the keys
    window.wait_line(r"^wgpu-lattice: low is the cheapest preset on the keys$")
    window.wait_title(r"^wgpu-lattice: lattice \| low \|", 60)


def test_g_adapts_and_a_bracket_then_g_returns_to_auto(window):
    window.key("g")  # the pinned window adapts
    window.wait_title(r"\| auto scale [\d.]+", 60)
    window.key("bracketright")  # a rung up, and the governor's floor there
    window.wait_title(r"\| (scale [\d.]+( AA4)?) \(\1 up; G: auto\)", 60)
    window.key("g")
    window.wait_title(r"\| auto scale [\d.]+", 60)


def test_an_unknown_key_hints_at_h(window):
    window.key("x")
    window.wait_line(r"^wgpu-lattice: no key 'x' here: H for help$")


STATUS_LINE = (20, 12)  # the one line of status at this size: a click opens the status panel
T_FIELD = (120, 40)  # the middle of the status panel's T field, its first row


def test_a_time_typed_past_the_range_is_set_at_its_end_and_keys_still_work(window):
    """Open the status panel, double-click the T field, type 1e20 and Enter: one line, the time at
    the end of the range, and the field lets the keys go (Q, next, quits)."""
    if "paused" not in window.title():
        window.toggle("space", r"paused at T = ")
    window.wait_title(r"\| 64 samples", 60)  # converged: what changes on screen now is the overlay's
    line = window.still()
    window._x("mousemove", "--window", window.wid, *map(str, STATUS_LINE), "click", "1")
    window.wait(lambda: not np.array_equal(window.shot(), line), 10, "the status panel to open")
    panel = window.still()
    window._x("mousemove", "--window", window.wid, *map(str, T_FIELD))
    window.wait(lambda: not np.array_equal(window.shot(), panel), 10, "the T field lit under the pointer")
    lit = window.still()
    window._x("click", "--repeat", "2", "--delay", "80", "1")
    window.wait(lambda: not np.array_equal(window.shot(), lit), 10, "the T field to take the keys")
    window.still()  # (the keys typed next go to the field only once a frame has made it active)
    window.key("ctrl+a")
    window._x("windowfocus", "--sync", window.wid, "type", "--delay", "60", "1e20")
    window.key("Return")
    window.wait_line(r"^wgpu-lattice: error: T = 1e\+20 s is beyond \+-1e\+12 s: set to 1e\+12 s$", stream="err")
    window.wait_title(r"^wgpu-lattice: lattice \| .*T = 1000000000000\.0")  # no typed key went to the keys


def test_q_quits_with_status_0(window):
    window.key("q")
    assert window.proc.wait(timeout=10) == 0
