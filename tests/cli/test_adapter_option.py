"""--adapter TEXT picks the adapter as WGPU_LATTICE_ADAPTER=TEXT does, for every command that makes
a GPU device; one that matches none is refused in one line that names the option. Each runs in a
process of its own, as the choice is made once a process."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV = {k: v for k, v in os.environ.items() if k != "WGPU_LATTICE_ADAPTER"} | {"PYTHONPATH": str(ROOT)}


def _cli(*args, cwd=None) -> subprocess.CompletedProcess:
    command = [sys.executable, "-m", "wgpu_lattice.cli", *args]
    return subprocess.run(command, capture_output=True, text=True, env=ENV, cwd=cwd, timeout=120)


def _backends() -> list[str]:
    from wgpu_lattice.render import gpu

    gpu.adapter()  # the environment's choice, as the suite's other tests make it
    import wgpu

    return sorted({a.info["backend_type"] for a in wgpu.gpu.enumerate_adapters_sync()})


def test_the_adapter_is_the_one_named():
    backends = _backends()
    if len(backends) < 2:
        pytest.skip(f"one backend here ({backends}): nothing to choose between")
    for backend in backends:
        proc = _cli("info", "--adapter", backend.lower())
        assert proc.returncode == 0, proc.stderr
        assert f"backend   {backend}\n" in proc.stdout


@pytest.mark.parametrize(
    "args",
    [
        ["info"],
        ["render", "--size", "16x9", "-o", "x.png", "-q"],
        ["profile", "--size", "16x9", "--frames", "1", "-q"],
        ["accuracy", "--size", "16x9", "--time", "1", "--knob", "samples=1", "-q"],
        ["check", "-q"],
        ["run", "--size", "16x9", "--frames", "1"],
    ],
    ids=lambda args: args[0],
)
def test_an_adapter_that_is_not_there_is_refused_naming_the_option(tmp_path, args):
    proc = _cli(*args, "--adapter", "No-Such-GPU", cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith("wgpu-lattice: error: no adapter matches --adapter 'no-such-gpu'; there are: ")
    assert not (tmp_path / "x.png").exists()
