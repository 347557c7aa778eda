"""One run of a sweep (:class:`PlannedRun`) and running it (:func:`run_one`).

What every executor runs: ``run_one`` is what ``aemrs train`` does (``--resume`` for an
unfinished run; a finished run is left exactly as it is).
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

__all__ = ["PlannedRun", "run_one"]


@dataclass(frozen=True, kw_only=True)
class PlannedRun:
    """One run of a sweep: where it lives (``key``, relative to the sweep folder) and its config.

    ``cell`` is the grid values ``((key, value), ...)``; ``experiment`` is ``case1``,
    ``case2``, ``schedule<i>`` or (no experiment given) ``case<c>`` / ``run``. ``config`` is
    a GA run's (``TrainConfig``) or a CMA-ES run's (``CmaConfig``): every executor runs both.
    """

    key: str
    cell: tuple[tuple[str, Any], ...]
    experiment: str
    seed: int
    config: RunConfig


def run_one(
    config: RunConfig,
    run_dir: str | Path,
    *,
    threads: int | None = None,
    callbacks: Iterable[TrainCallback] = (),
) -> bool:
    """Train, resume or keep the run of ``config`` in ``run_dir``; whether it trained.

    What ``aemrs train`` does (``--resume`` for an unfinished run); a finished run is left
    exactly as it is.
    """
    run = Path(run_dir)
    if (run / files.CONFIG).exists():
        check_run(run, config)
        if is_finished(run, config):
            return False
        train(None, out_dir=run, resume=True, callbacks=callbacks, threads=threads)
    else:
        train(config, out_dir=run, callbacks=callbacks, threads=threads)
    return True
