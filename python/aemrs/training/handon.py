"""Which individual a run hands on to its test (``config.select``).

* ``last``: the best of the last generation (the paper's case 2);
* ``best-ever``: the best seen in the last schedule stage (earlier stages trained in other
  rooms and are not compared);
* ``best-of-run``: the best of all generations, each scored in its own generation's room
  (the paper's case 1, "the best individual of the 180 generations"): the history's highest
  ``best``, the earliest generation on a tie, its genome that generation's best;
* ``retest``: the last generation's ``ga.elites`` best (``RunState.last_elites``), each
  re-tested on ``RETEST_EPISODES`` episodes in the last generation's room with the run's
  episode settings; the highest mean is handed on (the better-ranked on a tie). Episode
  ``t`` runs on the simulator seed ``derive(seed, RETEST, t)``, the elite of rank ``e`` on
  the simulator's stream ``(that seed, e)``: keyed by the run's seed alone, so a resumed
  run re-tests exactly as an uninterrupted one.

Each returns ``(training fitness, generation, genome)`` of the individual handed on.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.config import RETEST_EPISODES, TrainConfig
from aemrs.sim import seeding
from aemrs.training.checkpoint import RunState
from aemrs.training.plan import RunPlan

__all__ = ["best_of_run", "hand_on", "retest_means", "retest_seeds"]


def hand_on(
    plan: RunPlan, state: RunState, rooms: dict[str, _core.Room], threads: int | None
) -> tuple[float, int, npt.NDArray[np.float64]]:
    """``(training fitness, generation, genome)`` of the individual ``plan.config`` hands on."""
    select = plan.config.select
    if select == "last":
        return state.last_best
    if select == "best-ever":
        return state.best_ever
    if select == "best-of-run":
        return best_of_run(state.history, state.generation_best)
    if select == "retest":
        assert isinstance(plan.config, TrainConfig)
        fitness, elites = state.last_elites
        last = len(state.history) - 1
        room = rooms[plan.stages[plan.stage_of(last)].rooms[0]]
        e = int(np.argmax(retest_means(plan.config, elites, room, threads)))
        return float(fitness[e]), last, elites[e]
    raise ValueError(f"select: unknown {select!r}")


def best_of_run(
    history: list[dict[str, Any]], generation_best: list[npt.NDArray[np.float64]]
) -> tuple[float, int, npt.NDArray[np.float64]]:
    """The best of all generations: the history's highest ``best``, the earliest on a tie."""
    bests = np.array([float(row["best"]) for row in history])
    g = int(np.argmax(bests))
    return float(bests[g]), g, generation_best[g]


def retest_seeds(seed: int) -> tuple[int, ...]:
    """The simulator seeds of the re-test's ``RETEST_EPISODES`` episodes."""
    return tuple(seeding.derive(seed, seeding.RETEST, t) for t in range(RETEST_EPISODES))


def retest_means(
    config: TrainConfig,
    elites: npt.NDArray[np.float64],
    room: _core.Room,
    threads: int | None,
) -> npt.NDArray[np.float64]:
    """Each elite's mean fitness over the re-test's episodes in ``room`` (summed in order)."""
    total = np.zeros(len(elites))
    for s in retest_seeds(config.seed):
        total += _core.evaluate(elites, room, seed=s, threads=threads, **config.episode_kwargs)
    return total / RETEST_EPISODES
