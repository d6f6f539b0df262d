"""The package's code stays in pieces one can read: no class over 250 lines, no function over 80.

A class or function counts from its `def` or `class` line to its last line, docstring and comments
included; a function inside a class or another function counts on its own too.
"""

import ast
from pathlib import Path

import wgpu_lattice

PACKAGE = Path(wgpu_lattice.__file__).resolve().parent
LIMITS = {"class": 250, "function": 80}

# Over a limit today, each to be cut to size (then struck from here): "path:name" -> its lines.
# A name here that is back within its limit fails too, so the list only shrinks.
ALLOWED: dict[str, int] = {}


def sizes() -> dict[str, tuple[str, int]]:
    """Every class and function in the package: "path:name" (path from the package, the names of
    what it is nested in before its own) -> ("class" or "function", its lines)."""
    found = {}

    def walk(node, path: str, outer: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                name = f"{outer}{child.name}"
                kind = "class" if isinstance(child, ast.ClassDef) else "function"
                found[f"{path}:{name}"] = (kind, child.end_lineno - child.lineno + 1)
                walk(child, path, f"{name}.")
            else:
                walk(child, path, outer)

    for file in sorted(PACKAGE.rglob("*.py")):
        walk(ast.parse(file.read_text(encoding="utf-8")), file.relative_to(PACKAGE).as_posix(), "")
    return found


def test_no_class_over_250_lines_and_no_function_over_80():
    over = {key: lines for key, (kind, lines) in sizes().items() if lines > LIMITS[kind]}
    unlisted = {key: lines for key, lines in over.items() if key not in ALLOWED}
    assert not unlisted, f"over the limits ({LIMITS}): {unlisted}"
    cut = sorted(set(ALLOWED) - set(over))
    assert not cut, f"within the limits now: strike from ALLOWED {cut}"


def test_the_walk_finds_the_window_and_the_renderer():
    """The walk sees classes and the methods in them (a test that finds nothing would pass)."""
    found = sizes()
    assert found["window/window.py:LatticeWindow"][0] == "class"
    assert found["render/renderer.py:Renderer.render"][0] == "function"
    assert found["window/window.py:LatticeWindow"][1] > 100
