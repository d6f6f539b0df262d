"""Two outputs of one command on one file (profile's --json and --trace, accuracy's --json and
--plot), or an output on the command's scene file (profile, accuracy, check, render): refused in one line
with exit status 2 before any work, whatever the names (./same.json, a symbolic or hard link), and
every file there is left as it was. A device takes any number of outputs."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import source_file

PROFILE = ["profile", "--size", "32x18", "--frames", "1", "--warmup", "0", "-q"]
ACCURACY = ["accuracy", "--size", "32x18", "-q"]


def one_error(capsys) -> str:
    captured = capsys.readouterr()
    assert captured.out == ""  # no table: refused before any work
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    return lines[0]


def contents(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """The working folder, holding a scene file, an earlier same.json and links to it."""
    monkeypatch.chdir(tmp_path)
    shutil.copyfile(source_file("lattice"), tmp_path / "scene.toml")
    shutil.copyfile(source_file("lattice"), tmp_path / "scene.png")  # a scene file by any name
    (tmp_path / "same.json").write_text("{}\n")
    (tmp_path / "link.json").symlink_to("same.json")
    (tmp_path / "hard.json").hardlink_to(tmp_path / "same.json")
    return tmp_path


@pytest.mark.parametrize(
    "argv, said",
    [
        ([*PROFILE, "--json", "same.json", "--trace", "same.json"], "--json and --trace both name same.json"),
        ([*PROFILE, "--json", "new.json", "--trace", "./new.json"], "--json and --trace both name ./new.json"),
        ([*PROFILE, "--json", "same.json", "--trace", "link.json"], "--json and --trace both name link.json"),
        ([*PROFILE, "--json", "hard.json", "--trace", "same.json"], "--json and --trace both name same.json"),
        ([*ACCURACY, "--json", "s.png", "--plot", "s.png"], "--json and --plot both name s.png"),
    ],
    ids=["same", "dot-slash", "symlink", "hard-link", "accuracy"],
)
def test_two_outputs_on_one_file_are_refused(folder, capsys, argv, said):
    before = contents(folder)
    assert main(argv) == 2
    assert one_error(capsys) == f"wgpu-lattice: error: {said}: give each its own file"
    assert contents(folder) == before


@pytest.mark.parametrize(
    "argv, option",
    [
        (["check", "scene.toml", "-q", "--json", "scene.toml"], "--json"),
        ([*PROFILE, "--scene", "scene.toml", "--trace", "./scene.toml"], "--trace"),
        ([*ACCURACY, "--scene", "./scene.toml", "--json", "scene.toml"], "--json"),
        (["render", "--size", "32x18", "-q", "--scene", "./scene.png", "-o", "scene.png"], "-o"),
    ],
    ids=["check", "profile", "accuracy", "render"],
)
def test_an_output_on_the_scene_file_is_refused(folder, capsys, argv, option):
    before = contents(folder)
    assert main(argv) == 2
    named = argv[argv.index(option) + 1]
    assert one_error(capsys) == (
        f"wgpu-lattice: error: {option} {named} is the scene file: it is not overwritten; give another name"
    )
    assert contents(folder) == before


def test_a_device_takes_both_outputs(folder, capsys):
    assert main([*PROFILE, "--json", "/dev/null", "--trace", "/dev/null"]) == 0
    out = capsys.readouterr().out
    assert "wrote /dev/null\n" in out and "wrote /dev/null (open it in Perfetto" in out


def test_a_check_result_linked_to_the_scene_file_is_refused(folder, capsys):
    """check writes NAME.check.json beside a scene file unless told otherwise: a link there to the
    scene file itself is not written through."""
    (folder / "scene.check.json").symlink_to("scene.toml")
    before = contents(folder)
    assert main(["check", "scene.toml", "-q"]) == 2
    assert one_error(capsys) == (
        "wgpu-lattice: error: the result file scene.check.json is the scene file: it is not overwritten; "
        "give another name"
    )
    assert contents(folder) == before
