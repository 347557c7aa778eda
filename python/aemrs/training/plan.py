"""What the runner needs of a run, strategy by strategy: its stages and its episodes.

:func:`plan_of` turns a run config into a :class:`RunPlan`: the strategy, the stages (the
rooms each generation is scored in, in order) and an evaluator of a generation.

* A GA or random-search run (``TrainConfig``, its ``strategy``): one stage per schedule
  entry, one room each; generation
  ``g`` is one ``_core.Evaluation`` per trial ``t`` on ``derive(seed, EVAL, g, t)``, its
  random individuals begun early (``training/evaluation.py``); the GA step draws from
  ``generator(seed, GA, g)``.
* A CMA-ES run (``CmaConfig``): one stage of all its rooms; a candidate's fitness is the
  mean over the rooms ``r`` and trials ``t`` of ``evaluate`` on ``derive(seed, CMAES, 2, g,
  r)`` (trial ``t > 0``: ``derive(seed, CMAES, 2, g, r, t)``), summed in that order.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.cma import CmaConfig, CmaES
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.ga import GA
from aemrs.evolve.random_search import RandomSearch
from aemrs.evolve.strategy import Strategy
from aemrs.scoring.trials import room_labels
from aemrs.sim import seeding
from aemrs.sim.rooms import room_label
from aemrs.training.evaluation import EvaluationAhead, Streams

__all__ = ["RunConfig", "RunPlan", "StagePlan", "plan_of"]

RunConfig = TrainConfig | CmaConfig
"""A run's config: a GA run's or a CMA-ES run's."""


@dataclass(frozen=True, kw_only=True)
class StagePlan:
    """A stretch of generations scored in the same rooms."""

    rooms: tuple[str, ...]
    label: str
    """The history's ``room``: ``"Room 1"``, or ``"Rooms 1,2,3"`` for several."""
    start: int
    generations: int


class Evaluator(Protocol):
    """A run's episodes: a generation's fitness, its seeds and its GA stream."""

    def streams(self, g: int) -> tuple[tuple[int, ...], np.random.Generator | None]:
        """Generation ``g``'s simulator seeds (of its first room) and its strategy stream."""
        ...

    def rest(
        self, g: int, population: npt.NDArray[np.float64], room: _core.Room
    ) -> Callable[[], npt.NDArray[np.float64]]:
        """Start evaluating generation ``g``; the returned function joins it."""
        ...

    def begin(self, g: int, rows: npt.NDArray[np.float64]) -> None:
        """Start evaluating generation ``g``'s last ``rows`` early."""
        ...


@dataclass(frozen=True, kw_only=True)
class RunPlan:
    """A run as the runner drives it."""

    config: RunConfig
    strategy: Strategy[Any]
    stages: tuple[StagePlan, ...]
    best_config: dict[str, Any]
    """What ``best.json`` records as the genome's config."""

    @property
    def generations(self) -> int:
        """Generations over all stages."""
        return sum(s.generations for s in self.stages)

    @property
    def elites(self) -> int:
        """How many of each generation's best the run keeps for the ``retest`` hand-on.

        A GA or random-search run's ``ga.elites``; none for CMA-ES.
        """
        return self.config.ga.elites if isinstance(self.config, TrainConfig) else 0

    def stage_of(self, g: int) -> int:
        """The index of the stage generation ``g`` is in."""
        for i, s in enumerate(self.stages):
            if g < s.start + s.generations:
                return i
        raise ValueError(f"generation {g} is beyond the run's {self.generations}")

    def stage_start(self, stage: int) -> int:
        """The first generation of stage ``stage``."""
        return self.stages[stage].start

    def evaluator(self, rooms: dict[str, _core.Room], threads: int | None) -> Evaluator:
        """The run's episodes in ``rooms`` (spec -> Room)."""
        if isinstance(self.config, TrainConfig):
            return _GAEvaluator(self.config, rooms, threads)
        return _CmaEvaluator(self.config, rooms, threads)


def plan_of(config: RunConfig) -> RunPlan:
    """The plan of a GA or CMA-ES run."""
    if isinstance(config, TrainConfig):
        labels = room_labels(config.training_rooms)  # display names, distinct per room
        stages = tuple(
            StagePlan(rooms=(s.room,), label=labels[s.room], start=config.stage_start(i),
                      generations=s.generations)
            for i, s in enumerate(config.schedule)
        )  # fmt: skip
        strategy: Strategy[Any] = (
            GA(config.ga) if config.strategy == "ga" else RandomSearch(config.ga)
        )
        return RunPlan(
            config=config, strategy=strategy, stages=stages, best_config=config.to_dict()
        )
    label = "Rooms " + ",".join(room_label(s).removeprefix("Room ") for s in config.rooms)
    stage = StagePlan(rooms=config.rooms, label=label, start=0, generations=config.generations)
    strategy = CmaES(popsize=config.popsize, sigma0=config.sigma0, init_range=config.init_range)
    return RunPlan(
        config=config,
        strategy=strategy,
        stages=(stage,),
        best_config={"optimizer": strategy.name, **config.to_dict()},
    )


class _GAEvaluator:
    def __init__(
        self, config: TrainConfig, rooms: dict[str, _core.Room], threads: int | None
    ) -> None:
        self._streams = Streams(config.seed, config.trials)
        self._ahead = EvaluationAhead(config, rooms, self._streams, threads)

    def streams(self, g: int) -> tuple[tuple[int, ...], np.random.Generator | None]:
        return self._streams.of(g)

    def rest(
        self, g: int, population: npt.NDArray[np.float64], room: _core.Room
    ) -> Callable[[], npt.NDArray[np.float64]]:
        return self._ahead.rest(g, population, room, self._streams.of(g)[0])

    def begin(self, g: int, rows: npt.NDArray[np.float64]) -> None:
        self._ahead.begin(g, rows)


class _CmaEvaluator:
    def __init__(self, config: CmaConfig, rooms: dict[str, _core.Room], threads: int | None):
        self.config, self.threads = config, threads
        self.rooms = [rooms[spec] for spec in config.rooms]

    def _seed(self, g: int, r: int, t: int) -> int:
        # trial 0's stream is the one-trial run's
        return seeding.derive(self.config.seed, seeding.CMAES, 2, g, r, *([t] if t else []))

    def streams(self, g: int) -> tuple[tuple[int, ...], np.random.Generator | None]:
        return tuple(self._seed(g, 0, t) for t in range(self.config.trials)), None

    def rest(
        self, g: int, population: npt.NDArray[np.float64], room: _core.Room
    ) -> Callable[[], npt.NDArray[np.float64]]:
        c = self.config
        fit = np.zeros(len(population))
        for r, each in enumerate(self.rooms):
            for t in range(c.trials):
                fit += _core.evaluate(
                    population, each, seed=self._seed(g, r, t), threads=self.threads,
                    **c.episode_kwargs,
                )  # fmt: skip
        fit /= len(self.rooms) * c.trials
        return lambda: fit

    def begin(self, g: int, rows: npt.NDArray[np.float64]) -> None:
        raise ValueError("CMA-ES evaluates no rows early")
