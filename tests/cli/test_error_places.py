"""One error format from every command and the Python API: a WGSL error, a TOML syntax error and a
scene file's wrong value each name file:line:column and show that line with a caret under it."""

import pytest

import wgpu_lattice
from tests.window.offscreen import offscreen_window
from wgpu_lattice.cli import main
from wgpu_lattice.errors import Place, excerpt, located
from wgpu_lattice.render.shader_error import ShaderError
from wgpu_lattice.scene.model import SceneError

VALUE = ('description = "mine"\n\n[geometry]\ntwist = 9.0\n', "mine.toml:4:9: geometry.twist = 9.0: out of range")
SYNTAX = ("[geometry]\ntwist 9\n", "mine.toml:2:7: TOML syntax error: Expected '=' after a key")
UNKNOWN = ("[camera]\nfov = 70\n\n[effects]\nblom = true\n", "mine.toml:5:1: unknown key effects.'blom' (did you")
INLINE = ("geometry = { kind = 'lattice', twist = 9.0 }\n", "mine.toml:1:40: geometry.twist = 9.0: out of range")
CASES = {"value": VALUE, "syntax": SYNTAX, "unknown": UNKNOWN, "inline": INLINE}
# a field file that lacks the `;` at the end of line 2 (naga names 3:1, at the `}`)
BROKEN_WGSL = "fn sdf(p: vec3f, time: f32) -> f32 {\n    return length(p - vec3f(0.0, 0.0, 3.0)) - 1.0\n}\n"
WGSL_LINES = [
    'ball.wgsl:2:50: expected `;`, found "}"',
    "  2 | return length(p - vec3f(0.0, 0.0, 3.0)) - 1.0",
    "    |                                              ^",
]
COMMANDS = {
    "render": ["render", "--size", "16x9", "-o", "x.png", "-q"],
    "run": ["run", "--size", "16x9", "--frames", "1"],
    "profile": ["profile", "--size", "16x9", "--frames", "1", "--warmup", "0", "-q"],
    "accuracy": ["accuracy", "--size", "16x9", "--time", "1", "--knob", "samples=1", "--frames", "1", "-q"],
}


def _scene(tmp_path, text: str):
    path = tmp_path / "mine.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("case", CASES)
def test_every_command_names_the_scene_file_s_place(tmp_path, monkeypatch, capsys, command, case):
    text, first = CASES[case]
    monkeypatch.chdir(tmp_path)
    _scene(tmp_path, text)
    assert main([*COMMANDS[command], "--scene", "mine.toml"]) == 2
    lines = capsys.readouterr().err.rstrip("\n").split("\n")
    assert len(lines) == 3 and lines[0].startswith(f"wgpu-lattice: error: {first}"), lines
    line, column = map(int, first.split(":")[1:3])
    assert lines[1] == f"  {line} | {text.split(chr(10))[line - 1].strip()}" and lines[2].endswith("^"), lines
    assert lines[2].index("^") - lines[1].index("|") == column + 1, lines  # under the column


@pytest.mark.parametrize("case", CASES)
def test_the_python_api_s_error_says_the_same(tmp_path, case):
    text, first = CASES[case]
    with pytest.raises(SceneError) as caught:
        wgpu_lattice.load_scene(_scene(tmp_path, text))
    lines = str(caught.value).split("\n")
    assert lines == caught.value.lines() and len(lines) == 3 and lines[0].startswith(f"{tmp_path}/{first}"), lines
    assert caught.value.place.line == int(first.split(":")[1])


def _ball(tmp_path):
    (tmp_path / "ball.wgsl").write_text(BROKEN_WGSL)
    return _scene(tmp_path, '[geometry]\nwgsl = "ball.wgsl"\n')


@pytest.mark.parametrize("command", ["render", "profile", "accuracy"])
def test_every_command_names_the_broken_wgsl_line(tmp_path, monkeypatch, capsys, command):
    monkeypatch.chdir(tmp_path)
    _ball(tmp_path)
    assert main([*COMMANDS[command], "--scene", "mine.toml"]) == 2
    said = capsys.readouterr().err.rstrip("\n").split("\n")
    assert said == [f"wgpu-lattice: error: {WGSL_LINES[0]}", *WGSL_LINES[1:]]


def test_the_window_and_the_python_api_name_the_broken_wgsl_line(tmp_path, monkeypatch):
    """`run` raises the first build's error as the command line prints it (cli: err.lines())."""
    monkeypatch.chdir(tmp_path)
    scene = _ball(tmp_path)
    with pytest.raises(ShaderError) as caught:
        wgpu_lattice.Renderer(str(scene), (16, 9))
    assert caught.value.lines() == WGSL_LINES and str(caught.value) == "\n".join(WGSL_LINES)
    with pytest.raises(ShaderError) as caught:
        window = offscreen_window(str(scene), (16, 9))
        window.canvas.draw()
    assert caught.value.lines() == WGSL_LINES


def test_a_long_or_indented_line_keeps_its_caret_under_the_place():
    long = "x = " + "1 + " * 100 + "oops"  # the place is past the shown width
    shown = excerpt(Place("f.wgsl", 7, len(long) - 3, long))
    assert shown[0].startswith("  7 | ...") and len(shown[0]) < 120
    assert shown[1].index("^") == shown[0].index("oops")
    assert excerpt(Place("f.wgsl", 12, 10, "\t    let x = 1")) == ["  12 | let x = 1", "     |     ^"]  # under "x"
    assert excerpt(Place("f.toml", 2, 9, "speed = ")) == ["  2 | speed =", "    |         ^"]  # past the end
    assert excerpt(Place("f.toml", None, None, "")) == [] and located("no place", None) == ["no place"]
