"""One reading's statistics: case 1, case 2 and the baselines per seed and room, summarised.

:func:`summarise` (pure, over the per-seed scores) gives the means with 95 % CIs, the paired
tests, the distances to the paper and the verdicts; ``reproduce`` and ``results`` both use it,
so a result read back from its files is the one computed when it ran.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from aemrs import _core
from aemrs.evolve.config import TrainConfig
from aemrs.experiments.report import macro, render
from aemrs.experiments.stats import fmt_ci, fmt_p, mean_ci, no_test, paired_t_test
from aemrs.scoring.paper import paper_pct
from aemrs.scoring.table import AVERAGE, Column, TableRow, paper_column, render_table1, room_rows
from aemrs.scoring.trials import room_labels
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import bundled_ref, load_room, room_id

if TYPE_CHECKING:
    pass


__all__ = [
    "CASES",
    "UNSEEN",
    "UNSEEN_ROOMS",
    "ReadingResult",
    "ReproduceResult",
    "unseen_rooms",
    "verdict",
]

CASES = ("case1", "case2")
"""Key of the six-room average in ``ReadingResult.tests`` / ``averages``."""


UNSEEN = "rooms 4-6"
"""Key of the rooms 4-6 average (the rooms neither case trains in)."""


UNSEEN_ROOMS = (4, 5, 6)


@dataclass(frozen=True, kw_only=True)
class ReadingResult:
    """Table 1 under one fitness reading: per-seed scores and the tests.

    ``scores[controller][room][i]`` is the exploration % for ``seeds[i]``; controllers are
    ``"case1"``, ``"case2"`` and the baselines' names, a room is its content key
    (``train.room_id``; ``rooms`` in the order of ``specs``, ``names`` their display labels,
    ``"Room 3"``). ``averages[key][controller]`` is the per-seed average over the six rooms
    (``key = AVERAGE``) or rooms 4-6 (``key = UNSEEN``). ``tests`` maps a room key,
    ``AVERAGE`` or ``UNSEEN`` to (t, one-sided p case 1 > case 2, two-sided p);
    ``distance[case]`` is the mean over the rooms of ``|mean across seeds - paper|``.
    """

    fitness: str
    seeds: tuple[int, ...]
    specs: tuple[str, ...]
    rooms: tuple[str, ...]
    scores: dict[str, dict[str, list[float]]]
    averages: dict[str, dict[str, list[float]]]
    tests: dict[str, tuple[float, float, float]]
    distance: dict[int, float]
    configs: dict[int, TrainConfig]
    """Each case's config with the first seed (the template of every seed's run)."""
    table: str
    run_dirs: dict[str, list[Path]]
    """``case -> run directory per seed``."""
    trained: int
    """How many of the runs trained (new or resumed) rather than being reused finished."""
    names: dict[str, str] = dataclasses.field(default_factory=dict)
    """Room key -> display label (``evaluation.room_labels`` of ``specs``)."""

    def summary(self, controller: str, key: str = AVERAGE) -> tuple[float, float]:
        """Mean across seeds and 95 % CI half-width of ``averages[key][controller]``."""
        return mean_ci(self.averages[key][controller])


@dataclass(frozen=True, kw_only=True)
class ReproduceResult:
    """``reproduce`` across readings: ``readings[fitness]`` in the order run."""

    seeds: tuple[int, ...]
    fitness: tuple[str, ...]
    readings: dict[str, ReadingResult]
    table: str
    """``reproduce.md``: every reading's table and verdict lines."""
    out_dir: Path | None


def unseen_rooms(specs: Sequence[str]) -> tuple[str, ...]:
    """The test rooms of ``specs`` numbered 4-6 (any bundled set): neither case trains there."""
    return tuple(s for s in specs if (ref := bundled_ref(s)) and ref[1] in UNSEEN_ROOMS)


