"""``aemrs study``: a measured study of Table 1's fidelity, written to ``docs/fidelity.md``.

The paper leaves several choices open; each row of the study runs case 1 and case 2 over
seeds ``0..N-1`` under one of them, everything else at the paper's settings:

1. fitness ``footprint`` and 2. fitness ``centre`` (the two readings of Z_v / Z_max); these
   are exactly ``aemrs reproduce --fitness both --out OUT`` (runs ``OUT/<reading>/...``);
3.-7. from the BASE reading (the one of rows 1-2 whose mean absolute difference to the
   paper, averaged over both cases, is smaller): additive noise, one-point crossover, the
   literal scheme, 3 trials, best-ever selection, one change each (``aemrs reproduce
   --fitness BASE --<option> --out OUT/<row>``).

A reference row optimises one generalist controller with CMA-ES on all six rooms with a
paper run's episode budget (``aemrs.cmaes``, runs ``OUT/cmaes/<reading>/s{seed}``), and a
confirmation runs case 1 against case 2 under the BASE reading over seeds ``0..M-1``
(reusing the rows' first N runs). Every number in the doc comes from the run directories;
re-running the command reuses every finished run and rewrites the doc and the figure.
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
from aemrs.experiments.reproduce import UNSEEN, ReadingResult, check_runs, reproduce, run_reading
from aemrs.experiments.stats import fmt_ci, fmt_p, mean_ci
from aemrs.scoring.paper import paper_average, paper_pct
from aemrs.scoring.table import AVERAGE
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import FITNESS_RULES
from aemrs.sim.rooms import bundled_ref, default_test_rooms
from aemrs.training import cmaes
from aemrs.training.cmaes import CmaRun

__all__ = [
    "READING_ROWS",
    "VARIANT_ROWS",
    "Row",
    "RowResult",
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
_ALLOWED_FIELDS = {"steps", "test_trials", "room_set"}


@dataclass(frozen=True, kw_only=True)
class RowResult:
    """A row's runs and Table 1 (``reading``), with the ``aemrs reproduce`` command it is."""

    row: Row
    reading: ReadingResult
    out_dir: Path
    command: str


@dataclass(frozen=True, kw_only=True)
class StudyResult:
    """What ``study`` measured and wrote."""

    base: str
    rows: tuple[RowResult, ...]
    cma: tuple[CmaRun, ...]
    """The CMA-ES reference run of each seed."""
    confirmation: ReadingResult
    doc: Path
    figure: Path
    text: str
    """The doc's Markdown."""
    conclusion: str
    seconds: float


StudyCallbacks = Callable[[str, str, int, int], Sequence[Any]]
"""``(row slug, reading, case, seed) -> observers`` of one training run."""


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
        if getattr(defaults, key, None) != value:
            if key == "noise":
                flags.append("--noise" if value else "--no-noise")
            elif key == "room_set":
                flags.append(f"--set {value}")
            else:
                flags.append(f"--{key.replace('_', '-')} {value}")
    return " ".join(flags)


def _template(**kwargs: Any) -> TrainConfig:
    """Case 1's config, seed 0, with ``kwargs`` as ``build_config`` arguments."""
    from aemrs.evolve.options import build_config

    return build_config(case=1, seed=0, **kwargs)


def _check(
    seeds: int, confirm_seeds: int, doc: Path, figure: Path, ga: Mapping, fields: Mapping
) -> None:
    for name, value in (("--seeds", seeds), ("--confirm-seeds", confirm_seeds)):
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
    other = sorted(set(fields) - _ALLOWED_FIELDS)
    if other:
        raise ConfigError(
            f"study: {other[0]!r} cannot be set (only steps, test trials and the room set)"
        )


