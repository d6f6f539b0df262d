"""A mistyped option, command or choice is a usage error (status 2) that says what was meant, by
the usage of the command it was given to."""

import pytest

from wgpu_lattice.cli import main


def _usage_error(capsys, argv) -> str:
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    return capsys.readouterr().err.rstrip("\n").split("\n")[-1]


@pytest.mark.parametrize(
    "argv, said",
    [
        (["render", "--sise", "64x36"], "wgpu-lattice render: error: unrecognized arguments: --sise 64x36 "
         "(did you mean --size?)"),
        (["profile", "--frams=3"], "wgpu-lattice profile: error: unrecognized arguments: --frams=3 "
         "(did you mean --frames?)"),
        (["run", "--watchh", "--shotsize", "8x8"], "wgpu-lattice run: error: unrecognized arguments: --watchh "
         "--shotsize 8x8 (did you mean --watch, --shot-size?)"),
        (["render", "--zzz"], "wgpu-lattice render: error: unrecognized arguments: --zzz"),
    ],
    ids=["size", "frames", "two", "none-near"],
)  # fmt: skip
def test_a_mistyped_option_says_the_one_meant(capsys, argv, said):
    assert _usage_error(capsys, argv) == said


def test_a_mistyped_command_says_the_one_meant(capsys):
    said = _usage_error(capsys, ["rendr"])
    assert said.startswith("wgpu-lattice: error: argument command: invalid choice: 'rendr' (did you mean 'render'? ")
    assert said.endswith("choose from 'render', 'join', 'info', 'profile', 'run', 'accuracy', 'check', 'scenes')")


@pytest.mark.parametrize(
    "argv, said",
    [
        (["render", "--format", "pgn"], "argument --format: invalid choice: 'pgn' (did you mean 'png'? choose from "),
        (["run", "--backend", "glwf"], "argument --backend: invalid choice: 'glwf' (did you mean 'glfw'? choose from "),
        (["run", "--backend", "tk"], "argument --backend: invalid choice: 'tk' (choose from 'glfw', 'qt')"),
    ],
)
def test_a_mistyped_choice_says_the_one_meant(capsys, argv, said):
    assert said in _usage_error(capsys, argv)
