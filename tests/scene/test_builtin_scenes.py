"""The built-in scenes (every TOML in wgpu_lattice/scene/scenes/): each matches its reference image,
each effect changes the picture, and user scene files load or fail with a clear error."""

import numpy as np
import pytest

from tests import screenshot
from wgpu_lattice import Renderer, SceneError, load_scene
from wgpu_lattice.cli import main
from wgpu_lattice.render import constants
from wgpu_lattice.scene.model import builtin_names, from_dict
from wgpu_lattice.scene.quality import PRESETS

SIZE = (160, 90)
FIGURES = [
    "sdf-slice",
    "normals",
    "lambert-sphere",
    "raymarch-cost",
    "sphere-trace-cost",
    "lattice-lambert",
    "lattice-ggx",
    "lattice-ggx-sss",
    "lattice",
]


def test_every_figure_of_the_seed_is_built_in():
    assert sorted(builtin_names()) == sorted(FIGURES)


@pytest.mark.parametrize("name", FIGURES)
def test_scene_matches_reference(name, regen):
    if not screenshot.is_lavapipe() and not regen:
        pytest.skip("reference images are made on lavapipe")
    r = Renderer(name, SIZE)
    r.render(2.0)
    screenshot.check(name, r.read(), regen)


def test_scenes_without_post_effects_dispatch_one_pass():
    """At full scale; below it, a scene with no post pass adds the upscale pass."""
    for name in FIGURES:
        r = Renderer(load_scene(name).with_knobs(render_scale=1.0, fill=False), (16, 16))  # no refine pass
        expected = ["march", "post"] if name == "lattice" else ["march"]
        assert r.passes == expected, name
        assert (r.post is None) == (expected == ["march"])


def test_disabled_effects_are_compiled_out():
    r = Renderer("lattice-lambert", (16, 16))
    march = constants.march(r.scene)
    assert march["LAMBERT"] and not march["GGX"] and not march["TRANSLUCENCY"]
    assert r.describe()["march_effects"] == ["lambert", "fog"]
    assert r.describe()["post_effects"] == []


def test_each_effect_changes_the_picture():
    """An effect switched on in a scene is really there: turning it off changes the frame."""
    base = {"effects": {"bloom": False, "vignette": False}}
    full = Renderer(from_dict(base, "all"), (64, 36))
    full.render(2.0)
    reference = full.read().astype(int)
    for effect in ("lambert", "ggx", "translucency", "colour", "fog"):
        scene = from_dict({"effects": {**base["effects"], effect: False}}, f"no-{effect}")
        r = Renderer(scene, (64, 36))
        r.render(2.0)
        assert np.abs(r.read().astype(int) - reference).mean() > 0.5, effect


def test_cost_views_compare_marchers():
    fixed = Renderer("raymarch-cost", SIZE)
    fixed.render(0.0)
    sphere = Renderer("sphere-trace-cost", SIZE)
    sphere.render(0.0)
    # the seed: about 1500 steps for the fixed-step marcher, about 100 for sphere tracing
    assert fixed.stats().max == 1500 and fixed.stats().mean > 500
    assert sphere.stats().max < 150
    assert fixed.stats().mean > 20 * sphere.stats().mean


