"""``aemrs study``: a measured study of Table 1's fidelity, written to ``docs/fidelity.md``.

The paper leaves several choices open. For every bundled room set (``structured`` and
``paper`` by default; runs in ``OUT/<set>``) each row of the study runs case 1 and case 2 over
seeds ``0..N-1`` under one of them, everything else at the paper's settings:

1. fitness ``footprint`` and 2. fitness ``centre`` (the two readings of Z_v / Z_max); these
   are exactly ``aemrs reproduce --set SET --fitness both --out OUT/SET``;
3.-8. from the BASE reading (the one of rows 1-2 whose mean absolute difference to the
   paper, averaged over both cases, is smaller): the other two noise models, one-point
   crossover, the literal scheme, 3 trials, best-ever selection, one change each
   (``aemrs reproduce --set SET --fitness BASE --<option> --out OUT/SET/<row>``).

Per set, a reference row optimises one generalist controller with CMA-ES on the set's six
rooms with a paper run's episode budget (``aemrs.cmaes``, runs ``OUT/SET/cmaes/<reading>``),
the ceiling (``aemrs.ceiling``: a CMA-ES specialist per room, runs ``OUT/SET/ceiling``)
measures what the controller class reaches in each room alone, and a confirmation runs case
1 against case 2 under the BASE reading over seeds ``0..M-1`` (reusing the rows' first N
runs). Every number in the doc comes from the run directories; the doc's prose is the
template ``aemrs/templates/fidelity.md.j2``, fed by the numbers computed here. Re-running the
command reuses every finished run and rewrites the doc and the figures.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.evolve.config import GAConfig, TrainConfig
from aemrs.evolve.options import build_config
from aemrs.experiments.ceiling import Ceiling, ceiling, format_matrix
from aemrs.experiments.executors import LocalExecutor
from aemrs.experiments.report import render
from aemrs.experiments.reproduce import (
    UNSEEN,
    ReadingResult,
    check_runs,
    reading_configs,
    reproduce,
    run_reading,
)
from aemrs.experiments.stats import fmt_ci, fmt_p, mean_ci
from aemrs.scoring.paper import paper_average, paper_pct
from aemrs.scoring.scores import score_table
from aemrs.scoring.table import AVERAGE
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import FITNESS_RULES
from aemrs.sim.rooms import ROOM_SETS, default_test_rooms, room_label
from aemrs.training import cmaes
from aemrs.training.cmaes import CmaRun
from aemrs.viz.progress import duration
from aemrs.viz.summaries import fidelity_figure, fidelity_rooms_figure

__all__ = [
    "READING_ROWS",
    "VARIANT_ROWS",
    "Row",
    "RowResult",
    "SetResult",
    "StudyResult",
    "study",
]

PAPER_AVERAGE = {c: float(paper_average(c, default_test_rooms()) or 0.0) for c in (1, 2)}
"""The paper's six-room averages: 76.5 (case 1) and 61.7 (case 2)."""


@dataclass(frozen=True, kw_only=True)
class Row:
    """One row of the study: a reading, or one change from the BASE reading."""

    slug: str
    """Its folder below the study's ``--out`` (the reading rows use ``OUT`` itself)."""
    title: str
    change: str
    fitness: str | None = None
    """The reading of a reading row; ``None``: the BASE reading."""
    ga: Mapping[str, Any] = field(default_factory=dict)
    fields: Mapping[str, Any] = field(default_factory=dict)


READING_ROWS = (
    Row(
        slug="footprint",
        title="fitness footprint",
        change="zones the swept body overlaps / zones the body can reach",
        fitness="footprint",
    ),
    Row(
        slug="centre",
        title="fitness centre",
        change="the centre's zone after each step / min(steps + 1, zones a centre can reach)",
        fitness="centre",
    ),
)
VARIANT_ROWS = (
    Row(
        slug="noise-multiplicative",
        title="noise multiplicative",
        change="a non-zero sensor reading is multiplied by (1 + u), u ~ U[-0.05, 0.05), and a "
        "zero reading stays zero (instead of u added to every reading)",
        fields={"noise_model": "multiplicative"},
    ),
    Row(
        slug="noise-additive",
        title="noise additive",
        change="u ~ U[-0.05, 0.05) of full scale is added to the non-zero readings only, a zero "
        "reading stays zero (instead of u added to every reading)",
        fields={"noise_model": "additive"},
    ),
    Row(
        slug="crossover-one-point",
        title="crossover one-point",
        change="one random cut instead of uniform crossover (each gene from either parent)",
        ga={"crossover": "one-point"},
    ),
    Row(
        slug="scheme-literal",
        title="scheme literal",
        change="elites x partners children + the rest random, elites not kept "
        "(instead of the elites kept + the children + the rest random)",
        ga={"scheme": "literal"},
    ),
    Row(
        slug="trials-3",
        title="trials 3",
        change="an individual's fitness is the mean of 3 episodes (noise streams) instead of 1",
        fields={"trials": 3},
    ),
    Row(
        slug="select-best-ever",
        title="select best-ever",
        change="hand on the best individual seen in the last schedule stage "
        "instead of the best of the last generation",
        fields={"select": "best-ever"},
    ),
)
_VARIED_GA = {"crossover", "scheme"}
_VARIED_FIELDS = {"noise_model", "trials", "select", "fitness"}
_ALLOWED_FIELDS = {"steps", "test_trials"}

