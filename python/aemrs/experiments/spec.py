"""A sweep's spec (``sweep.toml``): fixed settings, experiments, a grid, seeds, checked once.

Its keys are the options' names (``evolve/options.py`` ``SWEEP_SETTINGS``: train's, then
``strategy`` and CMA-ES's own): ``set``, ``mutation-rate``, ``episodes``; a field's name
(``room_set``) is read too. :class:`SweepSpec` is what
``aemrs sweep`` and its presets (``reproduce``) hand to the planner (``experiments/sweep.py``).
"""

from __future__ import annotations

import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aemrs.evolve.options import SWEEP_SETTINGS, settings_by_key
from aemrs.sim.errors import ConfigError

__all__ = ["GRID_KEYS", "SweepSpec", "check_key", "fmt_value", "key_of"]

_ORDER = tuple(s.name for s in SWEEP_SETTINGS)
GRID_KEYS = tuple(s.key for s in SWEEP_SETTINGS if s.sweep)
"""The grid keys, each an option's name (``set``, ``mutation-rate``, ``strategy``,
``episodes``): the settings a sweep may fix or vary (cases and schedules are its
experiments, the seeds its own)."""
_BY_KEY = {**{s.name: s for s in SWEEP_SETTINGS}, **settings_by_key()}


def key_of(name: str) -> str:
    """The grid / ``sweep.toml`` key of setting ``name`` (``room_set`` -> ``set``)."""
    return _BY_KEY[name].key


_NOT_SETTINGS = {
    "seed": "the seeds are given by seeds / first_seed (--seeds, --first-seed)",
    "out": "--out names the sweep folder",
    "resume": "a sweep resumes its unfinished runs by itself",
    "threads": "threads change no result: give --threads to aemrs sweep",
}


