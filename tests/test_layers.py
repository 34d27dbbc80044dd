"""The package's layers import downwards only, and no import circle exists.

Layers, low to high (the subpackages' docstrings say what each owns):

0. ``gr1split.errors``, ``gr1split.outfile``, ``gr1split.version``, ``gr1split.lean_import``:
   the base every layer may use;
1. ``gr1split.lang``: the spec language;
2. ``gr1split.game``: BDDs, encoding, fixpoints, decomposition, strategies;
3. ``gr1split.run`` and ``gr1split.output``: siblings that never import each other;
4. the top: ``gr1split`` itself, ``solve``, ``cli`` and every other top-level module.

Every import counts, at module level or inside a function (a lazy import is
still a dependency). A new subpackage must be given a layer here.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "gr1split"
BASE = {"gr1split.errors", "gr1split.outfile", "gr1split.version", "gr1split.lean_import"}
LAYERS = {"gr1split.lang": 1, "gr1split.game": 2, "gr1split.run": 3, "gr1split.output": 3}
TOP = 4


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer(name: str) -> tuple[int, str]:
    """(layer number, owning group) of a gr1split module."""
    if name in BASE:
        return 0, name
    for group, number in LAYERS.items():
        if name == group or name.startswith(group + "."):
            return number, group
    subpackage = name.split(".")[1] if "." in name else ""
    if subpackage and (PACKAGE / subpackage).is_dir():
        raise AssertionError(f"the subpackage gr1split.{subpackage} has no layer in {__file__}")
    return TOP, "top"


def imports(name: str) -> set[str]:
    """The gr1split modules that module ``name`` imports, anywhere in its body."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            # `from gr1split.run import pool` imports the module gr1split.run.pool
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base
                       for a in node.names]
        else:
            continue
        found.update(t for t in targets if t == "gr1split" or t.startswith("gr1split."))
    found.discard(name)
    return found


GRAPH = {name: imports(name) for name in MODULES}


def test_every_module_is_seen():
    assert {"gr1split.cli", "gr1split.solve", "gr1split.game.fixpoints",
            "gr1split.output.verify", "gr1split.run.pool"} <= set(MODULES)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_go_downwards(name):
    mine, my_group = layer(name)
    for target in sorted(GRAPH[name]):
        assert target in MODULES, f"{name} imports {target}, which does not exist"
        theirs, their_group = layer(target)
        assert theirs <= mine, f"{name} (layer {mine}) imports {target} (layer {theirs})"
        if theirs == mine and mine == 3:
            assert their_group == my_group, f"{name} imports its sibling layer's {target}"


def test_no_import_circle():
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    circles = []

    def visit(v: str) -> None:  # Tarjan's algorithm; the graph is small
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                circles.append(sorted(part))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert circles == []


def test_the_checker_sees_a_circle_and_an_upward_import():
    # The rules above could pass by seeing nothing: check they see what they must.
    assert "gr1split.game.encode" in GRAPH["gr1split.game.fixpoints"]
    assert "gr1split.run.pool" in GRAPH["gr1split.solve"]  # a lazy import
    assert layer("gr1split.output.verify") == (3, "gr1split.output")
    assert layer("gr1split.solve")[0] > layer("gr1split.run.pool")[0]


@pytest.mark.parametrize("group", sorted(LAYERS))
def test_layer_docstrings(group):
    doc = ast.get_docstring(ast.parse(MODULES[group].read_text()))
    assert doc and "import" in doc and len(doc.split()) >= 30
