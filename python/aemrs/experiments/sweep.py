"""``aemrs sweep``: a grid of training runs, run by an executor, and one summary.

A :class:`SweepSpec` holds fixed train settings, the experiments (``--case`` and
``--schedule`` entries), a grid (``KEY -> values``, any train setting) and the seeds.
:func:`plan` expands it into :class:`PlannedRun` entries, grid values outermost, then the
seed, then the experiment, each with its resolved ``TrainConfig`` and its directory below
the sweep folder: ``<cell>/<experiment>-s<seed>``, where ``<cell>`` is the grid values
joined by commas (no grid: no cell level). A run directory is exactly what ``aemrs train``
writes for its config. One rule of equal budgets: ``generations`` is per room of case 1, and
a case-2 experiment trains ``CASE2_BUDGET`` times as many in its one room.

:func:`execute` checks every existing run (same settings, same world) before anything is
written, skips finished ones and hands the rest to an executor (``aemrs.experiments.executors``:
in-process, or one Ray task per run); a run is deterministic, so the executor never
changes a result. :func:`sweep` adds ``sweep.toml`` (the spec), ``summary.csv``,
``summary.md`` (per grid cell and test room: mean ± 95 % Student-t CI over seeds) and
``summary.png``. ``aemrs reproduce`` plans and executes its runs through this module.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import runs
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import CASE2_BUDGET, SETTINGS, config_from_settings, settings_by_key
from aemrs.experiments.executors import Executor, LocalExecutor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.stats import ci_note, fmt_mean_ci, mean_ci
from aemrs.runs.run_dir import check_run, finished_scores, is_finished, recorded_test_keys
from aemrs.scoring.table import AVERAGE, Column, TableRow, render_table1
from aemrs.scoring.trials import room_labels
from aemrs.sim.errors import ConfigError
from aemrs.viz.figures import sweep_figure

if TYPE_CHECKING:
    from aemrs.evolve.callbacks import TrainCallback
    from aemrs.viz.progress import SweepProgress

__all__ = [
    "AVERAGE",
    "GRID_KEYS",
    "SPEC",
    "SUMMARY_CSV",
    "SUMMARY_MD",
    "SUMMARY_PNG",
    "CellSummary",
    "SweepResult",
    "SweepSpec",
    "execute",
    "plan",
    "summarise",
    "sweep",
]

_ORDER = tuple(s.name for s in SETTINGS)
SPEC = "sweep.toml"
SUMMARY_CSV = "summary.csv"
SUMMARY_MD = "summary.md"
SUMMARY_PNG = "summary.png"
"""Label of a cell's average over its test rooms (per seed, then across seeds)."""

