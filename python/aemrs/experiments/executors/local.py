"""A sweep's runs in this process, each in its run directory, as many at once as fill the cores.

A training run alternates the simulator (Rust, on every evaluation thread, the GIL released)
with its GA step (Python, one core), so one run at a time leaves a core idle for part of
each generation. Unless told otherwise (``jobs``), the executor trains as many runs at once as
there are cores, each in its own thread with ``cores // jobs`` evaluation threads; one run,
or ``threads`` that already take every core, run alone as before. A run is fixed by its
config whatever its thread count, so the files are those of one run at a time, bit for bit
(the wall times in ``history.csv`` aside).

Each run is checkpointed in its directory, so an interrupted run resumes. Ctrl-C (or a run
that fails) stops the runs under way at their next generation, each checkpointed as a
Ctrl-C in ``aemrs train`` leaves it, starts no other, and is then raised.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Generator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from pathlib import Path
from typing import Any

from aemrs.evolve.callbacks import TrainCallback
from aemrs.experiments.planned import PlannedRun, prefix_dir, run_one
from aemrs.sim.errors import ConfigError

__all__ = ["LocalExecutor", "concurrency"]


def concurrency(
    runs: int, *, jobs: int | None = None, threads: int | None = None, cores: int | None = None
) -> tuple[int, int | None]:
    """(runs at once, each run's evaluation threads) for ``runs`` runs on ``cores`` cores.

    ``jobs`` given: that many at once (at most ``runs``). Else as many as keep the cores
    busy: ``cores // threads`` when ``threads`` is given, else one per core. Each run's
    threads are ``threads``, or ``cores // jobs`` (``None``, every core, for one run at a
    time).
    """
    cores = cores if cores is not None else os.cpu_count() or 1
    if jobs is None:
        jobs = cores // threads if threads is not None else cores
    jobs = max(1, min(jobs, runs))
    if jobs == 1:
        return 1, threads
    return jobs, threads if threads is not None else max(1, cores // jobs)


class _Stop(TrainCallback):
    """Raises ``KeyboardInterrupt`` in a run at its next generation once ``event`` is set.

    The run then checkpoints and ends as after a Ctrl-C.
    """

    def __init__(self, event: threading.Event) -> None:
        self.event = event

    def _check(self) -> None:
        if self.event.is_set():
            raise KeyboardInterrupt

    def on_start(self, config: Any, *, resumed_from: int) -> None:
        """Stop before the first generation if asked already."""
        self._check()

    def on_room(self, stage: int, room: Any, room_label: str, first_generation: int) -> None:
        """Stop at a stage's start if asked."""
        self._check()

    def on_generation(self, record: Any) -> None:
        """Stop after a generation (it is committed) if asked."""
        self._check()

    def on_finish(self, result: Any) -> None:
        """Nothing: the run has ended."""
        return None


class LocalExecutor:
    """Each run in this process, ``jobs`` at once, started in plan order.

    ``jobs`` defaults to enough runs to fill the cores, ``threads`` (each run's evaluation
    threads) to its share of them (see :func:`concurrency`).
    """

    def __init__(self, *, threads: int | None = None, jobs: int | None = None) -> None:
        if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
            raise ConfigError(f"jobs: expected None or an integer >= 1, got {jobs!r}")
        self.threads = threads
        self.jobs = jobs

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
        """Train (or resume) each run in its directory; yield it when it is done.

        A run with ``start_from`` starts from its prefix's folder, which must be finished
        (run the prefixes in an earlier call: the runs of one call run at once).
        """
        jobs, threads = concurrency(len(planned), jobs=self.jobs, threads=self.threads)
        if jobs == 1:
            for run in planned:
                cbs = callbacks(run) if callbacks is not None else ()
                run_one(run.config, out_dir / run.key, start_from=prefix_dir(run, out_dir),
                        threads=threads, callbacks=cbs)  # fmt: skip
                yield run
            return
        yield from _at_once(planned, out_dir, callbacks, jobs, threads)


def _at_once(
    planned: Sequence[PlannedRun],
    out_dir: Path,
    callbacks: Callable[[PlannedRun], Sequence[TrainCallback]] | None,
    jobs: int,
    threads: int | None,
) -> Generator[PlannedRun, None, None]:
    """``jobs`` runs at once in worker threads, started in plan order; each yielded as it ends.

    On any exception here (Ctrl-C in this thread, a run's error, the consumer closing the
    generator) the runs under way are stopped at their next generation and waited for, no
    other starts, and the first exception is raised.
    """
    stop = threading.Event()

    def train(run: PlannedRun) -> PlannedRun:
        if stop.is_set():  # a run picked up as the others stop
            raise KeyboardInterrupt
        cbs = (*(callbacks(run) if callbacks is not None else ()), _Stop(stop))
        try:
            run_one(run.config, out_dir / run.key, start_from=prefix_dir(run, out_dir),
                    threads=threads, callbacks=cbs)  # fmt: skip
        except BaseException:
            stop.set()  # at once: this thread would start the next run otherwise
            raise
        return run

    pool = ThreadPoolExecutor(max_workers=jobs, thread_name_prefix="aemrs-run")
    futures: list[Future[PlannedRun]] = [pool.submit(train, run) for run in planned]
    pending = set(futures)
    try:
        while pending:
            done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            for f in sorted(done, key=futures.index):  # plan order within one wake-up
                yield f.result()  # a run's error is raised here
    finally:
        if pending:
            stop.set()
            for f in pending:
                f.cancel()
        _shut_down(pool, futures)


def _shut_down(pool: ThreadPoolExecutor, futures: list[Future[PlannedRun]]) -> None:
    """Wait for every started run to end.

    A second Ctrl-C meanwhile still waits for them: a run's files are whole only once it
    has checkpointed.
    """
    while True:
        try:
            pool.shutdown(wait=True)
            return
        except KeyboardInterrupt:
            for f in futures:
                f.cancel()