def check_key(key: str, *, where: str, grid: bool = False) -> str:
    """The setting name of ``key`` (an option's name, ``set``; or its field's, ``room_set``).

    Raises:
        ConfigError: naming ``key`` and the grid keys, for a key that is no sweep setting.

    """
    k = key.strip()
    setting = _BY_KEY.get(k) or _BY_KEY.get(k.replace("_", "-")) or _BY_KEY.get(k.replace("-", "_"))
    name = setting.name if setting else k.replace("-", "_")
    if name in _NOT_SETTINGS:
        raise ConfigError(f"{where}: {key!r} is not a sweep setting ({_NOT_SETTINGS[name]})")
    if name in ("case", "schedule") and (grid or setting is None):
        raise ConfigError(
            f"{where}: {key!r}: give several experiments with --case / --schedule "
            "(repeatable; in a spec file: case = [1, 2], schedule = [...]) rather than a grid"
        )
    if setting is None or not (setting.sweep or name in ("case", "schedule")):
        raise ConfigError(
            f"{where}: unknown train setting {key!r} (expected one of {', '.join(GRID_KEYS)})"
        )
    return name


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """A sweep: fixed settings, experiments, a grid and seeds (what ``sweep.toml`` holds).

    ``settings`` and ``grid`` use the setting names of ``SWEEP_SETTINGS`` (the options
    with ``_``); ``cases`` and ``schedules`` are the experiments (none: one
    experiment made of the fixed settings alone, as ``aemrs train`` makes it); the seeds
    are ``first_seed .. first_seed + seeds - 1``.
    """

    settings: tuple[tuple[str, Any], ...] = ()
    cases: tuple[int, ...] = ()
    schedules: tuple[str, ...] = ()
    grid: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    seeds: int | tuple[int, ...] = 1
    """How many seeds (from ``first_seed``), or the seeds themselves."""
    first_seed: int = 0

    def __post_init__(self) -> None:
        names = [check_key(k, where="setting") for k, _ in self.settings]
        if len(set(names)) != len(names):
            raise ConfigError("settings: a setting is given twice")
        # canonical form: setting names with "_", fixed settings in SETTINGS order (their
        # order means nothing; the grid's order names the cells and stays as given)
        settings = sorted(zip(names, (v for _, v in self.settings), strict=True),
                          key=lambda kv: _ORDER.index(kv[0]))  # fmt: skip
        object.__setattr__(self, "settings", tuple(settings))
        grid = tuple((check_key(k, where="grid", grid=True), tuple(vs)) for k, vs in self.grid)
        object.__setattr__(self, "grid", grid)
        self._check_experiments(names)
        self._check_grid(names)
        self._check_seeds()

    def _check_experiments(self, names: list[str]) -> None:
        for name in names:
            if name in ("case", "schedule"):
                raise ConfigError(f"setting {name!r}: give it as an experiment (cases/schedules)")
        for c in self.cases:
            if c not in (1, 2) or isinstance(c, bool):
                raise ConfigError(f"case: expected 1 or 2, got {c!r}")
        if len(set(self.cases)) != len(self.cases):
            raise ConfigError("case: a case is given twice")
        if len(set(self.schedules)) != len(self.schedules):
            raise ConfigError("schedule: a schedule is given twice")

    def _check_grid(self, names: list[str]) -> None:
        seen: set[str] = set()
        for key, values in self.grid:
            name = check_key(key, where="grid", grid=True)
            if name in seen:
                raise ConfigError(f"grid {name}: the key is given twice")
            if name in names:
                raise ConfigError(f"grid {name}: also given as a fixed setting; give it once")
            seen.add(name)
            if not values:
                raise ConfigError(f"grid {name}: expected at least one value")
            if len({json.dumps(v) for v in values}) != len(values):
                raise ConfigError(f"grid {name}: a value is given twice")

    def _check_seeds(self) -> None:
        checks = [("first_seed", self.first_seed, 0)]
        if isinstance(self.seeds, tuple):
            if not self.seeds or len(set(self.seeds)) != len(self.seeds):
                raise ConfigError(f"seeds: expected distinct seeds, got {list(self.seeds)}")
            checks += [("seeds", s, 0) for s in self.seeds]
        else:
            checks.append(("seeds", self.seeds, 1))
        for what, n, lo in checks:
            if isinstance(n, bool) or not isinstance(n, int) or not lo <= n < 2**63:
                raise ConfigError(f"{what}: expected an integer >= {lo}, got {n!r}")

    @property
    def seed_list(self) -> tuple[int, ...]:
        """The run seeds, in order."""
        if isinstance(self.seeds, tuple):
            return self.seeds
        return tuple(range(self.first_seed, self.first_seed + self.seeds))

    def to_toml(self) -> str:
        """The spec as TOML (``from_toml`` reads it back to an equal spec)."""
        lines = ["# aemrs sweep spec: run it with `aemrs sweep THIS_FILE --out DIR`", ""]
        if isinstance(self.seeds, tuple):
            lines.append(f"seeds = {_toml_value(list(self.seeds))}")
        else:
            lines.append(f"seeds = {self.seeds}")
            lines.append(f"first_seed = {self.first_seed}")
        if self.cases:
            lines.append(f"case = {_toml_value(list(self.cases))}")
        if self.schedules:
            lines.append(f"schedule = {_toml_value(list(self.schedules))}")
        for name, value in self.settings:
            lines.append(f"{key_of(name)} = {_toml_value(value)}")
        if self.grid:
            lines += ["", "[grid]"]
            lines += [f"{key_of(n)} = {_toml_value(list(vs))}" for n, vs in self.grid]
        return "\n".join(lines) + "\n"

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, where: str) -> SweepSpec:
        """Build a spec from a parsed TOML document; errors name ``where`` and the key."""
        data = dict(data)
        data.pop("out", None)  # the sweep folder: read by the CLI, not part of the spec
        grid = data.pop("grid", {})
        if not isinstance(grid, Mapping):
            raise ConfigError(f"{where}: field 'grid': expected a table KEY = [values]")
        cases = data.pop("case", [])
        schedules = data.pop("schedule", [])
        seeds = data.pop("seeds", 1)
        seeds = tuple(seeds) if isinstance(seeds, list) else seeds
        first = data.pop("first_seed", data.pop("first-seed", 0))
        cases = [cases] if isinstance(cases, int) else cases
        schedules = [schedules] if isinstance(schedules, str) else schedules
        if not isinstance(cases, list) or not isinstance(schedules, list):
            raise ConfigError(f"{where}: fields 'case', 'schedule': expected lists")
        gridded = []
        for key, values in grid.items():
            if not isinstance(values, list):
                raise ConfigError(f"{where}: grid {key}: expected a list of values")
            gridded.append((check_key(key, where=f"{where}: grid", grid=True), tuple(values)))
        settings = tuple((check_key(k, where=f"{where}: field {k!r}"), v) for k, v in data.items())
        try:
            return cls(
                settings=settings,
                cases=tuple(cases),
                schedules=tuple(schedules),
                grid=tuple(gridded),
                seeds=seeds,
                first_seed=first,
            )
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None

    @classmethod
    def from_toml(cls, path: str | Path) -> SweepSpec:
        """Read a spec file (``sweep.toml``); errors name the file and the field."""
        try:
            data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc})") from None
        return cls.from_mapping(data, where=str(path))


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ConfigError(f"setting value {value!r}: expected a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ConfigError(f"setting value {value!r}: expected a number, string, boolean or list")


def fmt_value(value: Any) -> str:
    """A setting's value as a cell name and a summary show it (``true``, ``0.02``)."""
    return ("true" if value else "false") if isinstance(value, bool) else str(value)
