"""Table 1: its rows and columns, the one Markdown renderer, a run's ``table.md`` / ``.csv``.

Every Table 1 is rendered by :func:`render_table1`: a run's table (:func:`format_table`,
``table.md``, ``aemrs eval``) and the across-seeds table of ``aemrs reproduce`` share its
room column, average rows (labelled ``AVERAGE``) and the paper's columns
(:func:`paper_column`).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.runs.files import TABLE_CSV, TABLE_MD, atomic_write_text
from aemrs.scoring.paper import paper_average, paper_pct
from aemrs.scoring.trials import RoomTest, room_labels

__all__ = [
    "AVERAGE",
    "TABLE_FIELDS",
    "Column",
    "TableRow",
    "format_table",
    "paper_column",
    "render_table1",
    "room_rows",
    "tables_csv",
    "write_tables",
]

AVERAGE = "average"
"""The label of the row (and key of the column) that averages the rooms' values."""

TABLE_FIELDS = (
    "room",
    "spec",
    "mean_pct",
    "std_pct",
    "min_pct",
    "max_pct",
    "trials",
    "test_seed",
    "paper_pct",
)


@dataclass(frozen=True, kw_only=True)
class TableRow:
    """A row of a Table 1: one room (``index`` = its position among the rooms) or an average.

    ``specs`` are the rooms the row covers: the room itself, or the rooms averaged.
    """

    label: str
    specs: tuple[str, ...]
    index: int | None = None

    @property
    def is_average(self) -> bool:
        """True for an average row."""
        return self.index is None


@dataclass(frozen=True, kw_only=True)
class Column:
    """A column of a Table 1: its header and the cell text of each row."""

    header: str
    cell: Callable[[TableRow], str]


def room_rows(
    specs: Sequence[str], averages: Sequence[tuple[str, Sequence[str]]] = ()
) -> list[TableRow]:
    """One row per room spec, then one per ``(label, specs averaged)`` in ``averages``.

    The rooms' labels are ``room_labels(specs)``: distinct for distinct specs.
    """
    labels = room_labels(specs)
    rows = [TableRow(label=labels[s], specs=(s,), index=i) for i, s in enumerate(specs)]
    rows += [TableRow(label=label, specs=tuple(group)) for label, group in averages]
    return rows


def paper_column(case: int) -> Column:
    """The paper's Table 1 values of ``case``: per room, and the mean of an average row's."""

    def cell(row: TableRow) -> str:
        value = paper_average(case, row.specs)
        return "" if value is None else f"{value:.1f}"

    return Column(header=f"paper case {case}", cell=cell)


def render_table1(
    rows: Sequence[TableRow], columns: Sequence[Column], *, title: str = "", first: str = "room"
) -> str:
    """The one Markdown renderer of Table 1: the room column (header ``first``), ``columns``."""
    head = [first, *(c.header for c in columns)]
    lines = [f"**{title}**", ""] if title else []
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        lines.append("| " + " | ".join([row.label, *(c.cell(row) for c in columns)]) + " |")
    return "\n".join(lines) + "\n"


def format_table(tests: Sequence[RoomTest], *, case: int | None = None, title: str = "") -> str:
    """Format a Markdown table of exploration % (mean ± sd over the trials), paper beside it.

    One row per test and an ``average`` row (the mean of the rooms' means); the paper's
    column of ``case`` when the rooms have paper values.
    """
    k = tests[0].fitness.size if tests else 0
    specs = [t.spec for t in tests]
    rows = room_rows(specs, [(AVERAGE, specs)] if tests else [])

    def mean(row: TableRow) -> str:
        if row.is_average:
            return f"{np.mean([t.mean_pct for t in tests]):.1f}"
        t = tests[row.index or 0]
        return f"{t.mean_pct:.1f} ± {t.std_pct:.1f}"

    def extreme(pick: Callable[[np.ndarray], Any]) -> Callable[[TableRow], str]:
        def cell(row: TableRow) -> str:
            return "" if row.is_average else f"{100 * pick(tests[row.index or 0].fitness):.1f}"

        return cell

    columns = [
        Column(header=f"exploration % (mean ± sd, {k} trials)", cell=mean),
        Column(header="min", cell=extreme(np.min)),
        Column(header="max", cell=extreme(np.max)),
    ]
    if case is not None and any(paper_pct(case, t.spec) is not None for t in tests):
        columns.append(paper_column(case))
    return render_table1(rows, columns, title=title)


def tables_csv(tests: Sequence[RoomTest]) -> str:
    """CSV text: one row per room (percentages)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TABLE_FIELDS)
    for t in tests:
        w.writerow(
            [
                t.label,
                t.spec,
                repr(t.mean_pct),
                repr(t.std_pct),
                repr(100 * float(t.fitness.min())),
                repr(100 * float(t.fitness.max())),
                t.fitness.size,
                t.test_seed,
                "" if t.paper is None else t.paper,
            ]
        )
    return buf.getvalue()


def write_tables(
    out_dir: str | os.PathLike[str], tests: Sequence[RoomTest], *, case: int | None = None
) -> None:
    """Write ``table.csv`` and ``table.md`` into ``out_dir``, atomically."""
    atomic_write_text(Path(out_dir) / TABLE_CSV, tables_csv(tests))
    atomic_write_text(Path(out_dir) / TABLE_MD, format_table(tests, case=case))
