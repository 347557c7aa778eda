"""The fidelity doc's numbers: what a study measured per set, and its template's context.

:class:`RowResult` and :class:`SetResult` are what ``aemrs.experiments.study`` measured;
:func:`doc_context` turns them into the numbers ``templates/fidelity.md.j2`` and
``fidelity_conclusion.md.j2`` write (pure: no run, no file), the prose being the templates'.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.schema import command_line
from aemrs.experiments.ceiling import Ceiling, format_matrix
from aemrs.experiments.ceiling_runs import CEILING_DEFAULTS, CEILING_SETTINGS
from aemrs.experiments.reproduce import UNSEEN, ReadingResult
from aemrs.experiments.stats import fmt_ci, fmt_p
from aemrs.experiments.study_plan import (
    PAPER_AVERAGE,
    Row,
    StudyPlan,
    reproduce_command,
    template_config,
)
from aemrs.scoring.paper import paper_pct
from aemrs.scoring.scores import score_table
from aemrs.scoring.table import AVERAGE
from aemrs.sim.model import FITNESS_RULES
from aemrs.sim.rooms import room_label
from aemrs.training.cmaes import CmaRun
from aemrs.viz.progress import duration

__all__ = ["RowResult", "SetResult", "cma_average", "doc_context"]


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


def cma_average(cma_runs: Sequence[CmaRun]) -> list[float]:
    """Each CMA-ES run's six-room average (its mean over its test rooms)."""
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
    return [  # the row's title and what it is: the template's
        fmt_ci(cma_average(sr.cma)), "—", f"{_distance_to(per_room, 1, cfg.test_rooms):.1f}",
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
        "unseen": key == UNSEEN,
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


def _set_context(sr: SetResult, plan: StudyPlan, template: TrainConfig) -> dict[str, Any]:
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
        "cma": {"avg": fmt_ci(cma_average(sr.cma)), "mean": float(np.mean(cma_average(sr.cma))),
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
        + [("confirmation", reproduce_command(sr.out_dir, plan.confirm_seeds, sr.base, "",
                                              sr.flags))],
        "out": sr.out_dir, "work": _work(sr), "settings": _settings(template, sr.room_set),
        "ceiling_command": _ceiling_command(sr, plan, template),
    }  # fmt: skip


def _ceiling_command(sr: SetResult, plan: StudyPlan, template: TrainConfig) -> str:
    """The ``aemrs ceiling`` command that is the set's ceiling (its settings: the schema's)."""
    c = sr.ceiling.config
    values = {"room_set": sr.room_set, "fitness": sr.base, "episodes": plan.ceiling_episodes,
              "noise": c.noise, "noise_model": c.noise_model, "steps": template.steps,
              "test_trials": template.test_trials}  # fmt: skip
    flags = command_line(CEILING_SETTINGS, values, CEILING_DEFAULTS)
    return f"aemrs ceiling {flags} --seeds {plan.ceiling_seeds} --out {sr.out_dir / 'ceiling'}"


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
    cause (what each changes is said in the template); each entry: ``cause``, ``numbers``
    (set -> points or None) and ``values`` (set -> the cell text).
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

    rows: list[tuple[str, str, Callable[[SetResult], float | None], bool]] = [
        ("reading", "reading", reading, True),
        ("noise-multiplicative", "noise", noise("multiplicative"), True),
        ("noise-additive", "noise", noise("additive"), True),
        ("rooms", "rooms", other_set, True),
        ("optimiser", "optimiser", cma, True),
        ("left", "left", lambda sr: both(sr.base_row.reading), False),
        ("ceiling", "ceiling", lambda sr: PAPER_AVERAGE[1] - _specialists(sr)["mean"], True),
    ]  # fmt: skip
    got = {}
    for key, cause, fn, signed in rows:
        numbers = {name: fn(sr) for name, sr in sets.items()}
        values = {
            name: "—" if v is None else (f"{v:+.1f}" if signed else f"{v:.1f}")
            for name, v in numbers.items()
        }
        known = [abs(v) if key == "rooms" else v for v in numbers.values() if v is not None]
        got[key] = {"cause": cause, "numbers": numbers, "values": values,
                    "span": _span(known), "positive": all(v > 0 for v in known)}  # fmt: skip
    return got


def _link(path: Path, doc: Path) -> str:
    return Path(os.path.relpath(path.resolve(), doc.resolve().parent)).as_posix()


def _settings(template: TrainConfig, room_set: str) -> dict[str, Any]:
    """The rows' shared settings, for the doc's sentence on them (in its template)."""
    g = template.ga
    default = template_config(room_set=room_set)
    return {
        "paper": template.replace(fitness=default.fitness) == default,
        "population": g.population, "elites": g.elites, "partners": g.partners,
        "mutation_rate": g.mutation_rate, "crossover": g.crossover, "scheme": g.scheme,
        "trials": template.trials, "select": template.select, "steps": template.steps,
        "noise_model": template.noise_model, "per_room": template.schedule[0].generations,
        "test_trials": template.test_trials,
    }  # fmt: skip


def doc_context(
    results: Sequence[SetResult],
    plan: StudyPlan,
    template: TrainConfig,
    command: str,
    seconds: float,
) -> dict[str, Any]:
    """The fidelity templates' context: every set's numbers, the causes, the costs."""
    by_set = {sr.room_set: sr for sr in results}
    sets = {
        sr.room_set: _set_context(sr, plan, template_config(
            ga=plan.ga, generations=plan.generations, **plan.set_fields(sr.room_set)))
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
