"""What `render` prints: by default what it renders and wrote, with -q nothing but errors, with
--stats (-v) the last frame's march statistics too; and its bar counts the samples of pictures
that accumulate (output/export.py), so a single converged still shows its progress."""

import dataclasses
import subprocess
import sys

from wgpu_lattice.cli import main
from wgpu_lattice.output.export import export
from wgpu_lattice.render.renderer import Renderer
from wgpu_lattice.scene.model import load


def test_render_q_prints_nothing_on_success_and_the_error_on_failure(tmp_path):
    out = tmp_path / "a.png"
    args = [sys.executable, "-m", "wgpu_lattice", "render", "--size", "32x18", "--accumulate", "2", "-q"]
    proc = subprocess.run([*args, "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "", "") and out.is_file()
    proc = subprocess.run([*args, "-o", str(tmp_path / "a.txt")], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and proc.stdout == "" and proc.stderr.startswith("wgpu-lattice: error: ")


def test_render_stats_prints_the_march_statistics_and_the_default_does_not(tmp_path, capsys):
    out = str(tmp_path / "a.png")
    assert main(["render", "--size", "32x18", "-o", out]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in lines] == ["rendering lattice at 32x18", f"wrote {out}"]
    for flag in ("--stats", "-v"):
        assert main(["render", "--size", "32x18", flag, "-o", out]) == 0
        said = capsys.readouterr().out
        assert "march steps per ray (last frame): mean " in said and "map evaluations per traced pixel" in said
        assert "passes dispatched: march" in said


def test_the_bar_counts_the_samples_of_an_accumulated_still(tmp_path, capsys):
    renderer = Renderer(dataclasses.replace(load("lattice"), accumulate=5), (32, 18))
    export(renderer, tmp_path / "a.png", progress=True)
    bar = capsys.readouterr().err
    assert "5/5" in bar and "sample" in bar
    export(Renderer(load("lattice"), (32, 18)), tmp_path / "b.png", progress=True)
    assert capsys.readouterr().err == ""  # one frame of one sample: nothing to count


def test_render_counts_the_statistics_only_where_it_prints_them(tmp_path, capsys, monkeypatch):
    """Compiled out by default (Renderer(stats=False)); counted with -v, and for a field file's
    scene, whose NaN pixels the warning names."""
    made, init = [], Renderer.__init__

    def spy(self, *args, **kwargs):
        init(self, *args, **kwargs)
        made.append(self.plan.stats)

    monkeypatch.setattr(Renderer, "__init__", spy)
    out = str(tmp_path / "a.png")
    assert main(["render", "--size", "32x18", "-o", out]) == 0
    assert main(["render", "--size", "32x18", "-v", "-o", out]) == 0
    (tmp_path / "nan.wgsl").write_text(
        "fn sdf(p: vec3f, time: f32) -> f32 { return length(p) - 1.0; }\n"
        "fn colour(p: vec3f, time: f32) -> vec3f { return vec3f(sqrt(-1.0 - abs(p.x))); }\n"
    )
    (tmp_path / "nan.toml").write_text('[geometry]\nwgsl = "nan.wgsl"\n')
    capsys.readouterr()
    assert main(["render", "--scene", str(tmp_path / "nan.toml"), "--size", "32x18", "-o", out]) == 0
    assert made == [False, True, True]
    assert "pixels of the last frame were NaN or infinite" in capsys.readouterr().err
