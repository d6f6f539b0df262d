"""What a field file may declare beside its distance: a colour of its own (fn colour), its own
parameters (its f32 overrides, set by name in [geometry] and offered by the settings panel) and
its reach (`far`), each seen in the picture."""

import math
from pathlib import Path

import numpy as np
import pytest

import wgpu_lattice
from wgpu_lattice import SceneError
from wgpu_lattice.cli import main
from wgpu_lattice.render import constants
from wgpu_lattice.scene.fields import file_params
from wgpu_lattice.scene.model import load
from wgpu_lattice.window.overlay import edited, settings_rules

SIZE = (96, 54)
BALL = """\
override radius: f32 = 1.0;   // 0.5 .. 2

fn sdf(p: vec3f, time: f32) -> f32 {
    return length(p - vec3f(0.0, 0.0, 4.0)) - radius;   // a ball four units ahead
}
"""
HALVES = """
fn colour(p: vec3f, time: f32) -> vec3f {
    return select(vec3f(0.9, 0.1, 0.1), vec3f(0.1, 0.9, 0.1), p.x > 0.0);   // red left, green right
}
"""


def scene_file(tmp_path: Path, body: str, geometry: str = "", folder: str = "a") -> Path:
    """A still camera before the ball of `body` (no bloom or vignette about its edge); each
    `folder` a file of its own, as a module is compiled once per file."""
    (tmp_path / folder).mkdir(exist_ok=True)
    (tmp_path / folder / "ball.wgsl").write_text(body)
    toml = tmp_path / folder / "ball.toml"
    effects = "[effects]\nbloom = false\nvignette = false\n"
    toml.write_text(f'[geometry]\nwgsl = "ball.wgsl"\n{geometry}\n[camera]\nspeed = 0.0\n{effects}')
    return toml


def picture(scene) -> np.ndarray:
    r = wgpu_lattice.Renderer(scene, SIZE)
    r.render(0.0)
    return r.read()[..., :3].astype(np.int64)


def lit_rows(image: np.ndarray) -> int:
    """Rows of the middle column that are not the background (its top row's colour)."""
    column = image[:, SIZE[0] // 2]
    return int(np.sum(np.abs(column - column[0]).sum(axis=1) > 3))


def ball_rows(radius: float, distance: float = 4.0, fov: float = 60.0) -> float:
    """The rows a ball of `radius` at `distance` covers in a frame SIZE[1] rows tall."""
    return SIZE[1] * math.tan(math.asin(radius / distance)) / math.tan(math.radians(fov) / 2.0)


def test_a_field_file_s_colour_is_the_surface_s(tmp_path):
    image = picture(load(str(scene_file(tmp_path, BALL + HALVES))))
    row = image[SIZE[1] // 2]
    left, right = row[SIZE[0] // 2 - 8], row[SIZE[0] // 2 + 8]
    assert left[0] > 2 * left[1] and right[1] > 2 * right[0], (left, right)
    plain = picture(load(str(scene_file(tmp_path, BALL, folder="b"))))[SIZE[1] // 2, SIZE[0] // 2 - 8]
    assert abs(plain[0] - plain[1]) < plain[2]  # the tint: white to blue, neither red nor green


def test_its_own_parameter_is_set_by_the_scene_file_and_changes_the_picture(tmp_path):
    for radius in (1.0, 1.5):
        scene = load(str(scene_file(tmp_path, BALL, f"radius = {radius}")))
        assert scene.geometry["radius"] == radius and constants.field(scene) == {"radius": radius}
        assert abs(lit_rows(picture(scene)) - ball_rows(radius)) <= 2, radius
    default = load(str(scene_file(tmp_path, BALL)))
    assert default.geometry["radius"] == 1.0  # the file's own default


def test_the_settings_panel_offers_its_parameters_and_an_edit_changes_them(tmp_path):
    scene = load(str(scene_file(tmp_path, BALL)))
    offered = {key: rule for table, key, rule in settings_rules(scene) if table == "geometry"}
    assert set(offered) == {"lipschitz", "far", "radius"}  # not the lattice's keys, not the path
    assert (offered["radius"].low, offered["radius"].high) == (0.5, 2.0)  # the range in its comment
    smaller = edited(scene, "geometry", "radius", 0.6)
    assert abs(lit_rows(picture(smaller)) - ball_rows(0.6)) <= 2
    with pytest.raises(SceneError, match="geometry.radius"):
        edited(scene, "geometry", "radius", 3.0)


def test_far_stops_the_rays_short_of_the_field(tmp_path):
    near = picture(load(str(scene_file(tmp_path, BALL, "far = 2.5"))))  # the ball's front is at 3
    assert lit_rows(near) == 0
    assert lit_rows(picture(load(str(scene_file(tmp_path, BALL, "far = 3.5"))))) > 0


def test_parameters_without_a_range_get_one_about_their_default():
    params = file_params("override k: f32 = 0.0;\noverride size: f32 = 0.5;\noverride w: f32 = 2.0; // 3 .. 1\n")
    assert {name: (rule.low, rule.high, default) for name, (rule, default) in params.items()} == {
        "k": (-1.0, 1.0, 0.0),
        "size": (0.0, 2.0, 0.5),
        "w": (1.0, 3.0, 2.0),
    }


def test_a_parameter_named_as_a_geometry_key_is_refused(tmp_path):
    toml = scene_file(tmp_path, BALL.replace("radius", "lipschitz"))
    with pytest.raises(SceneError, match="override lipschitz has the name of a \\[geometry\\] key"):
        load(str(toml))


def test_a_colour_of_the_wrong_signature_names_its_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    toml = scene_file(tmp_path, BALL + "\nfn colour(p: vec3f) -> vec3f { return p; }\n")
    assert main(["render", "--scene", str(toml), "--size", "16x9", "-o", "x.png", "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 3 and err.endswith("\n  7 | fn colour(p: vec3f) -> vec3f { return p; }\n    | ^\n"), err
    assert "ball.wgsl:7:1: the surface's colour is fn colour(p: vec3f, time: f32) -> vec3f" in err, err


@pytest.mark.parametrize(
    "line, expected",
    [
        (
            "fn cross(a: vec3f, b: vec3f) -> vec3f { return a; }",
            "ball.wgsl:1:4: fn cross would hide WGSL's built-in cross(), which the shaders call: rename it",
        ),
        ("const map = 2.0;", "ball.wgsl:1:7: const map would hide the shaders' own map (user_field.wgsl): rename it"),
    ],
    ids=["builtin", "shaders-own"],
)
def test_a_name_that_would_hide_the_shaders_own_names_its_line(tmp_path, monkeypatch, capsys, line, expected):
    monkeypatch.chdir(tmp_path)
    toml = scene_file(tmp_path, line + "\n" + BALL)
    assert main(["render", "--scene", str(toml), "--size", "16x9", "-o", "x.png", "-q"]) == 2
    err = capsys.readouterr().err
    assert err.split("\n")[1:] == [f"  1 | {line}", f"    | {' ' * (int(expected.split(':')[2]) - 1)}^", ""], err
    assert expected in err, err


def test_a_function_s_own_names_may_be_any(tmp_path):
    body = BALL.replace("return length(", "let map = 0.0;\n    let cross = map;\n    return cross + length(")
    assert lit_rows(picture(load(str(scene_file(tmp_path, body))))) > 0
