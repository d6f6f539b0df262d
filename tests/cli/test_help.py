"""What `--help` tells: every option of every command explained, every default shown (and the
one run's window really opens at); a bare `wgpu-lattice` prints the help and exits 0."""

from __future__ import annotations

import argparse
import inspect
import re
import subprocess
import sys

import pytest

from wgpu_lattice.cli import build_parser, main, shown_default

PARSER = build_parser()
COMMANDS = next(a for a in PARSER._actions if isinstance(a, argparse._SubParsersAction)).choices


def help_text(argv: list[str], capsys) -> str:
    with pytest.raises(SystemExit) as done:
        main([*argv, "--help"])
    assert done.value.code == 0
    return capsys.readouterr().out


def entries(text: str) -> dict[str, str]:
    """Each option's entry of the help ("--fps FPS  frames per second ... (default 30)"), whitespace
    folded, by each of its option strings."""
    found, current = {}, None
    section = text.split("\noptions:\n", 1)[1].split("\n\n", 1)[0]
    for line in section.splitlines():
        if re.match(r"  -", line):
            current = [line.strip()]
            for name in re.findall(r"(?:^|, )(--?[\w-]+)", line.strip().split("  ")[0]):
                found[name] = current
        else:
            current.append(line.strip())
    return {name: " ".join(lines) for name, lines in found.items()}


def options(parser):
    return [a for a in parser._actions if a.option_strings and a.help is not argparse.SUPPRESS]


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_every_option_is_explained_and_shows_its_default(command, capsys):
    parser = PARSER if command is None else COMMANDS[command]
    shown = entries(help_text([] if command is None else [command], capsys))
    for action in options(parser):
        entry = shown[action.option_strings[-1]]
        invocation = ", ".join(action.option_strings)
        assert action.help and len(entry) > len(invocation) + 2, f"{command} {invocation} has no help"
        flag = isinstance(action.default, bool)  # on or off is what its name says
        if (
            not flag
            and action.default not in (None, argparse.SUPPRESS)
            and not isinstance(action, argparse._VersionAction)
        ):
            assert "default" in entry, f"{command} {invocation}: its default {action.default!r} is not shown"
            if "default:" not in entry:  # not described in words: the value itself
                assert f"(default {shown_default(action.default)})" in entry, entry


@pytest.mark.parametrize(
    "command, option, text",
    [
        ("render", "--output", "(default lattice.mp4)"),
        ("render", "--fps", "(default 30)"),
        ("render", "--time", "default: the scene file's time where it holds a view, else 0"),
        ("render", "--crf", "(default 10)"),
        ("profile", "--warmup", "(default 10)"),
        ("info", "--json", "JSON"),
        ("join", "--output", "the joined MP4"),
    ],
)
def test_the_defaults_people_asked_about(command, option, text, capsys):
    assert text in entries(help_text([command], capsys))[option]


def test_run_says_the_size_its_window_opens_at(capsys):
    from wgpu_lattice.window.window import LatticeWindow

    opens_at = inspect.signature(LatticeWindow).parameters["size"].default
    assert COMMANDS["run"].get_default("size") == tuple(opens_at)
    assert f"(default {opens_at[0]}x{opens_at[1]})" in entries(help_text(["run"], capsys))["--size"]


def test_a_bare_command_prints_the_help_and_exits_0():
    proc = subprocess.run([sys.executable, "-m", "wgpu_lattice"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: wgpu-lattice") and proc.stderr == ""
    for command in COMMANDS:
        assert re.search(rf"^    {command} ", proc.stdout, re.M), command
