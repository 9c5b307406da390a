"""The packages' boundaries, read from their sources (every import, function-level ones included).

``fmuexport`` and ``pyharness`` share the system model through ``sspsystem`` and import neither
each other nor another module's private (``_``-prefixed) names; ``sspsystem`` imports neither.
Inside ``pyharness`` data flows one way: its modules' import graph has no cycle (issue 29: the
runner and ``isolate.py`` imported each other).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("fmuexport", "pyharness", "sspsystem")
FORBIDDEN = {"fmuexport": {"pyharness"}, "pyharness": {"fmuexport"}, "sspsystem": {"fmuexport", "pyharness"}}


def _imports(path: Path):
    """``(line, imported module, names)`` of every import statement in ``path``."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, []
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module, [alias.name for alias in node.names]


@pytest.mark.parametrize("package", PACKAGES)
def test_no_package_imports_the_one_it_must_not(package):
    found = [f"{path.relative_to(ROOT)}:{line}: imports {module}"
             for path in sorted((ROOT / package).rglob("*.py"))
             for line, module, _ in _imports(path) if module.split(".")[0] in FORBIDDEN[package]]
    assert not found, "\n".join(found)


@pytest.mark.parametrize("package", PACKAGES)
def test_no_module_imports_another_modules_private_names(package):
    found = [f"{path.relative_to(ROOT)}:{line}: from {module} import {name}"
             for path in sorted((ROOT / package).rglob("*.py"))
             for line, module, names in _imports(path) if module.split(".")[0] in PACKAGES
             for name in names if name.startswith("_") and not name.startswith("__")]
    assert not found, "\n".join(found)


def test_the_check_sees_a_forbidden_import(tmp_path):
    (tmp_path / "m.py").write_text("def f():\n    from pyharness.ssp import _q\n    import fmuexport.build\n")
    assert [(m, n) for _, m, n in _imports(tmp_path / "m.py")] == [("pyharness.ssp", ["_q"]),
                                                                    ("fmuexport.build", [])]


def _module(path: Path, root: Path) -> str:
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _graph(package: Path) -> dict[str, set[str]]:
    """Module -> the modules of ``package`` it imports (``from a import b`` counts ``a`` and, where
    ``a.b`` is a module, ``a.b``); the package itself (``__init__``) is a module like any other."""
    root = package.parent
    modules = {_module(p, root): p for p in package.rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        for _, module, names in _imports(path):
            for target in [module, *(f"{module}.{n}" for n in names)]:
                if target in modules and target != name:
                    graph[name].add(target)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (its modules in order, the first repeated at the end), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for target in sorted(graph[node]):
            if state.get(target) == 1:
                return path[path.index(target):] + [target]
            if target not in state and (found := visit(target)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_the_harness_imports_in_one_direction():
    cycle = _cycle(_graph(ROOT / "pyharness"))
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_check_sees_a_cycle_through_a_function_level_import(tmp_path):
    package = tmp_path / "p"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("from p.b import f\n")
    (package / "b.py").write_text("def f():\n    from p import c\n")
    (package / "c.py").write_text("import p.a\n")
    assert _cycle(_graph(package)) == ["p.a", "p.b", "p.c", "p.a"]
    (package / "c.py").write_text("import p\n")
    assert _cycle(_graph(package)) is None