def test_cost_view_has_a_legend():
    r = Renderer("raymarch-cost", SIZE)
    r.render(0.0)
    img = r.read()[..., :3].astype(int)
    band = img[-13:]  # 160x90: one font pixel per pixel, a 13-row band
    # the colour bar runs dark to bright from left to right, and there are white digits
    bar = band[1:4, SIZE[0] // 10 + 2 : -SIZE[0] // 10 - 2].mean(axis=(0, 2))
    assert bar[-1] > bar[0] + 150
    assert (band.min(axis=-1) > 240).sum() > 10


def test_render_prints_steps_for_cost_views(tmp_path, capsys):
    assert (
        main(["render", "--scene", "sphere-trace-cost", "--size", "48x27", "--stats", "-o", str(tmp_path / "c.png")])
        == 0
    )
    assert "mean" in capsys.readouterr().out


def test_scenes_command_lists_every_scene(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in FIGURES:
        assert name in out
    assert "effects: ggx, translucency, colour, fog, bloom, vignette" in out


def test_user_scene_file_loads_by_path(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('description = "mine"\n[effects]\nbloom = false\nvignette = false\n[quality]\npreset = "high"\n')
    scene = load_scene(str(path))
    assert scene.name == "mine" and scene.post_effects == () and scene.quality["samples"] == 4
    assert Renderer(scene, (8, 8)).passes == ["march"]


@pytest.mark.parametrize(
    "text, message",
    [
        ("[efects]\n", "unknown key 'efects' (did you mean 'effects'?)"),
        ("[effects]\nblom = true\n", "unknown key effects.'blom' (did you mean 'bloom'?)"),
        ("[effects]\nbloom = 1\n", "effects.bloom = 1: expected true or false"),
        ("[camera]\nfov = 400\n", "camera.fov = 400: out of range, allowed [10, 150]"),
        ('[camera]\nfov = "wide"\n', "camera.fov = 'wide': expected a number"),
        ('[view]\nmode = "xray"\n', "view.mode = 'xray': expected one of"),
        ("[quality]\nmax_steps = 2.5\n", "quality.max_steps = 2.5: expected an integer"),
        ("[camera]\nspeed = \n", "bad.toml:2:9: TOML syntax error: Invalid value"),
        ("effects = 3\n", "effects = 3: expected a table"),
    ],
)
def test_bad_scene_files_give_clear_errors(tmp_path, capsys, text, message):
    """The loader names the mistake at its place in the file, and the command says it in a line
    with the file's line and a caret under it, exits 2 and writes nothing
    (tests/scene/test_hostile_files.py runs `python -m wgpu_lattice` on a bad scene once)."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SceneError) as err:
        load_scene(str(path))
    assert message in str(err.value)
    assert main(["render", "--scene", str(path), "-o", str(tmp_path / "x.png")]) == 2
    stderr = capsys.readouterr().err
    assert stderr.startswith(f"wgpu-lattice: error: {path}:") and stderr.count("\n") == 3, stderr
    assert stderr.split("\n")[1].startswith(f"  {err.value.place.line} | ") and stderr.endswith("^\n"), stderr
    assert message in stderr and "Traceback" not in stderr
    assert not (tmp_path / "x.png").exists()


def test_quality_preset_keeps_the_scenes_own_settings():
    scene = load_scene("raymarch-cost").with_quality("high")
    assert scene.quality["max_steps"] == 1500 and scene.quality["max_dist"] == 15.0
    assert scene.quality["epsilon"] == PRESETS["high"]["epsilon"] and scene.quality["samples"] == 4  # the preset
    assert load_scene("lattice").with_quality("low").quality["render_scale"] == 0.5
    assert load_scene("sdf-slice").with_quality("low").quality["render_scale"] == 1.0  # a figure keeps its pixels


def test_geometry_parameters_reach_the_shader():
    thick = from_dict({"geometry": {"outer_thickness": 0.06, "inner_thickness": 0.04}}, "thick")
    r_thin, r_thick = Renderer("lattice-lambert", (64, 36)), Renderer(thick, (64, 36))
    r_thin.render(1.0)
    r_thick.render(1.0)
    assert r_thick.stats().mean < r_thin.stats().mean  # thicker bars: rays stop sooner


def test_missing_scene_file_is_a_clear_error(tmp_path):
    with pytest.raises(SceneError, match="not found"):
        load_scene(str(tmp_path / "nope.toml"))


def test_the_lattice_s_own_gradient_is_the_finite_differences_normal():
    """The analytic normal (the distance functions' derivatives through the twist, the repetition
    and the inner frame's turn) and six-tap central differences of the same field agree on the
    lattice's faces; they part only where the stencil straddles an edge or a crease (measured:
    mean 0.2 degrees, 1% of pixels past 5, at 320x180)."""
    views = []
    for normals in ("analytic", "central"):
        scene = from_dict({"view": {"mode": "normals"}}, "lattice-normals").with_knobs(normals=normals)
        r = Renderer(scene, (160, 90))
        r.render(2.0)
        views.append(r.read()[..., :3].astype(float) / 255.0 * 2.0 - 1.0)
    n = [v / np.linalg.norm(v, axis=-1, keepdims=True).clip(1e-6) for v in views]
    hit = np.linalg.norm(views[1], axis=-1) > 0.5  # the normals view leaves misses black
    angle = np.degrees(np.arccos(np.clip((n[0] * n[1]).sum(axis=-1), -1.0, 1.0)))[hit]
    assert hit.mean() > 0.9
    assert np.median(angle) < 0.5 and np.mean(angle > 5.0) < 0.03, (np.median(angle), np.mean(angle > 5.0))
    # a sign or a turn wrong anywhere in the chain would tilt whole faces
    assert np.percentile(angle, 95) < 2.0


def test_the_normals_view_is_written_linear():
    """Figure 4 writes n * 0.5 + 0.5 as it is: the sphere's centre faces the camera, n = (0, 0, -1),
    so its red and green read back as 127.5 (sRGB-encoded they were 187); across the sphere red is
    0.5 + 0.5 n_x, rising from near 0 at its left rim to near 255 at its right."""
    r = Renderer("normals", SIZE)
    r.render(0.0)
    image = r.read()[..., :3].astype(float)
    h, w = SIZE[1] // 2, SIZE[0] // 2
    centre = image[h - 1 : h + 1, w - 1 : w + 1].reshape(-1, 3).mean(axis=0)
    assert abs(centre[0] - 127.5) <= 1.5 and abs(centre[1] - 127.5) <= 1.5 and centre[2] <= 1.0
    row = image[h]
    red = row[np.flatnonzero(np.abs(row - image[0, 0]).sum(axis=1) > 0), 0]  # the sphere, not the background
    assert red[0] < 60 and red[-1] > 195 and np.all(np.diff(red) > 0)
