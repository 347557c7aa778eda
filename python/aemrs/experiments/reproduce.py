"""``aemrs reproduce``: the paper's Table 1 across seeds, per fitness reading, with tests.

For each fitness reading (``aemrs.FITNESS_RULES``: ``footprint``, ``centre``) and each seed
``s`` it runs case 1 and case 2 (run dirs ``OUT/<reading>/case{c}-s{s}``; an unfinished one
is resumed, a finished one is reused as it is, without training or testing again), and
scores the scripted baselines (``aemrs.BASELINES``) in the same test rooms with the same
trials. A controller's score in a room for one seed is the mean of its test trials; the
table gives, per room, the mean across seeds ± the half-width of the 95 % Student-t
confidence interval, and the paper's two columns.

Case 1 versus case 2 is a paired t-test across seeds (``scipy.stats.ttest_rel``), one-sided
(H1: case 1 explores more) with the two-sided p beside it: per room, on the per-seed
average over the six rooms and on the per-seed average over rooms 4-6, the rooms neither
case trained on. The distance to the paper of a case is the mean over the six rooms of
``|mean across seeds - paper|``, in percentage points.

Every existing run directory is checked (same settings, same world: model version and
rooms) before anything is written. ``experiments/results.py`` reads a
finished folder back and renders ``docs/results.md`` (``aemrs results``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from aemrs import _core, runs
from aemrs.evolve.config import TrainConfig
from aemrs.experiments.executors import LocalExecutor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.stats import fmt_ci, fmt_p, mean_ci, paired_t_test
from aemrs.experiments.sweep import SweepSpec, execute, plan
from aemrs.runs.run_dir import check_run
from aemrs.scoring.scores import read_scores
from aemrs.scoring.table import AVERAGE
from aemrs.scoring.trials import test_baseline
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import DEFAULT_FITNESS, FITNESS_RULES
from aemrs.sim.seeding import check_seeds

if TYPE_CHECKING:
    from aemrs.experiments.executors import Executor
    from aemrs.viz.progress import SweepProgress

from aemrs.experiments.readings import (
    CASES,
    UNSEEN,
    UNSEEN_ROOMS,
    ReadingResult,
    ReproduceResult,
    _csv,
    _room_keys,
    _summarise,
    _tables,
    verdict,
)

__all__ = [
    "AVERAGE",
    "CASES",
    "UNSEEN",
    "UNSEEN_ROOMS",
    "ReadingResult",
    "ReproduceResult",
    "check_runs",
    "fmt_ci",
    "fmt_p",
    "mean_ci",
    "paired_t_test",
    "parse_fitness",
    "reading_configs",
    "reproduce",
    "run_reading",
    "verdict",
]

FORMAT = "aemrs-reproduce"
SETTINGS = "reproduce.json"
SCORES = "reproduce.csv"
TABLES = "reproduce.md"


CallbackFactory = Callable[[str, int, int], Sequence[Any]]
"""``(fitness reading, case, seed) -> observers`` of one training run."""


def parse_fitness(value: str | Sequence[str]) -> tuple[str, ...]:
    """Read ``"both"``, one reading or a sequence of readings into a tuple of readings."""
    if isinstance(value, str):
        items: tuple[str, ...] = FITNESS_RULES if value == "both" else (value,)
    else:
        items = tuple(value)
    if not items:
        raise ConfigError("fitness: expected at least one reading")
    for f in items:
        if f not in FITNESS_RULES:
            raise ConfigError(f"fitness: expected {', '.join(FITNESS_RULES)} or both, got {f!r}")
    if len(set(items)) != len(items):
        raise ConfigError(f"fitness: a reading is given twice ({', '.join(items)})")
    return items


def check_runs(
    out_dir: str | Path, fitness: str, configs: Mapping[tuple[int, int], TrainConfig]
) -> None:
    """Check every existing run directory of one reading before anything is written.

    Raises:
        ConfigError: a run directory ``out_dir/<fitness>/case{c}-s{seed}`` holds a run with
            other settings, of another model version, or whose rooms changed.

    """
    for (case, seed), config in configs.items():
        run_dir = Path(out_dir) / fitness / f"case{case}-s{seed}"
        if (run_dir / runs.CONFIG).exists():
            check_run(run_dir, config)


def reading_spec(
    fitness: str,
    seeds: Sequence[int],
    ga: Mapping[str, Any] | None,
    generations: int | None,
    fields: Mapping[str, Any],
) -> SweepSpec:
    """The sweep of one reading: cases 1 and 2 x ``seeds``, grid ``fitness = [reading]``.

    Its runs are ``<reading>/case{c}-s{seed}``: ``reproduce`` is this preset of ``sweep``.
    """
    for bad in ("fitness", "case", "seed", "schedule", "room", "test_rooms"):
        if bad in fields:
            raise ConfigError(f"reproduce: {bad!r} is fixed by reproduce (got {bad}=...)")
    settings = {**dict(ga or {}), **dict(fields)}
    if generations is not None:
        settings["generations"] = generations
    return SweepSpec(
        settings=tuple(settings.items()),
        cases=(1, 2),
        grid=(("fitness", (fitness,)),),
        seeds=tuple(seeds),
    )


def _plan(
    fitness: str,
    seeds: Sequence[int],
    ga: Mapping[str, Any] | None,
    generations: int | None,
    fields: Mapping[str, Any],
) -> list[PlannedRun]:
    return plan(reading_spec(fitness, seeds, ga, generations, fields))


def _configs(planned: Sequence[PlannedRun]) -> dict[tuple[int, int], TrainConfig]:
    """``(case, seed) -> config`` of a reading's planned runs (GA runs, as ``plan`` makes)."""
    return {(int(r.config.case or 0), r.seed): cast(TrainConfig, r.config) for r in planned}


