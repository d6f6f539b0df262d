"""The command line's handlers are in place as the package loads, before the command line's own
imports (some 50 ms of a busy machine's start), so a Ctrl-C then is the one line and 130, not a
KeyboardInterrupt traceback (issue 35, defect 16); importing the package as a library leaves
the handlers alone."""

from __future__ import annotations

import os
import subprocess
import sys

AS_PROGRAM = """
import os, signal, sys
sys.argv = [{argv0!r}]  # as `python -m wgpu_lattice` or the wgpu-lattice script sees it
sys.orig_argv = [sys.executable, "-m", "wgpu_lattice"]
import wgpu_lattice
print(getattr(signal.getsignal(signal.SIGINT), "__name__", "?"))
os.kill(os.getpid(), signal.SIGINT)  # before main() runs: noted, and acted on by main()
from wgpu_lattice.cli import main
sys.exit(main(["scenes"]))
"""

AS_LIBRARY = """
import signal
import wgpu_lattice
print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)
"""


def python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)


def test_a_ctrl_c_before_main_is_noted_as_the_package_loads():
    for argv0 in ("-m", "/usr/local/bin/wgpu-lattice"):
        out = python(AS_PROGRAM.format(argv0=argv0))
        assert out.returncode == 130, out.stderr
        assert out.stdout == "_note\n"
        assert out.stderr == "wgpu-lattice: interrupted by SIGINT: nothing written\n"


def test_the_package_as_a_library_leaves_the_handlers_alone(tmp_path):
    out = python(AS_LIBRARY)
    assert out.stdout == "True\n", out.stderr
    # another module run with -m that imports the package (the harness, pytest) keeps them too
    (tmp_path / "other.py").write_text(AS_LIBRARY)
    out = subprocess.run([sys.executable, "-m", "other"], cwd=tmp_path, capture_output=True, text=True, timeout=60,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})  # fmt: skip
    assert out.stdout == "True\n", out.stderr
