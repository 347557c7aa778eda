"""Each run of a sweep in this process, one after another, in its run directory.

Checkpointed there every generation, so an interrupted run resumes.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Sequence
from pathlib import Path

from aemrs.evolve.callbacks import TrainCallback
from aemrs.experiments.planned import PlannedRun, run_one

__all__ = ["LocalExecutor"]


class LocalExecutor:
    """Each run in this process, in plan order, with ``threads`` worker threads (all cores)."""

    def __init__(self, *, threads: int | None = None) -> None:
        self.threads = threads

    def check(self) -> None:
        """Nothing to check: the in-process executor always runs."""

    def close(self) -> None:
        """Nothing to release."""

    def run(
        self,
        planned: Sequence[PlannedRun],
        out_dir: Path,
        *,
        callbacks: Callable[[PlannedRun], Sequence[TrainCallback]] | None = None,
    ) -> Generator[PlannedRun, None, None]:
        """Train (or resume) each run in its directory; yield it when it is done."""
        for run in planned:
            cbs = callbacks(run) if callbacks is not None else ()
            run_one(run.config, out_dir / run.key, threads=self.threads, callbacks=cbs)
            yield run
