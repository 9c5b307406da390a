"""The packages' boundaries, read from their sources (every import, function-level ones included).

``fmuexport`` and ``pyharness`` share the system model through ``sspsystem`` and import neither
each other nor another module's private (``_``-prefixed) names; ``sspsystem`` imports neither.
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