def reading_configs(
    fitness: str,
    seeds: Sequence[int],
    ga: Mapping[str, Any] | None,
    generations: int | None,
    fields: Mapping[str, Any],
) -> dict[tuple[int, int], TrainConfig]:
    """``(case, seed) -> config`` of one reading's runs, as :func:`reproduce` plans them."""
    return _configs(_plan(fitness, seeds, ga, generations, fields))


def _check_seeds(seeds: Sequence[int]) -> tuple[int, ...]:
    try:
        return check_seeds(tuple(seeds) if not isinstance(seeds, (int, str)) else seeds)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


def run_reading(
    seeds: Sequence[int],
    *,
    out_dir: str | Path,
    fitness: str = DEFAULT_FITNESS,
    ga: Mapping[str, Any] | None = None,
    generations: int | None = None,
    callbacks: CallbackFactory = lambda fitness, case, seed: (),
    threads: int | None = None,
    executor: Executor | None = None,
    progress: SweepProgress | None = None,
    **fields: Any,
) -> ReadingResult:
    """Run (or reuse) case 1 and case 2 for every seed under one reading; score and test.

    The runs are ``out_dir/<fitness>/case{c}-s{seed}``, planned and executed by
    ``aemrs.experiments.sweep`` (:func:`reading_spec`); nothing else is written. The arguments are
    those of :func:`reproduce`, with one reading.
    """
    if executor is None:
        executor = LocalExecutor(threads=threads)
    seeds = _check_seeds(seeds)
    fitness = parse_fitness(fitness)[0]
    planned = _plan(fitness, seeds, ga, generations, fields)
    configs = _configs(planned)
    check_runs(out_dir, fitness, configs)
    template = configs[(1, seeds[0])]
    specs = template.test_rooms
    key_of = _room_keys(specs)
    names = (*CASES, *_core.BASELINES)
    scores: dict[str, dict[str, list[float]]] = {n: {key_of[s]: [] for s in specs} for n in names}
    dirs: dict[str, list[Path]] = {c: [] for c in CASES}

    def run_callbacks(run: PlannedRun) -> Sequence[Any]:
        return callbacks(fitness, int(run.config.case or 0), run.seed)

    trained = execute(
        planned, out_dir, executor=executor, progress=progress, callbacks=run_callbacks
    )
    for run in planned:
        run_dir = Path(out_dir) / run.key
        got = read_scores(run_dir).by_spec()  # ConfigError if it has not finished
        dirs[run.experiment].append(run_dir)
        for spec in specs:
            scores[run.experiment][key_of[spec]].append(got[spec])
    _score_baselines(template, seeds, key_of, scores)
    trained_runs = sum(trained.values())
    return _summarise(
        fitness=fitness,
        seeds=seeds,
        specs=specs,
        scores=scores,
        configs={1: template, 2: configs[(2, seeds[0])]},
        run_dirs=dirs,
        trained=trained_runs,
    )


