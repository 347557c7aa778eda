"""The module paths of aemrs before it was laid out by layer, kept importable.

Each old path (``aemrs.config``, ``aemrs.train``, ``aemrs.gym``, ...) is an alias: a path
that moved whole is the new module itself (``aemrs.gym is aemrs.envs.explore``), so its
names, private ones included, and attribute patches are the new module's; a path whose
names went to several modules (``aemrs.config``, ``aemrs.train``, ``aemrs.evaluation``)
is a module that hands on the names of its ``__all__`` from where they live now. New code
imports the new paths (ARCHITECTURE.md has the table); nothing here warns, since README and
docs named some old paths (``import aemrs.gym``) for years.

The aliases are made when first imported, by a finder that ``aemrs/__init__.py`` installs,
so ``import aemrs`` loads none of the modules behind them.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["MOVED", "RENAMED", "SPLIT", "attribute", "install", "split_module"]

MOVED: Mapping[str, str] = {
    "aemrs.seeding": "aemrs.sim.seeding",
    "aemrs.buildinfo": "aemrs.sim.buildinfo",
    "aemrs.ga": "aemrs.evolve.ga",
    "aemrs.callbacks": "aemrs.evolve.callbacks",
    "aemrs.cmaes": "aemrs.training.cmaes",
    "aemrs.figures": "aemrs.viz.figures",
    "aemrs.progress": "aemrs.viz.progress",
    "aemrs.recording": "aemrs.viz.recording",
    "aemrs.recording._rerun": "aemrs.viz.recording._rerun",
    "aemrs.recording.replay": "aemrs.viz.recording.replay",
    "aemrs.recording.train": "aemrs.viz.recording.generations",
    "aemrs.sweep": "aemrs.experiments.sweep",
    "aemrs.reproduce": "aemrs.experiments.reproduce",
    "aemrs.study": "aemrs.experiments.study",
    "aemrs.ceiling": "aemrs.experiments.ceiling",
    "aemrs.gym": "aemrs.envs.explore",
    "aemrs.commands_viz": "aemrs.cli.viz",
}
"""Old path -> the module that is now all of it."""

SPLIT: Mapping[str, Sequence[str]] = {
    "aemrs.config": (
        "aemrs.sim.errors",
        "aemrs.sim.model",
        "aemrs.sim.rooms",
        "aemrs.scoring.paper",
        "aemrs.evolve.config",
        "aemrs.evolve.options",
    ),
    "aemrs.train": ("aemrs.training.loop", "aemrs.runs.run_dir"),
    "aemrs.evaluation": ("aemrs.scoring.trials", "aemrs.scoring.table"),
    "aemrs.executors": ("aemrs.experiments.executors", "aemrs.experiments.executors.ray"),
}
"""Old path -> the modules its names went to (each module's ``__all__``)."""

RENAMED: Mapping[str, Mapping[str, str]] = {
    "aemrs.train": {"room_id": "aemrs.sim.rooms:room_id", "world": "aemrs.runs.run_dir:run_world"},
}
"""Old path -> {old name: "module:new name"} for the names of a split path kept elsewhere."""


def split_module(name: str) -> types.ModuleType:
    """A module ``name`` that hands on the ``__all__`` names of the modules in ``SPLIT``."""
    parts = [importlib.import_module(p) for p in SPLIT[name]]
    where = {n: (p, n) for p in parts for n in getattr(p, "__all__", ())}
    for old, new in RENAMED.get(name, {}).items():
        mod, _, attr = new.partition(":")
        where[old] = (importlib.import_module(mod), attr)
    doc = f"Moved: the names of {name} now live in {', '.join(SPLIT[name])}."
    module = types.ModuleType(name, doc)
    module.__all__ = sorted(where)  # type: ignore[attr-defined]

    def __getattr__(attr: str) -> Any:
        if attr in where:
            part, new = where[attr]
            return getattr(part, new)
        for part in parts:  # a private name of the old module, say
            if hasattr(part, attr):
                return getattr(part, attr)
        raise AttributeError(
            f"module {name!r} has no attribute {attr!r}: {name} was split into "
            f"{', '.join(SPLIT[name])} (see ARCHITECTURE.md)"
        )

    module.__getattr__ = __getattr__  # type: ignore[method-assign]
    module.__dir__ = lambda: sorted(where)  # type: ignore[method-assign]
    return module


class _Alias(importlib.abc.Loader):
    def __init__(self, name: str) -> None:
        self.name = name

        self.spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        if self.name in SPLIT:
            return split_module(self.name)
        module = importlib.import_module(MOVED[self.name])
        self.spec = module.__spec__
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        # the import system gave the module the alias's spec: the module keeps its own
        if self.spec is not None:
            module.__spec__ = self.spec


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: types.ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname in MOVED or fullname in SPLIT:
            return importlib.util.spec_from_loader(fullname, _Alias(fullname))
        return None


def install() -> None:
    """Put the finder of the old paths on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())  # before the path finder: an alias of a package
        # (aemrs.recording) must not load its submodules a second time under the old name


def attribute(name: str) -> types.ModuleType:
    """``aemrs.NAME`` for an old module path ``aemrs.NAME`` (imported now), else AttributeError."""
    if f"aemrs.{name}" in MOVED or f"aemrs.{name}" in SPLIT:
        return importlib.import_module(f"aemrs.{name}")
    raise AttributeError(f"module 'aemrs' has no attribute {name!r}")
