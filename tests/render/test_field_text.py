"""A field of your own given as WGSL text (Scene.from_wgsl): kept as a field file named for its
text, it renders what the same text in a file beside a scene file renders, the probes evaluate
it, and its errors name "<wgsl string>" at the text's line and column."""

import doctest
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

import wgpu_lattice
from wgpu_lattice import Scene, SceneError
from wgpu_lattice.render.shader_error import ShaderError
from wgpu_lattice.scene import field_text
from wgpu_lattice.scene.model import load

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SPHERE = "fn sdf(p: vec3f, time: f32) -> f32 {\n    return length(p - vec3f(0.0, 0.0, 3.0)) - 1.0;\n}\n"


@pytest.fixture(autouse=True)
def cache(tmp_path, monkeypatch) -> Path:
    """The user's cache folder, this test's own."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache" / "wgpu-lattice" / "fields"


def gyroid_from_text() -> Scene:
    """examples/gyroid.toml with its field given as the text of gyroid.wgsl."""
    data = tomllib.loads((EXAMPLES / "gyroid.toml").read_text())
    geometry = data.pop("geometry")
    text = (EXAMPLES / "gyroid.wgsl").read_text()
    return Scene.from_wgsl(text, geometry["lipschitz"], name="gyroid", **data)


def test_a_field_from_text_renders_the_field_file_s_pixels():
    scene = gyroid_from_text()
    assert scene.geometry["kind"] == "file" and scene.geometry["lipschitz"] == 1.75
    images = []
    for s in (scene, load(str(EXAMPLES / "gyroid.toml"))):
        renderer = wgpu_lattice.Renderer(s, (64, 36))
        renderer.render(1.0)
        images.append(renderer.read())
    assert images[0][..., :3].std() > 10  # walls lit and unlit, not one flat colour
    assert np.array_equal(images[0], images[1])


def test_the_docstring_example_runs():
    (test,) = doctest.DocTestFinder(recurse=False).find(Scene.from_wgsl, "Scene.from_wgsl", globs={})
    runner = doctest.DocTestRunner()
    runner.run(test)
    assert len(test.examples) >= 2 and runner.summarize(verbose=False).failed == 0


def test_the_probes_evaluate_it():
    scene = Scene.from_wgsl(SPHERE, effects={"bloom": False})
    p = np.random.default_rng(5).uniform(-2.0, 4.0, (500, 3))
    want = np.linalg.norm(p - [0.0, 0.0, 3.0], axis=1) - 1.0
    assert np.abs(wgpu_lattice.sdf(p, 0.0, scene=scene) - want).max() < 1e-5
    assert not scene.effects["bloom"]  # the other tables as a scene file's


def test_the_text_is_one_file_named_for_it(cache):
    a, b = Scene.from_wgsl(SPHERE), Scene.from_wgsl(SPHERE, lipschitz=2.0)
    path = Path(a.geometry["wgsl"])
    assert path == Path(b.geometry["wgsl"]) == (cache / f"{field_text.sha256(SPHERE)}.wgsl").resolve()
    assert path.read_text() == SPHERE and list(cache.iterdir()) == [path]
    path.write_text(SPHERE[:20])  # cut short, or edited: written again when next stored
    assert Path(Scene.from_wgsl(SPHERE).geometry["wgsl"]).read_text() == SPHERE
    other = Scene.from_wgsl(SPHERE.replace("1.0;", "0.5;"))
    assert Path(other.geometry["wgsl"]) != path and len(list(cache.iterdir())) == 2


def test_a_scene_whose_file_was_cleared_from_the_cache_names_the_string(cache):
    scene = Scene.from_wgsl(SPHERE.replace("1.0;", "0.75;"))
    Path(scene.geometry["wgsl"]).unlink()  # the cache folder emptied after the scene was made
    with pytest.raises(ShaderError, match=r"^<wgsl string>: no such field file"):
        wgpu_lattice.Renderer(scene, (16, 9))


def test_the_fields_page_example_runs():
    text = (ROOT / "docs" / "fields.md").read_text(encoding="utf-8")
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    names: dict = {}
    exec(compile(code, "docs/fields.md", "exec"), names)
    image = names["image"]
    assert image.shape == (180, 320, 4) and abs(names["d"][0] - 2.0) < 1e-5
    centre, corner = image[80:100, 150:170, :3].mean(), image[:20, :20, :3].mean()
    assert abs(centre - corner) > 20  # the ball in the middle, the background about it


@pytest.mark.parametrize(
    "text, expected",
    [
        ("// a ball\nfn ball(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }\n", "<wgsl string>: no fn sdf"),
        (
            "// a ball\n\nfn sdf(p: vec3f) -> f32 { return length(p) - 1.0; }\n",
            "<wgsl string>:3:1: the field's distance is fn sdf(p: vec3f, time: f32) -> f32",
        ),
        (SPHERE.replace("1.0;", "1.0"), '<wgsl string>:2:50: expected `;`, found "}"\n  2 | return length('),
    ],
    ids=["no-sdf", "signature", "wgsl-error"],
)
def test_its_errors_name_the_string_and_the_place(text, expected):
    with pytest.raises(ShaderError) as error:
        wgpu_lattice.Renderer(Scene.from_wgsl(text), (16, 9))
    assert str(error.value).startswith(expected), error.value
    assert "cache" not in str(error.value)  # not the cache file's path


def test_what_it_refuses_is_a_scene_error():
    with pytest.raises(SceneError, match="is text"):
        Scene.from_wgsl(SPHERE.encode())
    with pytest.raises(SceneError, match="give no geometry.wgsl"):
        Scene.from_wgsl(SPHERE, geometry={"wgsl": "x.wgsl"})
    with pytest.raises(SceneError, match="lipschitz"):
        Scene.from_wgsl(SPHERE, lipschitz=0.5)  # below a distance's 1
    with pytest.raises(SceneError, match="unknown key effects.'blom'"):
        Scene.from_wgsl(SPHERE, effects={"blom": False})