def study(
    *,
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
    callbacks: StudyCallbacks = lambda row, fitness, case, seed: (),
    log: Callable[[str], None] = lambda line: None,
    threads: int | None = None,
    command: str | None = None,
    **fields: Any,
) -> StudyResult:
    """Run (or reuse) every row, the CMA-ES reference and the confirmation; write the doc.

    Args:
        seeds: N, the seeds ``0..N-1`` of each row and of the CMA-ES reference.
        confirm_seeds: M >= N, the seeds ``0..M-1`` of the confirmation.
        out_dir: the run directories (see the module doc).
        doc: the Markdown report to write.
        figure: the PNG to write (linked from the doc).
        ga: GAConfig fields for every row (a smaller study; default the paper's); the
            crossover and the scheme are what rows vary and cannot be given.
        generations: generations per room (default the paper's 60 and 180).
        cma_episodes: the CMA-ES episode budget per seed (default: a case-1 run's,
            population x generations = 36 000 at the paper's settings).
        cma_popsize: CMA-ES candidates per generation.
        cma_sigma0: CMA-ES initial step size.
        callbacks: ``(row slug, reading, case, seed) -> observers`` of each training run.
        log: receives one line per step of the study.
        threads: evaluate's worker threads.
        command: the command line to state in the doc (default: ``aemrs study``).
        **fields: ``steps`` and ``test_trials`` for every row.

    Raises:
        ConfigError: bad settings (before any run starts) or run directories holding runs
            with other settings.
        KeyboardInterrupt: Ctrl-C (``TrainInterrupted`` during a GA run); finished runs are
            kept and reused by the next call.

    """
    t0 = time.perf_counter()
    out, doc_path, fig_path = Path(out_dir), Path(doc), Path(figure)
    ga = dict(ga or {})
    _check(seeds, confirm_seeds, doc_path, fig_path, ga, fields)
    # Validate, then act: every row's settings, the CMA-ES budget and every run directory
    # that exists already (same settings, same world) before any run starts.
    for fitness in FITNESS_RULES:
        for row in VARIANT_ROWS:
            _template(
                ga=ga | dict(row.ga), generations=generations, fitness=fitness,
                **fields | dict(row.fields),
            )  # fmt: skip
    template = _template(ga=ga, generations=generations, **fields)
    budget = cma_episodes or template.ga.population * template.generations
    cmaes.CmaConfig(episodes=budget, popsize=cma_popsize, sigma0=cma_sigma0)
    _check_existing(out, seeds, confirm_seeds, ga, generations, fields)

    seed_list = list(range(seeds))
    flags = _cli_flags(ga, generations, fields)

    def cbs(slug: str) -> Callable[[str, int, int], Sequence[Any]]:
        return lambda fitness, case, seed: callbacks(slug, fitness, case, seed)

    log(f"rows 1-2: fitness footprint and centre, {seeds} seeds -> {out}")
    both = reproduce(
        seed_list, out_dir=out, fitness=FITNESS_RULES, ga=ga, generations=generations,
        callbacks=cbs("reading"), threads=threads, **fields,
    )  # fmt: skip
    results = [
        RowResult(
            row=row,
            reading=both.readings[row.fitness or ""],
            out_dir=out,
            command=_command(out, seeds, "both", "", flags),
        )
        for row in READING_ROWS
    ]
    mean_distance = {
        r.row.fitness: float(np.mean(list(r.reading.distance.values()))) for r in results
    }
    base = min(FITNESS_RULES, key=lambda f: mean_distance[f])
    for i, row in enumerate(VARIANT_ROWS, 3):
        row_dir = out / row.slug
        log(f"row {i}: {row.title} (from the {base} reading), {seeds} seeds -> {row_dir}")
        row_ga, row_fields = ga | dict(row.ga), fields | dict(row.fields)
        got = reproduce(
            seed_list, out_dir=row_dir, fitness=(base,), ga=row_ga, generations=generations,
            callbacks=cbs(row.slug), threads=threads, **row_fields,
        )  # fmt: skip
        change = _cli_flags(dict(row.ga), None, dict(row.fields))
        results.append(
            RowResult(
                row=row,
                reading=got.readings[base],
                out_dir=row_dir,
                command=_command(row_dir, seeds, base, change, flags),
            )
        )

    log(f"CMA-ES reference ({base} reading, {budget} episodes per seed), {seeds} seeds")
    cma_runs = []
    for seed in seed_list:
        config = cmaes.CmaConfig(
            seed=seed,
            episodes=budget,
            popsize=cma_popsize,
            sigma0=cma_sigma0,
            steps=template.steps,
            noise=template.noise,
            noise_model=template.noise_model,
            fitness=base,
            rooms=template.test_rooms,
            test_rooms=template.test_rooms,
            test_trials=template.test_trials,
        )
        cma_runs.append(
            cmaes.run(config, out_dir=out / "cmaes" / base / f"s{seed}", threads=threads)
        )

    log(f"confirmation: {base} reading, {confirm_seeds} seeds -> {out / base}")
    confirmation = run_reading(
        list(range(confirm_seeds)), out_dir=out, fitness=base, ga=ga,
        generations=generations, callbacks=cbs("confirmation"), threads=threads, **fields,
    )  # fmt: skip

    seconds = time.perf_counter() - t0
    work = _work(results, cma_runs, confirmation)
    base_index = [r.row.fitness for r in results].index(base)
    cma_avg = _cma_average(cma_runs)
    from aemrs.viz.figures import fidelity_figure

    fidelity_figure(
        [(r.row.title, r.reading.summary("case1"), r.reading.summary("case2")) for r in results],
        fig_path,
        paper=(PAPER_AVERAGE[1], PAPER_AVERAGE[2]),
        reference=("CMA-ES generalist", mean_ci(cma_avg)),
        base=base_index,
        title=f"Table 1's six-room average under each setting ({seeds} seeds per row)",
    )
    conclusion = _conclusion(
        results, base, mean_distance, cma_avg, cma_runs[0].config.episodes_used, confirmation
    )
    text = _document(
        results=results,
        base=base,
        mean_distance=mean_distance,
        cma_runs=cma_runs,
        cma_avg=cma_avg,
        confirmation=confirmation,
        conclusion=conclusion,
        template=template,
        seeds=seeds,
        confirm_seeds=confirm_seeds,
        out=out,
        doc=doc_path,
        figure=fig_path,
        command=command or "aemrs study",
        flags=flags,
        seconds=seconds,
        work=work,
    )
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    runs.atomic_write_text(doc_path, text)
    return StudyResult(
        base=base,
        rows=tuple(results),
        cma=tuple(cma_runs),
        confirmation=confirmation,
        doc=doc_path,
        figure=fig_path,
        text=text,
        conclusion=conclusion,
        seconds=seconds,
    )


