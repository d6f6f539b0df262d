"""What a user sees of the package itself: its version, its changelog."""

import subprocess
import sys
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def test_version_flag_prints_the_project_version():
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "--version"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"wgpu-lattice {PROJECT['version']}"


def test_changelog_has_a_section_for_this_version():
    lines = (ROOT / "CHANGELOG.md").read_text().splitlines()
    headings = [line for line in lines if line.startswith("## ")]
    assert headings and headings[0].split()[1] == PROJECT["version"]