CEILING_EPISODES = 72_000
"""The study's ceiling budget per specialist (``aemrs ceiling``'s default)."""
CEILING_SEEDS = 2
"""The study's ceiling seeds per room (``aemrs ceiling`` defaults to 3)."""


@dataclass(frozen=True, kw_only=True)
class RowResult:
    """A row's runs and Table 1 (``reading``), with the ``aemrs reproduce`` command it is."""

    row: Row
    reading: ReadingResult
    out_dir: Path
    command: str


@dataclass(frozen=True, kw_only=True)
class SetResult:
    """What the study measured in one room set."""

    room_set: str
    base: str
    """The reading closer to the paper in this set (the variant rows' reading)."""
    mean_distance: dict[str, float]
    """Reading -> mean over rooms and both cases of ``|ours - paper|`` (points)."""
    rows: tuple[RowResult, ...]
    cma: tuple[CmaRun, ...]
    """The CMA-ES generalist of each seed."""
    confirmation: ReadingResult
    ceiling: Ceiling
    out_dir: Path
    figure: Path
    """The set's rows figure (six-room averages per row)."""
    flags: str
    """The ``aemrs reproduce`` options every row of the set shares."""

    def row(self, title: str) -> RowResult:
        """The row titled ``title`` (``"fitness centre"``, ``"trials 3"``, ...)."""
        return next(r for r in self.rows if r.row.title == title)

    @property
    def base_row(self) -> RowResult:
        """The row of the base reading."""
        return next(r for r in self.rows if r.row.fitness == self.base)


@dataclass(frozen=True, kw_only=True)
class StudyResult:
    """What ``study`` measured and wrote."""

    sets: tuple[SetResult, ...]
    doc: Path
    figure: Path
    """The per-room figure (every set's panels)."""
    text: str
    """The doc's Markdown."""
    conclusion: str
    seconds: float


StudyCallbacks = Callable[[str, str, int, int], Sequence[Any]]
"""``(row slug, reading, case, seed) -> observers`` of one training run (the slug is
``SET/row``)."""


@dataclass(frozen=True, kw_only=True)
class _Plan:
    """Everything a study call runs, checked before anything runs."""

    sets: tuple[str, ...]
    seeds: int
    confirm_seeds: int
    out: Path
    doc: Path
    figure: Path
    ga: dict[str, Any]
    generations: int | None
    fields: dict[str, Any]
    cma_episodes: int
    cma_popsize: int
    cma_sigma0: float
    ceiling_episodes: int
    ceiling_seeds: int
    threads: int | None
    jobs: int | None = None

    def set_figure(self, room_set: str) -> Path:
        """The rows figure of one set: ``<figure stem>-<set>.png`` beside the figure."""
        return self.figure.with_name(f"{self.figure.stem}-{room_set}{self.figure.suffix}")

    def set_fields(self, room_set: str) -> dict[str, Any]:
        """The run fields of one set's rows."""
        return self.fields | {"room_set": room_set}


def _cli_flags(ga: Mapping[str, Any], generations: int | None, fields: Mapping[str, Any]) -> str:
    """The ``aemrs reproduce`` options for non-default GA / run settings."""
    defaults_ga = GAConfig()
    defaults = TrainConfig(schedule=_template().schedule)
    flags = []
    for key, value in ga.items():
        if getattr(defaults_ga, key) != value:
            flags.append(f"--{key.replace('_', '-')} {value}")
    if generations is not None:
        flags.append(f"--generations {generations}")
    for key, value in fields.items():
        if key == "room_set":
            flags.append(f"--set {value}")
        elif getattr(defaults, key, None) != value:
            if key == "noise":
                flags.append("--noise" if value else "--no-noise")
            else:
                flags.append(f"--{key.replace('_', '-')} {value}")
    return " ".join(flags)


def _template(**kwargs: Any) -> TrainConfig:
    """Case 1's config, seed 0, with ``kwargs`` as ``build_config`` arguments."""
    return build_config(case=1, seed=0, **kwargs)


