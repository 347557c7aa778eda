"""``aemrs sweep``: plan a spec (``experiments/spec.py``) into runs, execute them, summarise.

:func:`plan` expands a :class:`SweepSpec` into :class:`PlannedRun` entries (grid values
outermost, then the seed, then the experiment), each with its ``TrainConfig`` and its folder
``<cell>/<experiment>-s<seed>`` (``<cell>``: the grid values joined by commas), exactly what
``aemrs train`` writes for its config; ``generations`` is per room of case 1, a case-2
experiment trains ``CASE2_BUDGET`` times as many. :func:`execute` checks every existing run
before anything is written, skips finished ones and hands the rest to an executor (local or
Ray; results never depend on it). :func:`sweep` adds ``sweep.toml``, ``summary.csv``,
``summary.md`` (mean ± 95 % CI per cell and room, ``experiments/summary.py``) and
``summary.png``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aemrs import runs
from aemrs.evolve.cma import CmaConfig
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import (
    CASE2_BUDGET,
    CMA_SETTINGS,
    run_config_from_settings,
    setting,
    takes,
)
from aemrs.experiments.executors import Executor, LocalExecutor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.spec import GRID_KEYS, SweepSpec, fmt_value, key_of
from aemrs.experiments.summary import (
    AVERAGE,
    CellSummary,
    cell_name,
    cell_summaries,
    summarise,
    summary_csv,
    summary_markdown,
)
from aemrs.runs.run_dir import RunConfig, check_run, is_finished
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
    "cell_name",
    "cell_summaries",
    "execute",
    "plan",
    "summarise",
    "summary_csv",
    "summary_markdown",
    "sweep",
]

SPEC = "sweep.toml"
SUMMARY_CSV = "summary.csv"
SUMMARY_MD = "summary.md"
SUMMARY_PNG = "summary.png"
"""Label of a cell's average over its test rooms (per seed, then across seeds)."""


def _config(settings: Mapping[str, Any], *, seed: int) -> RunConfig:
    return run_config_from_settings(settings, seed=seed)


def plan(spec: SweepSpec) -> list[PlannedRun]:
    """Every run of ``spec`` with its config: grid cells, then seeds, then experiments.

    A run's ``strategy`` (``ga`` unless set) picks its settings: a CMA-ES run is one
    experiment, ``cma-es``, and takes none of the GA's settings (nor a GA run CMA-ES's).

    Raises:
        ConfigError: a setting or grid value that makes no valid config (named with its
            cell), or one that no run of the sweep takes, before anything is run or written.

    """
    experiments: list[tuple[str | None, dict[str, Any]]] = [
        (f"case{c}", {"case": c}) for c in spec.cases
    ]
    experiments += [(f"schedule{i}", {"schedule": s}) for i, s in enumerate(spec.schedules, 1)]
    keys = [k for k, _ in spec.grid]
    cells = [tuple(zip(keys, values, strict=True)) for values in _product(spec.grid)]
    fixed = dict(spec.settings)
    out, used = [], set()
    for cell in cells:
        chosen = {**fixed, **dict(cell)}
        strategy = chosen.get("strategy") or TrainConfig.STRATEGY
        exps = [(CmaConfig.STRATEGY, {})] if strategy == CmaConfig.STRATEGY else experiments
        for seed in spec.seed_list:
            for name, exp in exps or [(None, {})]:
                settings = {k: v for k, v in {**chosen, **exp}.items() if takes(strategy, k)}
                used |= set(settings)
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
    _check_taken(spec, used)
    if len({r.key for r in out}) != len(out):
        raise ConfigError("grid: two grid cells would share a run folder (values too alike)")
    return out


def _check_taken(spec: SweepSpec, used: set[str]) -> None:
    """Refuse a setting or experiment that no run of ``spec`` takes (another strategy's)."""
    given = [*(k for k, _ in spec.settings), *(k for k, _ in spec.grid)]
    given += ["case"] * bool(spec.cases) + ["schedule"] * bool(spec.schedules)
    for name in given:
        if name not in used:
            whose = "CMA-ES" if name in {s.name for s in CMA_SETTINGS} else "GA"
            what = "experiment" if name in ("case", "schedule") else "setting"
            raise ConfigError(
                f"{setting(name).flag}: a {whose} {what}, and no run of this sweep is a "
                f"{whose} run (--strategy {'cma-es' if whose == 'CMA-ES' else 'ga or random'})"
            )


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


@dataclass(frozen=True, kw_only=True)
class SweepResult:
    """A finished sweep: its runs, which of them trained now, the summary per cell."""

    spec: SweepSpec
    runs: tuple[PlannedRun, ...]
    trained: dict[str, bool]
    cells: tuple[CellSummary, ...]
    table: str
    out_dir: Path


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
