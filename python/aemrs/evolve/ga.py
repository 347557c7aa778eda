"""The genetic algorithm's step as pure numpy functions (docs/domain.md §4).

Every function takes its randomness from an explicit ``numpy.random.Generator`` (in
training: ``seeding.generator(seed, seeding.GA, g)`` for generation ``g``), so one
generation's step depends only on the population, its fitness and that stream.

Layout of the next population (``paper`` scheme, defaults in brackets):

* rows ``0 .. E-1``: the elites [10], best first, copied unchanged;
* rows ``E .. E+E*K-1``: the children [100], ``K`` per elite in elite order, each elite
  crossed with ``K`` [10] partners drawn without replacement from the non-elite rest (the
  rest's ``K`` smallest of fresh uniform keys, in the order of their keys);
* the remaining rows [90]: new individuals uniform in ``[-r, r]``.

Every non-elite row is then mutated: each gene replaced, with probability
``mutation_rate``, by a new uniform value. The ``literal`` scheme keeps no elites: the
children come first and the rest is random. The draws are made in a fixed order (partners,
crossover, random individuals, mutation mask, mutation values).
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.config import GAConfig
from aemrs.sim import seeding

__all__ = [
    "GA",
    "Draws",
    "GAState",
    "breed",
    "crossover",
    "draw",
    "mutate",
    "next_generation",
    "random_population",
    "rank",
]

GENOME_SIZE: int = _core.GENOME_SIZE


def random_population(
    rng: np.random.Generator, n: int, *, init_range: float = 1.0, genes: int = GENOME_SIZE
) -> npt.NDArray[np.float64]:
    """``(n, genes)`` genomes uniform in ``[-init_range, init_range]``."""
    return rng.uniform(-init_range, init_range, size=(n, genes))


def rank(fitness: npt.ArrayLike) -> npt.NDArray[np.intp]:
    """Return the indices from best to worst; ties keep the lower index first (stable)."""
    f = np.asarray(fitness, dtype=np.float64)
    return np.argsort(-f, kind="stable")


def crossover(
    rng: np.random.Generator,
    first: npt.NDArray[np.float64],
    second: npt.NDArray[np.float64],
    kind: str = "uniform",
) -> npt.NDArray[np.float64]:
    """Cross rows pairwise: one child per pair.

    ``uniform``: each gene from either parent with p = 1/2; ``one-point``:
    ``first[:c]`` then ``second[c:]``, the cut ``c`` uniform in 1..genes-1.
    """
    n, genes = first.shape
    return np.where(_take_first(rng, n, genes, kind), first, second)


def _take_first(rng: np.random.Generator, n: int, genes: int, kind: str) -> npt.NDArray[np.bool_]:
    """``crossover``'s draws: where each of ``n`` children takes its first parent's gene."""
    if kind == "uniform":
        return rng.random((n, genes)) < 0.5
    if kind == "one-point":
        cuts = rng.integers(1, genes, size=n) if genes > 1 else np.zeros(n, dtype=np.int64)
        return np.arange(genes)[None, :] < cuts[:, None]
    raise ValueError(f"crossover: unknown kind {kind!r}")


def mutate(
    rng: np.random.Generator,
    genomes: npt.NDArray[np.float64],
    rate: float,
    *,
    init_range: float = 1.0,
) -> npt.NDArray[np.float64]:
    """Replace each gene with probability ``rate`` by a new uniform value (a new array)."""
    out = genomes.copy()
    _mutate_in_place(rng, out, rate, init_range)
    return out


def next_generation(
    population: npt.ArrayLike,
    fitness: npt.ArrayLike,
    rng: np.random.Generator,
    config: GAConfig,
) -> npt.NDArray[np.float64]:
    """Breed the next population from an evaluated one (see the module docstring).

    Args:
        population: ``(P, genes)`` float64 genomes, ``P == config.population``.
        fitness: ``(P,)`` their fitness (higher is better).
        rng: the generation's random stream.
        config: the GA settings.

    Returns:
        A new ``(P, genes)`` float64 array; the inputs are not modified.

    """
    pop = np.asarray(population, dtype=np.float64)
    fit = np.asarray(fitness, dtype=np.float64)
    if pop.ndim != 2 or pop.shape[0] != config.population:
        raise ValueError(
            f"population: expected shape ({config.population}, genes), got {pop.shape}"
        )
    if fit.shape != (pop.shape[0],):
        raise ValueError(f"fitness: expected shape ({pop.shape[0]},), got {fit.shape}")
    return breed(pop, rank(fit), draw(rng, config, pop.shape[1]), config)


@dataclasses.dataclass(frozen=True, slots=True)
class Draws:
    """A generation's random choices, made before its fitness is known (``draw``)."""

    partners: npt.NDArray[np.intp]
    """``(E, K)`` each elite's partners, as positions in the ranking (E..P-1)."""
    take_first: npt.NDArray[np.bool_]
    """``(E, K, genes)`` where a child takes its elite's gene rather than its partner's."""
    randoms: npt.NDArray[np.float64]
    """``(P - kept - E*K, genes)`` the new random individuals, already mutated."""
    mutated: npt.NDArray[np.bool_]
    """``(E*K, genes)`` the children's mutated genes."""
    mutations: npt.NDArray[np.float64]
    """Their new values, in row-major order."""


