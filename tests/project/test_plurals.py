"""Counts said right: "1 frame", "2 frames", and no "frame(s)" in any message of the package."""

import io
import re
import tokenize
from pathlib import Path

import wgpu_lattice
from wgpu_lattice.plural import counted

PACKAGE = Path(wgpu_lattice.__file__).parent


def test_a_count_of_one_is_singular():
    assert [counted(n, "frame") for n in (0, 1, 2)] == ["0 frames", "1 frame", "2 frames"]
    assert counted(1, "temporary file") == "1 temporary file" and counted(3, "index", "indices") == "3 indices"


def test_no_message_says_word_s():
    """Every string in the package's source, its f-strings' text included (docstrings too)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for token in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
            if token.type == tokenize.STRING and re.search(r"[a-z]\(s\)", token.string):
                found.append(f"{path.relative_to(PACKAGE)}:{token.start[0]}: {token.string[:60]}")
    assert not found, found