GRID_KEYS = tuple(s.key for s in SETTINGS if s.sweep)
"""The grid keys, each a train option's name (``set``, ``mutation-rate``): the settings a
sweep may fix or vary (cases and schedules are its experiments, the seeds its own)."""
_NAMES = tuple(s.name for s in SETTINGS if s.sweep)
_BY_KEY = {**{s.name: s for s in SETTINGS}, **settings_by_key()}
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

    ``settings`` and ``grid`` use the setting names of ``SETTINGS`` (``aemrs train``'s
    options with ``_``); ``cases`` and ``schedules`` are the experiments (none: one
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
            lines.append(f"{_BY_KEY[name].key} = {_toml_value(value)}")
        if self.grid:
            lines += ["", "[grid]"]
            lines += [f"{_BY_KEY[n].key} = {_toml_value(list(vs))}" for n, vs in self.grid]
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


def _fmt(value: Any) -> str:
    return ("true" if value else "false") if isinstance(value, bool) else str(value)


def cell_name(cell: Sequence[tuple[str, Any]]) -> str:
    """The folder of a grid cell: its values joined by commas (safe characters only)."""
    return re.sub(r"[^A-Za-z0-9._,=:+-]", "_", ",".join(_fmt(v) for _, v in cell))


def _config(settings: Mapping[str, Any], *, seed: int) -> TrainConfig:
    return config_from_settings(settings, seed=seed)


def plan(spec: SweepSpec) -> list[PlannedRun]:
    """Every run of ``spec`` with its config: grid cells, then seeds, then experiments.

    Raises:
        ConfigError: a setting or grid value that makes no valid config (named with its
            cell), before anything is run or written.

    """
    experiments: list[tuple[str | None, dict[str, Any]]] = [
        (f"case{c}", {"case": c}) for c in spec.cases
    ]
    experiments += [(f"schedule{i}", {"schedule": s}) for i, s in enumerate(spec.schedules, 1)]
    if not experiments:
        experiments = [(None, {})]
    keys = [k for k, _ in spec.grid]
    cells = [tuple(zip(keys, values, strict=True)) for values in _product(spec.grid)]
    fixed = dict(spec.settings)
    out = []
    for cell in cells:
        for seed in spec.seed_list:
            for name, exp in experiments:
                settings = {**fixed, **dict(cell), **exp}
                if exp.get("case") == 2 and settings.get("generations") is not None:
                    settings["generations"] = CASE2_BUDGET * settings["generations"]
                try:
                    config = _config(settings, seed=seed)
                except ConfigError as exc:
                    where = ", ".join(
                        f"{_BY_KEY[k].key}={_fmt(v)}" for k, v in (*exp.items(), *cell)
                    )
                    raise (ConfigError(f"{where}: {exc}") if where else exc) from None
                exp_name = name or (f"case{config.case}" if config.case else "run")
                rel = f"{exp_name}-s{seed}"
                key = f"{cell_name(cell)}/{rel}" if cell else rel
                out.append(
                    PlannedRun(key=key, cell=cell, experiment=exp_name, seed=seed, config=config)
                )
    if len({r.key for r in out}) != len(out):
        raise ConfigError("grid: two grid cells would share a run folder (values too alike)")
    return out


def _product(grid: Sequence[tuple[str, Sequence[Any]]]) -> list[tuple[Any, ...]]:
    combos: list[tuple[Any, ...]] = [()]
    for _, values in grid:
        combos = [(*c, v) for c in combos for v in values]
    return combos


# --------------------------------------------------------------------------- running


def execute(
    planned: Sequence[PlannedRun],
    out_dir: str | Path,
    *,
    executor: Executor | None = None,
    progress: SweepProgress | None = None,
    callbacks: Callable[[PlannedRun], Sequence[TrainCallback]] | None = None,
) -> dict[str, bool]:
    """Run every unfinished run of ``planned`` below ``out_dir``: run key -> trained?

    Every existing run directory is checked first (nothing is written before); finished
    runs are skipped, unfinished ones resumed. ``callbacks`` (per run) only reach runs of
    the in-process executor.

    Raises:
        ConfigError: an existing run with other settings or of another world.
        KeyboardInterrupt: Ctrl-C (every file is whole; the same call continues).

    """
    out = Path(out_dir)
    pending = []
    for run in planned:
        run_dir = out / run.key
        if (run_dir / runs.CONFIG).exists():
            check_run(run_dir, run.config)
            if is_finished(run_dir, run.config):
                continue
        pending.append(run)
    if progress is not None:
        progress.start(total=len(planned), done=len(planned) - len(pending))
    trained = {r.key: False for r in planned}
    ex = executor if executor is not None else LocalExecutor()
    running = ex.run(pending, out, callbacks=callbacks)
    try:
        for run in running:
            trained[run.key] = True
            if progress is not None:
                progress.advance(run.key)
    finally:
        running.close()  # a Ctrl-C between two runs: the executor stops (Ray: tasks cancelled)
        if progress is not None:
            progress.close()
    return trained


# --------------------------------------------------------------------------- summary


@dataclass(frozen=True, kw_only=True)
class CellSummary:
    """One grid cell and experiment: per test room (and ``AVERAGE``) the per-seed scores.

    Rooms are keyed by their content key (``keys``, ``train.room_id``, as the runs'
    ``config.json`` records it), never by a label: two rooms with one file name are two
    rooms, two files with one content are one. ``names`` gives each key its display name
    (distinct across the sweep, ``evaluation.room_labels``).
    """

    cell: tuple[tuple[str, Any], ...]
    experiment: str
    seeds: tuple[int, ...]
    specs: tuple[str, ...]
    keys: tuple[str, ...]
    """The test rooms' content keys, each once, in the order of ``specs``."""
    names: dict[str, str]
    """Room key -> display name."""
    scores: dict[str, list[float]]
    """Room key (or ``AVERAGE``) -> exploration % per seed, in seed order."""

    @property
    def name(self) -> str:
        """``"<cell> <experiment>"``, e.g. ``"one-point,centre case1"``."""
        values = ",".join(_fmt(v) for _, v in self.cell)
        return f"{values} {self.experiment}" if values else self.experiment

    def label(self, key: str) -> str:
        """The display name of room ``key`` (``AVERAGE`` for the average)."""
        return self.names.get(key, key)

    def ci(self, key: str) -> tuple[float, float]:
        """Mean and 95 % CI half-width of ``scores[key]`` across seeds."""
        return mean_ci(self.scores[key])


@dataclass(frozen=True, kw_only=True)
class SweepResult:
    """A finished sweep: its runs, which of them trained now, the summary per cell."""

    spec: SweepSpec
    runs: tuple[PlannedRun, ...]
    trained: dict[str, bool]
    cells: tuple[CellSummary, ...]
    table: str
    out_dir: Path


def summarise(planned: Sequence[PlannedRun], out_dir: str | Path) -> tuple[CellSummary, ...]:
    """Read every run's ``table.csv``: the scores per grid cell and experiment, keyed by room.

    A room is its content key as the run's ``config.json`` records it; the average is each
    seed's mean over the cell's distinct rooms.

    Raises:
        ConfigError: a run has not finished, or its ``table.csv`` / ``config.json`` is
            malformed (the file named).

    """
    groups: dict[tuple[Any, ...], list[PlannedRun]] = {}
    for run in planned:
        groups.setdefault((run.cell, run.experiment), []).append(run)
    found = []
    first_spec: dict[str, str] = {}  # room key -> the spec that names it
    for (cell, experiment), members in groups.items():
        specs = members[0].config.test_rooms
        per_key: dict[str, list[float]] = {}
        for run in members:
            run_dir = Path(out_dir) / run.key
            got = finished_scores(
                run_dir, test_rooms=run.config.test_rooms, test_trials=run.config.test_trials
            )
            if got is None:
                raise ConfigError(f"{run_dir}: the run has not finished")
            keys = recorded_test_keys(run_dir, run.config.test_rooms)
            seen = set()
            for spec, key in zip(run.config.test_rooms, keys, strict=True):
                if key not in seen:  # one content, one room (its test stream is the same)
                    seen.add(key)
                    per_key.setdefault(key, []).append(got[spec])
                    first_spec.setdefault(key, spec)
        if any(len(v) != len(members) for v in per_key.values()):
            raise ConfigError(
                f"{out_dir}: the runs of {experiment} {cell_name(cell)} were tested in rooms "
                "of different contents"
            )
        found.append((cell, experiment, members, specs, per_key))
    labels = room_labels(list(first_spec.values()))
    names = {key: labels[spec] for key, spec in first_spec.items()}
    out = []
    for cell, experiment, members, specs, per_key in found:
        keys = tuple(per_key)
        scores = dict(per_key)
        scores[AVERAGE] = [float(x) for x in np.mean([per_key[k] for k in keys], axis=0)]
        out.append(
            CellSummary(
                cell=cell,
                experiment=experiment,
                seeds=tuple(r.seed for r in members),
                specs=specs,
                keys=keys,
                names={k: names[k] for k in keys},
                scores=scores,
            )
        )
    return tuple(out)


def summary_csv(cells: Sequence[CellSummary], grid_keys: Sequence[str]) -> str:
    """``summary.csv``: one row per cell and room (and average), mean and CI half-width.

    ``room`` is the room's display name, ``room_key`` its content key (empty for the average).
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(
        [
            "cell",
            *(_BY_KEY[k].key for k in grid_keys),
            "experiment",
            "room",
            "room_key",
            "seeds",
            "mean_pct",
            "ci95_pct",
        ]
    )
    for c in cells:
        values = dict(c.cell)
        for key, per_seed in c.scores.items():
            mean, half = mean_ci(per_seed)
            w.writerow(
                [
                    cell_name(c.cell),
                    *(_fmt(values[k]) for k in grid_keys),
                    c.experiment,
                    c.label(key),
                    "" if key == AVERAGE else key,
                    len(per_seed),
                    repr(mean),
                    "" if math.isnan(half) else repr(half),
                ]
            )
    return buf.getvalue()


def summary_markdown(spec: SweepSpec, cells: Sequence[CellSummary]) -> str:
    """``summary.md``: per test room (and the average) one column per grid cell."""
    names = {k: c.label(k) for c in cells for k in c.keys}
    keys = tuple(names)
    rows = [TableRow(label=names[k], specs=(k,), index=i) for i, k in enumerate(keys)]
    rows.append(TableRow(label=AVERAGE, specs=keys))

    def column(c: CellSummary) -> Column:
        def cell(row: TableRow) -> str:
            key = AVERAGE if row.is_average else keys[row.index or 0]
            return fmt_mean_ci(*c.ci(key)) if key in c.scores else ""

        return Column(header=c.name, cell=cell)

    seeds = spec.seed_list
    grid = "; ".join(f"{_BY_KEY[k].key} = {', '.join(_fmt(v) for v in vs)}" for k, vs in spec.grid)
    fixed = ", ".join(f"{_BY_KEY[k].key} = {_fmt(v)}" for k, v in spec.settings)
    lines = [
        f"# Sweep: {len(cells)} cell(s) x {len(seeds)} seed(s)",
        "",
        f"Exploration % of each run's chosen individual, mean ± 95% CI (Student t) across "
        f"seeds {seeds[0]}-{seeds[-1]}{ci_note(len(seeds))}; the average row is each seed's "
        "mean over the cell's test rooms.",
        "",
        f"Grid: {grid or 'none'}. Fixed settings: {fixed or 'the defaults of aemrs train'}.",
        "",
        render_table1(rows, [column(c) for c in cells]).rstrip("\n"),
    ]
    return "\n".join(lines) + "\n"


def sweep(
    spec: SweepSpec,
    *,
    out_dir: str | Path,
    executor: Executor | None = None,
    progress: SweepProgress | None = None,
    callbacks: Callable[[PlannedRun], Sequence[TrainCallback]] | None = None,
    figure: bool = True,
) -> SweepResult:
    """Plan, check, run and summarise a sweep in ``out_dir`` (resumes a started one).

    Writes ``sweep.toml`` (the spec), one run directory per run, ``summary.csv``,
    ``summary.md`` and (with ``figure`` and matplotlib installed) ``summary.png``.

    Raises:
        ConfigError: a bad spec or value (named), ``out_dir`` holding another sweep, or a
            run directory with other settings; before anything is written.
        KeyboardInterrupt: Ctrl-C (every file whole; the same call continues).

    """
    out = Path(out_dir)
    planned = plan(spec)
    spec_path = out / SPEC
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out}: exists and is not a directory")
    if spec_path.is_file() and SweepSpec.from_toml(spec_path) != spec:
        raise ConfigError(
            f"{spec_path}: {out} holds another sweep; run it with `aemrs sweep {spec_path} "
            f"--out {out}` or choose another --out"
        )
    for run in planned:  # validate, then act
        if (out / run.key / runs.CONFIG).exists():
            check_run(out / run.key, run.config)
    if executor is not None:
        executor.check()
    out.mkdir(parents=True, exist_ok=True)
    if not spec_path.is_file():  # else it is this sweep's already
        runs.atomic_write_text(spec_path, spec.to_toml())
    trained = execute(planned, out, executor=executor, progress=progress, callbacks=callbacks)
    cells = summarise(planned, out)
    keys = [k for k, _ in spec.grid]
    table = summary_markdown(spec, cells)
    runs.atomic_write_text(out / SUMMARY_CSV, summary_csv(cells, keys))
    runs.atomic_write_text(out / SUMMARY_MD, table)
    if figure:
        try:
            import matplotlib  # noqa: F401  (optional: the figure is skipped without it)
        except ImportError:
            pass
        else:
            sweep_figure(out / SUMMARY_PNG, cells)
    return SweepResult(
        spec=spec, runs=tuple(planned), trained=trained, cells=cells, table=table, out_dir=out
    )
