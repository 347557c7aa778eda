"""Validate, then act: what ``train`` checks before it creates or changes a file.

:func:`prepare_dir` checks a run folder and the run's world (``runs.run_dir``: a fresh
start, or a resume in the world the run was made in); :func:`check_arguments` the other
arguments of ``train``.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import cast

from aemrs import _core
from aemrs.evolve.callbacks import TrainCallback
from aemrs.runs import files
from aemrs.runs.run_dir import RunConfig, check_resume, check_start
from aemrs.scoring.best_of import GENERATIONS_CSV
from aemrs.sim.errors import ConfigError

__all__ = ["check_arguments", "prepare_dir", "remove_strays"]


def prepare_dir(
    config: RunConfig | None, out: Path, resume: bool
) -> tuple[RunConfig, dict[str, _core.Room]]:
    """Check everything, then create or clean the run directory (nothing is touched first)."""
    if resume:
        saved, rooms = check_resume(out)
        if config is not None and config != saved:
            raise ConfigError(
                f"{out}: the given config differs from the run's {files.CONFIG}; "
                "resume with the saved config (pass None)"
            )
        return saved, rooms
    rooms = check_start(config, out)  # type: ignore[arg-type]  # refuses None by name
    return cast(RunConfig, config), rooms


def remove_strays(out: Path) -> None:
    """Remove the temporary files a hard kill mid-write left."""
    for name in (files.CONFIG, files.HISTORY, files.CHECKPOINT, files.BEST, files.TABLE_CSV,
                 files.TABLE_MD, GENERATIONS_CSV):  # fmt: skip
        for stray in out.glob(f".{name}.*.tmp"):  # left by a hard kill mid-write
            stray.unlink(missing_ok=True)


_CALLBACK_METHODS = ("on_start", "on_room", "on_generation", "on_finish")


def check_arguments(
    callbacks: Iterable[TrainCallback], threads: int | None, checkpoint_seconds: float
) -> tuple[TrainCallback, ...]:
    """Check ``train``'s other arguments before anything is touched (ConfigError naming one)."""
    cbs = tuple(callbacks)
    for i, cb in enumerate(cbs):
        missing = [m for m in _CALLBACK_METHODS if not callable(getattr(cb, m, None))]
        if missing:
            raise ConfigError(
                f"callbacks[{i}]: expected a TrainCallback (methods {', '.join(_CALLBACK_METHODS)})"
                f", got {type(cb).__name__} without {missing[0]}"
            )
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, int) or threads < 1
    ):
        raise ConfigError(f"threads: expected None or an integer >= 1, got {threads!r}")
    s = checkpoint_seconds
    if isinstance(s, bool) or not isinstance(s, (int, float)) or not s >= 0:
        raise ConfigError(f"checkpoint_seconds: expected a number >= 0, got {s!r}")
    return cbs