def _check_sets(sets: Sequence[str] | None) -> tuple[str, ...]:
    chosen = tuple(dict.fromkeys(ROOM_SETS if sets is None else sets))
    if not chosen or isinstance(sets, str):
        raise ConfigError(f"study sets: expected one or more of {', '.join(ROOM_SETS)}")
    for s in chosen:
        if s not in ROOM_SETS:
            raise ConfigError(f"study sets: expected one of {', '.join(ROOM_SETS)}, got {s!r}")
    return chosen


def _check(
    seeds: int,
    confirm_seeds: int,
    ceiling_seeds: int,
    doc: Path,
    figure: Path,
    ga: Mapping,
    fields: Mapping,
) -> None:
    for name, value in (("--seeds", seeds), ("--confirm-seeds", confirm_seeds),
                        ("--ceiling-seeds", ceiling_seeds)):  # fmt: skip
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"{name}: expected an integer >= 1, got {value!r}")
    if confirm_seeds < seeds:
        raise ConfigError(
            f"--confirm-seeds: expected at least --seeds ({seeds}), got {confirm_seeds}"
        )
    if figure.suffix.lower() != ".png":
        raise ConfigError(f"--figure {figure}: expected a .png file name")
    for name, path in (("--doc", doc), ("--figure", figure)):
        if path.is_dir():
            raise ConfigError(f"{name} {path}: is a directory, expected a file name")
    varied = sorted((set(ga) & _VARIED_GA) | (set(fields) & _VARIED_FIELDS))
    if varied:
        raise ConfigError(f"study: {varied[0]!r} is what the rows vary; it cannot be set")
    if "room_set" in fields:
        raise ConfigError("study: the room set is chosen with sets= (--set), not a field")
    other = sorted(set(fields) - _ALLOWED_FIELDS)
    if other:
        raise ConfigError(f"study: {other[0]!r} cannot be set (only steps and test trials)")


def _validate(plan: _Plan) -> None:
    """Every row's settings, the CMA-ES budgets and every existing run directory, per set."""
    for room_set in plan.sets:
        fields = plan.set_fields(room_set)
        for fitness in FITNESS_RULES:
            for row in VARIANT_ROWS:
                _template(
                    ga=plan.ga | dict(row.ga), generations=plan.generations, fitness=fitness,
                    **fields | dict(row.fields),
                )  # fmt: skip
        rooms = default_test_rooms(room_set)
        cmaes.CmaConfig(
            episodes=plan.cma_episodes, popsize=plan.cma_popsize, sigma0=plan.cma_sigma0,
            rooms=rooms, test_rooms=rooms,
        )  # fmt: skip
        cmaes.CmaConfig(episodes=plan.ceiling_episodes, rooms=rooms[:1], test_rooms=rooms[:1])
        _check_existing(
            plan.out / room_set, plan.seeds, plan.confirm_seeds, plan.ga, plan.generations,
            fields,
        )  # fmt: skip


