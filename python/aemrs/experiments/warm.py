"""``aemrs ceiling --warm-start RUN_DIR``: the GA robots a ceiling run starts from.

Each given run folder is a finished run (GA or any other); its ``best.json`` genome is a
robot and its ``table.csv`` its test scores. For a ceiling run trained in rooms ``R``, the
robots are ranked by their mean test score over ``R`` (rooms matched by content key, so a
robot must have been tested in every room of ``R``), the best first, the earlier given first
on a tie; seed ``s`` starts from the robot of rank ``s mod n`` (its genome is CMA-ES's start
mean, ``CmaConfig.x0``): the best GA robot for seed 0, the next for seed 1, and so on.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from aemrs import runs
from aemrs.scoring.scores import read_scores
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room, room_id

__all__ = ["Robot", "ranked", "warm_start"]

Robot = tuple[Path, dict[str, float], tuple[float, ...]]
"""A run folder, its test score per room content key, its genome."""


def robots(run_dirs: Sequence[str | Path]) -> list[Robot]:
    """Each run folder's robot (ConfigError: not a finished run, or no ``best.json``)."""
    out = []
    for run in map(Path, run_dirs):
        got = read_scores(run)
        if got.scores is None:
            raise ConfigError(f"--warm-start {run}: the run has not finished")
        genome, _ = runs.load_genome(run / runs.BEST)
        out.append((run, {s.room: s.mean_pct for s in got.scores}, tuple(map(float, genome))))
    return out


def ranked(robots: Sequence[Robot], rooms: Sequence[str]) -> list[Robot]:
    """``robots`` best first by their mean test score over ``rooms`` (specs)."""
    keys = [room_id(load_room(spec)) for spec in rooms]

    def score(robot: Robot) -> float:
        run, scores, _ = robot
        missing = next((spec for spec, k in zip(rooms, keys, strict=True) if k not in scores),
                       None)  # fmt: skip
        if missing is not None:
            raise ConfigError(f"--warm-start {run}: the run was not tested in {missing}")
        return float(np.mean([scores[k] for k in keys]))

    values = [score(r) for r in robots]
    order = sorted(range(len(robots)), key=lambda i: (-values[i], i))
    return [robots[i] for i in order]


def warm_start(robots: Sequence[Robot], rooms: Sequence[str], seed: int) -> tuple[float, ...]:
    """The start mean of the run in ``rooms`` with ``seed`` (none: ``()``)."""
    if not robots:
        return ()
    best = ranked(robots, rooms)
    return best[seed % len(best)][2]
