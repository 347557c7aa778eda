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
rooms) before anything is written. :func:`load_results` rebuilds the result from a
finished output folder's ``reproduce.json`` and ``reproduce.csv`` and
:func:`results_document` renders it as ``docs/results.md`` (``aemrs results``): the
README's Results are generated, never pasted.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import _core, runs
from aemrs.evolve.config import GAConfig, TrainConfig
from aemrs.evolve.options import build_config
from aemrs.experiments.executors import LocalExecutor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.stats import fmt_ci, fmt_p, mean_ci, no_test, paired_t_test
from aemrs.experiments.sweep import SweepSpec, execute, plan
from aemrs.runs.run_dir import check_run, finished_scores
from aemrs.scoring.paper import paper_pct
from aemrs.scoring.table import AVERAGE, Column, TableRow, paper_column, render_table1, room_rows
from aemrs.scoring.trials import room_labels, test_baseline
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import DEFAULT_FITNESS, FITNESS_RULES
from aemrs.sim.rooms import bundled_ref, load_room, room_id
from aemrs.sim.seeding import check_seeds
from aemrs.viz.progress import duration

if TYPE_CHECKING:
    from aemrs.experiments.executors import Executor
    from aemrs.viz.progress import SweepProgress

__all__ = [
    "AVERAGE",
    "CASES",
    "UNSEEN",
    "UNSEEN_ROOMS",
    "ReadingResult",
    "ReproduceResult",
    "check_runs",
    "finished_scores",
    "fmt_ci",
    "fmt_p",
    "load_results",
    "mean_ci",
    "paired_t_test",
    "parse_fitness",
    "reading_configs",
    "reproduce",
    "reproduce_command",
    "results_document",
    "run_reading",
    "verdict",
]

FORMAT = "aemrs-reproduce"
SETTINGS = "reproduce.json"
SCORES = "reproduce.csv"
TABLES = "reproduce.md"

CASES = ("case1", "case2")
"""Key of the six-room average in ``ReadingResult.tests`` / ``averages``."""
UNSEEN = "rooms 4-6"
"""Key of the rooms 4-6 average (the rooms neither case trains in)."""
UNSEEN_ROOMS = (4, 5, 6)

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


@dataclass(frozen=True, kw_only=True)
class ReadingResult:
    """Table 1 under one fitness reading: per-seed scores and the tests.

    ``scores[controller][room][i]`` is the exploration % for ``seeds[i]``; controllers are
    ``"case1"``, ``"case2"`` and the baselines' names, a room is its content key
    (``train.room_id``; ``rooms`` in the order of ``specs``, ``names`` their display labels,
    ``"Room 3"``). ``averages[key][controller]`` is the per-seed average over the six rooms
    (``key = AVERAGE``) or rooms 4-6 (``key = UNSEEN``). ``tests`` maps a room key,
    ``AVERAGE`` or ``UNSEEN`` to (t, one-sided p case 1 > case 2, two-sided p);
    ``distance[case]`` is the mean over the rooms of ``|mean across seeds - paper|``.
    """

    fitness: str
    seeds: tuple[int, ...]
    specs: tuple[str, ...]
    rooms: tuple[str, ...]
    scores: dict[str, dict[str, list[float]]]
    averages: dict[str, dict[str, list[float]]]
    tests: dict[str, tuple[float, float, float]]
    distance: dict[int, float]
    configs: dict[int, TrainConfig]
    """Each case's config with the first seed (the template of every seed's run)."""
    table: str
    run_dirs: dict[str, list[Path]]
    """``case -> run directory per seed``."""
    trained: int
    """How many of the runs trained (new or resumed) rather than being reused finished."""
    names: dict[str, str] = dataclasses.field(default_factory=dict)
    """Room key -> display label (``evaluation.room_labels`` of ``specs``)."""

    def summary(self, controller: str, key: str = AVERAGE) -> tuple[float, float]:
        """Mean across seeds and 95 % CI half-width of ``averages[key][controller]``."""
        return mean_ci(self.averages[key][controller])


@dataclass(frozen=True, kw_only=True)
class ReproduceResult:
    """``reproduce`` across readings: ``readings[fitness]`` in the order run."""

    seeds: tuple[int, ...]
    fitness: tuple[str, ...]
    readings: dict[str, ReadingResult]
    table: str
    """``reproduce.md``: every reading's table and verdict lines."""
    out_dir: Path | None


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
    """``(case, seed) -> config`` of a reading's planned runs."""
    return {(int(r.config.case or 0), r.seed): r.config for r in planned}


