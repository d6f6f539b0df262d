"""No adapter, or no device on it: one line saying so, with the hint that fixes it, exit status 2,
and no file written (issue 35, defect 4). wgpu-native raises where it once returned None, and
logs an error per backend that failed; neither is a traceback or a second line here."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

NOWHERE = "/nonexistent/icd.json"
# every place the Vulkan and EGL loaders look for a driver, pointed at nothing
NO_DRIVERS = {"VK_ICD_FILENAMES": NOWHERE, "VK_DRIVER_FILES": NOWHERE, "__EGL_VENDOR_LIBRARY_FILENAMES": NOWHERE}

FAILING_DEVICE = """
import sys
import wgpu
from wgpu_lattice.cli import main

def out_of_memory(self, **kwargs):
    raise RuntimeError("Request device failed: Out of Memory\\n\\nCaused by:\\n  not enough memory left")

wgpu.GPUAdapter.request_device_sync = out_of_memory
sys.exit(main(sys.argv[1:]))
"""


def run(args, cwd, env=None, script=None):
    command = [sys.executable, "-c", script, *args] if script else [sys.executable, "-m", "wgpu_lattice", *args]
    env = {**os.environ, **(env or {})}
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


def error_lines(stderr: str) -> list[str]:
    """Our lines on stderr (a driver's loader may print its own first, libEGL's warning)."""
    return [line for line in stderr.splitlines() if not line.startswith("libEGL") and line.strip()]


@pytest.mark.parametrize("args", [["info"], ["render", "--size", "64x36", "-q", "-o", "a.png"]])
def test_no_driver_is_the_documented_line_with_its_hint(tmp_path, args):
    out = run(args, tmp_path, NO_DRIVERS)
    assert out.returncode == 2, out.stderr
    lines = error_lines(out.stderr)
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("wgpu-lattice: error: no GPU adapter found: install a GPU driver"), lines
    assert "apt-get install mesa-vulkan-drivers" in lines[0]
    assert os.listdir(tmp_path) == []


def test_a_device_that_cannot_be_made_is_one_line(tmp_path):
    out = run(["info"], tmp_path, script=FAILING_DEVICE)
    assert out.returncode == 2, out.stderr
    lines = error_lines(out.stderr)
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith("wgpu-lattice: error: cannot make a device on "), lines
    assert lines[0].endswith("Out of Memory: not enough memory left"), lines