def _check_existing(
    out: Path,
    seeds: int,
    confirm_seeds: int,
    ga: Mapping[str, Any],
    generations: int | None,
    fields: Mapping[str, Any],
) -> None:
    """Check the run directories a study would reuse, for either BASE reading."""
    from aemrs.evolve.options import build_config

    def configs(fitness: str, n: int, row_ga: Mapping, row_fields: Mapping) -> dict:
        return {
            (case, seed): build_config(
                case=case,
                seed=seed,
                fitness=fitness,
                ga=dict(row_ga),
                generations=generations,
                **row_fields,
            )
            for seed in range(n)
            for case in (1, 2)
        }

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


def _work(
    results: Sequence[RowResult], cma_runs: Sequence[CmaRun], confirmation: ReadingResult
) -> dict[str, Any]:
    """What this call trained and how long all the runs' histories say training took."""
    dirs: set[Path] = set()
    for r in results:
        for per_case in r.reading.run_dirs.values():
            dirs.update(per_case)
    for per_case in confirmation.run_dirs.values():
        dirs.update(per_case)
    trained = sum(r.reading.trained for r in results) + confirmation.trained
    history = 0.0
    for d in [*dirs, *(r.out_dir for r in cma_runs if r.out_dir is not None)]:
        path = Path(d) / runs.HISTORY
        if path.is_file():
            history += sum(row["seconds"] for row in runs.read_history(path))
    return {
        "ga_runs": len(dirs),
        "ga_trained": trained,
        "cma_runs": len(cma_runs),
        "cma_trained": sum(r.trained for r in cma_runs),
        "history_seconds": history,
    }


def _duration(seconds: float) -> str:
    s = round(seconds)
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    if h:
        return f"{h} h {m:02d} min {s:02d} s"
    return f"{m} min {s:02d} s" if m else f"{seconds:.1f} s"


def _distance_to(values: Mapping[str, float], case: int, specs: Sequence[str]) -> float:
    """Mean over ``specs`` of ``|values[spec] - paper|`` (``values``: room spec -> %)."""
    return float(np.mean([abs(values[s] - (paper_pct(case, s) or 0.0)) for s in specs]))


