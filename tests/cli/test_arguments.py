"""Command-line values refused up front, each in one line with exit status 2: sizes that are not
WIDTHxHEIGHT in decimal digits, a window larger than the adapter renders, a frame cap rendercanvas
cannot pace, frames whose times fall past the renderer's range (render, profile, accuracy), and
output and scene names that name no file (each with a message about what was given)."""

from __future__ import annotations

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.errors import LatticeError
from wgpu_lattice.measure.accuracy import run_accuracy
from wgpu_lattice.measure.profile import run_profile
from wgpu_lattice.render import gpu
from wgpu_lattice.scene.model import load


def one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: ") and err.count("\n") == 1, err
    return err


def argument_error(capsys, command: str) -> str:
    """argparse's refusal: its usage, then one line naming the argument."""
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("usage: ") and lines[-1].startswith(f"wgpu-lattice {command}: error: argument ")
    return lines[-1]


# --- sizes (defect 13) ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "size, message",
    [
        ("-1x5", "size must be positive, got '-1x5'"),
        ("160_0x90", "size must look like 640x360, got '160_0x90'"),
        ("+64x36", "size must look like 640x360, got '+64x36'"),
    ],
)
@pytest.mark.parametrize("command", ["render", "run", "profile"])
def test_a_size_that_is_not_decimal_width_by_height_is_refused(tmp_path, capsys, command, size, message):
    argv = [command, "--size", size] + (["-o", str(tmp_path / "x.png")] if command == "render" else [])
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    assert message in argument_error(capsys, command)
    assert list(tmp_path.iterdir()) == []


# --- the window (defect 10) ----------------------------------------------------------------------


@pytest.mark.parametrize("size", ["20000x20000", "16385x10"])
def test_run_refuses_a_size_the_adapter_cannot_render_before_any_window(capsys, monkeypatch, size):
    monkeypatch.setenv("DISPLAY", ":12345")  # a display that is not there: the size is refused first
    limit = gpu.describe()["limits"]["max-texture-dimension-2d"]
    assert main(["run", "--size", size]) == 2
    assert f"error: size {size} is outside 1..{limit} for this adapter" in one_line(capsys)


@pytest.mark.parametrize("value", ["0.5", "0.999", "-1", "inf"])
def test_run_refuses_a_frame_cap_rendercanvas_cannot_pace(capsys, value):
    with pytest.raises(SystemExit) as exit_:
        main(["run", "--max-fps", value])
    assert exit_.value.code == 2
    assert argument_error(capsys, "run").endswith(
        f"argument --max-fps: must be 0 (uncapped) or a positive number of at least 1 frame a second, got {value}"
    )


def test_the_window_refuses_a_frame_cap_from_python_too():
    from wgpu_lattice.window.backend import WindowError, open_canvas

    with pytest.raises(WindowError, match="max_fps must be 0 .uncapped. or at least 1 frame a second"):
        open_canvas(None, (32, 18), 0.5)


# --- the last frame's time (defect 8) ------------------------------------------------------------


@pytest.mark.parametrize(
    "argv",
    [
        ["--time", "1e12", "--frames", "2"],
        ["--first", "100000000000000"],
        ["--time", "999999999999", "--fps", "0.01", "--frames", "2"],
    ],
)
def test_render_refuses_a_last_frame_past_the_time_range_before_rendering(tmp_path, capsys, argv):
    out = tmp_path / "f_%04d.png"
    assert main(["render", "--size", "16x8", "-q", "-o", str(out), *argv]) == 2
    assert "would be at time" in one_line(capsys)
    assert list(tmp_path.iterdir()) == []  # no partial series


def test_profile_refuses_frames_past_the_time_range_before_rendering():
    said = r"^the 2 frames measured, 1/60 s apart from 1000000000000.0 s, would end at 1000000000000.0167 s: a scene"
    with pytest.raises(LatticeError, match=said):
        run_profile(load("lattice"), (16, 8), frames=2, warmup=0, start_time=1e12, progress=False)


def test_profile_refuses_more_frames_than_the_time_range_holds(capsys):
    assert main(["profile", "--size", "16x8", "-q", "--frames", str(60 * 10**12)]) == 2
    assert "frames measured, 1/60 s apart from 0.0 s, would end at" in one_line(capsys)


def test_accuracy_times_its_rows_at_the_times_asked_and_refuses_one_it_cannot_take(tmp_path, capsys):
    """The rows' frames are at the times given, none past them: the last time the renderer takes
    is one the rounds can time; a clip past it is refused in one line before anything renders."""
    from wgpu_lattice.measure.rounds import Settings
    from wgpu_lattice.scene.limits import TIME_LIMIT

    got = run_accuracy(
        load("lattice"), (16, 8), (TIME_LIMIT,), sweeps={}, settings=Settings(max_rounds=2), progress=False
    )
    assert got["times"] == [TIME_LIMIT] and got["timing"]["rounds"] == 2
    report = tmp_path / "a.json"
    assert main(["accuracy", "--size", "16x8", "-q", "--time", "1e12", "--clip", "2", "--json", str(report)]) == 2
    said = one_line(capsys)
    assert "the 2 frames of each clip, 1/30 s apart from 1000000000000.0 s, would end at" in said
    assert not report.exists()
    with pytest.raises(LatticeError, match="time must be a finite number"):
        run_accuracy(load("lattice"), (16, 8), times=(2.0, float("nan")), sweeps={}, progress=False)


# --- output and scene names ------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, message",
    [
        ("", "the output name is empty: give a file name such as out.png"),
        (".png", "'.png' is only an extension: give a name before it, such as out.png"),
        (".MP4", "'.MP4' is only an extension: give a name before it, such as out.MP4"),
        ("{tmp}/d.png/", "ends in '/', so it names a folder: give a file name such as out.png"),
    ],
    ids=["empty", "only-an-extension", "only-an-extension-upper", "trailing-slash"],
)
def test_output_names_get_a_message_about_what_was_given(tmp_path, capsys, name, message):
    assert main(["render", "--size", "16x16", "-o", name.format(tmp=tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == f"wgpu-lattice: error: {message}\n" or (message in err and err.count("\n") == 1), err
    assert list(tmp_path.iterdir()) == []


def test_an_empty_scene_name_says_so(tmp_path, capsys):
    assert main(["render", "--scene", "", "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: the scene name is empty: give a built-in scene (")
    assert "lattice" in err and "folder" not in err


@pytest.mark.parametrize("option", ["--json", "--trace"])
def test_profile_outputs_get_the_same_checks(tmp_path, capsys, option):
    assert main(["profile", "--size", "16x16", option, ""]) == 2
    assert "the output name is empty" in capsys.readouterr().err