def study(
    *,
    sets: Sequence[str] | None = None,
    seeds: int = 10,
    confirm_seeds: int = 30,
    out_dir: str | Path = "runs/study",
    doc: str | Path = "docs/fidelity.md",
    figure: str | Path = "docs/img/fidelity.png",
    ga: Mapping[str, Any] | None = None,
    generations: int | None = None,
    cma_episodes: int | None = None,
    cma_popsize: int = 24,
    cma_sigma0: float = 0.5,
    ceiling_episodes: int = CEILING_EPISODES,
    ceiling_seeds: int = CEILING_SEEDS,
    callbacks: StudyCallbacks = lambda row, fitness, case, seed: (),
    log: Callable[[str], None] = lambda line: None,
    threads: int | None = None,
    jobs: int | None = None,
    command: str | None = None,
    **fields: Any,
) -> StudyResult:
    """Run (or reuse) every set's rows, references, ceiling and confirmation; write the doc.

    Args:
        sets: the bundled room sets to study (default: all, ``ROOM_SETS``).
        seeds: N, the seeds ``0..N-1`` of each row and of the CMA-ES reference.
        confirm_seeds: M >= N, the seeds ``0..M-1`` of the confirmation.
        out_dir: the run directories, ``OUT/<set>/...`` (see the module doc).
        doc: the Markdown report to write.
        figure: the per-room PNG to write; each set's rows figure goes beside it as
            ``<stem>-<set>.png`` (all linked from the doc).
        ga: GAConfig fields for every row (a smaller study; default the paper's); the
            crossover and the scheme are what rows vary and cannot be given.
        generations: generations per room of case 1 (default 60); case 2 trains 3 times as
            many in its room (180), the same budget.
        cma_episodes: the CMA-ES generalist's episode budget per seed (default: a case-1
            run's, population x generations = 36 000 at the paper's settings).
        cma_popsize: the generalist's CMA-ES candidates per generation.
        cma_sigma0: the generalist's CMA-ES initial step size.
        ceiling_episodes: the episode budget of each ceiling specialist.
        ceiling_seeds: the ceiling's seeds per room.
        callbacks: ``(SET/row slug, reading, case, seed) -> observers`` of each training run.
        log: receives one line per step of the study.
        threads: evaluate's worker threads (per run; default the run's share of the cores).
        jobs: GA runs trained at once (``LocalExecutor``; default: as many as fill the cores).
        command: the command line to state in the doc (default: ``aemrs study``).
        **fields: ``steps`` and ``test_trials`` for every row.

    Raises:
        ConfigError: bad settings (before any run starts) or run directories holding runs
            with other settings.
        KeyboardInterrupt: Ctrl-C (``TrainInterrupted`` during a GA run); finished runs are
            kept and reused by the next call.

    """
    t0 = time.perf_counter()
    doc_path, fig_path, ga = Path(doc), Path(figure), dict(ga or {})
    _check(seeds, confirm_seeds, ceiling_seeds, doc_path, fig_path, ga, fields)
    LocalExecutor(threads=threads, jobs=jobs)  # checks jobs before anything runs
    template = _template(ga=ga, generations=generations, **fields)
    plan = _Plan(
        sets=_check_sets(sets), seeds=seeds, confirm_seeds=confirm_seeds, out=Path(out_dir),
        doc=doc_path, figure=fig_path, ga=ga, generations=generations, fields=dict(fields),
        cma_episodes=cma_episodes or template.ga.population * template.generations,
        cma_popsize=cma_popsize, cma_sigma0=cma_sigma0, ceiling_episodes=ceiling_episodes,
        ceiling_seeds=ceiling_seeds, threads=threads, jobs=jobs,
    )  # fmt: skip
    _validate(plan)  # validate, then act: nothing runs before every set's settings are checked
    results = tuple(_run_set(plan, s, callbacks, log) for s in plan.sets)
    _draw(results, plan)
    seconds = time.perf_counter() - t0
    context = _context(results, plan, template, command or "aemrs study", seconds)
    conclusion = render("fidelity_conclusion.md.j2", context)
    text = render("fidelity.md.j2", context | {"conclusion": conclusion})
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    runs.atomic_write_text(doc_path, text)
    return StudyResult(
        sets=results, doc=doc_path, figure=fig_path, text=text, conclusion=conclusion,
        seconds=seconds,
    )  # fmt: skip


def _run_set(
    plan: _Plan, room_set: str, callbacks: StudyCallbacks, log: Callable[[str], None]
) -> SetResult:
    """One set's rows, CMA-ES generalist, ceiling and confirmation (run or reused)."""
    out, fields = plan.out / room_set, plan.set_fields(room_set)
    seed_list = list(range(plan.seeds))
    flags = _cli_flags(plan.ga, plan.generations, fields)

    def cbs(slug: str) -> Callable[[str, int, int], Sequence[Any]]:
        return lambda fitness, case, seed: callbacks(f"{room_set}/{slug}", fitness, case, seed)

    executor = LocalExecutor(threads=plan.threads, jobs=plan.jobs)  # GA runs, many at once
    common: dict[str, Any] = {"ga": plan.ga, "generations": plan.generations,
                              "threads": plan.threads}  # fmt: skip
    log(f"[{room_set}] rows 1-2: fitness footprint and centre, {plan.seeds} seeds -> {out}")
    both = reproduce(
        seed_list, out_dir=out, fitness=FITNESS_RULES, callbacks=cbs("reading"),
        executor=executor, **common, **fields,
    )  # fmt: skip
    results = [
        RowResult(
            row=row,
            reading=both.readings[row.fitness or ""],
            out_dir=out,
            command=_command(out, plan.seeds, "both", "", flags),
        )
        for row in READING_ROWS
    ]
    mean_distance, base = _base_reading(results)
    for i, row in enumerate(VARIANT_ROWS, 3):
        row_dir = out / row.slug
        log(f"[{room_set}] row {i}: {row.title} (from the {base} reading) -> {row_dir}")
        row_common: dict[str, Any] = {**common, "ga": plan.ga | dict(row.ga)}
        got = reproduce(
            seed_list, out_dir=row_dir, fitness=(base,), callbacks=cbs(row.slug),
            executor=executor, **row_common, **fields | dict(row.fields),
        )  # fmt: skip
        change = _cli_flags(dict(row.ga), None, dict(row.fields))
        results.append(
            RowResult(
                row=row,
                reading=got.readings[base],
                out_dir=row_dir,
                command=_command(row_dir, plan.seeds, base, change, flags),
            )
        )
    template = _template(ga=plan.ga, generations=plan.generations, **fields)
    cma_runs = _generalists(plan, template, base, out, log)
    reach = _ceiling(plan, template, base, out, log)
    log(f"[{room_set}] confirmation: {base} reading, {plan.confirm_seeds} seeds -> {out / base}")
    confirmation = run_reading(
        list(range(plan.confirm_seeds)), out_dir=out, fitness=base,
        callbacks=cbs("confirmation"), executor=executor, **common, **fields,
    )  # fmt: skip
    return SetResult(
        room_set=room_set, base=base, mean_distance=mean_distance, rows=tuple(results),
        cma=cma_runs, confirmation=confirmation, ceiling=reach, out_dir=out,
        figure=plan.set_figure(room_set), flags=flags,
    )  # fmt: skip