def _table(
    results: Sequence[RowResult], base: str, cma_runs: Sequence[CmaRun], cma_avg: list[float]
) -> list[str]:
    head = [
        "row",
        "what changes",
        "case 1 (six-room avg)",
        "case 2 (six-room avg)",
        "distance to paper, case 1",
        "distance to paper, case 2",
        "p case 1 > case 2 (six rooms)",
        "p (rooms 4-6)",
        "seeds",
    ]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in results:
        rd = r.reading
        title = r.row.title + (" (base)" if r.row.fitness == base else "")
        change = r.row.change if r.row.fitness else f"{r.row.change} ({base} reading)"
        cells = [
            title,
            change,
            fmt_ci(rd.averages[AVERAGE]["case1"]),
            fmt_ci(rd.averages[AVERAGE]["case2"]),
            f"{rd.distance[1]:.1f}",
            f"{rd.distance[2]:.1f}",
            fmt_p(rd.tests[AVERAGE][1]),
            fmt_p(rd.tests[UNSEEN][1]),
            str(len(rd.seeds)),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    cfg = cma_runs[0].config
    specs = cfg.test_rooms
    per_room = {lb: float(np.mean([r.scores[lb] for r in cma_runs])) for lb in cma_runs[0].scores}
    lines.append(
        "| "
        + " | ".join(
            [
                "CMA-ES generalist (reference)",
                f"one controller optimised on rooms {', '.join(cfg.rooms)} at once, "
                f"{cfg.episodes_used} episodes "
                f"({base} reading); shown in the case 1 columns",
                fmt_ci(cma_avg),
                "—",
                f"{_distance_to(per_room, 1, specs):.1f}",
                "—",
                "—",
                "—",
                str(len(cma_runs)),
            ]
        )
        + " |"
    )
    lines.append(
        f"| paper (one run per case) | Navarro et al., Table 1 | {PAPER_AVERAGE[1]:.1f} "
        f"| {PAPER_AVERAGE[2]:.1f} | 0 | 0 | — | — | 1 |"
    )
    return lines


def _moves(results: Sequence[RowResult], base: str) -> tuple[list[str], list[str], bool]:
    """Variant rows whose average leaves the base row's CI, per case; the others."""
    base_row = next(r for r in results if r.row.fitness == base)
    moved, stayed = [], []
    no_ci = False
    for r in results:
        if r.row.fitness is not None:
            continue
        left = []
        for case in (1, 2):
            m_b, h_b = base_row.reading.summary(f"case{case}")
            m_r, _ = r.reading.summary(f"case{case}")
            if math.isnan(h_b):
                no_ci = True
                continue
            if abs(m_r - m_b) > h_b:
                d_b, d_r = base_row.reading.distance[case], r.reading.distance[case]
                closer = "closer to" if d_r < d_b else "further from"
                left.append(
                    f"{'raises' if m_r > m_b else 'lowers'} case {case}'s average from "
                    f"{m_b:.1f} to {m_r:.1f} % ({m_r - m_b:+.1f} points; the base CI is "
                    f"± {h_b:.1f}), {closer} the paper (|ours - paper| {d_b:.1f} → {d_r:.1f})"
                )
        if left:
            moved.append(f"*{r.row.title}* " + "; it ".join(left) + ".")
        else:
            stayed.append(f"*{r.row.title}*")
    return moved, stayed, no_ci


def _significance(reading: ReadingResult, key: str) -> str:
    _, one, _ = reading.tests[key]
    c1 = fmt_ci(reading.averages[key]["case1"])
    c2 = fmt_ci(reading.averages[key]["case2"])
    where = "the six-room average" if key == AVERAGE else "rooms 4-6, which neither case trains in"
    if math.isnan(one):
        return f"on {where} there is no test (one seed): case 1 {c1} %, case 2 {c2} %"
    verdict = "is significant" if one < 0.05 else "is not significant"
    return (
        f"on {where}, case 1 > case 2 {verdict} at 5 % (one-sided paired t-test, "
        f"p = {fmt_p(one)}; case 1 {c1} %, case 2 {c2} %)"
    )


def _conclusion(
    results: Sequence[RowResult],
    base: str,
    mean_distance: Mapping[str | None, float],
    cma_avg: list[float],
    cma_episodes: int,
    confirmation: ReadingResult,
) -> str:
    other = next(f for f in FITNESS_RULES if f != base)
    by_reading = {r.row.fitness: r.reading for r in results if r.row.fitness}
    d_b, d_o = mean_distance[base], mean_distance[other]
    b, o = by_reading[base], by_reading[other]
    lines = []
    if d_b == d_o:
        lines.append(
            f"- The two readings are equally far from the paper ({d_b:.1f} points on "
            "average); the study takes footprint as its base."
        )
    else:
        lines.append(
            f"- The **{base}** reading comes closer to the paper's Table 1: its per-room means "
            f"are {d_b:.1f} percentage points from the paper's on average (case 1 "
            f"{b.distance[1]:.1f}, case 2 {b.distance[2]:.1f}), against {d_o:.1f} under the "
            f"{other} reading (case 1 {o.distance[1]:.1f}, case 2 {o.distance[2]:.1f}): "
            f"{d_o - d_b:.1f} points closer."
        )
    moved, stayed, no_ci = _moves(results, base)
    if no_ci:
        lines.append(
            "- With one seed per row there is no confidence interval, so no single setting "
            "change can be judged against the base row."
        )
    else:
        if moved:
            lines.append(
                "- Single changes from the base row whose six-room average falls outside "
                "the base row's 95 % CI (a descriptive rule, not a test of the difference):"
            )
            lines += [f"  - {m}" for m in moved]
        else:
            lines.append(
                "- No single setting change moves a six-room average outside the base row's "
                "95 % CI."
            )
        if stayed:
            lines.append(
                f"- Within the base row's CI in both cases: {', '.join(stayed)}; with these "
                "seeds the study cannot tell their effect from noise."
            )
    m_c = float(np.mean(cma_avg))
    m_1, h_1 = by_reading[base].summary("case1")
    if math.isnan(h_1):
        where = "(no CI with one seed)"
    elif m_c > m_1 + h_1:
        where = "above the base row's case-1 CI"
    elif m_c < m_1 - h_1:
        where = "below the base row's case-1 CI"
    else:
        where = "inside the base row's case-1 CI"
    lines.append(
        f"- The CMA-ES generalist, optimised on all six rooms ({cma_episodes} episodes per "
        f"seed), averages {fmt_ci(cma_avg)} % over the six rooms, {where} "
        f"({m_1:.1f} %); the paper's case 1: {PAPER_AVERAGE[1]:.1f} %."
    )
    top = {
        1: max(results, key=lambda r: r.reading.summary("case1")[0]),
        2: max(results, key=lambda r: r.reading.summary("case2")[0]),
    }
    lines.append(
        "- The highest six-room averages of any row: case 1 "
        f"{top[1].reading.summary('case1')[0]:.1f} % (*{top[1].row.title}*), case 2 "
        f"{top[2].reading.summary('case2')[0]:.1f} % (*{top[2].row.title}*); the paper's: "
        f"{PAPER_AVERAGE[1]:.1f} and {PAPER_AVERAGE[2]:.1f} %."
    )
    n = len(confirmation.seeds)
    lines.append(
        f"- Confirmation with {n} seeds under the {base} reading: "
        f"{_significance(confirmation, AVERAGE)}; {_significance(confirmation, UNSEEN)}."
    )
    return "\n".join(lines) + "\n"


def _settings(template: TrainConfig) -> str:
    g = template.ga
    per_room = template.schedule[0].generations
    default = _template()
    same_rooms = {"schedule": default.schedule, "test_rooms": default.test_rooms}
    paper = template.replace(fitness=default.fitness, **same_rooms) == default
    ref = bundled_ref(template.schedule[0].room)
    room_set = f"the {ref[0]} room set, " if ref else ""
    text = (
        f"{room_set}"
        f"population {g.population}, {g.elites} elites x {g.partners} partners, mutation rate "
        f"{g.mutation_rate:g}, {g.crossover} crossover, the {g.scheme} scheme, "
        f"{template.trials} trial{'s' if template.trials > 1 else ''} per individual, "
        f"select {template.select}, "
        f"{template.steps} steps, {template.noise_model} noise, case 1: rooms 1, 2, 3 x "
        f"{per_room} generations, case 2: room 1 x {3 * per_room}; "
        f"{template.test_trials} test trials per room"
    )
    if paper:
        return f"the paper's settings ({text})"
    return f"**smaller than the paper's** ({text})"


def _document(
    *,
    results: Sequence[RowResult],
    base: str,
    mean_distance: Mapping[str | None, float],
    cma_runs: Sequence[CmaRun],
    cma_avg: list[float],
    confirmation: ReadingResult,
    conclusion: str,
    template: TrainConfig,
    seeds: int,
    confirm_seeds: int,
    out: Path,
    doc: Path,
    figure: Path,
    command: str,
    flags: str,
    seconds: float,
    work: Mapping[str, Any],
) -> str:
    other = next(f for f in FITNESS_RULES if f != base)
    fig_link = Path(os.path.relpath(figure.resolve(), doc.resolve().parent)).as_posix()
    cfg = cma_runs[0].config
    same = cfg.episodes == template.ga.population * template.generations
    budget_text = (
        f"the episode budget of one GA run ({template.ga.population} individuals x "
        f"{template.generations} generations = {cfg.episodes_used} episodes, "
        f"{cfg.generations} CMA generations of {cfg.popsize})"
        if same
        else f"a budget set by hand ({cfg.episodes_used} episodes, {cfg.generations} CMA "
        f"generations of {cfg.popsize})"
    )
    lines = [
        "# Fidelity: a measured study of Table 1",
        "",
        f"<!-- Generated by `{command}` (aemrs {_core.__version__}); do not edit by hand. -->",
        "",
        "Navarro et al. give Table 1 from one run per case and leave open several details "
        "that decide its numbers (see docs/domain.md, sections 3 and 4): how the fitness "
        "f = Z_v / Z_max counts visited zones and Z_max, how the ±5 % sensor noise enters a "
        'reading, what their "random crossover" is, whether the 10 elites are kept beside '
        "the 100 children, how many episodes score an individual, and which individual is "
        "handed on. Each row below runs the paper's case 1 and case 2 under one choice, "
        f"over seeds 0-{seeds - 1}, with {_settings(template)} otherwise, and tests the "
        "chosen individual in the six rooms as Table 1 does.",
        "",
        "- *fitness footprint* and *fitness centre*: the two readings of Z_v / Z_max, "
        "everything else as in the paper.",
        f"- The other rows change one setting each from the **base reading**, the one of the "
        f"first two rows whose per-room means are closer to the paper's (the mean over the "
        f"six rooms and both cases of |ours - paper|): here **{base}** "
        f"({mean_distance[base]:.1f} points, against {mean_distance[other]:.1f} for "
        f"{other}).",
        f"- The reference row is one generalist controller optimised with CMA-ES "
        f"(`cma`, population {cfg.popsize}, sigma0 = {cfg.sigma0:g}, a seeded uniform start "
        f"point) on all six rooms at once, a candidate's fitness being the mean of one "
        f"episode per room, with {budget_text}, under the {base} reading; the "
        "best candidate of its last generation is tested like a trained individual.",
        "",
        "Each cell is the six-room average of Table 1 (per seed the mean over the six rooms "
        "of the mean over the test trials), as the mean across seeds ± the half-width of "
        "the 95 % Student-t confidence interval. |ours - paper| is the mean over the six "
        "rooms of |mean across seeds - the paper's value|, in percentage points. The "
        "p-values are one-sided paired t-tests across seeds (H1: case 1 explores more "
        "than case 2) on the per-seed six-room average and on the per-seed average of "
        "rooms 4-6, the rooms neither case trains in.",
        "",
        *_table(results, base, cma_runs, cma_avg),
        "",
        f"The paper's six-room averages: case 1 {PAPER_AVERAGE[1]:.1f} %, case 2 "
        f"{PAPER_AVERAGE[2]:.1f} %.",
        "",
        f"![Six-room averages per row, with the paper's and the CMA-ES reference]({fig_link})",
        "",
        f"## Confirmation: case 1 against case 2, {base} reading, {confirm_seeds} seeds",
        "",
        *[ln for ln in confirmation.table.splitlines() if not ln.startswith("## ")][1:],
        "",
        "## Conclusion",
        "",
        conclusion.rstrip("\n"),
        "",
        "## How this was made",
        "",
        f"Generated by `{command}` with aemrs {_core.__version__} (`make fidelity` runs "
        "the default). Its runs are kept in "
        f"`{out}` and reused when the command runs again; each row is also an "
        "`aemrs reproduce` run:",
        "",
        *[f"- {r.row.title}: `{r.command}`" for r in results],
        f"- confirmation: `{_command(out, confirm_seeds, base, '', flags)}`",
        f"- CMA-ES: `{out}/cmaes/{base}/s<seed>` (`best.json`, `table.csv`, `history.csv`; "
        "`aemrs replay .../best.json` replays it)",
        "",
        f"This invocation took {_duration(seconds)} of wall time: it trained "
        f"{work['ga_trained']} of the {work['ga_runs']} GA runs and {work['cma_trained']} "
        f"of the {work['cma_runs']} CMA-ES runs, the others were reused. The runs' "
        f"history files record {_duration(work['history_seconds'])} of training in total.",
        "",
    ]
    return "\n".join(lines)
