"""Packaging facts checked without building: `make package-smoke` builds and installs for real.

The declared dependencies cover what the package imports, the core crate carries the rooms
it compiles in (through its `rooms` symlink to the one top-level `rooms/`), the wheel is
abi3 and CI runs the packaging smoke test.
"""

import ast
import itertools
import json
import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import aemrs
from aemrs.sim.rooms import BUNDLED_ROOMS

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PROJECT = PYPROJECT["project"]
# import name -> distribution name, where they differ
DISTRIBUTION = {"rerun": "rerun-sdk"}


def _names(requirements):
    return {re.split(r"[\s<>=!~;\[]", r, maxsplit=1)[0].lower() for r in requirements}


REQUIRED = _names(PROJECT["dependencies"])
OPTIONAL = set().union(*(_names(r) for r in PROJECT["optional-dependencies"].values()))


def test_rerun_and_scipy_are_required_matplotlib_is_an_extra():
    assert {"numpy", "click", "scipy", "rerun-sdk"} <= REQUIRED
    assert "matplotlib" not in REQUIRED
    assert "matplotlib" in _names(PROJECT["optional-dependencies"]["figures"])


def _imports(path):
    """(module-level, nested) third-party top-level import names of one source file."""
    tree = ast.parse(path.read_text(), str(path))
    top, nested = set(), set()

    def visit(node, at_top):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            return  # typing-only imports
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            names = []
        for name in names:
            root = name.split(".")[0]
            if root != "aemrs" and root not in sys.stdlib_module_names:
                (top if at_top else nested).add(DISTRIBUTION.get(root, root).lower())
        deeper = at_top and not isinstance(
            node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef | ast.Lambda
        )
        for child in ast.iter_child_nodes(node):
            visit(child, deeper)

    visit(tree, True)
    return top, nested


# modules that exist for an extra and import it at module level: `import aemrs.envs.explore` needs
# `aemrs[gym]` and says so; `import aemrs` never imports them
EXTRA_MODULES = {"python/aemrs/envs/explore.py": {"gymnasium"}}


def test_every_import_is_a_declared_dependency():
    sources = sorted((ROOT / "python" / "aemrs").rglob("*.py"))
    assert sources
    undeclared, optional_at_import = [], []
    for path in sources:
        top, nested = _imports(path)
        rel = path.relative_to(ROOT).as_posix()
        undeclared += [f"{rel}: {n}" for n in sorted(top | nested) if n not in REQUIRED | OPTIONAL]
        # a module-level import of an extra breaks `import aemrs...` without that extra,
        # except in the module that is the extra's own entry point (it says what to install)
        own = EXTRA_MODULES.get(rel, set())
        optional_at_import += [f"{rel}: {n}" for n in sorted(top) if n not in REQUIRED | own]
    assert undeclared == [], "imported but not in pyproject's dependencies or extras"
    assert optional_at_import == [], "imported at module level but not a required dependency"


def test_the_core_crate_owns_the_rooms_it_embeds():
    sets = {"paper": "paper/", "structured": ""}  # each set's folder below rooms/, default first
    assert set(sets) == set(aemrs.ROOM_SETS)
    files = [
        f"{folder}{p.name}"
        for folder in sets.values()
        for p in sorted((ROOT / "rooms" / folder).glob("*.toml"))
    ]
    assert files == [f"{d}room{n}.toml" for d in sets.values() for n in range(1, BUNDLED_ROOMS + 1)]
    crate = ROOT / "crates" / "aem-core"
    link = crate / "rooms"
    assert link.is_symlink() and link.resolve() == (ROOT / "rooms").resolve()
    room_rs = (crate / "src" / "room" / "sets.rs").read_text()
    # paths inside the crate only: `cargo package` leaves out anything above it
    embedded = re.findall(r'include_str!\("([^"]+)"\)', room_rs)
    assert embedded == [f"../../rooms/{f}" for f in files]
    include = tomllib.loads((crate / "Cargo.toml").read_text())["package"].get("include")
    assert include is None or {"/rooms/*.toml", "/rooms/paper/*.toml"} <= set(include)


