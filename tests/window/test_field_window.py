"""The window on a scene's own field (docs/fields.md): under the governor, with the field's last
check in its status panel, and a broken edit of the field file shown there with its place while
the last good picture stays."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from tests.window.offscreen import offscreen_window
from wgpu_lattice.cli import main
from wgpu_lattice.render import shaders

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def draw(w, frames: int = 1) -> np.ndarray:
    for _ in range(frames):
        image = np.asarray(w.canvas.draw())
    return image


@pytest.fixture
def field_window(tmp_path, monkeypatch):
    """A LatticeWindow (offscreen) on a copy of examples/gyroid with its bound understated, its
    quality left to the governor."""
    monkeypatch.chdir(tmp_path)
    shutil.copy(EXAMPLES / "gyroid.wgsl", tmp_path / "gyroid.wgsl")
    text = (EXAMPLES / "gyroid.toml").read_text().replace("lipschitz = 1.75", "lipschitz = 1.0")
    (tmp_path / "gyroid.toml").write_text(text)
    w = offscreen_window(str(tmp_path / "gyroid.toml"), (64, 36), record_fps=24)
    w.overlay.expanded = True  # the status panel, not the one line of a window this small
    w.folder = tmp_path
    draw(w, 2)  # "compiling", then the pipelines
    yield w
    w.finish()
    shaders.clear()  # the next test reads its own copy of the file


def test_the_window_runs_a_field_file_under_the_governor_and_shows_its_check(field_window):
    w = field_window
    first = draw(w, 3)
    assert w.governor is not None and first[..., :3].std() > 5  # walls, not one flat colour
    assert not any("check:" in line for line in w.overlay.lines["status"])  # none run yet
    assert main(["check", str(w.folder / "gyroid.toml"), "-q"]) == 1
    draw(w)
    status = w.overlay.lines["status"]
    assert "check: failed: the field's gradient reaches 1.73: set lipschitz = 1.8" in status


def test_a_broken_field_file_is_shown_with_its_place_and_the_picture_stays(field_window):
    w = field_window
    before = draw(w, 2)
    wgsl = w.folder / "gyroid.wgsl"
    lines = wgsl.read_text().split("\n")
    n = next(i for i, line in enumerate(lines) if line.startswith("const WALL"))
    lines[n] = lines[n].replace(";", "", 1)
    wgsl.write_text("\n".join(lines))
    shaders.clear()
    assert w.rebuild() is False
    draw(w)
    status = w.overlay.lines["status"]
    # naga names the next token; the line is moved back to the broken one (shader_error.broken_line)
    assert f'reload failed: gyroid.wgsl:{n + 1}:18: expected `;`, found "const"' in status, status
    assert status[-2:] == [f"  {n + 1} | {lines[n]}", f"  {' ' * len(str(n + 1))} | {' ' * 17}^"], status
    assert w.renderer.scene.geometry["lipschitz"] == 1.0 and draw(w).shape == before.shape
