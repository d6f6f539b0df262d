"""Hostile scene files are refused where they enter, in one line and at once: nesting hundreds
deep, a huge value, a device, a FIFO, a file over a megabyte, /dev/zero on the command line."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import SceneError, load


@pytest.mark.parametrize(
    "text",
    [
        "a = " + "[" * 500 + "]" * 500,
        "a = " + "{b = " * 500 + "1" + "}" * 500,
        "[geometry]\ntwist = " + "[" * 150 + "]" * 150,  # parses: the value is shown short
    ],
    ids=["arrays-500-deep", "inline-tables-500-deep", "a-value-150-deep"],
)
def test_a_deeply_nested_scene_is_one_line(tmp_path, capsys, text):
    path = tmp_path / "deep.toml"
    path.write_text(text)
    assert main(["render", "--scene", str(path), "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    lines = err.splitlines()  # the error, and where the file parses its line cut short, with a caret
    assert len(lines) in (1, 3) and err.startswith("wgpu-lattice: error: "), err[:500]
    assert all(len(line) < 200 for line in lines), err[:500]


def test_a_huge_value_is_shown_short(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text('[geometry]\ntwist = "' + "y" * 100_000 + '"')
    with pytest.raises(SceneError) as err:
        load(path)
    first, source, caret = err.value.lines()
    assert "geometry.twist = 'yyy" in first and source.startswith('  2 | twist = "yyy') and caret.endswith("^")
    assert all(len(line) < 200 for line in err.value.lines())


def test_a_device_is_refused_at_once():
    start = time.perf_counter()
    with pytest.raises(SceneError, match="scene /dev/zero is not a regular file"):
        load("/dev/zero")
    assert time.perf_counter() - start < 1.0


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "scene.toml"
    os.mkfifo(fifo)
    result = []
    thread = threading.Thread(target=lambda: result.append(pytest.raises(SceneError, load, fifo)), daemon=True)
    thread.start()
    thread.join(timeout=5)
    if thread.is_alive():  # let the thread go: open it for writing once
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        pytest.fail("loading a FIFO waited for a writer")
    assert "is not a regular file" in str(result[0].value)


def test_a_scene_file_over_a_megabyte_is_refused(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text("# " + "x" * (1 << 20) + "\n")
    with pytest.raises(SceneError, match="at most 1,048,576"):
        load(path)


def test_dev_zero_on_the_command_line_is_one_line_at_once(tmp_path):
    """`python -m wgpu_lattice` end to end on a file that never ends: the real entry point's exit
    status 2 and one line, at once (the other bad-input cases call cli.main in this process)."""
    start = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "render", "--scene", "/dev/zero", "-o", str(tmp_path / "x.png")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("wgpu-lattice: error: scene /dev/zero is not a regular file")
    assert proc.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
    assert time.perf_counter() - start < 20  # /dev/zero never ends: reading it would take the whole timeout
