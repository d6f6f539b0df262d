"""What a caller or a file hands in, checked where it enters: hostile scene files are one line, the
Python API refuses what it cannot answer for (naming the argument), and output names get a
message about what was given."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import wgpu_lattice
from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import SceneError, load

# --- hostile scene files -------------------------------------------------------------------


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
    assert err.count("\n") == 1 and err.startswith("wgpu-lattice: error: ") and len(err) < 200, err[:500]


def test_a_huge_value_is_shown_short(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text('[geometry]\ntwist = "' + "y" * 100_000 + '"')
    with pytest.raises(SceneError) as err:
        load(path)
    assert "geometry.twist = 'yyy" in str(err.value) and len(str(err.value)) < 200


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


# --- the Python API -----------------------------------------------------------------------

POINT = [[0.1, 0.2, 0.3]]


@pytest.mark.parametrize("t", [float("nan"), float("inf"), -float("inf"), 1e30, -2e12])
def test_probes_refuse_a_time_they_cannot_use(t):
    with pytest.raises(ValueError, match=r"^time must be a finite number of seconds within \+-1e\+12"):
        wgpu_lattice.sdf(POINT, time=t)
    with pytest.raises(ValueError, match=r"^time must be a finite number"):
        wgpu_lattice.march(POINT, [[0.0, 0.0, 1.0]], time=t)


def test_the_renderer_refuses_a_time_it_cannot_use():
    r = Renderer("lattice", (16, 16))
    with pytest.raises(ValueError, match="^time must be a finite number"):
        r.render(float("nan"))
    r.render(1e12)  # the bound itself is fine


@pytest.mark.parametrize(
    "point, axis", [([0.0, 0.0, 1e20], "z"), ([1e39, 0.0, 0.0], "x"), ([0.0, -2e4, 0.5], "y"), ([1e5, 0.0, 0.0], "x")]
)
def test_probes_refuse_points_they_cannot_represent(point, axis):
    with pytest.raises(ValueError, match=rf"^points\[1\] has {axis} = .*beyond what the probes can represent"):
        wgpu_lattice.sdf([[0.1, 0.2, 0.3], point])
    with pytest.raises(ValueError, match=rf"^origins\[0\] has {axis} ="):
        wgpu_lattice.march([point], [[0.0, 0.0, 1.0]])


def test_probes_answer_at_the_edge_of_their_range():
    """Just inside the bounds the answer is still the float64 reference's, to within a third of
    the thinnest frame (limits.py): the bound is where answers stop describing the point asked."""
    from harness import seed_reference as ref

    p = np.random.default_rng(3).uniform(-1.0, 1.0, (2000, 3)) + [9998.0, -9998.0, 1e6]
    got = wgpu_lattice.sdf(p, 0.5).astype(np.float64)
    clear = ref.slab_distance(p, 0.5) > 1e-2
    assert clear.mean() > 0.9
    assert np.abs(got - ref.lattice(p, 0.5))[clear].max() < 0.016 / 3


@pytest.mark.parametrize("size", [(64.7, 36.2), (64, 36, 3), 64, (64,), ("64", "36"), (True, 36), (0, 36), (64, -1)])
def test_renderer_sizes_must_be_two_positive_integers(size):
    with pytest.raises(ValueError, match=r"^size must be \(width, height\), two positive integers, got "):
        Renderer("lattice", size)


def test_renderer_sizes_may_be_numpy_integers():
    r = Renderer("lattice", np.array([20, 10]))
    assert r.size == (20, 10) and isinstance(r.size[0], int)


def test_an_unknown_pass_is_refused():
    r = Renderer("lattice", (16, 16))
    with pytest.raises(ValueError, match="unknown pass 'bogus': this Renderer's passes are march, post"):
        r.render(0.0, passes=["bogus"])


def test_reading_a_frame_a_resize_dropped_says_so():
    r = Renderer("lattice", (32, 18))
    n = r.render(0.0)
    r.resize((40, 20))
    with pytest.raises(RuntimeError, match=f"frame {n} was dropped by the resize to 40x20"):
        r.read(n)
    with pytest.raises(RuntimeError, match="dropped by the resize"):
        r.read()  # the latest frame is that one
    r.render(0.1)
    assert r.read().shape == (20, 40, 4)


# --- output names ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, message",
    [
        ("", "the output name is empty: give a file name such as out.png"),
        (".png", "'.png' is only an extension: give a name before it, such as out.png"),
        (".MP4", "'.MP4' is only an extension: give a name before it, such as out.MP4"),
        ("{tmp}/d.png/", "ends in '/', so it names a folder: give a file name such as out.png"),
    ],
    ids=["empty", "only-an-extension", "only-an-extension-upper", "trailing-slash"],
)
def test_output_names_get_a_message_about_what_was_given(tmp_path, capsys, name, message):
    assert main(["render", "--size", "16x16", "-o", name.format(tmp=tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err == f"wgpu-lattice: error: {message}\n" or (message in err and err.count("\n") == 1), err
    assert list(tmp_path.iterdir()) == []


def test_an_empty_scene_name_says_so(tmp_path, capsys):
    assert main(["render", "--scene", "", "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: the scene name is empty: give a built-in scene (")
    assert "lattice" in err and "folder" not in err


@pytest.mark.parametrize("option", ["--json", "--trace"])
def test_profile_outputs_get_the_same_checks(tmp_path, capsys, option):
    assert main(["profile", "--size", "16x16", option, ""]) == 2
    assert "the output name is empty" in capsys.readouterr().err