def _summarise(
    *,
    fitness: str,
    seeds: tuple[int, ...],
    specs: tuple[str, ...],
    scores: dict[str, dict[str, list[float]]],
    configs: dict[int, TrainConfig],
    run_dirs: dict[str, list[Path]],
    trained: int,
) -> ReadingResult:
    """Averages, tests, distances and the table from the per-seed scores of one reading.

    ``scores[controller]`` is keyed by room key (``_room_keys(specs)``).
    """
    names = (*CASES, *_core.BASELINES)
    key_of = _room_keys((*specs, *unseen_rooms(specs)))
    keys = tuple(dict.fromkeys(key_of[s] for s in specs))
    unseen = tuple(key_of[s] for s in unseen_rooms(specs))
    averages = {
        AVERAGE: {n: _mean_over(scores[n], keys) for n in names},
        UNSEEN: {n: _mean_over(scores[n], unseen) for n in names},
    }
    tests = {k: paired_t_test(scores["case1"][k], scores["case2"][k]) for k in keys}
    for key in (AVERAGE, UNSEEN):
        tests[key] = paired_t_test(averages[key]["case1"], averages[key]["case2"])
    distance = {
        case: float(
            np.mean(
                [abs(mean_ci(scores[f"case{case}"][key_of[s]])[0] - _paper(case, s)) for s in specs]
            )
        )
        for case in (1, 2)
    }
    partial = ReadingResult(
        fitness=fitness,
        seeds=seeds,
        specs=specs,
        rooms=keys,
        scores=scores,
        averages=averages,
        tests=tests,
        distance=distance,
        configs=configs,
        table="",
        run_dirs=run_dirs,
        trained=trained,
        names={key_of[s]: label for s, label in room_labels(specs).items()},
    )
    return _with_table(partial)


def _room_keys(specs: Sequence[str]) -> dict[str, str]:
    """Room spec -> its content key (``train.room_id``) as the room is now."""
    return {s: room_id(load_room(s)) for s in dict.fromkeys(specs)}


def _paper(case: int, spec: str) -> float:
    value = paper_pct(case, spec)
    if value is None:
        raise ConfigError(f"room {spec}: the paper's Table 1 has no value for it")
    return value


def _mean_over(per_room: Mapping[str, list[float]], keys: Sequence[str]) -> list[float]:
    return [float(x) for x in np.mean([per_room[k] for k in keys], axis=0)]


def _tables(
    seeds: Sequence[int], readings: Sequence[str], results: Mapping[str, ReadingResult]
) -> str:
    """``reproduce.md``: every reading's section under one heading (templates/reproduce.md.j2)."""
    tables = [results[f].table for f in readings]
    return render("reproduce.md.j2", {"seeds": seeds, "readings": readings, "tables": tables})


def _display(name: str) -> str:
    return f"case {name[-1]}" if name in CASES else name


def _verdict_numbers(result: ReadingResult, key: str) -> dict[str, object]:
    """What the verdict line on ``key`` says (templates/verdict.md.j2's ``verdict``)."""
    t, one, two = result.tests[key]
    return {
        "average": key == AVERAGE,
        "c1": float(np.mean(result.averages[key]["case1"])),
        "c2": float(np.mean(result.averages[key]["case2"])),
        "significant": not math.isnan(one) and one < 0.05,
        "why": no_test(len(result.seeds)),
        "t": t,
        "one": fmt_p(one),
        "two": fmt_p(two),
        "n": len(result.seeds),
    }


def verdict(result: ReadingResult, key: str) -> str:
    """One line: does case 1 beat case 2 on ``key`` (``AVERAGE`` or ``UNSEEN``) at 5 %?"""
    return str(macro("verdict.md.j2", "verdict")(_verdict_numbers(result, key)))


def _with_table(r: ReadingResult) -> ReadingResult:
    names = (*CASES, *_core.BASELINES)
    rows = room_rows(r.specs, [(AVERAGE, r.specs), (UNSEEN, unseen_rooms(r.specs))])

    def key(row: TableRow) -> str:  # a room row's room key, or the average's key
        return row.label if row.is_average else r.rooms[row.index or 0]

    def controller(name: str) -> Column:
        def cell(row: TableRow) -> str:  # per-seed values: a room's scores or an average
            if row.is_average:
                return fmt_ci(r.averages[row.label][name])
            return fmt_ci(r.scores[name][key(row)])

        return Column(header=_display(name), cell=cell)

    columns = [
        *(controller(n) for n in names),
        paper_column(1),
        paper_column(2),
        Column(header="p (case 1 > case 2)", cell=lambda row: fmt_p(r.tests[key(row)][1])),
    ]
    text = render("reading.md.j2", {
        "fitness": r.fitness, "seeds": r.seeds, "test_trials": r.configs[1].test_trials,
        "no_test": no_test(len(r.seeds)), "table": render_table1(rows, columns).rstrip("\n"),
        "distance": r.distance, "average": _verdict_numbers(r, AVERAGE),
        "unseen": _verdict_numbers(r, UNSEEN),
    })  # fmt: skip
    return dataclasses.replace(r, table=text)


def _csv(results: Mapping[str, ReadingResult]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["fitness", "controller", "room", "room_key", "seed", "exploration_pct"])
    for f, r in results.items():
        for n, per_room in r.scores.items():
            for k in r.rooms:
                for s, v in zip(r.seeds, per_room[k], strict=True):
                    w.writerow([f, n, r.names[k], k, s, repr(v)])
    return buf.getvalue()
