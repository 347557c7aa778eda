"""Where a sweep's runs run: in this process (``local``), or one Ray task per run (``ray``).

Both executors run :func:`aemrs.experiments.planned.run_one` (what ``aemrs train`` does) and
give the same files bit for bit, timings aside: a run is fixed by its config. A run with
``start_from`` starts from its prefix run's finished folder: an executor runs the runs of one
call in any order (several at once), so the caller runs the prefixes in one call and the runs
started from them in the next.
``local.LocalExecutor`` trains each run in this process; ``ray.RayExecutor`` submits each
run as a Ray task. ``ray`` itself is imported only when a Ray executor starts.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Sequence
from pathlib import Path
from typing import Protocol

from aemrs.evolve.callbacks import TrainCallback
from aemrs.experiments.executors.local import LocalExecutor
from aemrs.experiments.executors.ray import RayExecutor
from aemrs.experiments.planned import PlannedRun

__all__ = ["EXECUTORS", "Executor", "LocalExecutor", "RayExecutor"]

EXECUTORS = ("local", "ray")


class Executor(Protocol):
    """Runs a sweep's unfinished runs; yields each run once its files are in place."""

    def check(self) -> None:
        """Check that the executor can run (e.g. Ray is installed), before anything is written."""

    def close(self) -> None:
        """Release what the executor started (a local Ray instance); safe to call twice."""

    def run(
        self,
        planned: Sequence[PlannedRun],
        out_dir: Path,
        *,
        callbacks: Callable[[PlannedRun], Sequence[TrainCallback]] | None = None,
    ) -> Generator[PlannedRun, None, None]:
        """Run ``planned`` below ``out_dir``, yielding each run as it finishes."""
        ...
