"""Counts in words: 1 frame, 2 frames; never a word with "(s)" after it."""

from __future__ import annotations


def counted(count: int, word: str, plural: str | None = None) -> str:
    """`count` and `word`, in the plural (`plural`, else word + "s") unless it is 1: "1 sample",
    "64 samples", "2 Renderers", "3 temporary files"."""
    return f"{count} {word if count == 1 else plural or word + 's'}"
