"""Testing a controller in rooms: the paper's Table 1.

Trial ``j`` of a genome in a test room is
``rollout(genome, room, seed=seeding.test_seed(run_seed, room), index=j)`` (the stream is
keyed by the room's content, not by its position in the list of test rooms); all
``k`` trials are computed at once with ``evaluate(np.tile(genome, (k, 1)), room, seed=...)``
(bit-identical by the core's contract). Baseline ``b`` (position in ``aemrs.BASELINES``)
uses ``seeding.baseline_seed(run_seed, b, room)`` the same way.

Every Table 1 is rendered by :func:`render_table1`: a run's table (:func:`format_table`,
``table.md``, ``aemrs eval``) and the across-seeds table of ``aemrs reproduce`` share its
room column, average rows and the paper's columns (:func:`paper_column`).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core, seeding
from aemrs.config import (
    DEFAULT_FITNESS,
    DEFAULT_NOISE_MODEL,
    load_room,
    paper_average,
    paper_pct,
    room_label,
)

__all__ = [
    "TABLE_FIELDS",
    "Column",
    "RoomTest",
    "TableRow",
    "format_table",
    "paper_column",
    "render_table1",
    "room_labels",
    "room_rows",
    "tables_csv",
    "test_baseline",
    "test_genome",
    "write_tables",
]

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
class RoomTest:
    """The test trials of one controller in one room.

    ``fitness`` holds the ``k`` trials' Z_v / Z_max; ``mean`` and ``std`` (sample standard
    deviation, 0 for one trial) are in the same 0..1 units; ``paper`` is the paper's Table 1
    value in percent for the paper's cases in bundled rooms, else ``None``.
    """

    label: str
    room: _core.Room
    test_seed: int
    fitness: np.ndarray
    mean: float
    std: float
    paper: float | None = None
    spec: str = ""
    """The room spec: a bundled room number or the file path."""

    @property
    def mean_pct(self) -> float:
        """Mean exploration in percent."""
        return 100.0 * self.mean

    @property
    def std_pct(self) -> float:
        """Standard deviation of the exploration in percent."""
        return 100.0 * self.std


def room_labels(specs: Sequence[str]) -> dict[str, str]:
    """Room spec -> display label, distinct for distinct specs (labels are for display only).

    A label is ``room_label(spec)`` (``"Room 3"``, the file name); files whose names
    collide are named by their shortest distinct path tail (``a/x.toml``, ``b/x.toml``),
    and specs that still collide get `` (2)``, `` (3)`` in the order of their spec text.
    The result depends on the set of specs alone, not on their order.
    """
    unique = list(dict.fromkeys(specs))
    base = {s: room_label(s) for s in unique}
    out: dict[str, str] = {}
    for label in dict.fromkeys(base.values()):
        group = sorted(s for s in unique if base[s] == label)
        if len(group) == 1:
            out[group[0]] = label
            continue
        files = [s for s in group if not s.isdigit()]
        names = {s: label for s in group if s.isdigit()}
        depth = max((len(Path(s).parts) for s in files), default=1)
        for k in range(2, depth + 1):
            tails = {s: Path(*Path(s).parts[-k:]).as_posix() for s in files}
            if len(set(tails.values())) == len(files):
                names |= tails
                break
        seen: dict[str, int] = {}
        for s in group:
            name = names.get(s, label)
            seen[name] = seen.get(name, 0) + 1
            out[s] = name if seen[name] == 1 else f"{name} ({seen[name]})"
    return out


def _summary(
    spec: str,
    room: _core.Room,
    seed: int,
    fit: np.ndarray,
    paper: float | None,
    label: str | None = None,
) -> RoomTest:
    fit = np.asarray(fit, dtype=np.float64)
    std = float(np.std(fit, ddof=1)) if fit.size > 1 else 0.0
    return RoomTest(
        label=room_label(spec) if label is None else label,
        room=room,
        test_seed=seed,
        fitness=fit,
        mean=float(np.mean(fit)),
        std=std,
        paper=paper,
        spec=spec,
    )


def _check_test(trials: object, seed: object, case: object) -> None:
    """ArgumentError naming ``trials``, ``seed`` or ``case`` if one is bad."""
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise _core.ArgumentError(f"trials: expected an integer >= 1, got {trials!r}")
    seeding.check_seed(seed)
    if case not in (None, 1, 2) or isinstance(case, bool):
        raise _core.ArgumentError(f"case: expected 1, 2 or None, got {case!r}")


def test_genome(
    genome: npt.ArrayLike,
    rooms: Sequence[str],
    *,
    trials: int,
    seed: int,
    steps: int = 1000,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    fitness: str = DEFAULT_FITNESS,
    case: int | None = None,
    threads: int | None = None,
    loaded: Mapping[str, _core.Room] | None = None,
) -> tuple[RoomTest, ...]:
    """Test ``genome`` with ``trials`` episodes in each room spec of ``rooms``.

    Args:
        genome: the (GENOME_SIZE,) controller.
        rooms: room specs (bundled room numbers or TOML paths); each room's test stream
            depends on the room alone, so any subset or order gives the same rows.
        trials: episodes per room (k).
        seed: the run seed the test seeds derive from.
        steps: steps per episode.
        noise: sensor noise on or off.
        noise_model: how the noise enters a reading (``aemrs.NOISE_MODELS``).
        fitness: the fitness reading (``aemrs.FITNESS_RULES``).
        case: 1 or 2 to attach the paper's Table 1 values, else None.
        threads: evaluate's worker threads (results do not depend on it).
        loaded: rooms already loaded (spec -> Room, e.g. a run's checked world); the
            others are loaded from their specs.

    """
    _check_test(trials, seed, case)
    g = np.asarray(genome, dtype=np.float64).reshape(1, -1)
    labels = room_labels(rooms)
    out = []
    for spec in rooms:
        room = loaded[spec] if loaded is not None and spec in loaded else load_room(spec)
        test_seed = seeding.test_seed(seed, room)
        fit = _core.evaluate(
            np.tile(g, (trials, 1)),
            room,
            steps=steps,
            seed=test_seed,
            noise=noise,
            noise_model=noise_model,
            fitness=fitness,
            threads=threads,
        )
        out.append(_summary(spec, room, test_seed, fit, paper_pct(case, spec), labels[spec]))
    return tuple(out)


def test_baseline(
    name: str,
    rooms: Sequence[str],
    *,
    trials: int,
    seed: int,
    steps: int = 1000,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    fitness: str = DEFAULT_FITNESS,
) -> tuple[RoomTest, ...]:
    """Test the scripted baseline ``name`` (one of ``aemrs.BASELINES``) like a genome."""
    _check_test(trials, seed, None)
    if name not in _core.BASELINES:
        raise _core.ArgumentError(
            f"baseline: expected one of {', '.join(_core.BASELINES)}, got {name!r}"
        )
    b = list(_core.BASELINES).index(name)
    labels = room_labels(rooms)
    out = []
    for spec in rooms:
        room = load_room(spec)
        test_seed = seeding.baseline_seed(seed, b, room)
        fit = np.array(
            [
                _core.rollout_baseline(
                    name,
                    room,
                    steps=steps,
                    seed=test_seed,
                    index=j,
                    noise=noise,
                    noise_model=noise_model,
                    fitness=fitness,
                ).fitness
                for j in range(trials)
            ]
        )
        out.append(_summary(spec, room, test_seed, fit, None, labels[spec]))
    return tuple(out)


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
    rows = room_rows(specs, [("average", specs)] if tests else [])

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
    from aemrs.runs import TABLE_CSV, TABLE_MD, atomic_write_text

    atomic_write_text(Path(out_dir) / TABLE_CSV, tables_csv(tests))
    atomic_write_text(Path(out_dir) / TABLE_MD, format_table(tests, case=case))


test_genome.__test__ = False  # type: ignore[attr-defined]  # not a pytest test
test_baseline.__test__ = False  # type: ignore[attr-defined]
