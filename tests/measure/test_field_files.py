"""The measuring tools on a scene's own field (examples/gyroid.toml): `wgpu-lattice profile` times
its passes, and `wgpu-lattice accuracy` holds its presets and knobs against its reference, as for
a built-in scene; the Python API's accuracy takes a field given as WGSL text alike."""

import json
import tomllib
from pathlib import Path

import pytest

from wgpu_lattice import Scene
from wgpu_lattice.cli import main
from wgpu_lattice.measure.accuracy import run_accuracy
from wgpu_lattice.measure.rounds import Settings
from wgpu_lattice.scene.quality import PRESETS

GYROID = Path(__file__).resolve().parents[2] / "examples" / "gyroid.toml"


def test_profile_times_the_passes_of_a_field_file(tmp_path, capsys):
    out = tmp_path / "p.json"
    # 96x54: the march pass well above an empty frame's time, loaded or not (at 32x18 it read 0 once)
    args = ["profile", "--scene", str(GYROID), "--size", "96x54", "--frames", "3", "--warmup", "1", "-q"]
    assert main([*args, "--json", str(out)]) == 0
    table = capsys.readouterr().out
    assert "scene    gyroid at 96x54" in table and "march (" in table and "post (" in table
    data = json.loads(out.read_text())
    assert data["scene"] == "gyroid" and data["frames"] == 3
    assert set(data["passes"]) == {"march", "refine", "post"}  # the edges refined below 360 rows
    # a pass timed alone is its frame less an empty frame: the post pass may read 0 on a
    # loaded machine (tests/measure/test_profile.py), never less; the march, the frame's work, more
    for times in data["passes"].values():
        assert 0 <= times["min_ms"] <= times["median_ms"] <= times["max_ms"]
    assert data["passes"]["march"]["median_ms"] > 0 and data["frame_wall_ms"]["min_ms"] > 0
    assert data["mean_steps"] > 1  # rays marched through the field, not stopped at once


def test_accuracy_holds_a_field_file_s_presets_and_knobs_against_its_reference(tmp_path, capsys):
    out = tmp_path / "a.json"
    args = ["accuracy", "--scene", str(GYROID), "--size", "32x18", "--time", "1", "--frames", "1", "-q"]
    assert main([*args, "--knob", "max_steps=4", "--json", str(out)]) == 0
    assert "reference" in capsys.readouterr().out
    data = json.loads(out.read_text())
    rows = {r["name"]: r for r in data["rows"]}
    assert data["scene"] == "gyroid" and set(rows) == {*PRESETS, "max_steps=4"}
    ref = rows["reference"]
    assert ref["flip"] == 0.0 and ref["psnr_db"] is None and ref["p99_error"] == 0.0  # None: inf, identical
    assert all(r["non_finite"] == 0 and r["mean_steps"] > 0 for r in rows.values())
    assert rows["low"]["share_over_2"] > 0  # a cheaper picture differs from the reference's
    assert rows["max_steps=4"]["psnr_db"] < rows["medium"]["psnr_db"]  # 4 steps stop short of the walls


@pytest.fixture
def gyroid_from_text(tmp_path, monkeypatch) -> Scene:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    data = tomllib.loads(GYROID.read_text())
    lipschitz = data.pop("geometry")["lipschitz"]
    return Scene.from_wgsl((GYROID.parent / "gyroid.wgsl").read_text(), lipschitz, name="gyroid", **data)


def test_accuracy_in_python_takes_a_field_from_text(gyroid_from_text):
    rounds = Settings(max_rounds=2)
    report = run_accuracy(gyroid_from_text, (32, 18), (1.0,), sweeps={}, settings=rounds, progress=False)
    rows = {r["name"]: r for r in report["rows"]}
    assert set(rows) == set(PRESETS) and rows["reference"]["flip"] == 0.0
    assert rows["seed"]["share_over_2"] > 0
