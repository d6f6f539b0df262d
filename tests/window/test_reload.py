"""Hot reload (`run --watch`) under Xvfb: saving the scene file changes the picture; a broken
scene file or broken WGSL keeps the last good pipeline running and reports the error; a fix
resumes. The window reads a copy of the WGSL (WGPU_LATTICE_SHADERS), never the real sources."""

import re
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from tests.xwindow import Window
from wgpu_lattice.render import shaders
from wgpu_lattice.render.shader_error import broken_line
from wgpu_lattice.scene.model import Scene, SceneError, builtin_dir, load
from wgpu_lattice.window.reload import failure, scene_file

LATTICE = (builtin_dir() / "lattice.toml").read_text()


@pytest.fixture(scope="module")
def watched(display, tmp_path_factory):
    """A paused --watch window on a scene file and a WGSL folder of the test's own."""
    folder = tmp_path_factory.mktemp("watch")
    wgsl = folder / "wgsl"
    shutil.copytree(shaders.wgsl_dir(), wgsl)
    (folder / "mine.toml").write_text(LATTICE)
    w = Window(
        display, "--size", "160x90", "--watch", "--scene", str(folder / "mine.toml"),
        cwd=folder, env={shaders.SHADERS_ENV: str(wgsl)},
    )  # fmt: skip
    try:
        w.paused_at = w.toggle("space", r"paused at T = ([\d.]+) s").group(1)
        w.folder, w.wgsl = folder, wgsl
        time.sleep(0.3)  # the watcher's thread is up by now
        yield w
    finally:
        assert w.close() == 0


def brightness(image) -> float:
    return float(image.astype(float).mean())


def test_saving_the_scene_file_changes_the_picture(watched):
    before = watched.still()
    # an untwisted lattice: every bar moves
    (watched.folder / "mine.toml").write_text(LATTICE.replace('kind = "lattice"', 'kind = "lattice"\ntwist = 0.0'))
    watched.wait_line(r"^wgpu-lattice: reloaded after mine\.toml changed$")
    watched.wait(lambda: np.abs(watched.shot().astype(int) - before).max() > 40, 10, "the picture to change")
    assert f"paused at T = {watched.paused_at} s" in watched.title()  # time and pause survive


def test_a_bad_scene_file_keeps_the_last_good_picture(watched):
    watched.wait_title(r"\| 64 samples", 60)  # converged first (still() may settle on two frames alike)
    good = watched.still()
    (watched.folder / "mine.toml").write_text(LATTICE.replace('kind = "lattice"', 'kind = "latice"'))
    line = watched.wait_line(
        r"^wgpu-lattice: reload failed: (.*) \(the last good pipeline keeps running\)$", stream="err"
    )
    assert line.group(1) == "mine.toml:4:8: geometry.kind = 'latice': expected one of 'lattice', 'sphere', 'file'"
    watched.wait_line(r'^    4 \| kind = "latice"$', stream="err")  # the line, and the caret under its value
    watched.wait_line(r"^      \|        \^$", stream="err")
    watched.wait_title(r"\| ERROR mine\.toml:4:8: geometry\.kind = 'latice'")
    assert watched.proc.poll() is None
    assert np.array_equal(watched.shot(), good)
    (watched.folder / "mine.toml").write_text(LATTICE)
    watched.wait_line(r"^wgpu-lattice: reloaded after mine\.toml changed$")
    watched.wait(lambda: "ERROR" not in watched.title(), 10, "the error to clear")


def test_broken_wgsl_keeps_the_window_running_and_a_fix_resumes(watched):
    watched.wait_title(r"\| 64 samples", 60)  # converged first (still() may settle on two frames alike)
    good = watched.still()
    common = (watched.wgsl / "common.wgsl").read_text()
    (watched.wgsl / "common.wgsl").write_text(common + "fn broken( {\n")
    line = common.count("\n") + 1
    watched.wait_title(rf"\| ERROR common\.wgsl:{line}:12: expected identifier")
    watched.wait_line(rf"^wgpu-lattice: reload failed: common\.wgsl:{line}:12: expected identifier", stream="err")
    assert watched.proc.poll() is None
    assert np.array_equal(watched.shot(), good)
    assert f"paused at T = {watched.paused_at} s" in watched.title()
    # the fix, and a visible change of another file: the blit inverts the picture
    blit = (watched.wgsl / "blit.wgsl").read_text()
    inverted, found = re.subn(r"(let c = [^;]+\.rgb);", r"\1;\n    let c = vec3f(1.0) - c0;", blit)
    assert found == 1, "blit.wgsl no longer reads its colour as `let c = ....rgb;`"
    (watched.wgsl / "blit.wgsl").write_text(inverted.replace("let c = textureLoad", "let c0 = textureLoad", 1))
    (watched.wgsl / "common.wgsl").write_text(common)
    watched.wait(lambda: "ERROR" not in watched.title(), 10, "the error to clear")
    watched.wait(lambda: brightness(watched.shot()) > 255 - brightness(good) - 20, 10, "the inverted picture")
    assert f"paused at T = {watched.paused_at} s" in watched.title()


