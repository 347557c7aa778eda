"""Runs compared: the data of ``aemrs figures RUN [RUN ...]`` and the table of ``aemrs compare``.

The runs come from ``aemrs.scoring.collect`` (folders read once); here they are grouped
(the seeds of one experiment: a run's label without its ``-s<seed>``), their means and
95 % intervals computed (``experiments.stats``), and handed to ``aemrs.viz.compare`` as
arrays, or written as the Markdown table ``aemrs compare`` prints: per room both sides'
tests, the difference and, with two or more seeds a side, a t-test (paired when both sides
ran the same seeds, Welch's otherwise; its prose ``templates/compare.md.j2``). Rooms are
matched by content key.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.experiments.report import render
from aemrs.experiments.stats import fmt_ci, fmt_p, mean_ci, no_test, paired_t_test, welch_t_test
from aemrs.scoring.best_of import BestOfCurve, best_of_b
from aemrs.scoring.collect import RunRecord, room_names
from aemrs.sim.errors import ConfigError
from aemrs.viz.best_of import ProgressCurve, best_of_b_figure
from aemrs.viz.compare import GroupBars, GroupCurves, RunCurve, overlay_figure, rooms_bars_figure

__all__ = [
    "BEST_OF_B",
    "COMPARE_FITNESS",
    "COMPARE_ROOMS",
    "best_of_b_curves",
    "compare_table",
    "fitness_groups",
    "group",
    "room_bars",
    "stages",
    "write_best_of_b_figure",
    "write_compare_figures",
]

COMPARE_FITNESS = "compare-fitness.png"
COMPARE_ROOMS = "compare-rooms.png"
BEST_OF_B = "best-of-b.png"
AVERAGE = "average"


def group(records: Sequence[RunRecord]) -> dict[str, list[RunRecord]]:
    """Group name -> its runs, in the order the groups first appear."""
    out: dict[str, list[RunRecord]] = {}
    for r in records:
        out.setdefault(r.group, []).append(r)
    return out


def _curve(r: RunRecord) -> RunCurve:
    h = r.history
    return RunCurve(
        label=r.label,
        generation=np.array([int(row["generation"]) for row in h], dtype=np.int64),
        best=np.array([float(row["best"]) for row in h]),
        elite_mean=np.array([float(row["elite_mean"]) for row in h]),
        interrupted=not r.finished,
    )


def _band(curves: Sequence[RunCurve], key: str, gens: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per generation: the mean over the runs that reached it and the CI half-width."""
    means, halves = np.full(gens.size, np.nan), np.full(gens.size, np.nan)
    for i, g in enumerate(gens):
        values = [float(getattr(c, key)[g]) for c in curves if g < c.generation.size]
        values = [v for v in values if np.isfinite(v)]
        if values:
            means[i], halves[i] = mean_ci(values)
    return means, halves


def fitness_groups(records: Sequence[RunRecord]) -> list[GroupCurves]:
    """Each group's run curves and, per generation, their mean and 95 % band."""
    out = []
    for name, runs in group(records).items():
        curves = [_curve(r) for r in runs]
        gens = np.arange(max(c.generation.size for c in curves), dtype=np.int64)
        mean, half = {}, {}
        for key in ("best", "elite_mean"):
            mean[key], half[key] = _band(curves, key, gens)
        out.append(GroupCurves(name=name, runs=curves, generation=gens, mean=mean, half=half))
    return out


def stages(records: Sequence[RunRecord]) -> list[tuple[int, str]]:
    """``(first generation, room)`` of each stage boundary of the runs' schedules.

    The rooms are named when every run has the one schedule; else each distinct boundary is
    marked without a name.
    """
    schedules = {tuple((s.room, s.generations) for s in r.config.schedule) for r in records}
    if len(schedules) == 1:
        r = records[0]
        return [(r.config.stage_start(i), r.history[r.config.stage_start(i)]["room"])
                for i in range(len(r.config.schedule))
                if r.config.stage_start(i) < len(r.history)]  # fmt: skip
    starts = sorted({s for r in records for s in r.stage_starts})
    return [(s, "") for s in starts]


def room_bars(records: Sequence[RunRecord]) -> tuple[list[str], list[GroupBars]]:
    """The room labels (``average`` last) and each group's finished tests per room, in %."""
    finished = [r for r in records if r.finished]
    if not finished:
        raise ConfigError("no finished run: no test to draw (the runs were interrupted)")
    names = room_names(finished)
    keys = list(names)
    bars = []
    for name, runs in group(finished).items():
        values = np.array(
            [[(r.scores or {}).get(k, np.nan) for k in keys] for r in runs], dtype=np.float64
        )
        values = np.column_stack([values, np.nanmean(values, axis=1)])
        cis = [mean_ci(col[np.isfinite(col)]) if np.isfinite(col).any() else (np.nan, np.nan)
               for col in values.T]  # fmt: skip
        bars.append(GroupBars(name=name, values=values, mean=np.array([c[0] for c in cis]),
                              half=np.array([c[1] for c in cis])))  # fmt: skip
    return [names[k] for k in keys] + [AVERAGE], bars