def _base_reading(results: Sequence[RowResult]) -> tuple[dict[str, float], str]:
    """Each reading's mean distance to the paper, and the closer one (the base reading)."""
    mean_distance = {
        r.row.fitness or "": float(np.mean(list(r.reading.distance.values()))) for r in results
    }
    return mean_distance, min(FITNESS_RULES, key=lambda f: mean_distance[f])


def _ceiling(
    plan: _Plan, template: TrainConfig, base: str, out: Path, log: Callable[[str], None]
) -> Ceiling:
    """The set's ceiling: a specialist per test room, under the base reading."""
    room_set = out.name
    log(f"[{room_set}] ceiling: a specialist per room, {plan.ceiling_episodes} episodes each")
    return ceiling(
        template.test_rooms, episodes=plan.ceiling_episodes, seeds=plan.ceiling_seeds,
        fitness=base, noise=template.noise, noise_model=template.noise_model,
        steps=template.steps, test_trials=template.test_trials, out_dir=out / "ceiling",
        threads=plan.threads, log=log, command=f"aemrs study ({room_set} set)",
    )  # fmt: skip


def _generalists(
    plan: _Plan, template: TrainConfig, base: str, out: Path, log: Callable[[str], None]
) -> tuple[CmaRun, ...]:
    """The CMA-ES generalist of each seed, on the set's rooms, under the base reading."""
    log(f"CMA-ES generalist ({base} reading, {plan.cma_episodes} episodes per seed)")
    got = []
    for seed in range(plan.seeds):
        config = cmaes.CmaConfig(
            seed=seed, episodes=plan.cma_episodes, popsize=plan.cma_popsize,
            sigma0=plan.cma_sigma0, steps=template.steps, noise=template.noise,
            noise_model=template.noise_model, fitness=base, rooms=template.test_rooms,
            test_rooms=template.test_rooms, test_trials=template.test_trials,
        )  # fmt: skip
        where = out / "cmaes" / base / f"s{seed}"
        got.append(cmaes.run(config, out_dir=where, threads=plan.threads))
    return tuple(got)


def _draw(results: Sequence[SetResult], plan: _Plan) -> None:
    """Each set's rows figure and the per-room figure of every set."""
    for sr in results:
        rows = [(r.row.title, r.reading.summary("case1"), r.reading.summary("case2"))
                for r in sr.rows]  # fmt: skip
        fidelity_figure(
            rows, sr.figure, paper=(PAPER_AVERAGE[1], PAPER_AVERAGE[2]),
            reference=("CMA-ES generalist", mean_ci(_cma_average(sr.cma))),
            base=[r.row.fitness for r in sr.rows].index(sr.base),
            title=f"The {sr.room_set} set: Table 1's six-room average under each setting "
            f"({plan.seeds} seeds per row)",
        )  # fmt: skip
    panels = []
    for sr in results:
        c = sr.confirmation
        labels = [room_label(s).replace(" (paper)", "") for s in c.specs]
        ours = {k: [mean_ci(c.scores[f"case{k}"][room]) for room in c.rooms] for k in (1, 2)}
        paper = {k: [paper_pct(k, s) for s in c.specs] for k in (1, 2)}
        title = f"the {sr.room_set} set ({sr.base} reading, {len(c.seeds)} seeds)"
        panels.append((title, labels, ours, paper))
    fidelity_rooms_figure(panels, plan.figure, title="Table 1 per room: ours beside the paper's")


def _check_existing(
    out: Path,
    seeds: int,
    confirm_seeds: int,
    ga: Mapping[str, Any],
    generations: int | None,
    fields: Mapping[str, Any],
) -> None:
    """Check the run directories a study would reuse, for either BASE reading."""

    def configs(fitness: str, n: int, row_ga: Mapping, row_fields: Mapping) -> dict:
        return reading_configs(fitness, range(n), row_ga, generations, row_fields)

    for fitness in FITNESS_RULES:
        check_runs(out, fitness, configs(fitness, confirm_seeds, ga, fields))
        for row in VARIANT_ROWS:
            row_ga, row_fields = dict(ga) | dict(row.ga), dict(fields) | dict(row.fields)
            row_configs = configs(fitness, seeds, row_ga, row_fields)
            check_runs(out / row.slug, fitness, row_configs)


