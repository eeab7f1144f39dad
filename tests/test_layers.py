"""The layers of docs/architecture.md hold: every import points down, and no folder has a cycle.

The layer order is declared once, in the table of docs/architecture.md (layer, folder,
imported as); pyproject.toml maps each folder to its package. This test reads both, finds
every import in every module of the package (at the top of a module or inside a function:
a late import is still a dependency), and fails on an import of a layer above or beside
the importer's, or on a cycle of imports among one folder's modules. The checker is run
on small made-up trees first, to show that it catches what it is meant to.
"""

from __future__ import annotations

import ast
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROW = re.compile(r"^\|\s*(\d+)\s*\|\s*`([\w/]+)/`\s*\|\s*`([\w.]+)`\s*\|")


@dataclass(frozen=True)
class Import:
    importer: str  # module
    target: str  # module
    path: Path
    line: int


def declared_layers(architecture: str) -> dict[str, tuple[int, str]]:
    """package -> (layer, folder), from the table rows `| 3 | `sim/` | `nudge.sim` | ...`."""
    layers = {}
    for line in architecture.splitlines():
        match = ROW.match(line)
        if match:
            layers[match.group(3)] = (int(match.group(1)), match.group(2))
    return layers


def package_dirs(pyproject: str) -> dict[str, str]:
    return tomllib.loads(pyproject)["tool"]["setuptools"]["package-dir"]


def modules(root: Path, packages: dict[str, str]) -> dict[str, Path]:
    """Every module of the installed packages, by dotted name (a package's own is its
    `__init__.py`). Packages are flat: a folder's modules, not subfolders."""
    found = {}
    for package, folder in packages.items():
        for path in sorted((root / folder).glob("*.py")):
            found[package if path.stem == "__init__" else f"{package}.{path.stem}"] = path
    return found


def imports(known: dict[str, Path]) -> list[Import]:
    """Every import of one known module by another, resolved to the module it names."""
    found = []
    for module, path in known.items():
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    parts = module.split(".")[: None if is_package else -1]
                    parts = parts[: len(parts) - node.level + 1]
                    base = ".".join(parts + ([base] if base else []))
                # `from package import module` names the module; anything else, the base
                names = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                         for a in node.names]
            else:
                continue
            for name in names:
                while name not in known and "." in name:
                    name = name.rsplit(".", 1)[0]
                if name in known and name != module:
                    found.append(Import(module, name, path, node.lineno))
    return found


def owner(module: str, packages) -> str:
    """The package a module belongs to: the longest declared package name it starts with."""
    return max((p for p in packages if module == p or module.startswith(p + ".")), key=len)


def layering_errors(found: list[Import], layers: dict[str, tuple[int, str]],
                    root: Path) -> list[str]:
    """One line per import of a package at the same layer or above (its own aside)."""
    errors = []
    for imp in found:
        here, there = owner(imp.importer, layers), owner(imp.target, layers)
        if here == there:
            continue
        (low, _), (high, _) = layers[there], layers[here]
        if low >= high:
            way = "beside" if low == high else "above"
            errors.append(f"{imp.path.relative_to(root)}:{imp.line}: {imp.importer} (layer "
                          f"{high}) imports {imp.target}, a layer {way} it ({low})")
    return errors


