"""The README and docs/ say what the program does: docs/cli.md is every command's --help as it is
now, the keys tables are the window's key table, every relative link leads somewhere, the GIF opens
and moves, the two commands are the ones CI runs, and the examples given run."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from wgpu_lattice.cli import build_parser
from wgpu_lattice.scene.model import load
from wgpu_lattice.window.keys import KEYS

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
PAGES = [README, ROOT / "CONTRIBUTING.md", *sorted(DOCS.glob("*.md"))]


@pytest.fixture(scope="module")
def make_cli():
    spec = importlib.util.spec_from_file_location("make_cli_reference", DOCS / "make_cli_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def section(text: str, heading: str) -> str:
    return text.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]


# --- docs/cli.md: --help, verbatim -------------------------------------------------------------


def test_cli_reference_is_every_commands_help_as_now(make_cli):
    committed = (DOCS / "cli.md").read_text(encoding="utf-8")
    made_with = re.search(r"argparse as Python (\d+\.\d+) formats it", committed).group(1)
    if made_with == f"{sys.version_info.major}.{sys.version_info.minor}":
        assert make_cli.reference() == committed, "docs/cli.md is stale: run python docs/make_cli_reference.py"
    # on any Python: every command and every option string is there, in its command's section
    for name, parser in make_cli.commands(build_parser()):
        block = committed.split(f"\n## {name}\n", 1)[1].split("\n## ", 1)[0]
        for action in parser._actions:
            for option in action.option_strings:
                assert re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", block), f"{name} {option}"


def test_an_option_added_without_regenerating_is_caught(make_cli):
    parser = build_parser()
    render = dict(make_cli.commands(parser))["wgpu-lattice render"]
    render.add_argument("--sparkle", type=float, default=0.5, help="an option nobody documented")
    text = make_cli.reference(parser)
    assert "--sparkle SPARKLE" in text and "an option nobody documented (default 0.5)" in text
    assert text != (DOCS / "cli.md").read_text(encoding="utf-8")


def test_cli_reference_does_not_depend_on_the_terminal(make_cli, monkeypatch):
    monkeypatch.setenv("COLUMNS", "40")
    narrow = make_cli.reference()
    monkeypatch.setenv("COLUMNS", "200")
    assert make_cli.reference() == narrow
    assert os.environ["COLUMNS"] == "200"  # put back as it was


# --- the keys ----------------------------------------------------------------------------------


def test_keys_table_is_exactly_the_window_key_table():
    text = (ROOT / "docs/window.md").read_text(encoding="utf-8")
    table = section(text, "Keys").split("| key | what it does |", 1)[1].split("\n\n", 1)[0]
    labels = re.findall(r"^\| `([^`]+)` \|", table, re.M)
    assert labels == [key.label for key in KEYS]


def test_the_readme_names_the_first_keys_and_links_the_table():
    keys = section(README.read_text(encoding="utf-8"), "Keys")
    assert "(docs/window.md#keys)" in keys
    for label in ("Space", "S ", "L ", "H ", "Esc"):
        assert label in keys, label


# --- links, the picture, the length -----------------------------------------------------------


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(page: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    return {slug(h) for h in re.findall(r"^#+ (.+)$", text, re.M)}


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_leads_somewhere(page):
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    assert links or page.name in ("layout.md", "credits.md", "cli.md", "testing.md")
    for link in links:
        if re.match(r"[a-z]+:", link):
            continue
        path, _, anchor = link.partition("#")
        target = (page.parent / path).resolve() if path else page
        assert target.is_file(), f"{page.name}: {link} leads nowhere"
        if anchor:
            assert anchor in anchors(target), f"{page.name}: {link}: no such heading in {target.name}"


def test_the_first_screen_shows_the_flight_moving():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert any("](docs/flight.gif)" in line for line in lines[:12]), "the GIF is not in the first screen"
    gif = DOCS / "flight.gif"
    assert gif.stat().st_size < 1.6e6
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames >= 20 and im.size == (320, 180)
        frames = []
        for k in (0, im.n_frames - 1):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB")).astype(int))
    assert frames[0].mean() > 20  # the lattice, not a black frame
    assert np.abs(frames[0] - frames[1]).mean() > 10  # it moves


def test_the_readme_reads_in_five_minutes():
    assert len(README.read_text(encoding="utf-8").split()) < 1500


# --- the two commands are CI's ------------------------------------------------------------------


def test_the_readme_commands_are_the_ones_ci_runs():
    blocks = re.findall(r"```sh\n(.*?)\n```", section(README.read_text(encoding="utf-8"), "Two commands"), re.S)
    setup, tests = blocks
    ci = (ROOT / ".ci" / "run").read_text()
    assert setup.startswith("bash .ci/run --setup-only && ")
    assert '"${1:-}" = "--setup-only"' in ci
    render = setup.split(" && ", 1)[1]
    assert f"render with {render}" in ci  # what --setup-only says to run next
    assert tests in ci.splitlines(), "README's test command is not the one .ci/run runs"


# --- the examples run -------------------------------------------------------------------------


def test_the_scenes_page_example_is_a_valid_scene_file(tmp_path):
    text = (DOCS / "scenes.md").read_text(encoding="utf-8")
    example = re.search(r"```toml\n(description = .*?)```", text, re.S).group(1)
    tables = set(re.findall(r"^\[(\w+)\]$", example, re.M))
    assert {"geometry", "camera", "view", "marcher", "effects", "quality"} <= tables
    path = tmp_path / "full.toml"
    path.write_text(example)
    scene = load(path)
    assert scene.description == "my lattice" and scene.quality["samples"] == 4


def test_the_python_page_example_runs():
    pytest.importorskip("flip_evaluator", reason="image_error's FLIP needs the accuracy extra")
    text = (DOCS / "python.md").read_text(encoding="utf-8")
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    names: dict = {}
    exec(compile(code, "docs/python.md", "exec"), names)
    assert names["image"].shape == (180, 320, 4) and len(names["clip"]) == 3
    assert 0 < names["image_error"].errors(names["sharp_image"], names["image"])["flip"] < 0.5
    assert names["d"].shape == (2,) and names["hits"].t.shape == (2,)


def test_the_readme_shader_copy_line_gives_a_folder_the_renderer_reads(tmp_path):
    block = section(README.read_text(encoding="utf-8"), "Editing the shaders")
    copy = re.search(r'^python -c "(.*)"$', block, re.M).group(1)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run([sys.executable, "-c", copy], cwd=tmp_path, env=env, check=True, timeout=60)
    package = ROOT / "wgsl"
    copied = sorted(p.name for p in (tmp_path / "my-wgsl").glob("*.wgsl"))
    assert copied == sorted(p.name for p in package.glob("*.wgsl"))
    shader = tmp_path / "my-wgsl" / "sdf.wgsl"
    shader.write_text(shader.read_text() + "\nfn broken( {\n")  # the copy is what is read: break it
    proc = subprocess.run(
        [sys.executable, "-m", "wgpu_lattice", "render", "--size", "48x27", "-q", "-o", "a.png"],
        cwd=tmp_path,
        env={**env, "WGPU_LATTICE_SHADERS": "my-wgsl"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "sdf.wgsl" in proc.stderr, proc.stderr
