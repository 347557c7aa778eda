"""BIPOP restarts of CMA-ES over keyed streams (``CmaES`` with ``restarts > 0``).

The restart rule is the ``cma`` package's ``fmin(..., restarts=N, bipop=True)`` (Hansen
2009), driven here through ask / tell, because ``fmin`` owns the loop and draws its regime
choices from numpy's global RNG. When a run's ``es.stop()`` fires, the next run is

* **small** while the evaluations spent in small runs (the first run counts as one) are
  fewer than those spent in large runs: step size ``sigma0 x 0.01**u1``, population
  ``popsize x floor(m**(u2**2))`` with ``m = 2**(large runs so far)``, at most ``0.5 x
  (large evaluations) / population`` iterations (its ``maxiter``);
* **large** otherwise: population ``popsize x 2**(large runs)``, step size ``sigma0``, at most
  ``maxiter`` iterations when one is set.

``u1, u2`` are uniform from ``generator(seed, CMAES, 3, k)`` for restart ``k``; restart
``k``'s normal draws come from ``generator(seed, CMAES, 1, k)`` and, without a warm start,
its start point from ``generator(seed, CMAES, 0, k)`` (run 0 keeps the streams of a run
without restarts). ``maxiter`` (``--restart-generations``) also stops every run after that
many CMA generations: under noisy fitness ``cma``'s own criteria seldom fire within a
ceiling's budget (none did in 1 000 generations of 24 in structured room 1). One departure:
every population is a whole multiple of ``popsize`` (the runner scores ``popsize``
candidates a generation, a CMA generation of ``j x popsize`` over ``j`` of them), so a
small run's population is rounded down to one. As in ``fmin``, a small run does not count
against ``restarts`` (the large ones do); once they are used, the last run goes on, its
stop ignored, until the budget is spent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from aemrs.sim import seeding

__all__ = ["MAX_RESTARTS", "NextRun", "Restarts"]

MAX_RESTARTS = 12
"""Most BIPOP restarts (the last large population: ``popsize x 2**12``)."""


@dataclass(frozen=True, kw_only=True)
class NextRun:
    """The settings of the next CMA-ES run of a restart sequence."""

    index: int
    """``k``: 0 for the first run."""
    popsize: int
    sigma: float
    maxiter: float | None
    small: bool


@dataclass(kw_only=True)
class Restarts:
    """The BIPOP bookkeeping of one run (rebuilt exactly by replaying its told fitness)."""

    restarts: int
    popsize: int
    sigma0: float
    maxiter: int = 0
    """Most CMA generations of a run (its ``maxiter``; 0: ``cma``'s own criteria alone)."""
    index: int = 0
    small_runs: int = 0
    small_evals: int = 0
    large_evals: int = 0
    current_small: bool = True  # the first run is accounted on the small budget
    ends: list[npt.NDArray[np.float64]] = field(default_factory=list)
    """Each finished run's final distribution mean, in order."""

    def next_run(self, seed: int, evals: int, mean: npt.NDArray[np.float64]) -> NextRun | None:
        """The run after the current one stopped (``evals`` spent, ``mean`` its end), or None.

        None: no restart left (``restarts`` large runs already made); the current run goes on.
        """
        k = self.index + 1
        if k - self.small_runs > self.restarts:
            return None
        self.ends.append(np.array(mean, dtype=np.float64))
        if self.current_small:
            self.small_evals += evals
        else:
            self.large_evals += evals
        u1, u2 = seeding.generator(seed, seeding.CMAES, 3, k).uniform(size=2)
        self.index = k
        if self.small_evals < max(1, self.large_evals):
            self.small_runs += 1
            mult = 2.0 ** (k - self.small_runs)
            popsize = self.popsize * max(1, math.floor(mult ** (u2**2)))
            self.current_small = True
            cap = 0.5 * self.large_evals / popsize
            return NextRun(index=k, popsize=popsize, sigma=self.sigma0 * 0.01**u1,
                           maxiter=min(cap, self.maxiter) if self.maxiter else cap,
                           small=True)  # fmt: skip
        self.current_small = False
        popsize = self.popsize * 2 ** (k - self.small_runs)
        return NextRun(index=k, popsize=popsize, sigma=self.sigma0, maxiter=self.maxiter or None,
                       small=False)  # fmt: skip