def _score_baselines(
    template: TrainConfig,
    seeds: Sequence[int],
    key_of: Mapping[str, str],
    scores: dict[str, dict[str, list[float]]],
) -> None:
    """Append each baseline's score per seed and test room of ``template`` to ``scores``."""
    for seed in seeds:
        for name in _core.BASELINES:
            tests = test_baseline(
                name,
                template.test_rooms,
                trials=template.test_trials,
                seed=seed,
                **template.episode_kwargs,  # the run's model, its options included
            )
            for t in tests:
                scores[name][key_of[t.spec]].append(t.mean_pct)


def reproduce(
    seeds: Sequence[int],
    *,
    out_dir: str | Path,
    fitness: str | Sequence[str] = FITNESS_RULES,
    ga: Mapping[str, Any] | None = None,
    generations: int | None = None,
    callbacks: CallbackFactory = lambda fitness, case, seed: (),
    threads: int | None = None,
    executor: Executor | None = None,
    progress: SweepProgress | None = None,
    **fields: Any,
) -> ReproduceResult:
    """Run case 1 and case 2 for every seed and reading, score baselines, write the tables.

    Args:
        seeds: the run seeds.
        out_dir: folder for the runs (``<reading>/case{c}-s{seed}``), ``reproduce.json``
            (the settings: seeds, readings, each reading's two resolved configs with the
            first seed as a template, aemrs version), ``reproduce.md`` and ``reproduce.csv``.
        fitness: the readings to run (``"both"``, one of ``aemrs.FITNESS_RULES`` or a
            sequence of them); default both.
        ga: GAConfig fields to change for both cases (e.g. a smaller population).
        generations: generations per room of case 1 (default 60); case 2 trains 3 times as
            many in its room (180), the same budget.
        callbacks: ``(reading, case, seed) -> observers`` for each training run.
        threads: evaluate's worker threads (the results do not depend on it).
        executor: where the runs run (``aemrs.experiments.executors``; default in this process, with
            ``threads``); ``callbacks`` only reach runs of the in-process executor.
        progress: one bar over each reading's runs (``aemrs.viz.progress.SweepProgress``).
        **fields: other TrainConfig fields for both cases (``trials``, ``test_trials``,
            ``steps``, ``noise``, ``noise_model``, ``select``); the test rooms are the six.

    Raises:
        ConfigError: bad settings (before any run starts), or a run directory holding a run
            with other settings.
        TrainInterrupted: Ctrl-C during a run (finished runs and the checkpoint are kept).

    """
    seeds = _check_seeds(seeds)
    readings = parse_fitness(fitness)
    configs = {f: _configs(_plan(f, seeds, ga, generations, fields)) for f in readings}
    if executor is not None:
        executor.check()
    for f in readings:  # validate, then act: every existing run before any file is written
        check_runs(out_dir, f, configs[f])
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs.write_json(
        out / SETTINGS,
        {
            "format": FORMAT,
            "version": 2,
            "aemrs_version": _core.__version__,
            "model_version": _core.MODEL_VERSION,
            "seeds": list(seeds),
            "fitness": list(readings),
            "readings": {
                f: {f"case{c}": configs[f][(c, seeds[0])].to_dict() for c in (1, 2)}
                for f in readings
            },
            "baselines": list(_core.BASELINES),
        },
    )
    results = {
        f: run_reading(
            seeds,
            out_dir=out,
            fitness=f,
            ga=ga,
            generations=generations,
            callbacks=callbacks,
            threads=threads,
            executor=executor,
            progress=progress,
            **fields,
        )
        for f in readings
    }
    table = _tables(seeds, readings, results)
    runs.atomic_write_text(out / TABLES, table)
    runs.atomic_write_text(out / SCORES, _csv(results))
    return ReproduceResult(
        seeds=seeds, fitness=readings, readings=results, table=table, out_dir=out
    )
