"""`wgpu-lattice check`: a field's Lipschitz bound measured against the declared one, overshoot,
float32 precision along the flight, NaN and infinite values and rays out of steps, each caught
on a field made to fail it, and passed by the example that declares its bound."""

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.measure import field_check
from wgpu_lattice.output import check_file
from wgpu_lattice.scene.model import load

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def scene_of(tmp_path: Path, body: str, lipschitz: float = 1.0, name: str = "mine") -> Path:
    (tmp_path / f"{name}.wgsl").write_text(body)
    toml = tmp_path / f"{name}.toml"
    toml.write_text(f'[geometry]\nwgsl = "{name}.wgsl"\nlipschitz = {lipschitz}\n')
    return toml


def gyroid_declaring(tmp_path: Path, lipschitz: float) -> Path:
    shutil.copy(EXAMPLES / "gyroid.wgsl", tmp_path / "gyroid.wgsl")
    toml = tmp_path / "gyroid.toml"
    text = (EXAMPLES / "gyroid.toml").read_text().replace("lipschitz = 1.75", f"lipschitz = {lipschitz}")
    toml.write_text(text)
    return toml


def rows(check) -> dict:
    return {r.name: r for r in check.rows}


def test_an_understated_bound_is_caught_with_the_measured_factor(tmp_path):
    # the gyroid's gradient reaches sqrt(3) at q = 0 (examples/gyroid.wgsl): declared 1, it fails
    check = field_check.run_check(load(str(gyroid_declaring(tmp_path, 1.0))), progress=False)
    lip = rows(check)["lipschitz"]
    assert lip.verdict == "fail" and not check.passed
    assert lip.data["measured"] == pytest.approx(math.sqrt(3.0), rel=0.01)
    assert lip.fix == f"the field's gradient reaches {lip.data['measured']:.3g}: set lipschitz = 1.8"


@pytest.mark.parametrize("example", sorted(p.name for p in EXAMPLES.glob("*.toml")))
def test_every_example_passes_with_its_bound_declared(example):
    scene = load(str(EXAMPLES / example))
    check = field_check.run_check(scene, progress=False)
    assert check.passed, field_check.format_table(check)
    lip = rows(check)["lipschitz"].data
    assert lip["measured"] <= lip["declared"] * field_check.SLACK and lip["declared"] == scene.geometry["lipschitz"]


def test_steps_four_times_too_long_pass_through_a_slab(tmp_path):
    # a slab 0.1 thick across the view whose value is four times its distance, declared exact
    toml = scene_of(tmp_path, "fn sdf(p: vec3f, time: f32) -> f32 { return 4.0 * (abs(p.z - 5.3) - 0.05); }")
    r = rows(field_check.run_check(load(str(toml)), progress=False))
    # every ray that meets it, at T = 0 and 5 (by T = 10 the camera has flown past it)
    assert r["overshoot"].verdict == "fail" and r["overshoot"].data["share"] == 0.5
    assert r["lipschitz"].data["measured"] == pytest.approx(4.0, rel=0.01)
    assert r["lipschitz"].fix.endswith("set lipschitz = 4.1")


def test_the_same_slab_with_its_bound_declared_passes(tmp_path):
    toml = scene_of(tmp_path, "fn sdf(p: vec3f, time: f32) -> f32 { return 4.0 * (abs(p.z - 5.3) - 0.05); }", 4.1)
    check = field_check.run_check(load(str(toml)), progress=False)
    assert check.passed, field_check.format_table(check)
    assert rows(check)["overshoot"].data["share"] == 0.0


def test_nan_distances_are_counted(tmp_path):
    # sqrt of a negative number is NaN: the left half of space
    toml = scene_of(
        tmp_path, "fn sdf(p: vec3f, time: f32) -> f32 { return sqrt(p.x) + length(p - vec3f(0.0, 0.0, 4.0)) - 1.0; }"
    )
    r = rows(field_check.run_check(load(str(toml)), progress=False))["finite"]
    assert r.verdict == "fail" and r.data["nan"] > 0


