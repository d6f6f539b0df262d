"""Values that start with a dash: a negative number or size (-2e12, -inf, -5x5) is refused by the
option's own check, not argparse's "expected one argument"; a file name that starts with a dash
(-o -take.png) is written as given; and /dev/stdout, which `-o -` points to, takes every format
(render --format, the lines render prints going to stderr)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from wgpu_lattice.cli import main

TIME = "argument --time: must be a finite number of seconds within +-1e+12, got"


def argument_error(capsys, command: str) -> str:
    lines = capsys.readouterr().err.splitlines()
    assert lines[0].startswith("usage: ") and lines[-1].startswith(f"wgpu-lattice {command}: error: argument ")
    return lines[-1]


@pytest.mark.parametrize(
    "argv, said",
    [
        (["render", "--time", "-2e12"], f"{TIME} -2e12"),
        (["render", "--time", "-inf"], f"{TIME} -inf"),
        (["render", "--fps", "-1e3"], "argument --fps: must be between 0.01 and 1000, got -1e3"),
        (["render", "--gop", "-1e3"], "argument --gop: expected an integer, got '-1e3'"),
        (["run", "--shot-size", "-5x5"], "argument --shot-size: size must be positive, got '-5x5'"),
        (["accuracy", "--time", "2", "-2e12"], f"{TIME} -2e12"),
        (["check", "--time", "-nan"], f"{TIME} -nan"),
    ],
)
def test_a_negative_value_is_refused_by_its_option(tmp_path, capsys, argv, said):
    with pytest.raises(SystemExit) as exit_:
        main([*argv, *(["-o", str(tmp_path / "x.png")] if argv[0] == "render" else [])])
    assert exit_.value.code == 2
    assert said in argument_error(capsys, argv[0])
    assert list(tmp_path.iterdir()) == []


def test_a_file_name_with_a_leading_dash_is_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["render", "--size", "32x18", "-q", "-o", "-take.png"]) == 0
    assert [p.name for p in tmp_path.iterdir()] == ["-take.png"]


def test_dash_points_to_dev_stdout(capsys):
    assert main(["render", "-o", "-"]) == 2
    assert capsys.readouterr().err == (
        "wgpu-lattice: error: '-' is not an output here: give a file name (./- for one named -), or /dev/stdout\n"
    )


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("mp4", b"ftyp"), ("gif", b"GIF89a")])
def test_dev_stdout_takes_every_format(fmt, magic):
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "render", "--size", "32x18", "--frames", "2" if fmt != "png" else "1",
         "--format", fmt, "-o", "/dev/stdout"],
        capture_output=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert magic in proc.stdout[:12]
    lines = proc.stderr.decode().splitlines()
    assert lines[0].startswith("rendering lattice at 32x18") and lines[1].startswith("wrote /dev/stdout")


def test_a_name_of_no_format_says_how_to_name_one(capsys):
    assert main(["render", "-o", "/dev/null"]) == 2
    said = "; for a device, a FIFO or /dev/stdout, name its format (render --format)\n"
    assert capsys.readouterr().err.endswith(said)


def test_a_format_that_is_not_the_names_is_refused(tmp_path, capsys):
    assert main(["render", "--format", "mp4", "-o", str(tmp_path / "x.png")]) == 2
    assert capsys.readouterr().err == "wgpu-lattice: error: 'x.png' ends in .png, not the .mp4 of the MP4 asked for\n"
