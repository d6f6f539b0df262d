"""Odd output names: each is written under the name given, or refused in one line with exit status
2 before any work; nothing else is left in the folder. MP4 names with a colon (which ffmpeg would
read as a URL's protocol), names that are folders (`.`, `..`), numbered names whose pattern does
not give every frame a name of its own (%c, %.0s, a width wider than a name), and the rest of the
family: unicode, a newline, spaces, a leading dash, %% and a padded %5d."""

from __future__ import annotations

import os
from pathlib import Path

import imageio.v3 as iio
import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.output.formats import is_numbered
from wgpu_lattice.output.join import metadata

RENDER = ["render", "--size", "32x18", "-q"]
MP4 = ["render", "--size", "32x18", "--frames", "2", "--gop", "2", "-q"]


def one_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wgpu-lattice: error: "), captured.err
    assert "rendering" not in captured.out  # refused before any work
    return lines[0]


def names(folder: Path) -> list[str]:
    return sorted(f.name for f in folder.iterdir())


# --- a colon: ffmpeg's protocol syntax (defect 7) -------------------------------------------------


def test_mp4_names_with_a_colon_are_written_and_joined(tmp_path, monkeypatch):
    """Relative names, as a user types them: take-12:30.mp4 in the working folder, a chunk in a
    folder run:1 whose own name has a colon, joined into j:1.mp4."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "run:1").mkdir()
    assert main([*MP4, "-o", "take-12:30.mp4"]) == 0
    assert main([*MP4, "--first", "2", "-o", "run:1/c-1:2.mp4"]) == 0
    assert main(["join", "take-12:30.mp4", "run:1/c-1:2.mp4", "-o", "j:1.mp4"]) == 0
    assert metadata("./j:1.mp4")["frames"] == 4
    assert names(tmp_path) == ["j:1.mp4", "run:1", "take-12:30.mp4"]
    assert names(tmp_path / "run:1") == ["c-1:2.mp4"]


# --- folders (defect 11) --------------------------------------------------------------------------


@pytest.mark.parametrize("name", [".", "..", "sub/.", "sub/.."])
@pytest.mark.parametrize(
    "command",
    [
        RENDER + ["-o"],
        ["profile", "--size", "32x18", "--frames", "1", "--warmup", "0", "-q", "--json"],
        ["accuracy", "--size", "32x18", "-q", "--json"],
        ["join", "chunk.mp4", "-o"],
    ],
    ids=["render", "profile", "accuracy", "join"],
)
def test_a_name_that_is_a_folder_is_refused(tmp_path, monkeypatch, capsys, command, name):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    assert main([*command, name]) == 2
    assert one_error(capsys) == f"wgpu-lattice: error: {name!r} names a folder: give a file name such as out.png"
    assert names(tmp_path) == ["sub"]


# --- numbered names (defect 12) -------------------------------------------------------------------


@pytest.mark.parametrize("name", ["x%c.png", "x%.0s.png", "x%s.png", "x%d%d.png", "x%(k)d.png", "50%.png"])
def test_a_pattern_that_does_not_number_every_frame_is_refused(tmp_path, capsys, name):
    assert main([*RENDER, "--frames", "3", "-o", str(tmp_path / name)]) == 2
    assert one_error(capsys).endswith(
        "3 frames need a numbered name such as frame_%04d.png (one %d, with a width such as %04d, and any other % "
        f"written %%), got {name!r}"
    )
    assert names(tmp_path) == []


@pytest.mark.parametrize("name", ["x%0999d.png", "x%099999999999d.png", "x%.99999999999d.png"])
def test_a_number_wider_than_a_name_is_refused(tmp_path, capsys, name):
    assert main([*RENDER, "--frames", "3", "-o", str(tmp_path / name)]) == 2
    assert "more than a name may have" in one_error(capsys)
    assert names(tmp_path) == []


@pytest.mark.parametrize(
    "name, written",
    [
        ("f_%03d.png", ["f_000.png", "f_001.png"]),
        ("100%%_%d.png", ["100%_0.png", "100%_1.png"]),
        ("y%5d.png", ["y    0.png", "y    1.png"]),
        ("h%#x.png", ["h0x0.png", "h0x1.png"]),
        ("-f %02i.png", ["-f 00.png", "-f 01.png"]),
    ],
)
def test_a_numbered_name_gives_each_frame_its_own_file(tmp_path, name, written):
    assert main([*RENDER, "--frames", "2", "-o", str(tmp_path / name)]) == 0
    assert names(tmp_path) == written


@pytest.mark.parametrize("name", ["x%c.png", "x%s.png", "100%%.png", "50%.png"])
def test_a_still_with_a_percent_that_numbers_nothing_keeps_its_name(tmp_path, name):
    assert not is_numbered(Path(name))
    assert main([*RENDER, "-o", str(tmp_path / name)]) == 0
    assert names(tmp_path) == [name]


# --- the rest of the family -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "name",
    ["ünïcödé-😀.png", "two\nlines.png", "  spaced  name .png", "-leading-dash.png", "x" * 250 + ".png"],
    ids=["unicode", "newline", "spaces", "dash", "long"],
)
def test_an_odd_name_is_written_as_given(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    assert main([*RENDER, "-o", name]) == 0
    assert names(tmp_path) == [name]
    assert iio.imread(name).shape == (18, 32, 4)


def test_an_mp4_name_with_a_newline_and_a_leading_dash_is_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*MP4, "-o", "-y\nz:1.mp4"]) == 0
    assert names(tmp_path) == ["-y\nz:1.mp4"]
    assert metadata(os.path.join(".", "-y\nz:1.mp4"))["frames"] == 2


def test_a_newline_in_a_name_keeps_the_error_on_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a\nb.png").mkdir()
    assert main([*RENDER, "-o", "a\nb.png"]) == 2
    assert one_error(capsys) == "wgpu-lattice: error: a\\nb.png is a folder"
