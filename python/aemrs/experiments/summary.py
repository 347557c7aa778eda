"""A sweep's summary, pure over its runs' score table: ``summary.csv``, ``summary.md``.

Per grid cell and test room the seeds' scores (:class:`CellSummary`, :func:`cell_summaries`),
``summary.csv`` and ``summary.md`` (its prose ``templates/sweep.md.j2``); :func:`cell_name`,
a cell's folder.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.report import render
from aemrs.experiments.spec import SweepSpec, fmt_value, key_of
from aemrs.experiments.stats import ci_note, fmt_mean_ci, mean_ci
from aemrs.scoring.scores import RunScores, ScoreTable, score_table
from aemrs.scoring.table import AVERAGE, Column, TableRow, render_table1
from aemrs.scoring.trials import room_labels
from aemrs.sim.errors import ConfigError

__all__ = [
    "AVERAGE",
    "CellSummary",
    "cell_name",
    "cell_summaries",
    "summarise",
    "summary_csv",
    "summary_markdown",
]


def cell_name(cell: Sequence[tuple[str, Any]]) -> str:
    """The folder of a grid cell: its values joined by commas (safe characters only)."""
    return re.sub(r"[^A-Za-z0-9._,=:+-]", "_", ",".join(fmt_value(v) for _, v in cell))


@dataclass(frozen=True, kw_only=True)
class CellSummary:
    """One grid cell and experiment: per test room (and ``AVERAGE``) the per-seed scores.

    Rooms are keyed by their content key (``keys``, ``train.room_id``, as the runs'
    ``config.json`` records it), never by a label: two rooms with one file name are two
    rooms, two files with one content are one. ``names`` gives each key its display name
    (distinct across the sweep, ``evaluation.room_labels``).
    """

    cell: tuple[tuple[str, Any], ...]
    experiment: str
    seeds: tuple[int, ...]
    specs: tuple[str, ...]
    keys: tuple[str, ...]
    """The test rooms' content keys, each once, in the order of ``specs``."""
    names: dict[str, str]
    """Room key -> display name."""
    scores: dict[str, list[float]]
    """Room key (or ``AVERAGE``) -> exploration % per seed, in seed order."""

    @property
    def name(self) -> str:
        """``"<cell> <experiment>"``, e.g. ``"one-point,centre case1"``."""
        values = ",".join(fmt_value(v) for _, v in self.cell)
        return f"{values} {self.experiment}" if values else self.experiment

    def label(self, key: str) -> str:
        """The display name of room ``key`` (``AVERAGE`` for the average)."""
        return self.names.get(key, key)

    def ci(self, key: str) -> tuple[float, float]:
        """Mean and 95 % CI half-width of ``scores[key]`` across seeds."""
        return mean_ci(self.scores[key])


def summarise(planned: Sequence[PlannedRun], out_dir: str | Path) -> tuple[CellSummary, ...]:
    """Every run's scores read (the score table), summarised (:func:`cell_summaries`).

    Raises:
        ConfigError: as :func:`cell_summaries`, or a malformed run file (named).

    """
    out = Path(out_dir)
    return cell_summaries(planned, score_table(out / run.key for run in planned), where=out)


def cell_summaries(
    planned: Sequence[PlannedRun], table: ScoreTable, *, where: Path
) -> tuple[CellSummary, ...]:
    """The scores per grid cell and experiment, keyed by room: pure over ``table``.

    ``table`` holds one run per run of ``planned``, in its order. A room is its content key
    as the run recorded it; the average is each seed's mean over the cell's distinct rooms.

    Raises:
        ConfigError: a run has not finished; the runs of a cell were tested in rooms of
            different contents (``where``: the sweep folder the message names).

    """
    groups: dict[tuple[Any, ...], list[tuple[PlannedRun, RunScores]]] = {}
    for run, tested in zip(planned, table.runs, strict=True):
        groups.setdefault((run.cell, run.experiment), []).append((run, tested))
    found = []
    first_spec: dict[str, str] = {}  # room key -> the spec that names it
    for (cell, experiment), members in groups.items():
        specs = members[0][0].config.test_rooms
        per_key: dict[str, list[float]] = {}
        for _, tested in members:
            # one content, one room (its test stream is the same); ConfigError: not finished
            for key, score in tested.by_key().items():
                per_key.setdefault(key, []).append(score)
            for s in tested.scores or ():
                first_spec.setdefault(s.room, s.spec)
        if any(len(v) != len(members) for v in per_key.values()):
            raise ConfigError(
                f"{where}: the runs of {experiment} {cell_name(cell)} were tested in rooms "
                "of different contents"
            )
        seeds = tuple(run.seed for run, _ in members)
        found.append((cell, experiment, seeds, specs, per_key))
    labels = room_labels(list(first_spec.values()))
    names = {key: labels[spec] for key, spec in first_spec.items()}
    out = []
    for cell, experiment, seeds, specs, per_key in found:
        keys = tuple(per_key)
        scores = dict(per_key)
        scores[AVERAGE] = [float(x) for x in np.mean([per_key[k] for k in keys], axis=0)]
        summary = CellSummary(
            cell=cell, experiment=experiment, seeds=seeds, specs=specs, keys=keys,
            names={k: names[k] for k in keys}, scores=scores,
        )  # fmt: skip
        out.append(summary)
    return tuple(out)


def summary_csv(cells: Sequence[CellSummary], grid_keys: Sequence[str]) -> str:
    """``summary.csv``: one row per cell and room (and average), mean and CI half-width.

    ``room`` is the room's display name, ``room_key`` its content key (empty for the average).
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    head = ("experiment", "room", "room_key", "seeds", "mean_pct", "ci95_pct")
    w.writerow(["cell", *(key_of(k) for k in grid_keys), *head])
    for c in cells:
        values = dict(c.cell)
        for key, per_seed in c.scores.items():
            mean, half = mean_ci(per_seed)
            w.writerow(
                [
                    cell_name(c.cell),
                    *(fmt_value(values[k]) for k in grid_keys),
                    c.experiment,
                    c.label(key),
                    "" if key == AVERAGE else key,
                    len(per_seed),
                    repr(mean),
                    "" if math.isnan(half) else repr(half),
                ]
            )
    return buf.getvalue()


def summary_markdown(spec: SweepSpec, cells: Sequence[CellSummary]) -> str:
    """``summary.md``: per test room (and the average) one column per grid cell.

    Its prose is ``templates/sweep.md.j2``'s.
    """
    names = {k: c.label(k) for c in cells for k in c.keys}
    keys = tuple(names)
    rows = [TableRow(label=names[k], specs=(k,), index=i) for i, k in enumerate(keys)]
    rows.append(TableRow(label=AVERAGE, specs=keys))

    def column(c: CellSummary) -> Column:
        def cell(row: TableRow) -> str:
            key = AVERAGE if row.is_average else keys[row.index or 0]
            return fmt_mean_ci(*c.ci(key)) if key in c.scores else ""

        return Column(header=c.name, cell=cell)

    return render(
        "sweep.md.j2",
        {
            "cells": len(cells), "seeds": spec.seed_list, "ci_note": ci_note(len(spec.seed_list)),
            "grid": [(key_of(k), [fmt_value(v) for v in vs]) for k, vs in spec.grid],
            "fixed": [(key_of(k), fmt_value(v)) for k, v in spec.settings],
            "table": render_table1(rows, [column(c) for c in cells]).rstrip("\n"),
        },
    )  # fmt: skip