def reading_configs(
    fitness: str,
    seeds: Sequence[int],
    ga: Mapping[str, Any] | None,
    generations: int | None,
    fields: Mapping[str, Any],
) -> dict[tuple[int, int], TrainConfig]:
    """``(case, seed) -> config`` of one reading's runs, as :func:`reproduce` plans them."""
    return _configs(_plan(fitness, seeds, ga, generations, fields))


def unseen_rooms(specs: Sequence[str]) -> tuple[str, ...]:
    """The test rooms of ``specs`` numbered 4-6 (any bundled set): neither case trains there."""
    return tuple(s for s in specs if (ref := bundled_ref(s)) and ref[1] in UNSEEN_ROOMS)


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
        got = finished_scores(
            run_dir, test_rooms=run.config.test_rooms, test_trials=run.config.test_trials
        )
        if got is None:  # pragma: no cover - execute leaves every run finished
            raise ConfigError(f"{run_dir}: the run has not finished")
        dirs[run.experiment].append(run_dir)
        for spec in specs:
            scores[run.experiment][key_of[spec]].append(got[spec])
    for seed in seeds:
        for name in _core.BASELINES:
            tests = test_baseline(
                name,
                specs,
                trials=template.test_trials,
                seed=seed,
                steps=template.steps,
                noise=template.noise,
                noise_model=template.noise_model,
                fitness=fitness,
            )
            for t in tests:
                scores[name][key_of[t.spec]].append(t.mean_pct)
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


def _summarise(
    *,
    fitness: str,
    seeds: tuple[int, ...],
    specs: tuple[str, ...],
    scores: dict[str, dict[str, list[float]]],
    configs: dict[int, TrainConfig],
    run_dirs: dict[str, list[Path]],
    trained: int,
) -> ReadingResult:
    """Averages, tests, distances and the table from the per-seed scores of one reading.

    ``scores[controller]`` is keyed by room key (``_room_keys(specs)``).
    """
    names = (*CASES, *_core.BASELINES)
    key_of = _room_keys((*specs, *unseen_rooms(specs)))
    keys = tuple(dict.fromkeys(key_of[s] for s in specs))
    unseen = tuple(key_of[s] for s in unseen_rooms(specs))
    averages = {
        AVERAGE: {n: _mean_over(scores[n], keys) for n in names},
        UNSEEN: {n: _mean_over(scores[n], unseen) for n in names},
    }
    tests = {k: paired_t_test(scores["case1"][k], scores["case2"][k]) for k in keys}
    for key in (AVERAGE, UNSEEN):
        tests[key] = paired_t_test(averages[key]["case1"], averages[key]["case2"])
    distance = {
        case: float(
            np.mean(
                [abs(mean_ci(scores[f"case{case}"][key_of[s]])[0] - _paper(case, s)) for s in specs]
            )
        )
        for case in (1, 2)
    }
    partial = ReadingResult(
        fitness=fitness,
        seeds=seeds,
        specs=specs,
        rooms=keys,
        scores=scores,
        averages=averages,
        tests=tests,
        distance=distance,
        configs=configs,
        table="",
        run_dirs=run_dirs,
        trained=trained,
        names={key_of[s]: label for s, label in room_labels(specs).items()},
    )
    return _with_table(partial)


def _room_keys(specs: Sequence[str]) -> dict[str, str]:
    """Room spec -> its content key (``train.room_id``) as the room is now."""
    return {s: room_id(load_room(s)) for s in dict.fromkeys(specs)}


def _paper(case: int, spec: str) -> float:
    value = paper_pct(case, spec)
    if value is None:
        raise ConfigError(f"room {spec}: the paper's Table 1 has no value for it")
    return value


def _mean_over(per_room: Mapping[str, list[float]], keys: Sequence[str]) -> list[float]:
    return [float(x) for x in np.mean([per_room[k] for k in keys], axis=0)]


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


def _tables(
    seeds: Sequence[int], readings: Sequence[str], results: Mapping[str, ReadingResult]
) -> str:
    return "\n".join(
        [f"# Table 1 across {len(seeds)} seed(s), {_plural(readings)}", ""]
        + [results[f].table for f in readings]
    )


def _plural(readings: Sequence[str]) -> str:
    if len(readings) == 1:
        return f"fitness reading {readings[0]}"
    return "fitness readings " + " and ".join(readings)


def _display(name: str) -> str:
    return f"case {name[-1]}" if name in CASES else name


