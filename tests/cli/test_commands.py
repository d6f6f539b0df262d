"""The command line: what each command prints, and its errors (one line, exit status 2, nothing
written), called through cli.main in this process; one render runs the real `python -m wgpu_lattice`."""

import json
import subprocess
import sys

import imageio.v3 as iio
import pytest

from wgpu_lattice.cli import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "wgpu_lattice", *args], capture_output=True, text=True, timeout=300)


def test_info_names_adapter_features_and_limits(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    for word in ("adapter", "backend", "timestamp-query", "max-texture-dimension-2d", "max-buffer-size"):
        assert word in out


def test_info_json(capsys):
    assert main(["info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["backend"] and isinstance(info["software"], bool)
    assert info["limits"]["max-texture-dimension-2d"] >= 2048


def test_render_png_through_module_entry_point(tmp_path):
    """End to end: the module entry point renders, prints and exits 0 in a process of its own."""
    out = tmp_path / "frame.png"
    proc = run("render", "--size", "48x27", "--time", "1.5", "-o", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"rendering lattice at 48x27: 1 frame to {out}\nwrote {out}: ")
    assert iio.imread(out).shape == (27, 48, 4)


def test_render_numbered_frames(tmp_path):
    assert main(["render", "--size", "32x18", "--frames", "2", "-q", "-o", str(tmp_path / "f%03d.png")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f000.png", "f001.png"]


# (arguments, message on stderr, whether argparse rejects them); {tmp} is the test's tmp_path.
ERROR_CASES = {
    "unknown-scene": (["render", "--scene", "latice", "-o", "{tmp}/x.png"], "did you mean 'lattice'", False),
    "bad-extension": (["render", "-o", "{tmp}/x.bmp"], "must end in", False),
    "fps-zero": (["render", "--fps", "0", "-o", "{tmp}/x.png"], "argument --fps: must be between", True),
    "size-not-wxh": (["render", "--size", "wide", "-o", "{tmp}/x.png"], "640x360", True),
    "time-inf": (["render", "--time", "inf", "-o", "{tmp}/x.png"], "argument --time: must be a finite", True),
    "time-nan": (["render", "--time", "nan", "-o", "{tmp}/x.png"], "argument --time: must be a finite", True),
    "time-huge": (["render", "--time", "1e30", "-o", "{tmp}/x.png"], "within +-1e+12", True),
    "frames-zero": (["render", "--frames", "0", "-o", "{tmp}/x.png"], "argument --frames: must be at least 1", True),
    "frames-not-int": (["render", "--frames", "2.5", "-o", "{tmp}/x.png"], "expected an integer, got '2.5'", True),
    "first-negative": (["render", "--first", "-1", "-o", "{tmp}/x.png"], "argument --first: must be at least 0", True),
    "gop-zero": (["render", "--gop", "0", "-o", "{tmp}/x.mp4"], "argument --gop: must be at least 1", True),
    "scene-is-folder": (["render", "--scene", "{tmp}", "-o", "{tmp}/x.png"], "is a folder", False),
    "size-too-big": (["render", "--size", "100000x100000", "-o", "{tmp}/x.png"], "outside 1..", False),
    "profile-frames-zero": (["profile", "--frames", "0"], "argument --frames: must be at least 1", True),
    "profile-warmup-negative": (["profile", "--warmup", "-1"], "argument --warmup: must be at least 0", True),
    "run-max-fps-negative": (
        ["run", "--max-fps", "-1"],
        "argument --max-fps: must be 0 (uncapped) or a positive",
        True,
    ),
    "run-unknown-backend": (["run", "--backend", "wx"], "argument --backend: invalid choice: 'wx'", True),
    "profile-json-no-folder": (["profile", "--json", "{tmp}/no/p.json"], "does not exist", False),
}


@pytest.mark.parametrize("args, message, by_argparse", ERROR_CASES.values(), ids=ERROR_CASES.keys())
def test_errors_are_clear_and_exit_2(tmp_path, capsys, args, message, by_argparse):
    args = [a.format(tmp=tmp_path) for a in args]
    if by_argparse:  # argparse reports the error and raises SystemExit(2) itself
        with pytest.raises(SystemExit) as exit_:
            main(args)
        code = exit_.value.code
    else:
        code = main(args)
    err = capsys.readouterr().err
    assert code == 2, (args, err)
    assert message in err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_library_errors_speak_in_api_terms(tmp_path):
    from wgpu_lattice.output.export import ExportError, as_clip, check_target

    with pytest.raises(ExportError, match="^fps must be between 0.01 and 1000"):
        check_target(tmp_path / "x.png", as_clip(frames=1, fps=0.0))
    with pytest.raises(ExportError, match="^frames must be at least 1"):
        check_target(tmp_path / "x.png", as_clip(frames=0))


def test_a_programming_error_shows_its_traceback(monkeypatch, tmp_path):
    """Only the project's own errors become one line: a bug must not hide behind exit status 2."""
    from wgpu_lattice.render import renderer

    def broken(*args, **kwargs):
        raise ValueError("a bug")

    monkeypatch.setattr(renderer.Renderer, "render", broken)
    with pytest.raises(ValueError, match="a bug"):
        main(["render", "--size", "32x18", "-o", str(tmp_path / "x.png")])
