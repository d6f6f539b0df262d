"""The package on its own: `python -m build` makes the sdist and, from it, the wheel; both pass twine's
checks and carry the licence; the wheel, installed into a fresh virtual environment with nothing else,
imports and renders from a folder with no checkout in sight.

Building (setuptools in an isolated environment) and installing (the wheel's dependencies) need the
package index. Where pip says it cannot reach it, these tests skip and quote pip's line; any other
failure fails.
"""

import os
import subprocess
import sys
import tarfile
import zipfile
from email.parser import HeaderParser
from pathlib import Path

import imageio.v3 as iio
import pytest

from wgpu_lattice.render import shaders

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.packaging

# What pip (and build, which runs pip) prints when it cannot reach the index, most telling first.
# pip prints them in its retry warnings, so clean_env() keeps at least one retry.
NETWORK_ERRORS = (
    "Failed to establish a new connection",
    "Temporary failure in name resolution",
    "Name or service not known",
    "NameResolutionError",
    "Network is unreachable",
    "ConnectTimeoutError",
    "ReadTimeoutError",
    "ProxyError",
    "NewConnectionError",
    "Max retries exceeded",
)


def clean_env(**extra) -> dict:
    """This process's environment without anything that points Python at the checkout or its venv."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    # Fail fast where the index is unreachable instead of retrying for minutes.
    env.update(PIP_DEFAULT_TIMEOUT="30", PIP_RETRIES="2", **extra)
    return env


def run(cmd, timeout=300, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout, **kwargs)


def fail_or_skip_offline(what: str, proc: subprocess.CompletedProcess):
    output = proc.stdout + proc.stderr
    for message in NETWORK_ERRORS:
        at = output.find(message)
        if at >= 0:
            said = output[at:].splitlines()[0].strip()[:200]
            pytest.skip(f"{what}: the package index cannot be reached (pip: {said})")
    pytest.fail(f"{what} failed with exit status {proc.returncode}:\n{output[-3000:]}")


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    proc = run([sys.executable, "-m", "build", "--outdir", out, ROOT], env=clean_env())
    if proc.returncode != 0:
        fail_or_skip_offline("python -m build", proc)
    wheels, sdists = list(out.glob("wgpu_lattice-*.whl")), list(out.glob("wgpu_lattice-*.tar.gz"))
    assert len(wheels) == 1 and len(sdists) == 1, proc.stdout[-2000:]
    return wheels[0], sdists[0]


@pytest.fixture(scope="module")
def wheel(dist):
    return dist[0]


@pytest.fixture(scope="module")
def installed(dist, tmp_path_factory):
    """A fresh virtual environment (no system site-packages) with the wheel and its dependencies only."""
    env_dir = tmp_path_factory.mktemp("fresh") / "venv"
    proc = run([sys.executable, "-m", "venv", env_dir], timeout=120, env=clean_env())
    assert proc.returncode == 0, proc.stderr
    python = env_dir / "bin" / "python"
    proc = run([python, "-m", "pip", "install", "-q", dist[0]], timeout=600, env=clean_env())
    if proc.returncode != 0:
        fail_or_skip_offline("pip install of the wheel into a fresh venv", proc)
    return env_dir


def wheel_metadata(wheel):
    with zipfile.ZipFile(wheel) as z:
        name = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        return HeaderParser().parsestr(z.read(name).decode())


def test_twine_check_passes_on_both(dist):
    proc = run([sys.executable, "-m", "twine", "check", "--strict", *dist], timeout=120, env=clean_env())
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("PASSED") == 2, proc.stdout


def test_licence_in_the_wheel_and_the_sdist(dist):
    wheel, sdist = dist
    licence = (ROOT / "LICENSE").read_bytes()
    with zipfile.ZipFile(wheel) as z:
        names = [n for n in z.namelist() if n.endswith(".dist-info/licenses/LICENSE")]
        assert names, "LICENSE is not in the wheel"
        assert z.read(names[0]) == licence
    with tarfile.open(sdist) as t:
        top = t.getnames()[0].split("/")[0]
        assert t.extractfile(f"{top}/LICENSE").read() == licence
        for name in (
            "CHANGELOG.md",
            "README.md",
            "wgsl/march.wgsl",
            "tests/conftest.py",
            "harness/soak.py",
        ):
            assert f"{top}/{name}" in t.getnames(), name
    meta = wheel_metadata(wheel)
    assert meta["License-Expression"] == "BSD-2-Clause"
    assert meta["License-File"] == "LICENSE"


def test_wheel_metadata_says_what_it_is(wheel):
    meta = wheel_metadata(wheel)
    classifiers = meta.get_all("Classifier")
    assert "Topic :: Multimedia :: Graphics :: 3D Rendering" in classifiers
    assert "Operating System :: POSIX :: Linux" in classifiers
    for minor in range(11, 14):
        assert f"Programming Language :: Python :: 3.{minor}" in classifiers
    assert not any(c.startswith("License ::") for c in classifiers), "PEP 639: the expression replaces them"
    assert "wgsl" in meta["Keywords"].split(",")
    assert "renderer" in meta["Summary"] and "wgpu" in meta["Summary"]
    assert meta["Description-Content-Type"] == "text/markdown"
    assert meta.get_all("Project-URL") is None  # no public address exists yet; none is made up


def test_wheel_carries_shaders_and_scenes(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    sources = sorted((ROOT / "wgsl").glob("*.wgsl"))
    assert len(sources) >= 10
    with zipfile.ZipFile(wheel) as z:
        for source in sources:  # the checkout's top-level wgsl/ is the wheel's wgpu_lattice/wgsl/
            assert z.read(f"wgpu_lattice/wgsl/{source.name}") == source.read_bytes(), source.name
    assert not [n for n in names if n.endswith(".wgsl") and not n.startswith("wgpu_lattice/wgsl/")]
    assert "wgpu_lattice/scene/scenes/lattice.toml" in names


def test_wheel_carries_nothing_of_the_tests(wheel):
    """The soak, the hard cases and the float64 oracle are the checkout's harness/, not the package's."""
    names = zipfile.ZipFile(wheel).namelist()
    assert not [n for n in names if n.startswith(("harness/", "tests/", "benchmarks/"))]
    assert not [n for n in names if n.rsplit("/", 1)[-1] in ("soak.py", "hard_cases.py", "seed_reference.py")]


def test_installed_wheel_finds_its_shaders(wheel, tmp_path):
    target = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(target)
    code = (
        "import wgpu_lattice.render.shaders as s; print(s.wgsl_dir()); print(len(s.compose('march')));"
        "print(len(s.chain_of('march')))"
    )
    # only the unpacked wheel on the path, run from a folder with no checkout in sight
    proc = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"},
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    where, length, files = proc.stdout.split()
    assert Path(where) == target / "wgpu_lattice" / "wgsl"  # the wheel's own, not a checkout's
    assert int(length) == len(shaders.compose("march"))  # the whole module, composed from its needs
    assert int(files) == len(shaders.chain_of("march")) > 5


def test_wheel_in_a_fresh_venv_imports_and_renders(installed, wheel, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    assert not any((folder / "pyproject.toml").exists() for folder in (elsewhere, *elsewhere.parents))
    bin_dir = installed / "bin"
    env = clean_env(PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '/usr/bin:/bin')}")

    proc = run([bin_dir / "python", "-c", "import wgpu_lattice; print(wgpu_lattice.__file__)"], env=env, cwd=elsewhere)
    assert proc.returncode == 0, proc.stderr
    assert Path(proc.stdout.strip()).is_relative_to(installed)

    proc = run([bin_dir / "wgpu-lattice", "render", "--size", "32x18", "-q", "-o", "x.png"], env=env, cwd=elsewhere)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    image = iio.imread(elsewhere / "x.png")
    assert image.shape == (18, 32, 4)
    assert image[..., :3].max() > 40  # the lattice, not a blank frame

    proc = run([bin_dir / "wgpu-lattice", "--version"], env=env, cwd=elsewhere)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"wgpu-lattice {wheel_metadata(wheel)['Version']}"
    proc = run([bin_dir / "wgpu-lattice", "info", "--credits"], env=env, cwd=elsewhere)
    assert proc.returncode == 0 and "Jaden Halevi" in proc.stdout, proc.stderr