def verdict(result: ReadingResult, key: str) -> str:
    """One line: does case 1 beat case 2 on ``key`` (``AVERAGE`` or ``UNSEEN``) at 5 %?"""
    t, one, two = result.tests[key]
    c1 = float(np.mean(result.averages[key]["case1"]))
    c2 = float(np.mean(result.averages[key]["case2"]))
    sig = not math.isnan(one) and one < 0.05
    what = "beats" if sig else "does not significantly beat"
    where = (
        "the average over the six test rooms"
        if key == AVERAGE
        else "the average over rooms 4-6 (trained on by neither case)"
    )
    if (why := no_test(len(result.seeds))) is not None:
        return f"Case 1 ({c1:.1f}%) against case 2 ({c2:.1f}%) on {where}: no test ({why})."
    return (
        f"Case 1 ({c1:.1f}%) {what} case 2 ({c2:.1f}%) on {where}: paired t = {t:.3g}, "
        f"one-sided p = {fmt_p(one)}, two-sided p = {fmt_p(two)} (n = {len(result.seeds)} seeds)."
    )


def _no_stats(n: int) -> str:
    """What the table's text adds when ``n`` seeds give no interval and no test."""
    why = no_test(n)
    return "" if why is None else f"; with {n} seed, means alone and no p ({why})"


def _with_table(r: ReadingResult) -> ReadingResult:
    names = (*CASES, *_core.BASELINES)
    rows = room_rows(r.specs, [(AVERAGE, r.specs), (UNSEEN, unseen_rooms(r.specs))])

    def key(row: TableRow) -> str:  # a room row's room key, or the average's key
        return row.label if row.is_average else r.rooms[row.index or 0]

    def controller(name: str) -> Column:
        def cell(row: TableRow) -> str:  # per-seed values: a room's scores or an average
            if row.is_average:
                return fmt_ci(r.averages[row.label][name])
            return fmt_ci(r.scores[name][key(row)])

        return Column(header=_display(name), cell=cell)

    columns = [
        *(controller(n) for n in names),
        paper_column(1),
        paper_column(2),
        Column(header="p (case 1 > case 2)", cell=lambda row: fmt_p(r.tests[key(row)][1])),
    ]
    lines = [
        f"## Fitness reading: {r.fitness}",
        "",
        f"Exploration % of the chosen individual, mean ± 95% CI across {len(r.seeds)} "
        f"seed(s) ({', '.join(map(str, r.seeds))}), {r.configs[1].test_trials} test trials "
        "per room and seed; p: one-sided paired t-test across seeds (H1: case 1 explores "
        f"more than case 2){_no_stats(len(r.seeds))}.",
        "",
        render_table1(rows, columns).rstrip("\n"),
        "",
        f"Mean |ours - paper| over the six rooms: case 1 {r.distance[1]:.1f}, "
        f"case 2 {r.distance[2]:.1f} percentage points.",
        "",
        verdict(r, AVERAGE),
        "",
        verdict(r, UNSEEN),
    ]
    text = "\n".join(lines) + "\n"
    return dataclasses.replace(r, table=text)


def _csv(results: Mapping[str, ReadingResult]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["fitness", "controller", "room", "room_key", "seed", "exploration_pct"])
    for f, r in results.items():
        for n, per_room in r.scores.items():
            for k in r.rooms:
                for s, v in zip(r.seeds, per_room[k], strict=True):
                    w.writerow([f, n, r.names[k], k, s, repr(v)])
    return buf.getvalue()