def test_a_nan_colour_is_counted(tmp_path):
    body = "fn sdf(p: vec3f, time: f32) -> f32 { return length(p - vec3f(0.0, 0.0, 4.0)) - 1.0; }\n"
    body += "fn colour(p: vec3f, time: f32) -> vec3f { return vec3f(sqrt(p.x)); }\n"  # NaN left of x = 0
    r = rows(field_check.run_check(load(str(scene_of(tmp_path, body))), progress=False))["finite"]
    assert r.verdict == "fail" and r.data["nan"] == 0 and r.data["bad_colours"] > 0
    assert r.fix.startswith("the shading comes out NaN or infinite")


def test_a_field_with_no_surface_runs_out_of_steps(tmp_path):
    toml = scene_of(tmp_path, "fn sdf(p: vec3f, time: f32) -> f32 { return 0.001 + 0.0 * p.x; }")
    r = rows(field_check.run_check(load(str(toml)), progress=False))["step limit"]
    assert r.verdict == "warn" and r.data["share"] == 1.0


def test_world_coordinates_lose_precision_where_the_lattice_does_not():
    # a field file sees world z in float32: its spacing at z passes a pixel's footprint along
    # the flight; the lattice is evaluated about the camera's cell and stays under one
    flight = 1e7
    gyroid = rows(field_check.run_check(load(str(EXAMPLES / "gyroid.toml")), flight=flight, progress=False))
    lattice = rows(field_check.run_check(load("lattice"), flight=flight, progress=False))
    g, lat = gyroid["precision"].data, lattice["precision"].data
    assert gyroid["precision"].verdict == "fail" and g["far"] > g["pixel"]
    assert g["start"] < 1e-5 and g["passes_pixel_at"] is not None and g["passes_pixel_at"] <= flight
    assert lattice["precision"].verdict == "pass" and lat["far"] < lat["pixel"] / 4


def test_the_float32_error_is_half_the_rounding_of_z(tmp_path):
    # a plane across z: its value along z steps by float32's spacing there; half a step off the line
    toml = scene_of(tmp_path, "fn sdf(p: vec3f, time: f32) -> f32 { return p.z - 4000.0 - 3.0 * p.x; }")
    scene = load(str(toml))
    points = np.array([[0.0, 0.0, 4000.0], [0.1, 0.0, 4000.3]])
    error = field_check.stair_error(scene, points, 0.0)
    assert error == pytest.approx(float(np.spacing(np.float32(4000.0))) / 2, rel=0.15)


def test_the_command_prints_the_table_writes_json_beside_the_scene_and_fails(tmp_path, capsys):
    toml = gyroid_declaring(tmp_path, 1.0)
    assert main(["check", str(toml), "-q"]) == 1
    out = capsys.readouterr().out
    assert "lipschitz" in out and "fail" in out and "set lipschitz = 1.8" in out
    data = json.loads((tmp_path / "gyroid.check.json").read_text())
    assert data["passed"] is False and data["field"] == "gyroid.wgsl"
    assert data["sha256"] == check_file.field_hash(load(str(toml)))
    assert [r["name"] for r in data["rows"]] == ["lipschitz", "overshoot", "precision", "finite", "step limit"]


def test_the_window_shows_the_last_result_and_when_the_field_has_changed_since(tmp_path):
    from wgpu_lattice.window.overlay import check_line

    toml = gyroid_declaring(tmp_path, 1.0)
    scene = load(str(toml))
    assert check_line(str(toml), scene) is None  # not checked yet
    assert main(["check", str(toml), "-q"]) == 1
    assert check_line(str(toml), scene) == "check: failed: the field's gradient reaches 1.73: set lipschitz = 1.8"
    wgsl = tmp_path / "gyroid.wgsl"
    wgsl.write_text(wgsl.read_text() + "\n// edited\n")
    assert check_line(str(toml), scene).endswith("(the field has changed since: run check again)")
    assert check_line("lattice", load("lattice")) is None