def draw(rng: np.random.Generator, config: GAConfig, genes: int = GENOME_SIZE) -> Draws:
    """Make one step's draws from ``rng``, in the order of the module docstring.

    None depends on the fitness: ``train`` makes them, and starts evaluating the next
    generation's random individuals, while the simulator runs. An elite's partners are the
    rest's K smallest of fresh uniform keys (a uniform random K-subset) in the order of
    their keys; a stable sort makes that order the same everywhere (argpartition's order
    within the K depends on the CPU: its SIMD and scalar paths differ in 99 % of draws,
    and so did the children).
    """
    p, e, k, kept = config.population, config.elites, config.partners, config.n_kept
    n = e * k
    keys = rng.random((e, p - e))
    partners = e + np.argsort(keys, axis=1, kind="stable")[:, :k]
    take_first = _take_first(rng, n, genes, config.crossover).reshape(e, k, genes)
    randoms = random_population(rng, config.n_random, init_range=config.init_range, genes=genes)
    mask = rng.random((p - kept, genes)) < config.mutation_rate  # children, then randoms
    values = rng.uniform(-config.init_range, config.init_range, int(np.count_nonzero(mask)))
    mutated = mask[:n]
    c = int(np.count_nonzero(mutated))
    randoms[mask[n:]] = values[c:]
    return Draws(partners, take_first, randoms, mutated, values[:c])


def breed(
    population: npt.NDArray[np.float64],
    order: npt.NDArray[np.intp],
    draws: Draws,
    config: GAConfig,
) -> npt.NDArray[np.float64]:
    """The next population from the ranking ``order = rank(fitness)`` and a step's draws.

    No checks (``next_generation`` makes them). Layout: kept elites, children, randoms.
    """
    p, genes = population.shape
    e, k, kept = config.elites, config.partners, config.n_kept
    n = e * k
    elites = population[order[:e]]
    mates = population[order[draws.partners].reshape(-1)].reshape(e, k, genes)
    out = np.empty((p, genes))
    out[:kept] = elites[:kept]
    children = out[kept : kept + n]
    children[:] = np.where(draws.take_first, elites[:, None, :], mates).reshape(n, genes)
    children[draws.mutated] = draws.mutations
    out[kept + n :] = draws.randoms
    return out


def _mutate_in_place(
    rng: np.random.Generator, genomes: npt.NDArray[np.float64], rate: float, init_range: float
) -> None:
    """``mutate`` writing into ``genomes``: the mask's draws, then one value per masked gene."""
    mask = rng.random(genomes.shape) < rate
    genomes[mask] = rng.uniform(-init_range, init_range, size=int(np.count_nonzero(mask)))


@dataclasses.dataclass(frozen=True, slots=True)
class GAState:
    """The GA's state between generations: the population, and the step's draws once made."""

    population: npt.NDArray[np.float64]
    draws: Draws | None = None


class GA:
    """The GA as a strategy (``aemrs.evolve.strategy``).

    ``draw`` in ``prepare``, ``breed`` in ``tell``: the next generation's random individuals
    are known before the fitness.
    """

    name = "ga"

    def __init__(self, config: GAConfig, genes: int = GENOME_SIZE) -> None:
        self.config, self.genes = config, genes

    def session(self) -> contextlib.AbstractContextManager[None]:
        """Nothing to set up."""
        return contextlib.nullcontext()

    def init(self, seed: int) -> GAState:
        """The initial population, from ``seeding.generator(seed, INIT)``."""
        rng = seeding.generator(seed, seeding.INIT)
        c = self.config
        pop = random_population(rng, c.population, init_range=c.init_range, genes=self.genes)
        return GAState(pop)

    def ask(self, state: GAState) -> tuple[npt.NDArray[np.float64], GAState]:
        """The population to evaluate (the state's)."""
        return state.population, state

    def prepare(
        self, state: GAState, rng: np.random.Generator | None
    ) -> tuple[GAState, npt.NDArray[np.float64]]:
        """The step's draws from the generation's stream; the new random individuals."""
        if rng is None:
            raise ValueError("GA.prepare: needs the generation's stream")
        draws = draw(rng, self.config, self.genes)
        return GAState(state.population, draws), draws.randoms

    def tell(self, state: GAState, fitness: npt.NDArray[np.float64]) -> GAState:
        """The next population: the ranking of ``fitness`` and the prepared draws."""
        if state.draws is None:
            raise ValueError("GA.tell: the step's draws are not made (prepare first)")
        return GAState(breed(state.population, rank(fitness), state.draws, self.config))

    def save(self, state: GAState) -> dict[str, npt.NDArray[Any]]:
        """The population."""
        return {"population": state.population}

    def load(self, seed: int, arrays: Mapping[str, npt.NDArray[Any]]) -> GAState:
        """The saved population (ValueError: not of this GA's shape)."""
        pop = arrays["population"]
        if pop.shape != (self.config.population, self.genes):
            raise ValueError(f"population shape {pop.shape}")
        return GAState(pop)

    def elite_mean(self, fitness: npt.NDArray[np.float64], order: npt.NDArray[np.intp]) -> float:
        """The mean fitness of the elites (``order``: the ranking, best first)."""
        return float(np.mean(fitness[order[: self.config.elites]]))