def _read_scores(path: Path) -> dict[tuple[str, str, str], dict[int, float]]:
    """``reproduce.csv``: (reading, controller, room key) -> seed -> %."""
    found: dict[tuple[str, str, str], dict[int, float]] = {}
    with path.open(encoding="utf-8", newline="") as fh:
        try:
            for row in csv.DictReader(fh):
                key = (row["fitness"], row["controller"], row["room_key"])
                found.setdefault(key, {})[int(row["seed"])] = float(row["exploration_pct"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"{path}: malformed ({exc})") from None
    return found


def load_results(out_dir: str | Path) -> ReproduceResult:
    """Rebuild a finished ``reproduce`` from its folder: ``reproduce.json`` + ``reproduce.csv``.

    The statistics are computed again from the per-seed scores (nothing is read from
    ``reproduce.md``), with the same functions as ``reproduce``.

    Raises:
        ConfigError: not a reproduce folder, or its files are missing, malformed or
            incomplete (an unfinished ``reproduce``: run it again).

    """
    out = Path(out_dir)
    path = out / SETTINGS
    if not path.is_file():
        raise ConfigError(f"{out}: no {SETTINGS} (not an `aemrs reproduce` output folder)")
    doc = runs.read_json(path)
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != 2:
        raise ConfigError(f"{path}: expected an {FORMAT!r} version 2 file")
    try:
        seeds = _check_seeds(doc["seeds"])
        readings = parse_fitness(list(doc["fitness"]))
        configs = {
            f: {c: TrainConfig.from_dict(doc["readings"][f][f"case{c}"]) for c in (1, 2)}
            for f in readings
        }
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: malformed ({exc})") from None
    if not (out / SCORES).is_file():
        raise ConfigError(f"{out}: no {SCORES} (has `aemrs reproduce` finished?)")
    names = (*CASES, *_core.BASELINES)
    found = _read_scores(out / SCORES)
    results = {}
    for f in readings:
        specs = configs[f][1].test_rooms
        key_of = _room_keys(specs)
        labels = room_labels(specs)
        scores: dict[str, dict[str, list[float]]] = {}
        for n in names:
            scores[n] = {}
            for spec in specs:
                per_seed = found.get((f, n, key_of[spec]), {})
                if set(per_seed) != set(seeds):
                    raise ConfigError(
                        f"{out / SCORES}: no score of {n} in {labels[spec]} (content key "
                        f"{key_of[spec]}) under the {f} reading for every seed (an unfinished "
                        "reproduce, or a room that changed since? run it again)"
                    )
                scores[n][key_of[spec]] = [per_seed[s] for s in seeds]
        results[f] = _summarise(
            fitness=f,
            seeds=seeds,
            specs=specs,
            scores=scores,
            configs=configs[f],
            run_dirs={f"case{c}": [out / f / f"case{c}-s{s}" for s in seeds] for c in (1, 2)},
            trained=0,
        )
    return ReproduceResult(
        seeds=seeds,
        fitness=readings,
        readings=results,
        table=_tables(seeds, readings, results),
        out_dir=out,
    )


def reproduce_command(result: ReproduceResult) -> str:
    """The ``aemrs reproduce`` command line that makes ``result`` (``--out`` aside)."""
    first = result.readings[result.fitness[0]].configs
    seeds = result.seeds
    flags = [f"--seeds {len(seeds)}"]
    if seeds != tuple(range(seeds[0], seeds[0] + len(seeds))):
        raise ConfigError(f"seeds {seeds}: not consecutive, no single command makes them")
    if seeds[0]:
        flags.append(f"--first-seed {seeds[0]}")
    if len(result.fitness) == 1:
        flags.append(f"--fitness {result.fitness[0]}")
    config = first[1]
    paper = build_config(case=1, seed=config.seed, fitness=config.fitness)
    for key in ("population", "elites", "partners", "mutation_rate", "crossover", "scheme"):
        if getattr(config.ga, key) != getattr(GAConfig(), key):
            flags.append(f"--{key.replace('_', '-')} {getattr(config.ga, key)}")
    if config.schedule[0].generations != paper.schedule[0].generations:
        flags.append(f"--generations {config.schedule[0].generations}")
    for key in ("trials", "select", "steps", "noise_model", "test_trials"):
        if getattr(config, key) != getattr(paper, key):
            flags.append(f"--{key.replace('_', '-')} {getattr(config, key)}")
    if not config.noise:
        flags.append("--no-noise")
    return " ".join(["aemrs reproduce", *flags])


def _training_seconds(result: ReproduceResult) -> float:
    return runs.history_seconds(
        d
        for reading in result.readings.values()
        for dirs in reading.run_dirs.values()
        for d in dirs
    )


def results_document(out_dir: str | Path, *, command: str | None = None) -> str:
    """``docs/results.md``: the README's Results, generated from a ``reproduce`` folder.

    Args:
        out_dir: the folder of a finished ``aemrs reproduce`` (its ``reproduce.json`` and
            ``reproduce.csv``).
        command: the command line to state as the generator (default ``aemrs results``).

    """
    result = load_results(out_dir)
    doc = runs.read_json(Path(out_dir) / SETTINGS)
    made = reproduce_command(result)
    config = result.readings[result.fitness[0]].configs[1]
    seeds = result.seeds
    paper = build_config(case=1, seed=config.seed, fitness=config.fitness)
    settings = "the paper's settings" if config == paper else "**not the paper's settings**"
    model = doc.get("model_version", "unrecorded")
    lines = [
        "<!-- Generated by `"
        + (command or "aemrs results")
        + "`; do not edit by hand (`make results` makes it again). -->",
        "",
        f"`{made}` (aemrs {doc.get('aemrs_version', '?')}, model version {model}): "
        f"case 1 and case 2 for seeds {seeds[0]}-{seeds[-1]} under "
        f"{_plural(result.fitness)}, {settings}, {config.test_trials} test trials per "
        "room, beside the paper's single runs and the scripted baselines "
        f"({', '.join(_core.BASELINES)}) with the same sensors and actions. The runs' "
        f"histories record {duration(_training_seconds(result))} of training.",
        "",
    ]
    for f in result.fitness:
        lines.append(result.readings[f].table.replace("## Fitness reading", "### Fitness reading"))
    return "\n".join(lines)