def write_compare_figures(records: Sequence[RunRecord], out: str | Path) -> list[Path]:
    """Write ``compare-fitness.png`` (and ``compare-rooms.png`` if a run finished) in ``out``."""
    out = Path(out)
    n, groups = len(records), group(records)
    cut = sum(not r.finished for r in records)
    what = f"{n} run{'s' * (n != 1)} in {len(groups)} group{'s' * (len(groups) != 1)}"
    note = f"; {cut} interrupted, drawn to their last generation" if cut else ""
    title = f"Fitness per generation: {what}{note}"
    curves = fitness_groups(records)
    written = [overlay_figure(curves, out / COMPARE_FITNESS, stages=stages(records), title=title)]
    if any(r.finished for r in records):
        rooms, bars = room_bars(records)
        written.append(rooms_bars_figure(rooms, bars, out / COMPARE_ROOMS))
    return written


def best_of_b_curves(
    records: Sequence[RunRecord],
) -> tuple[list[BestOfCurve], list[ProgressCurve]]:
    """The finished random searches' best-of-B curves and the GA runs' progress."""
    random = [
        best_of_b(*r.generation_tests, population=r.config.ga.population)
        for r in records
        if r.config.strategy == "random" and r.generation_tests is not None
    ]
    ga = []
    for r in records:
        if r.config.strategy == "ga":
            n, scores = len(r.history), r.scores
            ga.append(ProgressCurve(
                evaluations=r.config.ga.population * np.arange(1, n + 1),
                best_so_far=np.array([float(row["best_so_far"]) for row in r.history]),
                test=float(np.mean(list(scores.values()))) / 100.0 if scores else None,
            ))  # fmt: skip
    return random, ga


def write_best_of_b_figure(records: Sequence[RunRecord], out: str | Path) -> Path:
    """Write ``best-of-b.png`` in ``out`` (ConfigError: no finished random search among them)."""
    random, ga = best_of_b_curves(records)
    if not random:
        raise ConfigError("no finished random-search run (aemrs train --strategy random)")
    n = f"{len(random)} random search{'es' * (len(random) != 1)}, {len(ga)} GA run"
    title = f"The best of B random genomes beside the GA ({n}{'s' * (len(ga) != 1)})"
    return best_of_b_figure(random, ga, Path(out) / BEST_OF_B, title=title)


# --------------------------------------------------------------------------- compare


@dataclass(frozen=True)
class _Side:
    name: str
    runs: list[RunRecord]

    def values(self, key: str) -> list[tuple[int, float]]:
        """(seed, the run's score in room ``key``, or its average over its rooms) per run."""
        out = []
        for r in self.runs:
            scores = r.scores or {}
            value = float(np.mean(list(scores.values()))) if key == AVERAGE else scores.get(key)
            if value is not None:
                out.append((r.config.seed, value))
        return out

    @property
    def seeds(self) -> list[int]:
        """Its runs' seeds, in order."""
        return [r.config.seed for r in self.runs]


def _cell(values: Sequence[tuple[int, float]]) -> str:
    return fmt_ci([v for _, v in values]) if values else "—"


def _test(a: Sequence[tuple[int, float]], b: Sequence[tuple[int, float]]) -> dict[str, Any]:
    """One row's test: which (``paired`` / ``welch``), its statistic, runs and two-sided p.

    Paired across seeds when both sides hold the same seeds, each once; Welch's otherwise.
    The template words it.
    """
    if (why := no_test(len(a), len(b))) is not None:
        return {"kind": "none", "why": why}
    da, db = dict(a), dict(b)
    if len(da) == len(a) and len(db) == len(b) and set(da) == set(db):
        seeds = sorted(da)
        t, _, two = paired_t_test([da[s] for s in seeds], [db[s] for s in seeds])
        return {"kind": "paired", "t": t, "n": len(seeds), "p": fmt_p(two)}
    t, _, two = welch_t_test([v for _, v in a], [v for _, v in b])
    return {"kind": "welch", "t": t, "na": len(a), "nb": len(b), "p": fmt_p(two)}


def compare_table(a: tuple[str, Sequence[RunRecord]], b: tuple[str, Sequence[RunRecord]]) -> str:
    """The Markdown that ``aemrs compare A B`` prints: both sides per room, A - B, a test.

    Its prose is ``templates/compare.md.j2``'s.

    Args:
        a: ``(name, runs)`` of side A; only its finished runs count.
        b: The same of side B.

    Raises:
        ConfigError: a side has no finished run.

    """
    sides = []
    for name, runs in (a, b):
        done = [r for r in runs if r.finished]
        if not done:
            raise ConfigError(f"{name}: no finished run to compare (interrupted runs have no test)")
        sides.append(_Side(name, done))
    left, right = sides
    names = room_names([*left.runs, *right.runs])
    why = no_test(len(left.runs), len(right.runs))
    rows = []
    for key in [*names, AVERAGE]:
        va, vb = left.values(key), right.values(key)
        diff = None
        if va and vb:
            diff = float(np.mean([v for _, v in va]) - np.mean([v for _, v in vb]))
        test = _test(va, vb) if va and vb and not why else None
        rows.append({"room": names.get(key, AVERAGE), "a": _cell(va), "b": _cell(vb),
                     "diff": diff, "test": test})  # fmt: skip
    cut = [(n, len(rs) - len(side.runs)) for (n, rs), side in zip((a, b), sides, strict=True)]
    left_out = [(n, k) for n, k in cut if k > 0]
    return render("compare.md.j2", {"sides": [("A", left), ("B", right)], "left_out": left_out,
                                    "why": why, "rows": rows})  # fmt: skip
