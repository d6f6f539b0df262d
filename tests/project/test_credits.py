"""The credits: `wgpu-lattice info --credits` names every work without asking for a GPU, and the
README's Credits section matches the package's list."""

import re
from pathlib import Path

import pytest

from wgpu_lattice import credits
from wgpu_lattice.cli import main
from wgpu_lattice.render import gpu

ROOT = Path(__file__).resolve().parents[2]


def authors(credit):
    return [a.strip() for a in re.split(r",| and ", credit.author) if a.strip()]


def test_info_credits_prints_every_work_without_a_gpu(capsys, monkeypatch):
    def no_gpu():
        raise AssertionError("--credits must not ask for an adapter")

    monkeypatch.setattr(gpu, "describe", no_gpu)
    assert main(["info", "--credits"]) == 0
    out = capsys.readouterr().out
    flat = " ".join(out.split())
    for c in credits.CREDITS:
        for name in authors(c):
            assert name in flat
        assert " ".join(c.source.split()) in flat
        if c.url:
            assert c.url in out.split()
    assert "written for this project from the description" in flat
    assert "BSD-2-Clause" in flat


@pytest.mark.parametrize(
    "needed",
    [
        "Jaden Halevi",
        "WebGL Infinite Lattice",
        "sdBoxFrame",
        "normalsSDF",
        "Filmic Worlds",
        "Jarzynski",
        "Olano",
        "bright pass",
        "sRGB",
    ],
)
def test_credits_name_what_the_issue_asks_for(needed):
    assert needed in credits.text()


def test_readme_credits_section_matches_the_package_list():
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Credits", 1)[1].split("\n## ", 1)[0]
    flat = " ".join(section.split())
    for c in credits.CREDITS:
        for name in authors(c):
            assert name in flat, name
        if c.url:
            assert c.url in flat, c.url
    assert "written for this project" in flat