def _command(out: Path, seeds: int, fitness: str, change: str, flags: str) -> str:
    parts = ["aemrs reproduce", f"--seeds {seeds}", f"--fitness {fitness}", change, flags]
    parts.append(f"--out {out}")
    return " ".join(p for p in parts if p)


def _cma_average(cma_runs: Sequence[CmaRun]) -> list[float]:
    return [float(np.mean(list(r.scores.values()))) for r in cma_runs]


def _work(sr: SetResult) -> dict[str, Any]:
    """What this call trained in one set and how long all its runs' histories say it took."""
    dirs: set[Path] = set()
    for reading in [*(r.reading for r in sr.rows), sr.confirmation]:
        for per_case in reading.run_dirs.values():
            dirs.update(per_case)
    cma = [*sr.cma, *(run for row in sr.ceiling.rows for run in row.runs)]
    history = score_table([*dirs, *(r.out_dir for r in cma if r.out_dir is not None)]).seconds
    return {
        "ga_runs": len(dirs),
        "ga_trained": sum(r.reading.trained for r in sr.rows) + sr.confirmation.trained,
        "cma_runs": len(cma),
        "cma_trained": sum(r.trained for r in cma),
        "history_seconds": history,
    }


def _distance_to(values: Mapping[str, float], case: int, specs: Sequence[str]) -> float:
    """Mean over ``specs`` of ``|values[spec] - paper|`` (``values``: room spec -> %)."""
    return float(np.mean([abs(values[s] - (paper_pct(case, s) or 0.0)) for s in specs]))


# --------------------------------------------------------------------------- the doc's numbers


def _row_cells(r: RowResult, base: str) -> list[str]:
    rd = r.reading
    title = r.row.title + (" (base)" if r.row.fitness == base else "")
    change = r.row.change if r.row.fitness else f"{r.row.change} ({base} reading)"
    return [
        title, change, fmt_ci(rd.averages[AVERAGE]["case1"]), fmt_ci(rd.averages[AVERAGE]["case2"]),
        f"{rd.distance[1]:.1f}", f"{rd.distance[2]:.1f}", fmt_p(rd.tests[AVERAGE][1]),
        fmt_p(rd.tests[UNSEEN][1]), str(len(rd.seeds)),
    ]  # fmt: skip


def _cma_cells(sr: SetResult) -> list[str]:
    cfg = sr.cma[0].config
    per_room = {s: float(np.mean([r.scores[s] for r in sr.cma])) for s in cfg.test_rooms}
    return [
        "CMA-ES generalist (reference)",
        f"one controller optimised on the set's six rooms at once, {cfg.episodes_used} "
        f"episodes ({sr.base} reading); shown in the case 1 columns",
        fmt_ci(_cma_average(sr.cma)), "—", f"{_distance_to(per_room, 1, cfg.test_rooms):.1f}",
        "—", "—", "—", str(len(sr.cma)),
    ]  # fmt: skip


def _moves(sr: SetResult) -> tuple[list[dict[str, Any]], list[str], bool]:
    """Variant rows whose average leaves the base row's CI, per case; the others."""
    base_row = sr.base_row
    moved, stayed, no_ci = [], [], False
    for r in sr.rows:
        if r.row.fitness is not None:
            continue
        left = []
        for case in (1, 2):
            m_b, h_b = base_row.reading.summary(f"case{case}")
            m_r, _ = r.reading.summary(f"case{case}")
            if math.isnan(h_b):
                no_ci = True
            elif abs(m_r - m_b) > h_b:
                d_b, d_r = base_row.reading.distance[case], r.reading.distance[case]
                left.append({"case": case, "m_b": m_b, "m_r": m_r, "h_b": h_b,
                             "d_b": d_b, "d_r": d_r})  # fmt: skip
        if left:
            moved.append({"title": r.row.title, "cases": left})
        else:
            stayed.append(r.row.title)
    return moved, stayed, no_ci


def _test(reading: ReadingResult, key: str) -> dict[str, Any]:
    """Case 1 > case 2 on ``key`` (``AVERAGE`` or ``UNSEEN``): the numbers a verdict needs."""
    _, one, _ = reading.tests[key]
    return {
        "where": "the six-room average" if key == AVERAGE else
        "rooms 4-6, which neither case trains in",
        "p": fmt_p(one), "none": math.isnan(one), "significant": one < 0.05,
        "c1": fmt_ci(reading.averages[key]["case1"]), "c2": fmt_ci(reading.averages[key]["case2"]),
    }  # fmt: skip


def _share(reading: ReadingResult) -> dict[int, dict[str, Any]]:
    """Per case: how many seeds' six-room averages reach the paper's, and the best seed's."""
    got = {}
    for case in (1, 2):
        values = reading.averages[AVERAGE][f"case{case}"]
        got[case] = {
            "reached": sum(v >= PAPER_AVERAGE[case] for v in values), "of": len(values),
            "best": max(values), "paper": PAPER_AVERAGE[case],
        }  # fmt: skip
    return got


