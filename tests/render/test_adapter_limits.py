"""Settings the adapter cannot honour, and errors that say what went wrong: a scene whose loops
llvmpipe would cut short is refused in every mode with the reason; a missing adapter says so on
every try (wgpu's errors and WGSL that is not UTF-8: tests/render/test_shaders.py); a Renderer used from
two threads at once says so."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import pytest

from wgpu_lattice import Renderer
from wgpu_lattice.cli import main
from wgpu_lattice.render import gpu, limits
from wgpu_lattice.render.plan import FramePlan
from wgpu_lattice.render.renderer import RendererBusy
from wgpu_lattice.scene.model import builtin_names, load
from wgpu_lattice.scene.quality import PRESETS

LIMIT = limits.loop_limit(gpu.adapter().info)
on_llvmpipe = pytest.mark.skipif(LIMIT is None, reason="no loop limit is known on this adapter")

# --- loops the adapter would cut short (defect 4) ------------------------------------------------


def test_llvmpipe_is_known_to_cut_loops_short_and_other_adapters_are_not():
    assert limits.loop_limit({"device": "llvmpipe (LLVM 15.0.6, 256 bits)", "description": "Mesa 22.3.6"}) == 65_535
    assert limits.loop_limit({"device": "NVIDIA H100 80GB HBM3", "description": "570.86"}) is None
    shown = gpu.describe()["limits"]["loop-iterations-per-invocation"]
    assert shown == (LIMIT if LIMIT is not None else "none known")


@on_llvmpipe
def test_raymarch_cost_with_64_samples_is_refused_on_llvmpipe_with_the_reason():
    scene = load("raymarch-cost").with_knobs(antialias="full", samples=64)
    with pytest.raises(limits.LoopLimitError) as caught:
        Renderer(scene, (32, 18))
    message = str(caught.value)
    runs = limits.loop_iterations(scene)["march"]  # 64 samples of 1500 steps, their counts, the legend
    assert 64 * 1500 < runs < 64 * 1600
    assert message.startswith(
        f"raymarch-cost: its march pass may run {runs:,} loop iterations in one shader invocation"
    )
    assert "(64 samples of up to 1500 steps)" in message and "more than the 65,535 llvmpipe runs" in message


@on_llvmpipe
def test_the_refine_pass_of_adaptive_anti_aliasing_is_counted_too():
    scene = load("lattice").with_quality("reference").with_knobs(antialias="adaptive", samples=64)
    assert set(limits.loop_iterations(scene)) == {"march", "refine"}
    with pytest.raises(limits.LoopLimitError, match="its refine pass may run"):
        Renderer(scene, (8, 4))


@on_llvmpipe
def test_the_refine_pass_s_grid_at_an_edge_is_counted():
    """edge_samples = 16 at 4,500 steps: each of the 16 rays of a pixel at an edge may take them all."""
    scene = load("lattice-lambert").with_knobs(max_steps=4500, edge_samples=16)
    assert limits.loop_iterations(scene)["refine"] > 16 * 4500
    assert limits.loop_iterations(scene.with_knobs(edge_samples=1))["refine"] < 4600
    with pytest.raises(limits.LoopLimitError, match=r"its refine pass may run .* \(16 samples of up to 4500 steps"):
        Renderer(scene, (320, 180))
    with pytest.raises(limits.LoopLimitError, match=r"lower quality.edge_samples \(or edge_below"):
        Renderer(scene, (320, 180))


@on_llvmpipe
def test_the_grid_is_counted_only_at_the_sizes_it_runs_at():
    """medium's grid runs below 360 rows: 20,000 steps are refused at 320x180 (4 rays a pixel at an
    edge, each up to all of them), allowed at 640x360, and refused again where it is resized to 320x180."""
    scene = load("lattice").with_knobs(max_steps=20000)
    with pytest.raises(limits.LoopLimitError, match=r"4 samples of up to 20000 steps"):
        Renderer(scene, (320, 180))
    r = Renderer(scene, (640, 360))
    assert max(limits.loop_iterations(scene, r.plan).values()) <= LIMIT  # the refine pass one ray a pixel
    assert max(limits.loop_iterations(scene, FramePlan.of(scene, (320, 180))).values()) > LIMIT
    with pytest.raises(limits.LoopLimitError):
        r.resize((320, 180))
    assert r.size == (640, 360)  # kept, and still renders
    r.read(r.render(2.0))


def test_every_built_in_scene_at_every_preset_is_within_the_limit():
    for name in builtin_names():
        for preset in PRESETS:
            scene = load(name).with_quality(preset)
            assert max(limits.loop_iterations(scene).values()) <= limits.LLVMPIPE_LOOP_ITERATIONS, (name, preset)
            limits.check_loops(scene, gpu.adapter().info)


@on_llvmpipe
@pytest.mark.parametrize(
    "command", [["render", "-o", "{tmp}/x.png"], ["profile", "--frames", "1"], ["accuracy", "--knob", "max_steps=25"]]
)
def test_every_command_refuses_such_a_scene_before_rendering(tmp_path, capsys, command):
    scene = tmp_path / "heavy.toml"
    scene.write_text('[quality]\npreset = "reference"\nsamples = 64\n')
    argv = [arg.format(tmp=tmp_path) for arg in command]
    assert main([*argv, "--scene", str(scene), "--size", "16x8", "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: heavy: its march pass may run") and err.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["heavy.toml"]


@on_llvmpipe
def test_run_refuses_such_a_scene_before_any_window(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)  # the scene is refused before a display is looked for
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    scene = tmp_path / "heavy.toml"
    scene.write_text('[quality]\nantialias = "full"\nsamples = 64\nmax_steps = 2000\n')
    assert main(["run", "--scene", str(scene), "--size", "16x8"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wgpu-lattice: error: heavy: its march pass may run") and err.count("\n") == 1


# --- errors that say what went wrong (defect 12) -----------------------------------------------

TWO_TRIES = """
from wgpu_lattice import Renderer
for _ in range(2):
    try:
        Renderer("lattice", (8, 4))
    except Exception as err:
        print(type(err).__name__, err)
"""


def test_a_missing_adapter_says_so_on_every_try():
    env = {**os.environ, "WGPU_LATTICE_ADAPTER": "no-such-adapter"}
    out = subprocess.run([sys.executable, "-c", TWO_TRIES], env=env, capture_output=True, text=True, timeout=120)
    lines = out.stdout.splitlines()
    assert len(lines) == 2, out.stdout + out.stderr
    for line in lines:
        assert line.startswith("NoAdapterError no adapter matches WGPU_LATTICE_ADAPTER='no-such-adapter'"), line


# --- one thread at a time (defect 13) ----------------------------------------------------------


def test_a_renderer_in_use_by_another_thread_says_so():
    r = Renderer("lattice", (16, 8))
    inside, tried, outcome = threading.Event(), threading.Event(), []

    def during_the_frame(_encoder):
        inside.set()
        tried.wait(30)

    def work():
        n = r.render(2.0, after=during_the_frame)
        outcome.append(r.read(n).shape)

    thread = threading.Thread(target=work, name="worker")
    thread.start()
    assert inside.wait(30)
    try:
        for call in (lambda: r.render(2.0), r.read, r.stats, lambda: r.resize((8, 4))):
            with pytest.raises(RendererBusy, match="in use by thread 'worker': a Renderer takes calls from one thread"):
                call()
    finally:
        tried.set()
        thread.join(30)
    assert outcome == [(8, 16, 4)]
    r.render(3.0)  # one thread after another is fine
    assert r.read().shape == (8, 16, 4) and r.size == (16, 8)
