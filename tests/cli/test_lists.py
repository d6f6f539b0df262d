"""What the command line lists: `scenes` in the window's number-key order (the seed's figure
order), --scene's help the built-in scenes, and accuracy --knob's help the knobs."""

import re

import pytest

from wgpu_lattice.cli import main
from wgpu_lattice.scene.model import builtin_names, in_figure_order
from wgpu_lattice.scene.quality import KNOBS


def test_scenes_are_listed_after_their_number_keys_in_figure_order(capsys):
    assert main(["scenes"]) == 0
    rows = [line.split()[:2] for line in capsys.readouterr().out.splitlines()[1:] if not line.startswith(" ")]
    assert rows == [[str(k), name] for k, (_, name) in enumerate(in_figure_order(), 1)]
    figures = [figure for figure, _ in in_figure_order()]
    assert figures == sorted(figures) and [name for _, name in rows] != sorted(name for _, name in rows)


def _help(capsys, *argv) -> str:
    with pytest.raises(SystemExit):
        main([*argv, "--help"])
    return re.sub(r"\s+", " ", capsys.readouterr().out)


@pytest.mark.parametrize("command", ["render", "run", "profile", "accuracy", "check"])
def test_scene_help_names_every_built_in_scene(capsys, command):
    assert f"a built-in scene ({', '.join(builtin_names())}) or the path of a .toml file" in _help(capsys, command)


def test_knob_help_names_every_knob(capsys):
    assert f"the knobs: {', '.join(KNOBS)} (docs/accuracy.md)" in _help(capsys, "accuracy")
