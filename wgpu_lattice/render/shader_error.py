"""The error of a WGSL source that does not compile, or of a field file that cannot be a field:
at the line that is broken (broken_line), which it shows with a caret (errors.located)."""

from __future__ import annotations

import re

from ..errors import LatticeError, Place

MISSING = re.compile(r"expected `[;,)\]}]`")  # naga's word for a closing token left out


class ShaderError(LatticeError, ValueError):
    """A WGSL source that does not compile: `file`, `line` and `column` (1-based, None where naga
    gave no place), naga's `message`, and the source line it points at (`text`, "" where not
    known), shown under the first line with a caret."""

    def __init__(self, file: str, line: int | None, column: int | None, message: str, text: str = ""):
        self.file, self.line, self.column, self.message, self.text = file, line, column, message, text
        super().__init__(message, Place(file, line, column, text))

    def __reduce__(self):  # a Dask worker's error travels to the client whole
        return ShaderError, (self.file, self.line, self.column, self.message, self.text)


def broken_line(text: str, line: int, column: int, message: str) -> tuple[int, int]:
    """The (line, column) to report for naga's error at (line, column) of source `text`. naga
    reports where it found the token it did not expect, so a missing `;` at the end of line 24
    is reported at the next token, 26:1. Where the message is that a closing token was expected
    (`;`, `,`, `)`, `]`, `}`) and nothing but blanks and comments lies between the token before
    and the reported place, the broken line is that token's: the place just after it. Any other
    error ("expected global item ..., found `let`") is where naga says."""
    lines = text.split("\n")
    if not MISSING.match(message) or not 1 <= line <= len(lines):
        return line, column
    if lines[line - 1][: column - 1].split("//")[0].strip():
        return line, column  # a token before it on the same line: the place is right
    for n in range(line - 1, 0, -1):
        code = lines[n - 1].split("//")[0].rstrip()
        if code.strip():
            return n, len(code) + 1
    return line, column


def at_source(file: str, text: str, line: int, column: int, message: str) -> ShaderError:
    """The ShaderError of naga's `message` at (line, column) of `file`, whose source is `text`:
    moved to the broken line (broken_line), with that line's text."""
    line, column = broken_line(text, line, column, message)
    lines = text.split("\n")
    return ShaderError(file, line, column, message, lines[line - 1] if 0 < line <= len(lines) else "")