@pytest.mark.parametrize("n", range(1, BUNDLED_ROOMS + 1))
@pytest.mark.parametrize(("room_set", "folder"), [("structured", ""), ("paper", "paper/")])
def test_the_compiled_in_rooms_are_the_files(n, room_set, folder):
    bundled = aemrs.Room.bundled(n, room_set)
    loaded = aemrs.Room.load(ROOT / "rooms" / f"{folder}room{n}.toml")
    assert bundled.to_toml() == loaded.to_toml()
    assert bundled.name == loaded.name and bundled.start == loaded.start
    assert np.array_equal(bundled.walls, loaded.walls)
    assert np.array_equal(bundled.obstacles, loaded.obstacles)


def test_one_abi3_wheel_for_cpython_3_11_and_later():
    assert PROJECT["requires-python"] == ">=3.11"
    py = tomllib.loads((ROOT / "crates" / "aem-py" / "Cargo.toml").read_text())
    assert "abi3-py311" in py["dependencies"]["pyo3"]["features"]


def test_ci_runs_the_packaging_smoke_test():
    # CI's commands (comments left out) run `make package-smoke`, which runs the script
    words = shlex.split((ROOT / ".ci" / "run").read_text(), comments=True)
    assert ("make", "package-smoke") in set(itertools.pairwise(words))
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}  # not nested
    dry = subprocess.run(["make", "-n", "--no-print-directory", "package-smoke"], cwd=ROOT,
                         env=env, capture_output=True, text=True, check=True)  # fmt: skip
    # the install first (the script compares a run of that build with the wheel's), then it
    last_words = [ln.split()[-1] for ln in dry.stdout.splitlines()]
    assert last_words == ["'.[dev]'", "scripts/package-smoke.sh"]
    script = ROOT / "scripts" / "package-smoke.sh"
    assert os.access(script, os.X_OK)
    subprocess.run(["bash", "-n", str(script)], check=True)  # it parses


def test_an_extra_module_names_its_extra_and_aemrs_never_imports_it():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import aemrs\n"
        "assert 'aemrs.envs.explore' not in sys.modules\n"
        "try:\n"
        "    import aemrs.envs.explore\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install 'aemrs[gym]'" in out.stdout


def test_all_is_every_extra():
    extras = PROJECT["optional-dependencies"]
    every = {r for name, reqs in extras.items() if name not in ("all", "dev") for r in reqs}
    assert sorted(extras["all"]) == sorted(every)
    assert set(extras["all"]) <= set(extras["dev"]) | set(PROJECT["dependencies"])


def test_the_license_file_is_the_declared_license():
    assert PROJECT["license"] == {"text": "MIT"}
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())
    assert cargo["workspace"]["package"]["license"] == "MIT"
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n") and "the aemrs authors" in text.splitlines()[2]
    assert "Permission is hereby granted, free of charge" in text


def _version(text: str) -> tuple[int, int, int]:
    """``"1.89"`` or ``"1.89.0"`` as ``(1, 89, 0)``."""
    major, minor, patch = [*text.split("."), "0", "0"][:3]
    return int(major), int(minor), int(patch)


def test_the_declared_rust_version_is_what_the_locked_dependencies_need():
    """`rust-version` (the MSRV) is no older than any locked crate's own: a toolchain that
    the workspace claims to support builds it. (It said 1.85 while nalgebra 0.35 needs
    1.89.)"""
    declared = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["package"][
        "rust-version"
    ]
    meta = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    )  # fmt: skip
    needs = {
        f"{p['name']} {p['version']}": p["rust_version"]
        for p in json.loads(meta.stdout)["packages"]
        if p.get("rust_version")
    }
    newest = max(needs.values(), key=_version)
    assert _version(declared) >= _version(newest), {
        k: v for k, v in needs.items() if _version(v) > _version(declared)
    }
