"""Long output names: any name that fits the folder's limit (NAME_MAX, 255 bytes here) is written,
its hidden temporary name cut to fit; a name over it is refused with one line before any work, by
every command (render here and on Dask, profile, accuracy, join)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import imageio.v3 as iio
import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.output.atomic import temporary_name

PROFILE = ["profile", "--size", "32x18", "--frames", "2", "--warmup", "0", "-q"]
RENDER = ["render", "--size", "64x36", "-q"]
NAME_MAX = 255


def named(folder: Path, size: int, suffix: str, fill: str = "x") -> Path:
    """A name of exactly `size` bytes (UTF-8) ending in `suffix`."""
    room = size - len(suffix.encode())
    stem = fill * (room // len(fill.encode()))
    stem += "y" * (room - len(stem.encode()))
    path = folder / (stem + suffix)
    assert len(os.fsencode(path.name)) == size
    return path


def one_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wgpu-lattice: error: "), captured.err
    assert captured.out == ""  # refused before any work: no table, nothing written
    return lines[0]


@pytest.fixture(autouse=True)
def name_max(tmp_path):
    if os.pathconf(tmp_path, "PC_NAME_MAX") != NAME_MAX:
        pytest.skip("this file system's limit on a name is not 255 bytes")


def test_temporary_names_fit_the_limit(tmp_path):
    for fill in ("x", "é", "水"):
        target = named(tmp_path, NAME_MAX, ".mp4", fill)
        tmp = temporary_name(target)
        assert len(os.fsencode(tmp.name)) <= NAME_MAX
        assert tmp.parent == tmp_path and tmp.name.startswith(".") and tmp.name.endswith(".part.mp4")
        assert f".{os.getpid()}-" in tmp.name
        tmp.name.encode("utf-8")  # no character cut in half


@pytest.mark.parametrize("size", [254, 255])
def test_a_legal_long_name_is_written(tmp_path, size):
    out = named(tmp_path, size, ".png", "é")
    assert main([*RENDER, "-o", str(out)]) == 0
    assert iio.imread(out).shape == (36, 64, 4)
    assert [f.name for f in tmp_path.iterdir()] == [out.name]


def test_profile_writes_a_legal_long_name(tmp_path):
    out = named(tmp_path, 254, ".json")
    assert main([*PROFILE, "--json", str(out)]) == 0
    assert json.loads(out.read_text())["frames"] == 2


COMMANDS = {
    "profile": lambda folder: [*PROFILE, "--json", str(named(folder, 256, ".json"))],
    "accuracy": lambda folder: ["accuracy", "--size", "32x18", "-q", "--plot", str(named(folder, 256, ".png"))],
    "render": lambda folder: [*RENDER, "-o", str(named(folder, 256, ".mp4"))],
    "join": lambda folder: ["join", "a.mp4", "b.mp4", "-o", str(named(folder, 256, ".mp4"))],
}


@pytest.mark.parametrize("command", COMMANDS.values(), ids=COMMANDS.keys())
def test_a_name_over_the_limit_is_refused_before_any_work(tmp_path, capsys, command):
    assert main(command(tmp_path)) == 2
    line = one_error(capsys)
    assert "is 256 bytes, over the 255 a name may have in" in line, line
    assert list(tmp_path.iterdir()) == []


def test_a_series_whose_numbered_names_are_over_the_limit_is_refused(tmp_path, capsys):
    """The pattern itself is short; the names it makes are 257 bytes."""
    assert main([*RENDER, "--frames", "2", "-o", str(tmp_path / "f_%0251d.png")]) == 2
    assert "is 257 bytes, over the 255 a name may have in" in one_error(capsys)
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def chunks(tmp_path_factory):
    folder = tmp_path_factory.mktemp("chunks")
    for name, first in (("a.mp4", 0), ("b.mp4", 4)):
        args = [*RENDER, "--gop", "4", "--first", str(first), "--frames", "4", "-o", str(folder / name)]
        assert main(args) == 0
    return folder / "a.mp4", folder / "b.mp4"


def test_join_writes_a_legal_long_name(tmp_path, chunks, capsys):
    out = named(tmp_path, 255, ".mp4")
    assert main(["join", *map(str, chunks), "-o", str(out)]) == 0
    assert f"wrote {out}: 2 chunks, frames 0..7 (8 frames)" in capsys.readouterr().out
    assert [f.name for f in tmp_path.iterdir()] == [out.name]


@pytest.mark.cluster
@pytest.mark.parametrize("size", [240, 255])
def test_a_dask_render_writes_a_legal_long_name(tmp_path, size):
    pytest.importorskip("distributed")
    out = named(tmp_path, size, ".mp4")
    args = [*RENDER, "--gop", "4", "--frames", "8", "--chunk", "4", "--workers", "1", "-o", str(out)]
    assert main(args) == 0
    assert [f.name for f in tmp_path.iterdir()] == [out.name]
