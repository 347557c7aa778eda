"""The strategy interface: an optimiser as ``ask`` / ``tell`` over an explicit state.

The shape of evosax and evojax: a strategy holds only its settings; everything that changes
from one generation to the next is in its state, which ``init`` makes from the run's seed
and ``tell`` replaces. A runner (``aemrs.training.loop``) owns the rest: the episodes that
score a population, rooms, stages, checkpoints, history and the run folder.

One generation, as the runner drives it::

    population, state = strategy.ask(state)        # the population to evaluate
    state, ahead = strategy.prepare(state, rng)    # draws that need no fitness (may be none)
    fitness = evaluate(population)                 # the runner's episodes
    state = strategy.tell(state, fitness)          # the next generation's state

``prepare`` lets a strategy make its random choices while the simulator runs; ``ahead``
holds the next population's last rows when they are already known (the GA's new random
individuals), which the runner starts evaluating before ``tell``. ``rng`` is the
generation's stream (``seeding.generator(seed, GA, g)``); a strategy with its own stream in
its state ignores it.
"""

from __future__ import annotations

from collections.abc import Mapping
from contextlib import AbstractContextManager
from typing import Any, Protocol, TypeVar

import numpy as np
import numpy.typing as npt

__all__ = ["Strategy"]

S = TypeVar("S")


class Strategy(Protocol[S]):
    """An optimiser over GENOME_SIZE weights, higher fitness better."""

    name: str
    """What ``config.json`` names it by (``"ga"``, ``"random"``, ``"cma-es"``)."""

    def session(self) -> AbstractContextManager[None]:
        """What a run of this strategy runs inside (CMA-ES: one BLAS thread)."""
        ...

    def init(self, seed: int) -> S:
        """The state before generation 0, from the run's seed alone."""
        ...

    def ask(self, state: S) -> tuple[npt.NDArray[np.float64], S]:
        """The population to evaluate, ``(P, GENOME_SIZE)``, and the state that asked it."""
        ...

    def prepare(
        self, state: S, rng: np.random.Generator | None
    ) -> tuple[S, npt.NDArray[np.float64] | None]:
        """The step's draws that need no fitness; the next population's known last rows."""
        ...

    def tell(self, state: S, fitness: npt.NDArray[np.float64]) -> S:
        """The next generation's state from the asked population's fitness."""
        ...

    def save(self, state: S) -> dict[str, npt.NDArray[Any]]:
        """The arrays a checkpoint keeps of ``state`` (after a ``tell``)."""
        ...

    def load(self, seed: int, arrays: Mapping[str, npt.NDArray[Any]]) -> S:
        """The state ``save`` kept, exactly (ValueError or KeyError: not this strategy's)."""
        ...

    def elite_mean(self, fitness: npt.NDArray[np.float64], order: npt.NDArray[np.intp]) -> float:
        """The history's ``elite_mean``: the mean fitness of the individuals it breeds from."""
        ...