def _specialists(sr: SetResult) -> dict[str, Any]:
    """The ceiling's diagonal: each room's specialist in its own room, beside the paper's."""
    c = sr.ceiling
    own = {row.trained[0]: float(np.mean(row.scores[room_label(row.trained[0])]))
           for row in c.rows if not row.is_generalist}  # fmt: skip
    below = [(room_label(s), own[s], paper_pct(1, s) or 0.0) for s in c.specs
             if own[s] < (paper_pct(1, s) or 0.0)]  # fmt: skip
    return {
        "mean": float(np.mean(list(own.values()))), "paper": PAPER_AVERAGE[1],
        "below": [{"room": r, "own": o, "paper": p, "short": p - o} for r, o, p in below],
    }  # fmt: skip


def _top(rows: Sequence[RowResult], case: int) -> RowResult:
    """The row with the highest six-room average of ``case``."""
    return max(rows, key=lambda r: r.reading.summary(f"case{case}")[0])


def _set_context(sr: SetResult, plan: _Plan, template: TrainConfig) -> dict[str, Any]:
    other = next(f for f in FITNESS_RULES if f != sr.base)
    rd = {r.row.fitness: r.reading for r in sr.rows if r.row.fitness}
    moved, stayed, no_ci = _moves(sr)
    cfg = sr.cma[0].config
    top = {k: _top(sr.rows, k) for k in (1, 2)}
    return {
        "name": sr.room_set, "base": sr.base, "other": other,
        "d_base": sr.mean_distance[sr.base], "d_other": sr.mean_distance[other],
        "by_reading": {f: {"d1": r.distance[1], "d2": r.distance[2]} for f, r in rd.items()},
        "rows": [_row_cells(r, sr.base) for r in sr.rows], "cma_cells": _cma_cells(sr),
        "cma": {"avg": fmt_ci(_cma_average(sr.cma)), "mean": float(np.mean(_cma_average(sr.cma))),
                "episodes": cfg.episodes_used, "generations": cfg.generations,
                "popsize": cfg.popsize, "sigma0": cfg.sigma0,
                "same_budget": cfg.episodes == template.ga.population * template.generations},
        "base_case1": sr.base_row.reading.summary("case1"),
        "moved": moved, "stayed": stayed, "no_ci": no_ci,
        "top": {k: {"value": top[k].reading.summary(f"case{k}")[0], "title": top[k].row.title}
                for k in (1, 2)},
        "figure": _link(sr.figure, plan.doc),
        "confirmation": [ln for ln in sr.confirmation.table.splitlines()
                         if not ln.startswith("## ")][1:],
        "confirm": {"n": len(sr.confirmation.seeds), "distance": sr.confirmation.distance,
                    "average": _test(sr.confirmation, AVERAGE),
                    "unseen": _test(sr.confirmation, UNSEEN)},
        "share": _share(sr.confirmation),
        "ceiling": format_matrix(sr.ceiling), "ceiling_seeds": len(sr.ceiling.seeds),
        "ceiling_config": sr.ceiling.config, "specialists": _specialists(sr),
        "commands": [(r.row.title, r.command) for r in sr.rows]
        + [("confirmation", _command(sr.out_dir, plan.confirm_seeds, sr.base, "", sr.flags))],
        "out": sr.out_dir, "work": _work(sr), "settings": _settings(template, sr.room_set),
        "ceiling_command": _ceiling_command(sr, plan, template),
    }  # fmt: skip


def _ceiling_command(sr: SetResult, plan: _Plan, template: TrainConfig) -> str:
    """The ``aemrs ceiling`` command that is the set's ceiling."""
    c = sr.ceiling.config
    parts = [f"aemrs ceiling --set {sr.room_set} --fitness {sr.base}",
             f"--seeds {plan.ceiling_seeds} --episodes {plan.ceiling_episodes}"]  # fmt: skip
    if c.noise_model != cmaes.CmaConfig().noise_model:
        parts.append(f"--noise-model {c.noise_model}")
    if not c.noise:
        parts.append("--no-noise")
    if template.steps != 1000:
        parts.append(f"--steps {template.steps}")
    if template.test_trials != 10:
        parts.append(f"--test-trials {template.test_trials}")
    return " ".join([*parts, f"--out {sr.out_dir / 'ceiling'}"])


def _span(values: Sequence[float]) -> str:
    """``"a"`` or ``"a to b"`` (one decimal) over ``values``; ``"—"`` when there are none."""
    if not values:
        return "—"
    lo, hi = min(values), max(values)
    return f"{lo:.1f}" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f} to {hi:.1f}"


