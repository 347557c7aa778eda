"""What a training run tells its observers (progress bar, rerun recorder, tests).

``aemrs.train(config, callbacks=[...])`` calls, in order: ``on_start`` once, ``on_room``
whenever the training room changes (and for the first room), ``on_generation`` after each
generation has been evaluated, and ``on_finish`` once with the tested result. Observers
only read; they never change the run, so a run with or without them is the same.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

from aemrs import _core
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL

if TYPE_CHECKING:
    import numpy as np

    from aemrs._core import Episode, Room


@dataclass(frozen=True, kw_only=True)
class GenerationRecord:
    """One evaluated generation.

    ``generation`` counts from 0 across the whole schedule; ``stage`` is the index of the
    schedule entry (room) it belongs to. ``best_genome`` is the generation's best individual,
    at position ``best_index`` of the evaluated population; its fitness is the mean over the
    trials whose simulator seeds are ``eval_seeds`` (trial ``t`` used
    ``evaluate(population, room, seed=eval_seeds[t])``), so
    ``rollout(best_genome, room, seed=eval_seeds[0], index=best_index)`` replays the path
    that earned trial 0's share of that fitness.

    ``best``, ``mean`` and ``worst`` are the generation's fitness; ``best_so_far`` is the
    highest ``best`` within the generation's stage so far (it restarts at each stage's
    first generation: rooms of different difficulty are not compared), as in
    ``history.csv``.
    """

    generation: int
    stage: int
    room: Room
    room_label: str
    best: float
    mean: float
    worst: float
    best_so_far: float
    seconds: float
    best_genome: np.ndarray
    best_index: int
    eval_seeds: tuple[int, ...]
    steps: int
    noise: bool
    noise_model: str = DEFAULT_NOISE_MODEL
    fitness: str = DEFAULT_FITNESS
    model: Mapping[str, Any] = field(default_factory=dict)
    """The model options the episodes ran with (``MODEL_OPTIONS``; missing: the default)."""

    def replay(self) -> Episode:
        """Re-run trial 0 of the generation's best: the path that earned its fitness."""
        return _core.rollout(
            self.best_genome,
            self.room,
            seed=self.eval_seeds[0],
            index=self.best_index,
            steps=self.steps,
            noise=self.noise,
            noise_model=self.noise_model,
            fitness=self.fitness,
            **self.model,
        )


class TrainCallback(Protocol):
    """Observer of a training run; every method is optional to act on but must exist.

    A class may subclass ``TrainCallback`` to inherit no-op methods and define only those
    it acts on.
    """

    def on_start(self, config: Any, *, resumed_from: int) -> None:
        """The run starts (``resumed_from`` = first generation to run, 0 when fresh)."""

    def on_room(self, stage: int, room: Room, room_label: str, first_generation: int) -> None:
        """Training moves to ``room`` (schedule entry ``stage``) at ``first_generation``."""

    def on_generation(self, record: GenerationRecord) -> None:
        """A generation has been evaluated."""

    def on_finish(self, result: Any) -> None:
        """The run has finished and its chosen individual has been tested."""
