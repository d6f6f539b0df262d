"""--set section.key=value: a scene file's value from the command line, applied as the file's own
would be (the same pixels) and refused as the file's would be (the same words, at `--set`)."""

import imageio.v3 as iio
import numpy as np
import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import builtin_dir, load, source_file
from wgpu_lattice.scene.settings import Settled, parse

LATTICE = (builtin_dir() / "lattice.toml").read_text()
SIZE = ["--size", "48x27"]
COMMANDS = {
    "render": ["render", "-o", "x.png", "-q"],
    "run": ["run", "--frames", "1"],
    "profile": ["profile", "--frames", "1", "--warmup", "0", "-q"],
    "accuracy": ["accuracy", "--time", "1", "--knob", "samples=1", "--frames", "1", "-q"],
}


def _lattice_with(tmp_path, lines: str):
    """The built-in lattice's file with `lines` added to its [geometry] table."""
    path = tmp_path / "mine.toml"
    path.write_text(LATTICE.replace('kind = "lattice"\n', f'kind = "lattice"\n{lines}'))
    return path


def _pixels(tmp_path, *args) -> np.ndarray:
    out = tmp_path / f"{len(list(tmp_path.iterdir()))}.png"
    assert main(["render", *SIZE, "-q", *args, "-o", str(out)]) == 0
    return iio.imread(out)


def test_a_set_value_renders_as_the_file_s_own(tmp_path, capsys):
    mine = _lattice_with(tmp_path, "twist = 0.7\nouter_thickness = 0.04\n")
    given = _pixels(tmp_path, "--set", "geometry.twist=0.7", "--set", "geometry.outer_thickness=0.04")
    assert np.array_equal(given, _pixels(tmp_path, "--scene", str(mine)))
    assert not np.array_equal(given, _pixels(tmp_path))  # the settings changed the picture


def test_a_set_value_wins_over_the_file_s(tmp_path, capsys):
    wrong = _lattice_with(tmp_path, "twist = 9.0\n")
    assert np.array_equal(
        _pixels(tmp_path, "--scene", str(wrong), "--set", "geometry.twist=0.7"),
        _pixels(tmp_path, "--scene", str(_lattice_with(tmp_path, "twist = 0.7\n"))),
    )


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize(
    "given, line",
    [("geometry.twist=9", "twist = 9"), ("view.mode=normal", 'mode = "normal"'), ("geometry.twsit=1", "twsit = 1")],
    ids=["range", "choice", "unknown"],
)
def test_a_bad_set_value_is_refused_as_the_file_s_would_be(tmp_path, monkeypatch, capsys, command, given, line):
    monkeypatch.chdir(tmp_path)
    section = given.split(".")[0]
    (tmp_path / "mine.toml").write_text(f"[{section}]\n{line}\n")
    assert main([*COMMANDS[command], *SIZE, "--scene", "mine.toml"]) == 2
    in_file = capsys.readouterr().err.split("\n")[0].removeprefix("wgpu-lattice: error: mine.toml:2:")
    detail = in_file.partition(": ")[2]
    assert detail, in_file
    assert main([*COMMANDS[command], *SIZE, "--set", given]) == 2
    assert capsys.readouterr().err == f"wgpu-lattice: error: --set {given}: {detail}\n"


@pytest.mark.parametrize("given", ["twist", "geometry.twist=", "=1", "a.b.c=1"])
def test_a_set_that_is_no_key_and_value_is_a_usage_error(capsys, given):
    with pytest.raises(SystemExit) as exit_:
        main(["render", "--set", given])
    assert exit_.value.code == 2
    assert "argument --set: expected section.key=value, such as geometry.twist=0.5" in capsys.readouterr().err


def test_values_are_read_as_toml_and_a_bare_word_as_text():
    assert [parse(t).value for t in ("a.b=0.5", "a.b=64", "a.b=false", 'a.b="x y"', "a.b=normals")] == [
        0.5, 64, False, "x y", "normals",
    ]  # fmt: skip
    assert parse("time=3").key == "time"


def test_the_window_shows_and_reloads_the_set_scene(tmp_path):
    source = Settled(source_file("lattice"), [parse("geometry.twist=0.7"), parse("effects.bloom=false")])
    assert load(source).geometry["twist"] == 0.7
    window = offscreen_window(source, (32, 18))
    window.canvas.draw()
    scene = window.renderer.scene
    assert (scene.name, scene.geometry["twist"], scene.effects["bloom"]) == ("lattice", 0.7, False)
    assert window.rebuild() is True  # as --watch reloads it: the settings again over the file
    assert (window.renderer.scene.geometry["twist"], window.renderer.scene.effects["bloom"]) == (0.7, False)


def test_a_switch_away_and_back_keeps_the_set_values():
    """`run --set` over a built-in scene: its number key after another scene's gives the scene with
    the settings again, not the built-in's own values."""
    source = Settled(source_file("lattice"), [parse("geometry.twist=0.7")])
    window = offscreen_window(source, (32, 18))
    window.canvas.draw()
    for key in ("2", "1"):  # sdf-slice, then lattice again
        window.on_key({"event_type": "key_down", "key": key, "modifiers": ()})
        window.canvas.draw()
        window.canvas.draw()  # a switch builds after its "compiling" frame
    scene = window.renderer.scene
    assert (scene.name, scene.geometry["twist"]) == ("lattice", 0.7)
