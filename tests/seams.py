"""The simulator's seams, for the tests: see, interrupt or fake every population evaluation.

A population is evaluated by ``aemrs._core.evaluate`` or, in training, by
``aemrs._core.Evaluation`` jobs (begun ahead, then joined); these helpers cover both, so a
test need not know which one a code path uses.
"""

from collections.abc import Callable

import numpy as np

from aemrs import _core


def on_evaluations(m, hook: Callable[[int], None]) -> None:
    """Call ``hook(n)`` before the n-th evaluation (from 0): an ``evaluate`` or a ``join``."""
    real_evaluate, real_job = _core.evaluate, _core.Evaluation
    count = [0]

    def before() -> None:
        n, count[0] = count[0], count[0] + 1
        hook(n)

    def evaluate(*args, **kwargs):
        before()
        return real_evaluate(*args, **kwargs)

    class Evaluation:
        def __init__(self, *args, **kwargs):
            self._job = real_job(*args, **kwargs)

        def join(self):
            before()
            return self._job.join()

    m.setattr(_core, "evaluate", evaluate)
    m.setattr(_core, "Evaluation", Evaluation)


def interrupt_at(m, n: int) -> None:
    """Raise KeyboardInterrupt at the n-th evaluation (from 0)."""

    def hook(i: int) -> None:
        if i == n:
            raise KeyboardInterrupt

    on_evaluations(m, hook)


def fake_simulator(m, fitness: Callable[[np.ndarray, _core.Room], np.ndarray]) -> None:
    """Replace the simulator by ``fitness(genomes, room)`` (a fitness per row)."""

    def evaluate(population, room, **_):
        return fitness(np.asarray(population), room)

    class Evaluation:
        def __init__(self, genomes, room, **_):
            self._fit = fitness(np.asarray(genomes), room)

        def join(self):
            return self._fit

    m.setattr(_core, "evaluate", evaluate)
    m.setattr(_core, "Evaluation", Evaluation)
