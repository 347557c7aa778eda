"""The package's layers (ARCHITECTURE.md) as the code has them; `lint-imports` checks the rest.

`make lint` runs the import-linter contract (pyproject.toml: each layer imports only the
layers below it, no two siblings import each other). These tests hold what it cannot see:
imports inside functions, imports of the package's face, the size of modules and functions.
"""

import ast
import importlib
import re
from pathlib import Path

import pytest

import aemrs

PACKAGE = Path(aemrs.__file__).resolve().parent
ROOT = PACKAGE.parents[1]
SOURCES = sorted(PACKAGE.rglob("*.py"))
FACE = {"__init__.py"}
"""The package's face: outside the layers."""

OPTIONAL = {"cma", "gymnasium", "matplotlib", "ray", "rerun", "threadpoolctl"}
"""Optional dependencies (or, rerun, a heavy one): imported where they are used."""
LEAD_REFACTOR: set[str] = set()
"""Files exempt from the size and import rules (none)."""


def _rel(path):
    return path.relative_to(PACKAGE).as_posix()


def _imports(path):
    """(line, module names, inside a function?) of every import of ``path``."""
    tree = ast.parse(path.read_text())
    out = []

    def visit(node, inside):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.Import):
                out.append((child.lineno, [a.name for a in child.names], inside))
            elif isinstance(child, ast.ImportFrom) and child.level == 0 and child.module:
                names = [f"{child.module}.{a.name}" for a in child.names]
                out.append((child.lineno, [child.module, *names], inside))
            deeper = inside or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            visit(child, deeper)

    visit(tree, False)
    return out


def _is_module(name):
    rel = Path(*name.split(".")[1:])
    return (PACKAGE / rel).with_suffix(".py").is_file() or (PACKAGE / rel).is_dir()


def test_the_sources_are_found():
    assert {"sim/rooms.py", "training/loop.py", "cli/main.py"} <= {_rel(p) for p in SOURCES}


def test_no_import_inside_a_function_but_optional_ones_and_documented_savings():
    # an import inside a function hides a dependency from the contract's reader: only an
    # optional dependency's, or one with a comment saying what it saves at start-up
    bad = []
    for path in SOURCES:
        if _rel(path) in LEAD_REFACTOR:
            continue
        lines = path.read_text().splitlines()
        for lineno, names, inside in _imports(path):
            if not inside or names[0].split(".")[0] in OPTIONAL or "#" in lines[lineno - 1]:
                continue
            bad.append(f"{_rel(path)}:{lineno}: {lines[lineno - 1].strip()}")
    assert bad == []


def test_no_layer_imports_the_face():
    bad = []
    for path in SOURCES:
        if _rel(path) in FACE:
            continue
        for lineno, names, _ in _imports(path):
            # `import aemrs` or `from aemrs import NAME` with NAME no module of it (a face name)
            face = names == ["aemrs"] or (
                names[0] == "aemrs"
                and not all(n == "aemrs._core" or _is_module(n) for n in names[1:])
            )
            if face:
                bad.append(f"{_rel(path)}:{lineno}: {', '.join(names)}")
    assert bad == []


def test_the_ready_layers_hold_no_upward_import():
    # the contract's order, held here too for a reader without import-linter at hand
    order = ["sim", "evolve", "runs", "scoring", "training", "viz", "experiments", "envs", "cli"]
    rank = {layer: i for i, layer in enumerate(order)}
    rank["envs"] = rank["experiments"]  # independent of each other, beside each other
    bad = []
    for path in SOURCES:
        if _rel(path) in FACE:
            continue
        mine = _rel(path).split("/")[0]
        for lineno, names, _ in _imports(path):
            for n in names:
                parts = n.split(".")
                if parts[0] == "aemrs" and len(parts) > 1 and parts[1] in rank:
                    if rank[parts[1]] > rank[mine] or (
                        parts[1] != mine and rank[parts[1]] == rank[mine]
                    ):
                        bad.append(f"{_rel(path)}:{lineno}: {n}")
    assert bad == []


OLD_PATHS = ("aemrs.config", "aemrs.gym", "aemrs.sweep", "aemrs.evaluation", "aemrs.cmaes")
"""Some module paths of aemrs before its layers: gone, nothing keeps them importable."""


@pytest.mark.parametrize("old", OLD_PATHS)
def test_an_old_module_path_is_gone(old):
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module(old)


def test_aemrs_train_is_the_function():
    assert aemrs.train is importlib.import_module("aemrs.training.loop").train


LONG_MODULES: dict[str, str] = {}
"""Modules allowed over 400 lines, each with the work that brings it under (none)."""


def test_no_module_over_400_lines():
    long = {}
    for path in SOURCES:
        lines = len(path.read_text().splitlines())
        if lines > 400:
            long[_rel(path)] = lines
    assert set(long) <= set(LONG_MODULES), long
    # an allowance is dropped once its module is back under the bound
    assert set(LONG_MODULES) <= set(long), set(LONG_MODULES) - set(long)


LONG_OK: set[str] = set()
"""Functions allowed over the length, each with its reason in its doc (none)."""


def test_no_function_over_60_lines():
    # ruff's C901 and PLR0915 (pyproject.toml) bound branches and statements; this bounds
    # lines, docstrings not counted
    long = []
    for path in SOURCES:
        if _rel(path) in LEAD_REFACTOR:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            doc = ast.get_docstring(node, clean=False)
            first = node.body[0]
            skip = first.end_lineno - first.lineno + 1 if doc is not None else 0
            lines = node.end_lineno - node.lineno + 1 - skip
            if lines > 60 and f"{_rel(path)}:{node.name}" not in LONG_OK:
                long.append(f"{_rel(path)}:{node.lineno} {node.name}: {lines} lines")
    assert long == []


def test_architecture_md_names_every_module():
    text = (ROOT / "ARCHITECTURE.md").read_text()
    named = set(re.findall(r"`([\w/]+\.py)`", text))
    missing = [r for r in map(_rel, SOURCES) if r not in named and Path(r).name not in named]
    assert missing == []
