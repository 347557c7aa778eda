"""The ceiling's transfer matrix: its rows, its Markdown, ``ceiling.md`` and ``ceiling.csv``."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.experiments.ceiling_runs import GENERALIST
from aemrs.experiments.report import render
from aemrs.experiments.stats import mean_ci
from aemrs.scoring.paper import paper_pct
from aemrs.scoring.table import Column, TableRow, render_table1
from aemrs.sim.rooms import room_label
from aemrs.training import cmaes

__all__ = [
    "CEILING_CSV",
    "CEILING_FIELDS",
    "CEILING_MD",
    "Ceiling",
    "MatrixRow",
    "ceiling_csv",
    "ceiling_document",
    "fmt_spread",
    "format_matrix",
    "own_rooms",
    "unreached",
]

CEILING_MD = "ceiling.md"
CEILING_CSV = "ceiling.csv"
CEILING_FIELDS = (
    "kind", "trained_on", "test_room", "test_spec", "median_pct", "max_pct", "mean_pct",
    "ci95_pct", "n", "values", "note",
)  # fmt: skip
"""``ceiling.csv``'s columns: ``kind`` is specialist, generalist, paper-case1, paper-case2,
best-baseline or boustrophedon; ``values`` the per-seed scores (``;``-separated)."""


@dataclass(frozen=True, kw_only=True)
class MatrixRow:
    """One row of the transfer matrix: the controllers trained on ``trained`` (one per seed)."""

    label: str
    """``"Room N"`` (a specialist) or ``"generalist"``."""
    trained: tuple[str, ...]
    scores: dict[str, list[float]]
    """Test room label -> exploration % per seed, in seed order."""
    runs: tuple[cmaes.CmaRun, ...]

    @property
    def is_generalist(self) -> bool:
        """True for the row of the controller trained on every room."""
        return self.label == GENERALIST


@dataclass(frozen=True, kw_only=True)
class Ceiling:
    """The transfer matrix and its references (what :func:`ceiling` returns)."""

    specs: tuple[str, ...]
    """The rooms (specs): training rooms and test columns, in order."""
    labels: tuple[str, ...]
    seeds: tuple[int, ...]
    rows: tuple[MatrixRow, ...]
    baseline: dict[str, tuple[str, list[float]]]
    """Test room label -> (the best baseline's name, its exploration % per seed)."""
    boustrophedon: dict[str, float]
    """Test room label -> the open-loop boustrophedon's exploration %."""
    config: cmaes.CmaConfig
    """The settings of the first run (seed 0, the first room): budget, reading, noise."""
    trained: int
    """Runs optimised now (the others were reused)."""
    seconds: float
    table: str
    """The Markdown matrix (what ``aemrs ceiling`` prints)."""
    out_dir: Path | None


def _paper(case: int, spec: str) -> str:
    v = paper_pct(case, spec)
    return "-" if v is None else f"{v:g}"


def fmt_spread(values: Sequence[float]) -> str:
    """Per-seed values as ``median [max M]`` (one value: itself)."""
    if len(values) == 1:
        return f"{values[0]:.1f}"
    return f"{float(np.median(values)):.1f} [max {max(values):.1f}]"


def format_matrix(result: Ceiling) -> str:
    """The transfer matrix in Markdown: rows trained on, columns tested in, references below.

    A specialist's own room is bold; each cell is the median over seeds and their max
    (:func:`fmt_spread`; every seed's value is in ``ceiling.csv`` and the own-room table).
    """
    cells: dict[str, Callable[[str, str], str]] = {}
    rows: list[TableRow] = []
    for row in result.rows:
        name = f"{GENERALIST} (all {len(row.trained)})" if row.is_generalist else row.label

        def cell(spec: str, lb: str, row: MatrixRow = row) -> str:
            text = fmt_spread(row.scores[lb])
            return f"**{text}**" if row.trained == (spec,) else text

        cells[name] = cell
        rows.append(TableRow(label=name, specs=row.trained, index=len(rows)))
    cells["paper, case 1 / case 2"] = lambda spec, lb: f"{_paper(1, spec)} / {_paper(2, spec)}"
    cells["best baseline"] = lambda spec, lb: (
        f"{fmt_spread(result.baseline[lb][1])} ({result.baseline[lb][0]})"
    )
    cells["open-loop boustrophedon"] = lambda spec, lb: f"{result.boustrophedon[lb]:.1f}"
    rows += [TableRow(label=name, specs=result.specs) for name in list(cells)[len(rows) :]]

    def column(spec: str, lb: str) -> Column:
        return Column(header=f"test in {lb}", cell=lambda r: cells[r.label](spec, lb))

    columns = [column(s, lb) for s, lb in zip(result.specs, result.labels, strict=True)]
    return render_table1(rows, columns, first="trained on")


def own_rooms(result: Ceiling) -> list[dict[str, Any]]:
    """Each row in its own room(s), every seed: values, median, max, the paper's values.

    A specialist's value is its own room's; the generalist's the mean over every room (its
    paper values the paper's averages over them are not given: ``None``).
    """
    out = []
    for row in result.rows:
        if row.is_generalist:
            values = [float(np.mean([row.scores[lb][i] for lb in result.labels]))
                      for i in range(len(result.seeds))]  # fmt: skip
            papers: tuple[float | None, ...] = (None, None)
        else:
            values = list(row.scores[row.label])
            papers = (paper_pct(1, row.trained[0]), paper_pct(2, row.trained[0]))
        out.append({"label": f"{GENERALIST} (mean of all)" if row.is_generalist else row.label,
                    "values": values, "median": float(np.median(values)), "max": max(values),
                    "paper": papers})  # fmt: skip
    return out


def unreached(result: Ceiling) -> dict[int, list[tuple[str, float, float]]]:
    """Per paper case, the rooms whose paper value no controller (any row, any seed) reaches.

    ``(label, paper value, the best any controller scored there)``, in the rooms' order.
    """
    out: dict[int, list[tuple[str, float, float]]] = {1: [], 2: []}
    for spec, lb in zip(result.specs, result.labels, strict=True):
        best = max(v for row in result.rows for v in row.scores[lb])
        for case in (1, 2):
            paper = paper_pct(case, spec)
            if paper is not None and best < paper:
                out[case].append((lb, paper, best))
    return out


def ceiling_document(result: Ceiling, *, command: str = "") -> str:
    """``ceiling.md`` (templates/ceiling.md.j2): what the matrix is, its settings, the matrix."""
    generalist = next((row.runs[0].config for row in result.rows if row.is_generalist), None)
    papered = [s for s in result.specs if paper_pct(1, s) is not None]
    return render("ceiling.md.j2", {
        "own": own_rooms(result), "unreached": unreached(result), "papered": len(papered),
        "seed_list": result.seeds,
        "config": result.config, "seeds": len(result.seeds), "generalist": generalist,
        "table": result.table, "baselines": _core.BASELINES, "csv": CEILING_CSV,
        "runs": len(result.rows) * len(result.seeds), "trained": result.trained,
        "history": _history_seconds(result), "seconds": result.seconds,
        "version": _core.__version__, "model_version": _core.MODEL_VERSION, "command": command,
    })  # fmt: skip


def _history_seconds(result: Ceiling) -> float:
    """The optimisation time the runs' ``history.csv`` files record (0 without run folders)."""
    return runs.history_seconds(
        run.out_dir for row in result.rows for run in row.runs if run.out_dir is not None
    )


def ceiling_csv(result: Ceiling) -> str:
    """``ceiling.csv``: one row per (matrix row or reference, test room)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CEILING_FIELDS)

    def put(kind: str, trained: str, spec: str, values: Sequence[float], note: str = "") -> None:
        mean, half = mean_ci(values) if values else (math.nan, math.nan)
        median, top = (float(np.median(values)), max(values)) if values else (math.nan, math.nan)
        w.writerow([
            kind, trained, room_label(spec), spec, repr(median), repr(float(top)), repr(mean),
            "" if math.isnan(half) else repr(half), len(values),
            ";".join(repr(float(v)) for v in values), note,
        ])  # fmt: skip

    for row in result.rows:
        kind = GENERALIST if row.is_generalist else "specialist"
        trained = ";".join(row.trained)
        for spec, lb in zip(result.specs, result.labels, strict=True):
            put(kind, trained, spec, row.scores[lb])
    for spec, lb in zip(result.specs, result.labels, strict=True):
        for case in (1, 2):
            v = paper_pct(case, spec)
            put(f"paper-case{case}", "", spec, [] if v is None else [v])
        name, values = result.baseline[lb]
        put("best-baseline", "", spec, values, name)
        put("boustrophedon", "", spec, [result.boustrophedon[lb]])
    return buf.getvalue()
