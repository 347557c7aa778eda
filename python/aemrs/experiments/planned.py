"""One run of a sweep (:class:`PlannedRun`) and running it (:func:`run_one`).

What every executor runs: ``run_one`` is what ``aemrs train`` does (``--resume`` for an
unfinished run, ``--start-from`` for a run started from its prefix; a finished run is left
exactly as it is).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from aemrs.evolve.callbacks import TrainCallback
from aemrs.runs import files
from aemrs.runs.run_dir import RunConfig, check_run, is_finished
from aemrs.training.loop import train
from aemrs.training.prefix import train_from_prefix

__all__ = ["PlannedRun", "prefix_dir", "run_one"]


@dataclass(frozen=True, kw_only=True)
class PlannedRun:
    """One run of a sweep: where it lives (``key``, relative to the sweep folder) and its config.

    ``cell`` is the grid values ``((key, value), ...)``; ``experiment`` is ``case1``,
    ``case2``, ``schedule<i>`` or (no experiment given) ``case<c>`` / ``run``. ``config`` is
    a GA run's (``TrainConfig``) or a CMA-ES run's (``CmaConfig``): every executor runs both.

    ``start_from`` is the ``key`` (in the same sweep folder) of another planned run, a GA run
    that is this one's exact prefix (``training/prefix.py``): this run starts from its
    finished folder instead of generation 0, with the same result. The prefix must be
    finished when this run starts: an executor runs the runs it is given in any order, so
    the caller runs the prefixes in one ``execute`` (``Executor.run``) and the runs started
    from them in the next.
    """

    key: str
    cell: tuple[tuple[str, Any], ...]
    experiment: str
    seed: int
    config: RunConfig
    start_from: str | None = None


def prefix_dir(run: PlannedRun, out_dir: Path) -> Path | None:
    """The folder of ``run``'s prefix run below the sweep folder ``out_dir``, if it has one."""
    return out_dir / run.start_from if run.start_from is not None else None


def run_one(
    config: RunConfig,
    run_dir: str | Path,
    *,
    start_from: Path | None = None,
    threads: int | None = None,
    callbacks: Iterable[TrainCallback] = (),
) -> bool:
    """Train, resume or keep the run of ``config`` in ``run_dir``; whether it trained.

    What ``aemrs train`` does (``--resume`` for an unfinished run); a finished run is left
    exactly as it is. A run not started yet starts from the finished prefix run in
    ``start_from`` when it is given (``training.prefix.train_from_prefix``; ConfigError: not
    this run's prefix, or not finished), else from generation 0.
    """
    run = Path(run_dir)
    if (run / files.CONFIG).exists():
        check_run(run, config)
        if is_finished(run, config):
            return False
        train(None, out_dir=run, resume=True, callbacks=callbacks, threads=threads)
    elif start_from is not None:
        train_from_prefix(config, run, start_from, callbacks=callbacks, threads=threads)
    else:
        train(config, out_dir=run, callbacks=callbacks, threads=threads)
    return True
