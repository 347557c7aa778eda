"""The random-search control as a strategy (``aemrs.evolve.strategy``).

Each generation is ``population`` genomes drawn from the GA's initial distribution (genes
uniform in ``[-init_range, init_range]``), whatever the fitness told. Generation 0 is the
GA's first generation (``generator(seed, INIT)``, the same genomes, scored on the same
streams); generation ``g > 0`` is drawn from its own stream ``generator(seed, RANDOM, g)``,
individual ``i`` its row ``i`` (the same genome whatever the population above ``i``). So
every genome is keyed by (run, generation, individual), and a run resumes from its
generation count. (A stream per individual, ``generator(seed, RANDOM, g, i)``, would cost
10-25 ms per generation of 200 in numpy's seeding, about as much as the generation's
episodes.) Over ``G``
generations it evaluates ``population x G`` genomes, the GA's budget (36 000 for the
paper's case 2, 200 x 180); the runner scores each as it scores a GA generation (one
episode in the generation's training room unless ``trials``), and a random-search run hands
on the best of them all (``select`` ``best-of-run`` by default).

``prepare`` draws the next generation: the runner evaluates all of it early.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.config import GAConfig
from aemrs.evolve.ga import random_population
from aemrs.sim import seeding

__all__ = ["RandomSearch", "RandomState", "random_generation"]


def random_generation(
    seed: int, g: int, config: GAConfig, genes: int = _core.GENOME_SIZE
) -> npt.NDArray[np.float64]:
    """Generation ``g``'s ``(population, genes)`` genomes (generation 0: the GA's first)."""
    rng = seeding.generator(seed, *((seeding.INIT,) if g == 0 else (seeding.RANDOM, g)))
    return random_population(rng, config.population, init_range=config.init_range, genes=genes)


@dataclass(frozen=True, slots=True)
class RandomState:
    """A random search between generations: the generation asked next and its genomes."""

    seed: int
    generation: int
    population: npt.NDArray[np.float64]
    following: npt.NDArray[np.float64] | None = None
    """The next generation's genomes, once ``prepare`` drew them."""


class RandomSearch:
    """Random search: every generation drawn afresh from the GA's initial distribution."""

    name = "random"

    def __init__(self, config: GAConfig, genes: int = _core.GENOME_SIZE) -> None:
        self.config, self.genes = config, genes

    def session(self) -> contextlib.AbstractContextManager[None]:
        """Nothing to set up."""
        return contextlib.nullcontext()

    def _state(self, seed: int, g: int) -> RandomState:
        return RandomState(seed, g, random_generation(seed, g, self.config, self.genes))

    def init(self, seed: int) -> RandomState:
        """Generation 0's genomes."""
        return self._state(seed, 0)

    def ask(self, state: RandomState) -> tuple[npt.NDArray[np.float64], RandomState]:
        """The generation's genomes."""
        return state.population, state

    def prepare(
        self, state: RandomState, rng: np.random.Generator | None
    ) -> tuple[RandomState, npt.NDArray[np.float64]]:
        """The next generation, drawn now (it needs no fitness): all of it evaluated early."""
        following = random_generation(state.seed, state.generation + 1, self.config, self.genes)
        return RandomState(state.seed, state.generation, state.population, following), following

    def tell(self, state: RandomState, fitness: npt.NDArray[np.float64]) -> RandomState:
        """The next generation (the fitness changes nothing)."""
        if state.following is None:
            return self._state(state.seed, state.generation + 1)
        return RandomState(state.seed, state.generation + 1, state.following)

    def save(self, state: RandomState) -> dict[str, npt.NDArray[Any]]:
        """The generation asked next."""
        return {"random_generation": np.array(state.generation, dtype=np.int64)}

    def load(self, seed: int, arrays: Mapping[str, npt.NDArray[Any]]) -> RandomState:
        """The saved generation, drawn again (KeyError: not a random search's checkpoint)."""
        g = int(arrays["random_generation"])
        if g < 0:
            raise ValueError(f"random_generation {g}")
        return self._state(seed, g)

    def elite_mean(self, fitness: npt.NDArray[np.float64], order: npt.NDArray[np.intp]) -> float:
        """The mean fitness of the generation's best ``elites`` (as the GA's history)."""
        return float(np.mean(fitness[order[: self.config.elites]]))
