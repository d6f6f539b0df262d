"""Which scene a name means, and what a loaded scene lets a caller do: a bare name is the built-in
scene whatever lies in the working folder, a path is a file; scene files may start with a byte-order
mark; a loaded Scene's tables are read-only; the README's example scene does what it says."""

from __future__ import annotations

import dataclasses
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import SceneError, load

README = Path(__file__).resolve().parents[2] / "README.md"

# --- a bare name is the built-in scene (defect 6) ---------------------------------------------


@pytest.fixture
def shadowed(tmp_path, monkeypatch):
    """A working folder holding a folder `lattice` and a file `normals`, named like built-ins."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "lattice").mkdir()
    (tmp_path / "normals").write_text("this is not a scene\n")
    return tmp_path


def test_a_folder_named_like_the_default_scene_does_not_hide_it(shadowed, capsys):
    assert main(["render", "--size", "16x8", "--frames", "1", "-o", "lattice/out.png"]) == 0
    assert (shadowed / "lattice" / "out.png").is_file()
    assert "of lattice at 16x8" in capsys.readouterr().out


def test_bare_names_are_built_in_scenes_and_paths_are_files(shadowed):
    assert load("lattice").description.startswith("the full effect")
    assert load("normals").view["mode"] == "normals"
    assert Renderer("lattice", (8, 4)).scene.name == "lattice"
    with pytest.raises(SceneError, match=r"scene lattice is a folder"):
        load("./lattice")
    with pytest.raises(SceneError, match="TOML syntax error"):
        load("./normals")
    (shadowed / "mine.toml").write_text('[geometry]\nkind = "sphere"\n')
    assert load("mine.toml").geometry["kind"] == "sphere"
    assert load(Path("mine.toml")).name == "mine"


def test_profile_takes_the_built_in_scene_past_a_folder_of_its_name(shadowed, capsys):
    assert main(["profile", "--size", "16x8", "--frames", "1", "--warmup", "0", "-q"]) == 0
    assert "scene    lattice at 16x8" in capsys.readouterr().out


def test_an_unknown_bare_name_that_is_a_file_here_says_how_to_load_it(shadowed, capsys):
    (shadowed / "mine").write_text('[geometry]\nkind = "sphere"\n')
    assert main(["render", "--scene", "mine", "-o", "x.png"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: unknown scene 'mine'") and "give ./mine" in err
    assert err.count("\n") == 1
    assert load("./mine").geometry["kind"] == "sphere"


# --- scene files --------------------------------------------------------------------------------


def test_a_byte_order_mark_is_read_past(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + b'[geometry]\nkind = "sphere"\n')
    assert load(path).geometry["kind"] == "sphere"


def test_a_scene_file_that_is_not_utf8_says_so(tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes('description = "caf\xe9"\n'.encode("latin-1"))
    assert main(["render", "--scene", str(path), "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is not UTF-8 text (byte 18" in err, err


def test_the_readme_example_scenes_samples_take_effect(tmp_path):
    text = README.read_text(encoding="utf-8")
    example = re.search(r"```toml\n(description = \"my lattice\".*?)```", text, re.S).group(1)
    assert re.search(r"^samples = 4 ", example, re.M)

    def image(toml: str):
        path = tmp_path / "example.toml"
        path.write_text(toml)
        r = Renderer(load(path), (48, 27))
        r.render(2.0)
        return r.read().astype(int)

    without = re.sub(r"^samples = 4 .*$", "", example, flags=re.M)
    assert np.abs(image(example) - image(without)).max() > 8  # anti-aliased edges


# --- a loaded scene's tables are read-only -----------------------------------------------------


def test_a_loaded_scenes_tables_are_read_only():
    scene = load("lattice")
    for table in (scene.geometry, scene.quality, scene.effects, scene.quality_overrides):
        with pytest.raises(TypeError, match="read-only"):
            table["twist"] = 2.0
        with pytest.raises(TypeError, match="read-only"):
            table.update(twist=2.0)
    assert load("lattice").geometry["twist"] == 1.0


def test_read_only_scenes_still_change_by_their_methods_and_travel():
    scene = load("lattice").with_quality("high").with_knobs(samples=9)
    assert scene.quality["samples"] == 9 and scene.quality["preset"] == "high"
    with pytest.raises(TypeError):
        scene.quality["samples"] = 4
    moved = dataclasses.replace(scene, geometry={**scene.geometry, "twist": 0.5})
    with pytest.raises(TypeError):
        moved.geometry["twist"] = 1.0
    assert pickle.loads(pickle.dumps(moved)) == moved  # a Dask job carries its scene
    assert dataclasses.asdict(moved)["geometry"]["twist"] == 0.5
