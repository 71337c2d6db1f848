"""Imports run one way down the layers, and no two modules import each other (issue 24).

Every import of every module of the package is read from its source (``ast``; imports inside
functions count too: a lazy import is still a dependency), and checked against the layer
order of README "Architecture". Fails naming the module, the line and what it imports.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "tailmorph"

#: Layer of each top-level part of the package, bottom (0) to top. A module may import its own layer and below.
LAYERS = {
    "schema": 0, "provenance": 0, "textfile": 0,
    "model": 1, "targets": 1,
    "dynamics": 2,
    "transcription": 3,
    "trajopt": 4,
    "campaign": 5, "reference": 5,
    "stats": 6,
    "specimens": 7,
    "reports": 8,
    "predict": 9,
    "cli": 10,
    "__init__": 11, "__main__": 11,
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _part(module: str) -> str:
    """``tailmorph.trajopt.solve`` → ``trajopt``; the package itself → ``__init__``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, absolute module) of every ``tailmorph`` import in ``path``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    here = _module_name(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target + "." + a.name for a in node.names] if not node.module and node.level else [target]
            out += [(node.lineno, t) for t in names if t.startswith("tailmorph")]
        elif isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("tailmorph")]
    return out


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}


def _resolve(target: str, modules: dict[str, Path]) -> str | None:
    """The module file an import names (``from .x import name`` may name a module or a name in it)."""
    while target and target not in modules:
        target = target.rpartition(".")[0]
    return target or None


def test_every_part_has_a_layer():
    parts = {_part(m) for m in _modules()}
    assert parts <= set(LAYERS), f"give these parts of the package a layer in LAYERS: {sorted(parts - set(LAYERS))}"


def test_no_module_imports_a_higher_layer():
    modules = _modules()
    upward = []
    for name, path in modules.items():
        for line, target in _imports(path):
            resolved = _resolve(target, modules)
            if resolved is None or resolved == "tailmorph":
                continue
            if LAYERS[_part(resolved)] > LAYERS[_part(name)]:
                upward.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {resolved}")
    assert not upward, "imports that run up the layers:\n" + "\n".join(upward)


def test_no_two_modules_import_each_other():
    modules = _modules()
    graph = {name: set() for name in modules}
    for name, path in modules.items():
        for _, target in _imports(path):
            resolved = _resolve(target, modules)
            if resolved and resolved != name and not name.startswith(resolved + ".") and resolved != "tailmorph":
                graph[name].add(resolved)
    cycles = []
    state: dict[str, int] = {}

    def visit(node, stack):
        state[node] = 1
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                cycles.append(" -> ".join(stack[stack.index(nxt):] + [nxt]) if nxt in stack else f"{node} -> {nxt}")
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    assert not cycles, "modules that import each other:\n" + "\n".join(sorted(set(cycles)))


@pytest.mark.parametrize("source, expected", [("from ..model.config import Limits", "tailmorph.model.config"),
                                               ("from . import settings", "tailmorph.trajopt.settings")])
def test_the_import_reader_resolves_relative_imports(tmp_path, source, expected, monkeypatch):
    path = PACKAGE / "trajopt" / "options.py"  # a real module's place, for the relative base
    monkeypatch.setattr(Path, "read_text", lambda self, *a, **k: source)
    assert [t for _, t in _imports(path)] == [expected]
