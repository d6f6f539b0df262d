"""Write docs/cli.md: every command's `--help`, verbatim, wrapped at a fixed width.

Run from the checkout root after changing an option: `python docs/make_cli_reference.py`.
tests/project/test_docs.py fails when docs/cli.md no longer matches what `--help` prints.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

COLUMNS = 100  # argparse wraps at COLUMNS - 2; fixed so that the file does not depend on the terminal
OUT = Path(__file__).resolve().parent / "cli.md"


def commands(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser]]:
    """The program's own parser, then each command's, in the order `--help` lists them."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return [(parser.prog, parser), *((p.prog, p) for p in sub.choices.values())]


def reference(parser: argparse.ArgumentParser | None = None) -> str:
    """docs/cli.md's text: a heading and the help of each command in a text block."""
    if parser is None:
        from wgpu_lattice.cli import build_parser

        parser = build_parser()
    before = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(COLUMNS)
    try:
        helps = [(name, p.format_help()) for name, p in commands(parser)]
    finally:
        if before is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = before
    version = f"{sys.version_info.major}.{sys.version_info.minor}"
    lines = [
        "# Command line reference",
        "",
        "Every command's `--help`, verbatim (argparse as Python " + version + " formats it, "
        f"{COLUMNS} columns). Made by `python docs/make_cli_reference.py`; do not edit by hand.",
        "",
        " · ".join(f"[{name}](#{name.replace(' ', '-')})" for name, _ in helps),
    ]
    for name, text in helps:
        lines += ["", f"## {name}", "", "```text", text.rstrip("\n"), "```"]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.path.insert(0, str(OUT.parent.parent))  # the checkout's package, not an installed one
    OUT.write_text(reference(), encoding="utf-8")
    print(f"wrote {OUT}")
