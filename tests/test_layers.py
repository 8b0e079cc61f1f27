"""The import structure of brakefe: one package per layer, imports only downwards, no circle
(docs/architecture.md). Read from the source, every import counted (those inside functions too)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "brakefe"

#: Bottom to top. A module may import from its own layer and the ones below.
LAYERS = (
    ("brakefe.errors", "brakefe.lazy", "brakefe.expressions", "brakefe.progress", "brakefe.parallel", "brakefe.atomic",
     "brakefe.params", "brakefe.wording",
     "brakefe.affine", "brakefe"),
    ("brakefe.fe",),
    ("brakefe.fom",),
    ("brakefe.rom",),
    ("brakefe.analysis",),
    ("brakefe.output",),
    ("brakefe.study",),
    ("brakefe.uq",),
    ("brakefe.cli", "brakefe.__main__"),
)


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The brakefe modules ``name`` imports (a name imported from a package counts as its
    submodule when it is one)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("brakefe"))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            if not base.startswith("brakefe"):
                continue
            for a in node.names:
                found.add(f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base)
    return {m for m in found if m != name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _layer(module: str) -> int:
    best = None
    for i, members in enumerate(LAYERS):
        for m in members:
            if module == m or (m != "brakefe" and module.startswith(m + ".")):
                best = i
    if best is None:
        raise AssertionError(f"{module} belongs to no layer of LAYERS")
    return best


def test_every_module_has_a_layer():
    for module in MODULES:
        _layer(module)


def test_no_import_runs_back_up():
    up = sorted(f"{a} (layer {_layer(a)}) imports {b} (layer {_layer(b)})"
                for a, deps in GRAPH.items() for b in deps if b in MODULES and _layer(b) > _layer(a))
    assert up == []


def test_no_circle():
    """Depth-first search for a back edge over every import (module level or inside a function)."""
    state: dict[str, int] = {}
    circles = []

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in sorted(GRAPH.get(m, ())):
            if d not in MODULES or d == "brakefe":
                continue  # the top-level package only re-exports, lazily
            if state.get(d) == 1:
                circles.append(" -> ".join(path[path.index(d):] + [d]) if d in path else f"{m} -> {d}")
            elif d not in state:
                visit(d, path + [d])
        state[m] = 2

    for m in sorted(MODULES):
        if m not in state:
            visit(m, [m])
    assert circles == []


@pytest.mark.parametrize("package", ["brakefe.fe", "brakefe.fom", "brakefe.rom", "brakefe.analysis", "brakefe.output",
                                     "brakefe.study", "brakefe.uq"])
def test_a_package_names_its_public_api(package):
    """``from brakefe.<package> import X`` for every name the package lists, so users need not
    import deep paths (scikit-fem's flat namespace)."""
    import importlib

    mod = importlib.import_module(package)
    assert mod.__all__, f"{package} lists no public names"
    for name in mod.__all__:
        assert getattr(mod, name) is not None
