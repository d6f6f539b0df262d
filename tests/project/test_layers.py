"""The package's layers, guarded: each subpackage imports only the layers below it.

    base (errors, signals, streams, credits, progress, plural, _version)  <  scene  <  render  <  output
        <  window, measure  <  cli

Every import in every module counts, at the top or inside a function; the harness, the tests and
the benchmarks stand outside the package and may import any of it.
"""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "wgpu_lattice"
BASE = {"errors", "signals", "streams", "credits", "progress", "plural", "_version"}
RANK = {"scene": 1, "render": 2, "output": 3, "window": 4, "measure": 4, "cli": 5, "__main__": 5}
# the package's own __init__ names the public API lazily: it may point anywhere, and nothing imports it back
TOP = {"__init__"}


def layer(module: str) -> str:
    """The layer of a dotted module under wgpu_lattice ('render' for wgpu_lattice.render.gpu)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def rank(name: str) -> int:
    return 0 if name in BASE else RANK[name]


def imports(path: Path) -> set[str]:
    """The wgpu_lattice modules a file imports, as absolute dotted names."""
    here = "wgpu_lattice." + ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
    package = here if path.name == "__init__.py" else here.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("wgpu_lattice")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if not module.startswith("wgpu_lattice"):
                continue
            if module.count(".") == 0 or (node.module is None and node.level):
                # `from . import x` / `from wgpu_lattice import x`: each name is a module or a public name
                found |= {f"{module}.{a.name}" for a in node.names}
            else:
                found.add(module)
    return found


def edges() -> list[tuple[str, str]]:
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        source = "wgpu_lattice." + ".".join(path.relative_to(PACKAGE).with_suffix("").parts)
        out += [(source, target) for target in imports(path)]
    return out


def test_every_module_belongs_to_a_layer():
    for path in PACKAGE.rglob("*.py"):
        name = layer("wgpu_lattice." + ".".join(path.relative_to(PACKAGE).with_suffix("").parts))
        assert name in BASE | set(RANK) | TOP, f"{path}: in no layer; add it to the table above"


def test_no_layer_imports_a_higher_one():
    wrong = []
    for source, target in edges():
        a, b = layer(source), layer(target)
        if a in TOP:
            continue
        if b in TOP:  # `from wgpu_lattice import Renderer` from inside: the public names sit above all
            wrong.append(f"{source} imports the package's public names ({target}): import the module")
        elif rank(b) > rank(a) or (rank(a) == rank(b) == 4 and a != b):
            wrong.append(f"{source} ({a}) imports {target} ({b})")
    assert not wrong, "\n".join(wrong)


def test_the_check_sees_an_upward_import(tmp_path, monkeypatch):
    """The check itself: a scene module importing the renderer is caught."""
    fake = tmp_path / "wgpu_lattice"
    (fake / "scene").mkdir(parents=True)
    (fake / "scene" / "bad.py").write_text("from ..render.renderer import Renderer\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", fake)
    with pytest.raises(AssertionError, match="scene.bad"):
        test_no_layer_imports_a_higher_one()


@pytest.mark.parametrize(
    "module",
    ["wgpu_lattice", "wgpu_lattice.cli", "wgpu_lattice.output.join", "wgpu_lattice.scene.model",
     "wgpu_lattice.scene.camera", "wgpu_lattice.credits"],
)  # fmt: skip
def test_light_modules_load_no_wgpu(module):
    """The command line, join and the scene layer import without wgpu-native (and the cli without numpy)."""
    code = f"import sys, {module}; print(sorted(m for m in ('wgpu', 'numpy') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    loaded = eval(out)
    assert "wgpu" not in loaded
    if module in ("wgpu_lattice", "wgpu_lattice.cli", "wgpu_lattice.credits"):
        assert loaded == []


def layout_sections() -> dict[str, list[str]]:
    """docs/layout.md's block as {top folder: [its own text, then each subfolder's section]}."""
    readme = (PACKAGE.parent / "docs" / "layout.md").read_text()
    start = readme.index("\nwgpu_lattice/   ")
    block = readme[start : readme.index("\n```", start)]
    tops: dict[str, list[str]] = {}
    for top in re.split(r"\n(?=\S)", block.strip("\n")):
        tops[re.match(r"(\w+)/", top).group(1)] = re.split(r"\n  (?=\w+/ )", top)
    return tops


def test_the_readme_layout_matches_the_tree():
    """docs/layout.md's block names every module and folder of the package, and nothing else."""
    named = set()
    for k, section in enumerate(layout_sections()["wgpu_lattice"]):
        prefix = "" if k == 0 else re.match(r"(\w+)/", section).group(1) + "/"
        named |= {prefix + name for name in re.findall(r"\b(\w+\.py)\b", section)}
    actual = {str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py")}
    actual -= {"__main__.py"} | {p for p in actual if p.endswith("/__init__.py")}
    missing, extra = sorted(actual - named), sorted(named - actual)
    assert named == actual, f"missing from docs/layout.md: {missing}; not in the tree: {extra}"
    shaders = {p.name for p in (PACKAGE.parent / "wgsl").glob("*.wgsl")}
    named = set(re.findall(r"\b(\w+\.wgsl)\b", layout_sections()["wgsl"][0]))
    assert named == shaders, f"docs/layout.md's wgsl/ names {sorted(named)}; wgsl/ has {sorted(shaders)}"


def test_the_layout_names_every_test_folder():
    """docs/layout.md's tests/ section names each folder of tests, and the tests mirror the layers."""
    tests = PACKAGE.parent / "tests"
    named = {re.match(r"(\w+)/", section).group(1) for section in layout_sections()["tests"][1:]}
    actual = {p.parent.name for p in tests.glob("*/test_*.py")}
    assert named == actual, f"docs/layout.md names {sorted(named)}; tests/ has {sorted(actual)}"
    assert not list(tests.glob("test_*.py")), "a test file at the top of tests/: put it in its layer's folder"
    assert actual - {"project"} <= set(RANK) - {"__main__"}, "a test folder that is no layer of the package"


def wgsl_identifiers() -> set[str]:
    """Every name the shaders declare (overrides, consts, functions, structs), and the codes'."""
    from wgpu_lattice.render import constants, shaders

    text = "\n".join(path.read_text() for path in shaders.wgsl_dir().glob("*.wgsl"))
    declared = re.findall(r"\b(?:override|const|fn|struct)\s+([A-Za-z_]\w*)", text)
    return set(declared) | set(constants.codes())


def code_strings(path: Path) -> set[str]:
    """The string constants of a module's code: not its docstrings."""
    tree = ast.parse(path.read_text())
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef) and ast.get_docstring(node) is not None:
            docs.add(id(node.body[0].value))
    return {
        node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs
    }


def test_the_scene_layer_names_no_wgsl_identifier():
    """A scene is data: the render layer gives its values their WGSL names (render/constants.py)."""
    names = wgsl_identifiers()
    assert {"GGX", "THICK_STEPS", "MARCHER_FIXED_STEP", "map"} <= names  # the scan sees the shaders
    for path in sorted((PACKAGE / "scene").glob("*.py")):
        named = sorted(s for s in code_strings(path) if s in names and not s.islower())
        assert not named, f"scene/{path.name} names WGSL identifiers {named}: move them to render/constants.py"
