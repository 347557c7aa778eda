"""``aemrs sweep``: plan a spec (``experiments/spec.py``) into runs, execute them, summarise.

:func:`plan` expands a :class:`SweepSpec` into :class:`PlannedRun` entries (grid values
outermost, then the seed, then the experiment), each with its ``TrainConfig`` and its folder
``<cell>/<experiment>-s<seed>`` (``<cell>``: the grid values joined by commas), exactly what
``aemrs train`` writes for its config; ``generations`` is per room of case 1, a case-2
experiment trains ``CASE2_BUDGET`` times as many. :func:`execute` checks every existing run
before anything is written, skips finished ones and hands the rest to an executor (local or
Ray; results never depend on it). :func:`sweep` adds ``sweep.toml``, ``summary.csv``,
``summary.md`` (mean ± 95 % CI per cell and room) and ``summary.png``.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import runs
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import CASE2_BUDGET, config_from_settings
from aemrs.experiments.executors import Executor, LocalExecutor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.spec import GRID_KEYS, SweepSpec, fmt_value, key_of
from aemrs.experiments.stats import ci_note, fmt_mean_ci, mean_ci
from aemrs.runs.run_dir import check_run, is_finished
from aemrs.scoring.scores import RunScores, ScoreTable, score_table
from aemrs.scoring.table import AVERAGE, Column, TableRow, render_table1
from aemrs.scoring.trials import room_labels
from aemrs.sim.errors import ConfigError
from aemrs.viz.summaries import sweep_figure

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
    "cell_summaries",
    "execute",
    "plan",
    "summarise",
    "sweep",
]

SPEC = "sweep.toml"
SUMMARY_CSV = "summary.csv"
SUMMARY_MD = "summary.md"
SUMMARY_PNG = "summary.png"
"""Label of a cell's average over its test rooms (per seed, then across seeds)."""


def cell_name(cell: Sequence[tuple[str, Any]]) -> str:
    """The folder of a grid cell: its values joined by commas (safe characters only)."""
    return re.sub(r"[^A-Za-z0-9._,=:+-]", "_", ",".join(fmt_value(v) for _, v in cell))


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
                        f"{key_of(k)}={fmt_value(v)}" for k, v in (*exp.items(), *cell)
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
        values = ",".join(fmt_value(v) for _, v in self.cell)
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
    """Every run's scores read (the score table), summarised (:func:`cell_summaries`).

    Raises:
        ConfigError: as :func:`cell_summaries`, or a malformed run file (named).

    """
    out = Path(out_dir)
    return cell_summaries(planned, score_table(out / run.key for run in planned), where=out)


def cell_summaries(
    planned: Sequence[PlannedRun], table: ScoreTable, *, where: Path
) -> tuple[CellSummary, ...]:
    """The scores per grid cell and experiment, keyed by room: pure over ``table``.

    ``table`` holds one run per run of ``planned``, in its order. A room is its content key
    as the run recorded it; the average is each seed's mean over the cell's distinct rooms.

    Raises:
        ConfigError: a run has not finished; the runs of a cell were tested in rooms of
            different contents (``where``: the sweep folder the message names).

    """
    groups: dict[tuple[Any, ...], list[tuple[PlannedRun, RunScores]]] = {}
    for run, tested in zip(planned, table.runs, strict=True):
        groups.setdefault((run.cell, run.experiment), []).append((run, tested))
    found = []
    first_spec: dict[str, str] = {}  # room key -> the spec that names it
    for (cell, experiment), members in groups.items():
        specs = members[0][0].config.test_rooms
        per_key: dict[str, list[float]] = {}
        for _, tested in members:
            # one content, one room (its test stream is the same); ConfigError: not finished
            for key, score in tested.by_key().items():
                per_key.setdefault(key, []).append(score)
            for s in tested.scores or ():
                first_spec.setdefault(s.room, s.spec)
        if any(len(v) != len(members) for v in per_key.values()):
            raise ConfigError(
                f"{where}: the runs of {experiment} {cell_name(cell)} were tested in rooms "
                "of different contents"
            )
        seeds = tuple(run.seed for run, _ in members)
        found.append((cell, experiment, seeds, specs, per_key))
    labels = room_labels(list(first_spec.values()))
    names = {key: labels[spec] for key, spec in first_spec.items()}
    out = []
    for cell, experiment, seeds, specs, per_key in found:
        keys = tuple(per_key)
        scores = dict(per_key)
        scores[AVERAGE] = [float(x) for x in np.mean([per_key[k] for k in keys], axis=0)]
        summary = CellSummary(
            cell=cell, experiment=experiment, seeds=seeds, specs=specs, keys=keys,
            names={k: names[k] for k in keys}, scores=scores,
        )  # fmt: skip
        out.append(summary)
    return tuple(out)


def summary_csv(cells: Sequence[CellSummary], grid_keys: Sequence[str]) -> str:
    """``summary.csv``: one row per cell and room (and average), mean and CI half-width.

    ``room`` is the room's display name, ``room_key`` its content key (empty for the average).
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    head = ("experiment", "room", "room_key", "seeds", "mean_pct", "ci95_pct")
    w.writerow(["cell", *(key_of(k) for k in grid_keys), *head])
    for c in cells:
        values = dict(c.cell)
        for key, per_seed in c.scores.items():
            mean, half = mean_ci(per_seed)
            w.writerow(
                [
                    cell_name(c.cell),
                    *(fmt_value(values[k]) for k in grid_keys),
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
    grid = "; ".join(f"{key_of(k)} = {', '.join(fmt_value(v) for v in vs)}" for k, vs in spec.grid)
    fixed = ", ".join(f"{key_of(k)} = {fmt_value(v)}" for k, v in spec.settings)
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
