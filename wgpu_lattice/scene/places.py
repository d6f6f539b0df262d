"""Where in a scene file's text a key is, for the errors that name file:line:column: a value that
breaks its rule is shown at the value, an unknown key at the key, a TOML syntax error where the
parser stopped.

The text is read line by line, as a scene file is written: [table] headers, `key = value` and
dotted keys (`geometry.twist = 0.5`), and inline tables (`geometry = { twist = 0.5 }`), enough
for every scene file the window, the docs and the examples write.
"""

from __future__ import annotations

import re

from ..errors import Place

_NAME = r"(?:[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*')"
_HEADER = re.compile(rf"^\s*\[\s*({_NAME}(?:\s*\.\s*{_NAME})*)\s*\]")
_ASSIGN = re.compile(rf"^\s*({_NAME}(?:\s*\.\s*{_NAME})*)\s*=\s*")
_PARTS = re.compile(_NAME)
_AT = re.compile(r"\s*\(at line (\d+), column (\d+)\)$")


def parts(dotted: str) -> list[str]:
    """A dotted TOML key's names, unquoted: 'a."b.c"' -> ['a', 'b.c']."""
    return [name.strip("\"'") for name in _PARTS.findall(dotted)]


def _inline(line: str, start: int, name: str, value: bool) -> int | None:
    """The 0-based column of `name = ` inside an inline table from `start` of `line`."""
    found = re.search(rf"[{{,]\s*({re.escape(name)})\s*=\s*", line[start:])
    if found is None:
        return None
    return start + (found.end() if value else found.start(1))


def key_column(text: str, key: str, value: bool = True) -> tuple[int, int] | None:
    """The 1-based (line, column) of `key` ("section.key", "time", or a table "geometry") in a
    scene file's `text`: of its value where `value`, else of the key; None where it is not
    there as a line of its own."""
    want, table, fallback = parts(key), [], None
    for n, line in enumerate(text.split("\n"), 1):
        if header := _HEADER.match(line):
            table = parts(header[1])
            if table == want:
                return n, header.start(1) + 1
            continue
        assign = _ASSIGN.match(line)
        if assign is None:
            continue
        full = table + parts(assign[1])
        if full == want:
            return n, (assign.end() if value else assign.start(1)) + 1
        if full == want[: len(full)] and (column := _inline(line, assign.end(), want[-1], value)) is not None:
            return n, column + 1
        if fallback is None and full[: len(want)] == want:
            fallback = n, assign.start(1) + 1  # a table given by its dotted keys
    return fallback


def key_place(file: str, text: str, key: str, value: bool = True) -> Place | None:
    """The Place of `key` in the scene file `file` of text `text` (key_column), or None."""
    found = key_column(text, key, value)
    if found is None:
        return None
    return Place(file, found[0], found[1], text.split("\n")[found[0] - 1])


def syntax_place(file: str, text: str, message: str) -> tuple[str, Place | None]:
    """tomllib's message, less its "(at line L, column C)", and that Place of `file`."""
    found = _AT.search(message)
    if found is None:
        return message, None
    line, column = int(found[1]), int(found[2])
    lines = text.split("\n")
    source = lines[line - 1] if 0 < line <= len(lines) else ""
    return message[: found.start()], Place(file, line, column, source)
