"""CMA-ES as a strategy (``aemrs.evolve.strategy``): the ``cma`` package's ask / tell.

Optional: ``pip install 'aemrs[cma]'``; ``cma`` is imported when a state is made. Seeding
(``aemrs.sim.seeding``, no global RNG): the start point is uniform in ``[-init_range,
init_range]`` from ``generator(seed, CMAES, 0)``; CMA's normal draws come from
``generator(seed, CMAES, 1)`` (its ``randn`` option, mirrors off).

The state owns the ``cma`` object, which ``ask`` and ``tell`` change in place: a state once
passed to either is spent (use the one returned). It also keeps every fitness told, so that
:meth:`CmaES.replay` rebuilds the state of any generation exactly from the seed and those
numbers alone, with no simulation (what a resumed run does; no pickled object is read).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.sim import seeding

__all__ = ["CmaES", "CmaState", "one_blas_thread"]


@dataclass(frozen=True, slots=True)
class CmaState:
    """CMA-ES between two calls: the ``cma`` object, the candidates asked, the fitness told."""

    es: Any
    asked: npt.NDArray[np.float64] | None = None
    told: tuple[npt.NDArray[np.float64], ...] = ()
    """Each told generation's fitness, in order (a checkpoint keeps them)."""


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run CMA's linear algebra on one BLAS thread (``threadpoolctl``, when installed).

    numpy and scipy each bundle an OpenBLAS; with both loaded, their thread pools fight over
    the cores the simulator has just used, and CMA's GENOME_SIZE x GENOME_SIZE
    eigendecompositions slow down by 30x or more. Results do not depend on it.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - depends on the environment
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


class CmaES:
    """CMA-ES over GENOME_SIZE weights (population ``popsize``, step size ``sigma0``)."""

    name = "cma-es"

    def __init__(self, *, popsize: int, sigma0: float, init_range: float) -> None:
        self.popsize, self.sigma0, self.init_range = popsize, sigma0, init_range

    def session(self) -> contextlib.AbstractContextManager[None]:
        """What a run of this strategy runs inside (one BLAS thread)."""
        return one_blas_thread()

    def init(self, seed: int) -> CmaState:
        """The start point and CMA's normal stream, from the run's seed."""
        import cma

        r = self.init_range
        x0 = seeding.generator(seed, seeding.CMAES, 0).uniform(-r, r, _core.GENOME_SIZE)
        normal = seeding.generator(seed, seeding.CMAES, 1)
        options = {
            "popsize": self.popsize,
            "seed": np.nan,  # never touch numpy's global RNG: every draw comes from `normal`
            "randn": lambda *shape: normal.standard_normal(shape),
            "CMA_mirrors": 0,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
        }
        return CmaState(cma.CMAEvolutionStrategy(x0, self.sigma0, options))

    def ask(self, state: CmaState) -> tuple[npt.NDArray[np.float64], CmaState]:
        """The generation's candidates (CMA's ``ask``)."""
        asked = np.ascontiguousarray(state.es.ask(), dtype=np.float64)
        return asked, CmaState(state.es, asked, state.told)

    def prepare(self, state: CmaState, rng: np.random.Generator) -> tuple[CmaState, None]:
        """Nothing: CMA's draws are in ``ask``, from its own stream."""
        return state, None

    def tell(self, state: CmaState, fitness: npt.NDArray[np.float64]) -> CmaState:
        """CMA's ``tell`` (it minimises: the fitness negated)."""
        if state.asked is None:
            raise ValueError("CmaES.tell: no candidates asked")
        state.es.tell(list(state.asked), [-float(f) for f in fitness])
        told = np.array(fitness, dtype=np.float64)
        return CmaState(state.es, None, (*state.told, told))

    def replay(self, seed: int, told: Sequence[npt.NDArray[np.float64]]) -> CmaState:
        """The state after telling ``told`` (one fitness row per generation), exactly."""
        state = self.init(seed)
        for fitness in told:
            _, state = self.ask(state)
            state = self.tell(state, np.asarray(fitness, dtype=np.float64))
        return state

    def save(self, state: CmaState) -> dict[str, npt.NDArray[Any]]:
        """Every generation's told fitness, ``(generations, popsize)``."""
        return {"told": np.array(state.told, dtype=np.float64).reshape(-1, self.popsize)}

    def load(self, seed: int, arrays: Mapping[str, npt.NDArray[Any]]) -> CmaState:
        """The state after the saved generations, replayed (ValueError: another shape)."""
        told = arrays["told"]
        if told.ndim != 2 or told.shape[1] != self.popsize:
            raise ValueError(f"told fitness shape {told.shape}")
        return self.replay(seed, list(told))

    def elite_mean(self, fitness: npt.NDArray[np.float64], order: npt.NDArray[np.intp]) -> float:
        """The mean fitness of CMA's parents (the better half, ``mu``)."""
        return float(np.mean(np.sort(fitness)[len(fitness) // 2 :]))