def _causes(sets: Mapping[str, SetResult]) -> dict[str, dict[str, Any]]:
    """Which part of the gap each cause carries: one change from each set's base, in points.

    Each value is how much farther from the paper (mean over rooms and both cases of
    ``|ours - paper|``, 10-seed rows) the change puts Table 1; negative: closer. Keyed by
    cause; each entry: ``cause``, ``change`` (what differs), ``numbers`` (set -> points or
    None) and ``values`` (set -> the cell text).
    """

    def both(reading: ReadingResult) -> float:
        return (reading.distance[1] + reading.distance[2]) / 2

    def reading(sr: SetResult) -> float:
        other = next(r for r in sr.rows if r.row.fitness not in (None, sr.base))
        return both(other.reading) - both(sr.base_row.reading)

    def noise(model: str) -> Callable[[SetResult], float]:
        return lambda sr: both(sr.row(f"noise {model}").reading) - both(sr.base_row.reading)

    def other_set(sr: SetResult) -> float | None:
        others = [o for o in sets.values() if o is not sr]
        return both(others[0].base_row.reading) - both(sr.base_row.reading) if others else None

    def cma(sr: SetResult) -> float:
        cfg = sr.cma[0].config
        per_room = {s: float(np.mean([r.scores[s] for r in sr.cma])) for s in cfg.test_rooms}
        return _distance_to(per_room, 1, cfg.test_rooms) - sr.base_row.reading.distance[1]

    rows: list[tuple[str, str, str, Callable[[SetResult], float | None], bool]] = [
        ("reading", "reading", "the other reading of Z_v / Z_max", reading, True),
        ("noise-multiplicative", "noise", "multiplicative noise (a zero reading spared)",
         noise("multiplicative"), True),
        ("noise-additive", "noise", "additive noise on non-zero readings only",
         noise("additive"), True),
        ("rooms", "rooms", "the other room set (its base row)", other_set, True),
        ("optimiser", "optimiser", "CMA-ES generalist instead of the GA (case 1 only, the "
         "same episode budget)", cma, True),
        ("left", "left", "the base row's own distance to the paper",
         lambda sr: both(sr.base_row.reading), False),
        ("ceiling", "ceiling", "paper case-1 average minus the mean of each room's "
         "specialist in its own room (> 0: even specialists fall short)",
         lambda sr: PAPER_AVERAGE[1] - _specialists(sr)["mean"], True),
    ]  # fmt: skip
    got = {}
    for key, cause, change, fn, signed in rows:
        numbers = {name: fn(sr) for name, sr in sets.items()}
        values = {
            name: "—" if v is None else (f"{v:+.1f}" if signed else f"{v:.1f}")
            for name, v in numbers.items()
        }
        known = [abs(v) if key == "rooms" else v for v in numbers.values() if v is not None]
        got[key] = {"cause": cause, "change": change, "numbers": numbers, "values": values,
                    "span": _span(known), "positive": all(v > 0 for v in known)}  # fmt: skip
    return got


def _link(path: Path, doc: Path) -> str:
    return Path(os.path.relpath(path.resolve(), doc.resolve().parent)).as_posix()


def _settings(template: TrainConfig, room_set: str) -> str:
    g = template.ga
    per_room = template.schedule[0].generations
    default = _template(room_set=room_set)
    paper = template.replace(fitness=default.fitness) == default
    text = (
        f"population {g.population}, {g.elites} elites x {g.partners} partners, mutation rate "
        f"{g.mutation_rate:g}, {g.crossover} crossover, the {g.scheme} scheme, "
        f"{template.trials} trial{'s' if template.trials > 1 else ''} per individual, "
        f"select {template.select}, {template.steps} steps, {template.noise_model} noise, "
        f"case 1: rooms 1, 2, 3 x {per_room} generations, case 2: room 1 x {3 * per_room}; "
        f"{template.test_trials} test trials per room"
    )
    return f"the paper's settings ({text})" if paper else f"**smaller than the paper's** ({text})"


def _context(
    results: Sequence[SetResult], plan: _Plan, template: TrainConfig, command: str, seconds: float
) -> dict[str, Any]:
    by_set = {sr.room_set: sr for sr in results}
    sets = {
        sr.room_set: _set_context(sr, plan, _template(ga=plan.ga, generations=plan.generations,
                                                      **plan.set_fields(sr.room_set)))
        for sr in results
    }  # fmt: skip
    return {
        "command": command, "version": _core.__version__, "sets": sets, "seeds": plan.seeds,
        "confirm_seeds": plan.confirm_seeds, "paper": PAPER_AVERAGE,
        "figure": _link(plan.figure, plan.doc), "causes": _causes(by_set),
        "duration": duration(seconds),
        "history": duration(sum(s["work"]["history_seconds"] for s in sets.values())),
        "ceiling_episodes": plan.ceiling_episodes, "ceiling_seeds": plan.ceiling_seeds,
        "steps": template.steps, "test_trials": template.test_trials,
    }  # fmt: skip
