"""The fidelity doc's numbers: its template's context, from what a study measured per set.

:class:`RowResult` and :class:`SetResult` (``experiments/study_results.py``) are what
``aemrs.experiments.study`` measured; :func:`doc_context` turns them into the numbers
``templates/fidelity.md.j2`` and ``fidelity_conclusion.md.j2`` write (pure: no run, no
file), the prose being the templates'.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.schema import command_line
from aemrs.experiments.causes import candidates, causes, distance_to, specialists
from aemrs.experiments.ceiling import format_matrix
from aemrs.experiments.ceiling_runs import CEILING_DEFAULTS, CEILING_SETTINGS
from aemrs.experiments.effects import average_effect, effects, with_q
from aemrs.experiments.readings import UNSEEN, ReadingResult
from aemrs.experiments.stats import fmt_ci, fmt_pct, percentile_of
from aemrs.experiments.study_plan import (
    PAPER_AVERAGE,
    PAPER_EFFECT,
    PARTS,
    StudyPlan,
    reproduce_command,
    template_config,
)
from aemrs.experiments.study_results import RowResult, SetResult, cma_average
from aemrs.scoring.table import AVERAGE
from aemrs.sim.model import FITNESS_RULES
from aemrs.viz.progress import duration

__all__ = ["doc_context"]


def _work(sr: SetResult) -> dict[str, Any]:
    """What this call trained in one set (the training time is the manifest's)."""
    dirs: set[Path] = set()
    readings = [*(r.reading for r in sr.rows), *([sr.confirmation] if sr.confirmation else [])]
    for reading in readings:
        for per_case in reading.run_dirs.values():
            dirs.update(per_case)
    cma = [*(sr.cma or ()), *(run for row in (sr.ceiling.rows if sr.ceiling else ())
                              for run in row.runs)]  # fmt: skip
    return {
        "ga_runs": len(dirs),
        "ga_trained": sum(r.trained for r in readings),
        "cma_runs": len(cma),
        "cma_trained": sum(r.trained for r in cma),
    }


def _with_pct(distance: float, side: Mapping[str, Any]) -> str:
    """``|ours - paper|`` with the paper's percentile among our episodes beside it."""
    return f"{distance:.1f} ({side['pct_text']})"


def _diff_cell(diff: Mapping[str, Any]) -> str:
    """Case 1 - case 2 with its 95 % CI and the BH q-value."""
    return f"{diff['text']}, q = {diff['q_text']}"


def _row_cells(r: RowResult, base: str, eff: Mapping[str, Any]) -> list[str]:
    rd, avg = r.reading, eff["average"]
    title = r.row.title + (" (base)" if r.row.fitness == base else "")
    change = r.row.change if r.row.fitness else f"{r.row.change} ({base} reading)"
    return [
        title, change, fmt_ci(rd.averages[AVERAGE]["case1"]), fmt_ci(rd.averages[AVERAGE]["case2"]),
        _with_pct(rd.distance[1], avg["c1"]), _with_pct(rd.distance[2], avg["c2"]),
        _diff_cell(avg["diff"]), _diff_cell(eff["unseen"]["diff"]), str(len(rd.seeds)),
    ]  # fmt: skip


def _cma_cells(sr: SetResult) -> list[str] | None:
    if not sr.cma or sr.cma_episodes is None:
        return None
    cfg = sr.cma[0].config
    per_room = {s: float(np.mean([r.scores[s] for r in sr.cma])) for s in cfg.test_rooms}
    per_trial = np.mean(list(sr.cma_episodes.values()), axis=0).ravel()
    pct = fmt_pct(percentile_of(per_trial, PAPER_AVERAGE[1]))
    return [  # the row's title and what it is: the template's
        fmt_ci(cma_average(sr.cma)), "—", f"{distance_to(per_room, 1, cfg.test_rooms):.1f} ({pct})",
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


def _top(rows: Sequence[RowResult], case: int) -> RowResult:
    """The row with the highest six-room average of ``case``."""
    return max(rows, key=lambda r: r.reading.summary(f"case{case}")[0])


def _cma(sr: SetResult, template: TrainConfig) -> dict[str, Any] | None:
    """The CMA-ES generalist's numbers (None: not run)."""
    if not sr.cma:
        return None
    cfg = sr.cma[0].config
    return {"avg": fmt_ci(cma_average(sr.cma)), "mean": float(np.mean(cma_average(sr.cma))),
            "episodes": cfg.episodes_used, "generations": cfg.generations,
            "popsize": cfg.popsize, "sigma0": cfg.sigma0, "rooms": ", ".join(cfg.rooms),
            "same_budget": cfg.episodes == template.ga.population * template.generations,
            "dir": sr.cma[0].out_dir.parent if sr.cma[0].out_dir else None}  # fmt: skip


def _confirm(sr: SetResult, plan: StudyPlan) -> dict[str, Any] | None:
    """The confirmation's effects, seeds, baselines and shares (None: not run)."""
    c = sr.confirmation
    if c is None:
        return None
    baselines = {n: fmt_ci(c.averages[AVERAGE][n]) for n in _core.BASELINES}
    return {
        "n": len(c.seeds), "first": c.seeds[0], "last": c.seeds[-1], "distance": c.distance,
        "effects": effects(c, sr.episodes["confirmation"]), "baselines": baselines,
        "share": _share(c), "test_trials": c.configs[1].test_trials,
        "command": reproduce_command(sr.out_dir, plan.confirm_seeds, sr.base,
                                     f"--first-seed {c.seeds[0]}", sr.flags),
    }  # fmt: skip


def _set_context(
    sr: SetResult, plan: StudyPlan, template: TrainConfig, row_effects: Mapping[str, Any]
) -> dict[str, Any]:
    other = next(f for f in FITNESS_RULES if f != sr.base)
    rd = {r.row.fitness: r.reading for r in sr.rows if r.row.fitness}
    moved, stayed, no_ci = _moves(sr)
    top = {k: _top(sr.rows, k) for k in (1, 2)}
    return {
        "name": sr.room_set, "base": sr.base, "other": other,
        "d_base": sr.mean_distance[sr.base], "d_other": sr.mean_distance[other],
        "by_reading": {f: {"d1": r.distance[1], "d2": r.distance[2]} for f, r in rd.items()},
        "rows": [_row_cells(r, sr.base, row_effects[r.row.slug]) for r in sr.rows],
        "cma_cells": _cma_cells(sr), "cma": _cma(sr, template),
        "base_case1": sr.base_row.reading.summary("case1"),
        "moved": moved, "stayed": stayed, "no_ci": no_ci,
        "top": {k: {"value": top[k].reading.summary(f"case{k}")[0], "title": top[k].row.title}
                for k in (1, 2)},
        "figure": _link(sr.figure, plan.doc), "confirm": _confirm(sr, plan),
        "ceiling": format_matrix(sr.ceiling) if sr.ceiling else None,
        "ceiling_seeds": len(sr.ceiling.seeds) if sr.ceiling else 0,
        "specialists": specialists(sr),
        "commands": [(r.row.title, r.command) for r in sr.rows],
        "out": sr.out_dir, "work": _work(sr), "settings": _settings(template, sr.room_set),
        "ceiling_command": _ceiling_command(sr, plan, template),
    }  # fmt: skip


def _row_effects(results: Sequence[SetResult]) -> dict[str, dict[str, Any]]:
    """Set -> row slug -> its averages' effects, the row-level tests BH-corrected together."""
    got = {
        sr.room_set: {
            r.row.slug: {name: average_effect(r.reading, sr.episodes[r.row.slug], key)
                         for name, key in (("average", AVERAGE), ("unseen", UNSEEN))}
            for r in sr.rows
        }
        for sr in results
    }  # fmt: skip
    where = [(s, slug, k) for s, rows in got.items() for slug, e in rows.items() for k in e]
    corrected = with_q([got[s][slug][k]["diff"] for s, slug, k in where])
    for (s, slug, k), diff in zip(where, corrected, strict=True):
        got[s][slug][k]["diff"] = diff
    return got


def _ceiling_command(sr: SetResult, plan: StudyPlan, template: TrainConfig) -> str | None:
    """The ``aemrs ceiling`` command that is the set's ceiling (None: not run)."""
    if sr.ceiling is None:
        return None
    c = sr.ceiling.config
    values = {"room_set": sr.room_set, "fitness": sr.base, "episodes": plan.ceiling_episodes,
              "noise": c.noise, "noise_model": c.noise_model, "steps": template.steps,
              "test_trials": template.test_trials, "trials": c.trials, "restarts": c.restarts,
              "restart_generations": c.restart_generations,
              "retest_episodes": c.retest_episodes}  # fmt: skip
    flags = command_line(CEILING_SETTINGS, values, CEILING_DEFAULTS)
    if c.x0:  # warm-started from the base reading's GA runs
        reading = next(r.reading for r in sr.rows if r.row.fitness == sr.base)
        flags += "".join(f" --warm-start {d}" for k in sorted(reading.run_dirs)
                         for d in reading.run_dirs[k])  # fmt: skip
    return f"aemrs ceiling {flags} --seeds {plan.ceiling_seeds} --out {sr.out_dir / 'ceiling'}"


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
    row_effects = _row_effects(results)
    sets = {
        sr.room_set: _set_context(sr, plan, template_config(
            ga=plan.ga, generations=plan.generations, **plan.set_fields(sr.room_set)),
            row_effects[sr.room_set])
        for sr in results
    }  # fmt: skip
    return {
        "command": command, "version": _core.__version__, "sets": sets, "seeds": plan.seeds,
        "confirm_seeds": plan.confirm_seeds, "confirm_first": plan.confirm_first,
        "parts": plan.parts, "all_parts": plan.parts == PARTS,
        "missing": [p for p in PARTS if p not in plan.parts],
        "row_tests": sum(2 * len(sr.rows) for sr in results),
        "paper": PAPER_AVERAGE, "paper_effect": PAPER_EFFECT,
        "figure": _link(plan.figure, plan.doc), "causes": causes(by_set),
        "candidates": candidates(by_set),
        "duration": duration(seconds), "cores": os.cpu_count() or 1,
        "ceiling_episodes": plan.ceiling_episodes, "ceiling_seeds": plan.ceiling_seeds,
        "steps": template.steps, "test_trials": template.test_trials,
    }  # fmt: skip