def test_scene_file_is_the_file_a_scene_comes_from(tmp_path):
    mine = tmp_path / "mine.toml"
    mine.write_text(LATTICE)
    assert scene_file(str(mine)) == mine.resolve()
    assert scene_file("normals").name == "normals.toml" and scene_file("normals").is_file()
    assert scene_file(load("normals")) is None and isinstance(load("normals"), Scene)


def test_a_missing_semicolon_is_reported_on_its_own_line(wgsl_copy):
    """naga reports a missing `;` at the next token, lines further on; the error (render's as
    the reload's) names the line that lacks it, with that line's source and a caret after it."""
    lines = (wgsl_copy / "common.wgsl").read_text().split("\n")
    # the first `const ...;` followed by a blank or comment line: the next token is 2+ lines on
    n = next(
        i for i, line in enumerate(lines[:-1])
        if line.startswith("const ") and ";" in line and lines[i + 1].strip()[:2] in ("", "//")
    )  # fmt: skip
    broken = lines[n].replace(";", "", 1)
    (wgsl_copy / "common.wgsl").write_text("\n".join(lines[:n] + [broken] + lines[n + 1 :]))
    with pytest.raises(shaders.ShaderError) as caught:
        shaders.module("post")
    column = len(broken.split("//")[0].rstrip()) + 1
    assert (caught.value.line, caught.value.column) == (n + 1, column)  # not naga's place, past it
    got = failure(caught.value)
    assert (got.file, got.line, got.source) == ("common.wgsl", n + 1, broken)
    assert str(got).startswith(f"common.wgsl:{n + 1}:{column}: expected")
    caret = " " * (len(str(n + 1)) + 3) + "| " + " " * (column - 1) + "^"
    assert got.lines() == [f"reload failed: {got}", f"  {n + 1} | {broken.strip()}", caret]
    assert str(caught.value).split("\n") == [str(got), f"  {n + 1} | {broken.strip()}", caret]


def test_an_error_with_a_token_before_it_on_its_line_keeps_its_place():
    text = "fn a() {\n    let x = 1 let y = 2;\n}\n"
    assert broken_line(text, 2, 15, "expected `;`, found 'let'") == (2, 15)
    assert broken_line("let x = 1 // one\n\n// two\nlet y = 2;\n", 4, 1, "expected `;`") == (1, 10)
    assert broken_line("a\nb\n", 2, 1, "unknown identifier: `b`") == (2, 1)


def test_failure_is_one_line():
    class Fake(Exception):
        pass

    text = "Validation Error\n\nCaused by:\n  In wgpuDeviceCreateComputePipeline\n    Pipeline constant error: 'X'"
    assert str(failure(Fake(text))) == "Pipeline constant error: 'X'"
    syntax = SceneError("mine: TOML syntax error: Expected '=' (at line 3, column 5)")
    assert str(failure(syntax, Path("/a/mine.toml"))) == (
        "mine.toml: TOML syntax error: Expected '=' (at line 3, column 5)"
    )


def test_an_edited_field_file_reloads_and_a_broken_one_keeps_the_last_picture(display, tmp_path):
    """A scene's own field (docs/fields.md) is watched beside its scene file."""
    sphere = "fn sdf(p: vec3f, time: f32) -> f32 {\n    return length(p - vec3f(0.0, 0.0, 3.0)) - RADIUS;\n}\n"
    (tmp_path / "ball.wgsl").write_text("const RADIUS = 1.0;\n" + sphere)
    (tmp_path / "ball.toml").write_text('[geometry]\nwgsl = "ball.wgsl"\n')
    w = Window(display, "--size", "160x90", "--watch", "--scene", str(tmp_path / "ball.toml"), cwd=tmp_path)
    try:
        w.toggle("space", r"paused at T = ([\d.]+) s")
        time.sleep(0.3)  # the watcher's thread is up by now
        small = w.still()
        (tmp_path / "ball.wgsl").write_text("const RADIUS = 2.0;\n" + sphere)
        w.wait_line(r"^wgpu-lattice: reloaded after ball\.wgsl changed$")
        w.wait(lambda: (np.abs(w.shot().astype(int) - small) > 40).mean() > 0.1, 10, "the bigger ball")
        # converged first: late in the accumulation two frames 0.2 s apart may round alike
        w.wait_title(r"\| 64 samples", 60)
        big = w.still()
        (tmp_path / "ball.wgsl").write_text("const RADIUS = 2.0\n" + sphere)
        w.wait_title(r"\| ERROR ball\.wgsl:1:")
        assert "| 64 samples" in w.title()  # the failed build left the accumulation as it was
        # the title may say so before the window draws again (its "compiling" frame still on
        # screen): then the last good picture
        w.wait(lambda: np.array_equal(w.shot(), big), 10, "the last good picture")
        assert w.proc.poll() is None
    finally:
        assert w.close() == 0
