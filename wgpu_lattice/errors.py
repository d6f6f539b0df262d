"""The project's own error types: what a user can cause, as opposed to a bug; and the one way an
error that has a place in a file says it.

Every module's user-facing error (SceneError, ExportError, SizeError, NoAdapterError, WindowError,
ShaderError) derives from LatticeError; the command line prints those as one line and exits 2,
and lets any other exception show its traceback, since that is a bug to report.

An error at a place in a file (a WGSL error, a TOML syntax error, a scene file's wrong value) names
it as compilers do, file:line:column, and shows that line with a caret under the column:

    mine.toml:4:9: geometry.twist = 9.0: out of range, allowed [-2, 2]
      4 | twist = 9.0
        |         ^

str() of such an error is those lines; the command line prints the first after its name and the
others as they are, the window's overlay and `run --watch` show the same.
"""

from __future__ import annotations

from dataclasses import dataclass

EXCERPT_WIDTH = 100  # the most characters of a source line shown: a longer one is cut round the column


@dataclass(frozen=True)
class Place:
    """Where an error is: the file as the user knows it, the line and column (1-based; None where
    not known) and that line's text ("" where not known)."""

    file: str
    line: int | None = None
    column: int | None = None
    source: str = ""

    def __str__(self) -> str:
        return self.file + "".join(f":{n}" for n in (self.line, self.column) if n is not None)


def excerpt(place: Place | None) -> list[str]:
    """The source line of `place` after its number, and a caret under its column: none where
    there is no source line; a long line cut to EXCERPT_WIDTH round the column, with "..."."""
    if place is None or place.line is None or not place.source.strip():
        return []
    text = place.source.rstrip("\r\n").replace("\t", " ")  # one column a character, as naga counts
    indent = len(text) - len(text.lstrip())
    text, column = text.rstrip()[indent:], max((place.column or 1) - 1 - indent, 0)
    if len(text) > EXCERPT_WIDTH:
        start = max(0, min(column - EXCERPT_WIDTH // 2, len(text) - EXCERPT_WIDTH))
        head, tail = ("..." if start else ""), ("..." if start + EXCERPT_WIDTH < len(text) else "")
        text, column = head + text[start : start + EXCERPT_WIDTH] + tail, column - start + len(head)
    number = str(place.line)
    shown = [f"  {number} | {text}"]
    if place.column is not None:
        shown.append(f"  {' ' * len(number)} | {' ' * min(column, len(text) + 1)}^")  # past the end: what is missing
    return shown


def located(message: str, place: Place | None) -> list[str]:
    """An error's lines: "file:line:column: message", then the source line and its caret."""
    if place is None:
        return [message]
    return [f"{place}: {message}", *excerpt(place)]


class LatticeError(Exception):
    """An error a user can cause; its message is meant for them as it is. Given a `place`, it
    names it and shows its source line (located); lines() gives the lines, str() them joined."""

    place: Place | None = None

    def __init__(self, message: str = "", place: Place | None = None):
        self.message, self.place = message, place  # what is wrong, and where
        self._lines = located(message, place)
        super().__init__("\n".join(self._lines))

    def lines(self) -> list[str]:
        """The error's first line (its place and what is wrong), then the source line and caret."""
        return list(getattr(self, "_lines", None) or [str(self)])


class MissingExtra(LatticeError, ImportError):
    """An optional dependency is not installed; the message names the extra that brings it."""


class ExportError(LatticeError, ValueError):
    """An output that cannot be written (an image, a video, a profile or accuracy report); the
    message names the file and says why."""
