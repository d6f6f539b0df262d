"""A scene's own field: a WGSL file its scene names ([geometry] wgsl), traced as a float64 tracer
of the same field traces it, stepped within its declared Lipschitz bound, and each mistake in it
one line naming the file, the line and column, and the source line."""

from pathlib import Path

import numpy as np
import pytest

import wgpu_lattice
from tests.example_fields import EXAMPLES, gyroid_sdf, sphere_trace
from wgpu_lattice import SceneError
from wgpu_lattice.cli import main
from wgpu_lattice.render import constants, probes, shaders
from wgpu_lattice.scene.model import from_dict, load


def field_file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "mine.wgsl"
    path.write_text(body)
    (tmp_path / "mine.toml").write_text('[geometry]\nwgsl = "mine.wgsl"\n')
    return tmp_path / "mine.toml"


def test_a_scene_names_its_field_file_beside_it():
    scene = load(str(EXAMPLES / "gyroid.toml"))
    assert scene.geometry["kind"] == "file" and scene.geometry["wgsl"] == str(EXAMPLES / "gyroid.wgsl")
    assert constants.tracer(scene)["LIPSCHITZ"] == 1.75
    assert not constants.march(scene)["CONE"]  # the cone's bound per block is the lattice's
    assert "examples/gyroid.wgsl" in shaders.of_scene("march", scene)


def test_its_distance_is_the_float64_field_s():
    scene = load(str(EXAMPLES / "gyroid.toml"))
    p = np.random.default_rng(2).uniform(-2.0, 2.0, (3000, 3))
    got = wgpu_lattice.sdf(p, 1.5, scene=scene).astype(np.float64)
    assert np.abs(got - gyroid_sdf(p, 1.5)).max() < 2e-5


def test_its_rays_end_where_a_float64_tracer_s_do():
    scene = load(str(EXAMPLES / "gyroid.toml")).with_quality("reference")  # plain steps, no relaxing
    rng = np.random.default_rng(3)
    d = rng.normal(size=(400, 3)) * [0.4, 0.4, 1.0] + [0.0, 0.0, 2.0]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.zeros_like(d)
    got = probes.march(o, d, 0.0, scene)
    tracing, q = scene.tracing(probes.PROBE_HEIGHT), scene.quality
    hit = lambda t: np.maximum(tracing["epsilon_slope"] * t, tracing["epsilon_floor"])  # noqa: E731
    want = sphere_trace(gyroid_sdf, o, d, 0.0, 1.75, hit, q["max_steps"], q["max_dist"])
    both = got.hit & np.isfinite(want)
    assert both.mean() > 0.9 and (got.hit == np.isfinite(want)).mean() > 0.98
    close = np.abs(got.t[both] - want[both]) < 1e-3 * want[both] + 2e-3
    assert close.mean() > 0.97, f"{close.mean():.3f} of the hits where the float64 tracer's are"


def test_a_field_file_renders_and_the_command_line_takes_it(tmp_path):
    out = tmp_path / "g.png"
    assert main(["render", "--scene", str(EXAMPLES / "gyroid.toml"), "--size", "64x36", "-o", str(out), "-q"]) == 0
    image = wgpu_lattice.Renderer(load(str(EXAMPLES / "gyroid.toml")), (64, 36))
    image.render(0.0)
    assert image.read()[..., :3].std() > 10  # walls lit and unlit, not one flat colour


def test_the_python_api_takes_a_field_file_by_its_path():
    scene = wgpu_lattice.Scene.from_dict({"geometry": {"wgsl": str(EXAMPLES / "gyroid.wgsl"), "lipschitz": 1.75}})
    assert scene.geometry["kind"] == "file"


@pytest.mark.parametrize(
    "body, expected",
    [
        (
            "fn distance(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }\n",
            "mine.wgsl: no fn sdf(p: vec3f, time: f32) -> f32: the field's distance",
        ),
        ("fn my_sdf(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }\n", "(it defines my_sdf)"),
        (
            "// a sphere\n\nfn sdf(p: vec3f) -> f32 { return length(p) - 1.0; }\n",
            "mine.wgsl:3:1: the field's distance is fn sdf(p: vec3f, time: f32) -> f32 (the point, the scene time; "
            "the distance)\n  3 | fn sdf(p: vec3f) -> f32 { return length(p) - 1.0; }\n    | ^\n",
        ),
        (
            "fn sdf(p: vec3f, time: f32) -> f32 {\n    return length(p) - 1.0\n}\n",
            'mine.wgsl:2:27: expected `;`, found "}"\n  2 | return length(p) - 1.0\n    |                       ^\n',
        ),
    ],
    ids=["no-sdf", "misnamed", "signature", "wgsl-error"],
)
def test_a_broken_field_file_is_one_error_naming_its_place(tmp_path, monkeypatch, capsys, body, expected):
    """One line, or where the error has a line of the file, that line and a caret under the place
    (the `;` left out at the end of line 2, not naga's 3:1 at the `}`)."""
    monkeypatch.chdir(tmp_path)
    scene = field_file(tmp_path, body)
    assert main(["render", "--scene", str(scene), "--size", "16x9", "-o", "x.png", "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == max(1, expected.count("\n")), err
    assert err.startswith("wgpu-lattice: error: "), err
    assert expected in err, err


def test_a_field_file_that_is_not_there_is_named_when_the_scene_loads(tmp_path):
    (tmp_path / "gone.toml").write_text('[geometry]\nwgsl = "gone.wgsl"\n')
    with pytest.raises(SceneError, match=r"geometry.wgsl = 'gone.wgsl': no such file \(.*gone.wgsl\)"):
        load(str(tmp_path / "gone.toml"))
    with pytest.raises(SceneError, match="its kind is 'file'"):
        from_dict({"geometry": {"kind": "sphere", "wgsl": str(EXAMPLES / "gyroid.wgsl")}}, "x")
