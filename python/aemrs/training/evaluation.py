"""A GA generation's evaluation: its seeds derived a block ahead, its random rows begun early.

The results are those of one ``aemrs.evaluate`` per trial of the whole population, bit for
bit (``derive(seed, EVAL, g, t)`` per trial ``t``; individual ``i`` on the core's stream
``(that seed, i)``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.config import TrainConfig
from aemrs.sim import seeding

__all__ = ["EvaluationAhead", "Streams"]


class Streams:
    """Each generation's evaluation seeds and GA generator, derived a block ahead.

    The same streams, but derived in a tight loop rather than each right after the
    simulator ran, when numpy's code and data are out of the caches (~0.17 ms a generation,
    2 % of one).
    """

    BLOCK = 64

    def __init__(self, seed: int, trials: int) -> None:
        self.seed, self.trials = seed, trials
        self.start = -1
        self.block: list[tuple[tuple[int, ...], np.random.Generator]] = []

    def of(self, g: int) -> tuple[tuple[int, ...], np.random.Generator]:
        """Generation ``g``'s ``derive(seed, EVAL, g, t)`` per trial, ``generator(seed, GA, g)``."""
        if not self.start <= g < self.start + len(self.block):
            trials = range(self.trials)
            self.start = g
            self.block = [
                (
                    tuple(seeding.derive(self.seed, seeding.EVAL, h, t) for t in trials),
                    seeding.generator(self.seed, seeding.GA, h),
                )
                for h in range(g, g + self.BLOCK)
            ]
        return self.block[g - self.start]


class EvaluationAhead:
    """A generation's evaluation begun before its population is whole.

    The GA's new random individuals need no fitness, so the pool's threads evaluate them
    (``begin``) while this thread ranks and breeds, and the step's Python does not leave a
    core idle. ``rest`` evaluates the other rows. The results are those of one
    ``evaluate`` per trial of the whole population, bit for bit: row r runs as individual
    r whenever it runs, and the trials are summed in order.
    """

    def __init__(
        self,
        config: TrainConfig,
        rooms: dict[str, _core.Room],
        streams: Streams,
        threads: int | None,
    ) -> None:
        self.config, self.rooms, self.streams, self.threads = config, rooms, streams, threads
        self.pending: tuple[int, int, _core.Evaluation] | None = None  # generation, row, job

    def _start(
        self, genomes: npt.NDArray[np.float64], room: _core.Room, seeds: Sequence[int], row: int
    ) -> _core.Evaluation:
        kw = self.config.episode_kwargs
        return _core.Evaluation(
            genomes, room, seeds=seeds, first_index=row, threads=self.threads, **kw
        )

    def begin(self, g: int, randoms: npt.NDArray[np.float64]) -> None:
        """Start evaluating generation ``g``'s random individuals, its last rows (or all)."""
        if len(randoms):
            room = self.rooms[self.config.schedule[self.config.stage_of(g)].room]
            row = self.config.ga.population - len(randoms)
            self.pending = (g, row, self._start(randoms, room, self.streams.of(g)[0], row))

    def rest(
        self,
        g: int,
        population: npt.NDArray[np.float64],
        room: _core.Room,
        seeds: Sequence[int],
    ) -> Callable[[], npt.NDArray[np.float64]]:
        """Start evaluating the rest of generation ``g``; the returned function joins both."""
        pending, self.pending = self.pending, None
        if pending is None or pending[0] != g:
            return self._start(population, room, seeds, 0).join
        _, row, tail = pending
        if row == 0:  # all of it begun early (a random search's generation)
            return tail.join
        head = self._start(population[:row], room, seeds, 0)

        def join() -> npt.NDArray[np.float64]:
            # this thread takes the head while the pool's threads go on with the tail, then
            # helps with the tail: one wait for the others' last rows, as in one evaluate
            first = head.join()
            return np.concatenate([first, tail.join()])

        return join
