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

Per set, a reference row optimises one generalist controller with CMA-ES on case 1's
training rooms (1-3) with a paper run's episode budget and tests it in the six
(``aemrs.cmaes``, runs ``OUT/SET/cmaes-rooms-1-3/<reading>``), the ceiling (``aemrs.ceiling``:
a CMA-ES specialist per room, runs ``OUT/SET/ceiling``) measures what the controller class
reaches in each room alone, and a confirmation runs case 1 against case 2 under the BASE
reading over fresh seeds ``F..F+M-1`` (100-129 by default: no row, design or choice used
them). ``rows=`` (``--rows``) runs a part of it: the two reading rows and the parts named.

Every number in the doc comes from the run directories (``experiments/fidelity.py``,
``effects.py``: the runs' single test episodes by testing each ``best.json`` again); the doc's
prose is the template ``aemrs/templates/fidelity.md.j2``, fed by the numbers computed there.
Beside the doc goes its run manifest (``experiments/manifest.py``). Re-running the command
reuses every finished run and rewrites the doc, the manifest and the figures.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import runs
from aemrs.evolve.config import TrainConfig
from aemrs.experiments.ceiling import Ceiling, ceiling
from aemrs.experiments.effects import reading_episodes, run_episodes
from aemrs.experiments.executors import LocalExecutor
from aemrs.experiments.fidelity import doc_context
from aemrs.experiments.manifest import manifest, manifest_summary, utc_now
from aemrs.experiments.report import render
from aemrs.experiments.reproduce import reproduce, run_reading
from aemrs.experiments.stats import mean_ci
from aemrs.experiments.study_plan import (
    CEILING_EPISODES,
    CEILING_SEEDS,
    CMA_DIR,
    CONFIRM_FIRST_SEED,
    PAPER_AVERAGE,
    READING_ROWS,
    VARIANT_ROWS,
    Row,
    StudyCallbacks,
    StudyPlan,
    check_arguments,
    check_parts,
    check_sets,
    cli_flags,
    cma_rooms,
    reproduce_command,
    template_config,
    validate,
)
from aemrs.experiments.study_results import RowResult, SetResult, cma_average
from aemrs.scoring.paper import paper_pct
from aemrs.sim.model import FITNESS_RULES
from aemrs.sim.rooms import room_label
from aemrs.training import cmaes
from aemrs.training.cmaes import CmaRun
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
    manifest: Path
    """The run manifest written beside the doc."""


def study(
    *,
    sets: Sequence[str] | None = None,
    seeds: int = 10,
    confirm_seeds: int = 30,
    confirm_first: int = CONFIRM_FIRST_SEED,
    rows: Sequence[str] | None = None,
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
        confirm_seeds: M, how many seeds the confirmation runs.
        confirm_first: F, the confirmation's first seed: it runs ``F..F+M-1``, none of them
            a row's (``0..N-1``) or a design's (``DESIGN_SEEDS``).
        rows: what to run besides the two reading rows (``PARTS``: the variant rows'
            slugs, ``cmaes``, ``ceiling``, ``confirmation``; default all): a partial study.
        out_dir: the run directories, ``OUT/<set>/...`` (see the module doc).
        doc: the Markdown report to write; the run manifest goes beside it
            (``<stem>-manifest.json``: every run it uses, settings, rooms, seeds, times).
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
    t0, started = time.perf_counter(), utc_now()
    doc_path, fig_path, ga = Path(doc), Path(figure), dict(ga or {})
    check_arguments(seeds, confirm_seeds, ceiling_seeds, doc_path, fig_path, ga, fields,
                    confirm_first)  # fmt: skip
    LocalExecutor(threads=threads, jobs=jobs)  # checks jobs before anything runs
    template = template_config(ga=ga, generations=generations, **fields)
    plan = StudyPlan(
        sets=check_sets(sets), seeds=seeds, confirm_seeds=confirm_seeds,
        confirm_first=confirm_first, parts=check_parts(rows), out=Path(out_dir),
        doc=doc_path, figure=fig_path, ga=ga, generations=generations, fields=dict(fields),
        cma_episodes=cma_episodes or template.ga.population * template.generations,
        cma_popsize=cma_popsize, cma_sigma0=cma_sigma0, ceiling_episodes=ceiling_episodes,
        ceiling_seeds=ceiling_seeds, threads=threads, jobs=jobs,
    )  # fmt: skip
    validate(plan)  # validate, then act: nothing runs before every set's settings are checked
    results = tuple(_run_set(plan, s, callbacks, log) for s in plan.sets)
    _draw(results, plan)
    seconds = time.perf_counter() - t0
    command = command or "aemrs study"
    listed = manifest(results, plan, command, started=started, ended=utc_now())
    context = doc_context(results, plan, template, command, seconds) | {
        "manifest": manifest_summary(listed, plan)
    }
    conclusion = render("fidelity_conclusion.md.j2", context)
    text = render("fidelity.md.j2", context | {"conclusion": conclusion})
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    runs.write_json(plan.manifest_path(), listed)
    runs.atomic_write_text(doc_path, text)
    return StudyResult(
        sets=results, doc=doc_path, figure=fig_path, text=text, conclusion=conclusion,
        seconds=seconds, manifest=plan.manifest_path(),
    )  # fmt: skip


def _run_set(
    plan: StudyPlan, room_set: str, callbacks: StudyCallbacks, log: Callable[[str], None]
) -> SetResult:
    """One set's rows, CMA-ES generalist, ceiling and confirmation (run or reused)."""
    out, fields = plan.out / room_set, plan.set_fields(room_set)
    flags = cli_flags(plan.ga, plan.generations, fields)

    def cbs(slug: str) -> Callable[[str, int, int], Sequence[Any]]:
        return lambda fitness, case, seed: callbacks(f"{room_set}/{slug}", fitness, case, seed)

    executor = LocalExecutor(threads=plan.threads, jobs=plan.jobs)  # GA runs, many at once
    common: dict[str, Any] = {"ga": plan.ga, "generations": plan.generations,
                              "threads": plan.threads, "executor": executor}  # fmt: skip
    results, mean_distance, base = _rows(plan, out, flags, common, fields, cbs, log)
    template = template_config(ga=plan.ga, generations=plan.generations, **fields)
    cma_runs = _generalists(plan, template, base, out, log) if "cmaes" in plan.parts else None
    reach = _ceiling(plan, template, base, out, log) if "ceiling" in plan.parts else None
    confirmation = None
    if "confirmation" in plan.parts:
        seeds = plan.confirm_seed_list
        log(f"[{room_set}] confirmation: {base} reading, fresh seeds {seeds[0]}-{seeds[-1]}"
            f" -> {out / base}")  # fmt: skip
        confirmation = run_reading(
            seeds, out_dir=out, fitness=base, callbacks=cbs("confirmation"), **common,
            **fields,
        )  # fmt: skip
    log(f"[{room_set}] single test episodes: each run's handed-on genome tested again")
    episodes = {r.row.slug: reading_episodes(r.reading, plan.threads) for r in results}
    if confirmation is not None:
        episodes["confirmation"] = reading_episodes(confirmation, plan.threads)
    return SetResult(
        room_set=room_set, base=base, mean_distance=mean_distance, rows=tuple(results),
        cma=cma_runs, confirmation=confirmation, ceiling=reach, out_dir=out,
        figure=plan.set_figure(room_set), flags=flags, episodes=episodes,
        cma_episodes=None if cma_runs is None else run_episodes(
            [r.out_dir for r in cma_runs if r.out_dir is not None],
            template.test_rooms, plan.threads),
    )  # fmt: skip


def _rows(
    plan: StudyPlan,
    out: Path,
    flags: str,
    common: Mapping[str, Any],
    fields: Mapping[str, Any],
    cbs: Callable[[str], Callable[[str, int, int], Sequence[Any]]],
    log: Callable[[str], None],
) -> tuple[list[RowResult], dict[str, float], str]:
    """The reading rows (which choose the base reading), then the chosen variant rows."""
    room_set, seed_list = out.name, list(range(plan.seeds))
    log(f"[{room_set}] rows 1-2: fitness footprint and centre, {plan.seeds} seeds -> {out}")
    both = reproduce(seed_list, out_dir=out, fitness=FITNESS_RULES, callbacks=cbs("reading"),
                     **common, **fields)  # fmt: skip
    results = [
        RowResult(row=row, reading=both.readings[row.fitness or ""], out_dir=out,
                  command=reproduce_command(out, plan.seeds, "both", "", flags))
        for row in READING_ROWS
    ]  # fmt: skip
    mean_distance, base = _base_reading(results)
    for i, row in enumerate(VARIANT_ROWS, 3):
        if row not in plan.variant_rows:
            continue
        row_dir = out / row.slug
        log(f"[{room_set}] row {i}: {row.title} (from the {base} reading) -> {row_dir}")
        got = reproduce(
            seed_list, out_dir=row_dir, fitness=(base,), callbacks=cbs(row.slug),
            **{**common, "ga": plan.ga | dict(row.ga)}, **dict(fields) | dict(row.fields),
        )  # fmt: skip
        change = cli_flags(dict(row.ga), None, dict(row.fields))
        results.append(
            RowResult(row=row, reading=got.readings[base], out_dir=row_dir,
                      command=reproduce_command(row_dir, plan.seeds, base, change, flags))
        )  # fmt: skip
    return results, mean_distance, base


def _base_reading(results: Sequence[RowResult]) -> tuple[dict[str, float], str]:
    """Each reading's mean distance to the paper, and the closer one (the base reading)."""
    mean_distance = {
        r.row.fitness or "": float(np.mean(list(r.reading.distance.values()))) for r in results
    }
    return mean_distance, min(FITNESS_RULES, key=lambda f: mean_distance[f])


def _ceiling(
    plan: StudyPlan, template: TrainConfig, base: str, out: Path, log: Callable[[str], None]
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
    plan: StudyPlan, template: TrainConfig, base: str, out: Path, log: Callable[[str], None]
) -> tuple[CmaRun, ...]:
    """The CMA-ES generalist of each seed, on case 1's rooms, under the base reading."""
    rooms = cma_rooms(template)
    log(f"CMA-ES generalist ({base} reading, trained on {', '.join(rooms)}, "
        f"{plan.cma_episodes} episodes per seed)")  # fmt: skip
    got = []
    for seed in range(plan.seeds):
        config = cmaes.CmaConfig(
            seed=seed, episodes=plan.cma_episodes, popsize=plan.cma_popsize,
            sigma0=plan.cma_sigma0, steps=template.steps, noise=template.noise,
            noise_model=template.noise_model, fitness=base, rooms=rooms,
            test_rooms=template.test_rooms, test_trials=template.test_trials,
        )  # fmt: skip
        where = out / CMA_DIR / base / f"s{seed}"
        got.append(cmaes.run(config, out_dir=where, threads=plan.threads))
    return tuple(got)


def _draw(results: Sequence[SetResult], plan: StudyPlan) -> None:
    """Each set's rows figure and the per-room figure of every set."""
    for sr in results:
        rows = [(r.row.title, r.reading.summary("case1"), r.reading.summary("case2"))
                for r in sr.rows]  # fmt: skip
        fidelity_figure(
            rows, sr.figure, paper=(PAPER_AVERAGE[1], PAPER_AVERAGE[2]),
            reference=None if sr.cma is None
            else ("CMA-ES generalist (rooms 1-3)", mean_ci(cma_average(sr.cma))),
            base=[r.row.fitness for r in sr.rows].index(sr.base),
            title=f"The {sr.room_set} set: Table 1's six-room average under each setting "
            f"({plan.seeds} seeds per row)",
        )  # fmt: skip
    panels = []
    for sr in results:
        c = sr.confirmation or sr.base_row.reading  # a partial study: the base row's seeds
        labels = [room_label(s).replace(" (paper)", "") for s in c.specs]
        ours = {k: [mean_ci(c.scores[f"case{k}"][room]) for room in c.rooms] for k in (1, 2)}
        paper = {k: [paper_pct(k, s) for s in c.specs] for k in (1, 2)}
        title = f"the {sr.room_set} set ({sr.base} reading, seeds {_seed_span(c.seeds)})"
        panels.append((title, labels, ours, paper))
    fidelity_rooms_figure(panels, plan.figure, title="Table 1 per room: ours beside the paper's")


def _seed_span(seeds: Sequence[int]) -> str:
    """``"100-129"`` (or one seed)."""
    return str(seeds[0]) if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}"
