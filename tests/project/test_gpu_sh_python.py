"""benchmarks/gpu.sh checks the Python it is given before it installs anything: too old a one
(Ubuntu 22.04's 3.10; wgpu 0.32 needs 3.11) is one line naming a newer Python on the PATH, or how
to get one where there is none."""

import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FAKE = '#!/bin/sh\ncase "$2" in *sys.exit*) exit {code};; *print*) echo {version};; esac\n'


def python(folder: Path, name: str, version: str) -> None:
    """A stand-in for Python `version` named `name`: it answers gpu.sh's version check."""
    path = folder / name
    path.write_text(FAKE.format(code=int(version < "3.11"), version=version))
    path.chmod(0o755)


def gpu_sh(folder: Path) -> subprocess.CompletedProcess:
    for tool in ("dirname", "mktemp", "rm"):
        (folder / tool).symlink_to(shutil.which(tool))
    env = {"PATH": str(folder), "PYTHON": "python3", "HOME": os.environ.get("HOME", "/tmp")}
    return subprocess.run(["/bin/bash", str(ROOT / "benchmarks" / "gpu.sh")], env=env, capture_output=True, text=True)


def test_too_old_a_python_is_refused_first_with_how_to_get_one(tmp_path):
    python(tmp_path, "python3", "3.10")
    done = gpu_sh(tmp_path)
    assert done.returncode == 1 and done.stdout == ""
    assert done.stderr == (
        "gpu.sh: python3 is Python 3.10; wgpu-lattice needs 3.11 or later (wgpu 0.32 does): install one "
        "(Ubuntu 22.04: apt-get install python3.11 python3.11-venv; or uv python install 3.11) and run again "
        "with PYTHON=python3.11\n"
    )


def test_too_old_a_python_names_a_newer_one_on_the_path(tmp_path):
    python(tmp_path, "python3", "3.10")
    python(tmp_path, "python3.12", "3.12")
    done = gpu_sh(tmp_path)
    assert done.returncode == 1
    assert done.stderr.endswith("needs 3.11 or later (wgpu 0.32 does): run again with PYTHON=python3.12\n")