def cycles(found: list[Import]) -> list[list[str]]:
    """The import cycles: strongly connected groups of two or more modules (Tarjan)."""
    graph: dict[str, set[str]] = {}
    for imp in found:
        graph.setdefault(imp.importer, set()).add(imp.target)
        graph.setdefault(imp.target, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    groups = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return groups


def check(root: Path, architecture: str, pyproject: str) -> tuple[list[str], list[list[str]]]:
    packages = package_dirs(pyproject)
    found = imports(modules(root, packages))
    return layering_errors(found, declared_layers(architecture), root), cycles(found)


# --- the checker on made-up trees --------------------------------------------------------

TOY_ARCHITECTURE = """
| layer | folder | imported as | its one job | knows nothing of |
|---|---|---|---|---|
| 1 | `low/` | `toy.low` | the bottom | everything |
| 2 | `left/` | `toy.left` | one side | the other |
| 2 | `right/` | `toy.right` | the other side | the first |
"""
TOY_PYPROJECT = """
[tool.setuptools.package-dir]
"toy.low" = "low"
"toy.left" = "left"
"toy.right" = "right"
"""


def toy(tmp_path: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    for folder in ("low", "left", "right"):
        (tmp_path / folder).mkdir(exist_ok=True)
        (tmp_path / folder / "__init__.py").touch()
    return tmp_path


def test_the_checker_passes_imports_that_point_down(tmp_path):
    root = toy(tmp_path, {"low/base.py": "X = 1\n",
                          "left/a.py": "from toy.low.base import X\nfrom . import b\n",
                          "left/b.py": "def f():\n    from toy.low import base\n"})
    assert check(root, TOY_ARCHITECTURE, TOY_PYPROJECT) == ([], [])


def test_the_checker_catches_an_upward_import_even_inside_a_function(tmp_path):
    root = toy(tmp_path, {"low/base.py": "def f():\n    from toy.left.a import Y\n",
                          "left/a.py": "Y = 2\n"})
    errors, _ = check(root, TOY_ARCHITECTURE, TOY_PYPROJECT)
    assert errors == ["low/base.py:2: toy.low.base (layer 1) imports toy.left.a, a layer "
                      "above it (2)"]


def test_the_checker_catches_an_import_of_a_sibling_layer(tmp_path):
    root = toy(tmp_path, {"left/a.py": "import toy.right.c\n", "right/c.py": "Z = 3\n"})
    errors, _ = check(root, TOY_ARCHITECTURE, TOY_PYPROJECT)
    assert errors == ["left/a.py:1: toy.left.a (layer 2) imports toy.right.c, a layer beside "
                      "it (2)"]


def test_the_checker_catches_a_cycle_inside_a_folder(tmp_path):
    root = toy(tmp_path, {"low/a.py": "from .b import B\nA = 1\n",
                          "low/b.py": "def f():\n    from .c import C\nB = 2\n",
                          "low/c.py": "from toy.low.a import A\nC = 3\n"})
    errors, found = check(root, TOY_ARCHITECTURE, TOY_PYPROJECT)
    assert errors == []
    assert found == [["toy.low.a", "toy.low.b", "toy.low.c"]]


# --- the real package ----------------------------------------------------------------------

def real() -> tuple[str, str]:
    return (ROOT / "docs" / "architecture.md").read_text(), (ROOT / "pyproject.toml").read_text()


def test_every_installed_package_has_one_declared_layer_and_folder():
    architecture, pyproject = real()
    layers, packages = declared_layers(architecture), package_dirs(pyproject)
    assert set(layers) == set(packages)
    assert {p: folder for p, (_, folder) in layers.items()} == packages
    assert set(tomllib.loads(pyproject)["tool"]["setuptools"]["packages"]) == set(packages)


def test_every_import_of_the_package_points_down():
    errors, _ = check(ROOT, *real())
    assert not errors, "\n".join(errors)


def test_no_package_has_an_import_cycle():
    _, found = check(ROOT, *real())
    assert not found, "\n".join(" <-> ".join(group) for group in found)


def test_the_simulated_robots_import_no_session_lab_or_command_line():
    """The issue's own wording of the rule for sim/, checked by name as well as by layer."""
    packages = package_dirs(real()[1])
    found = imports(modules(ROOT, packages))
    above = [f"{i.path.relative_to(ROOT)}:{i.line}: {i.target}" for i in found
             if owner(i.importer, packages) == "nudge.sim"
             and owner(i.target, packages) in {"nudge.sessions", "nudge.lab", "nudge"}]
    assert not above, "\n".join(above)
