"""Run folders read into data, in one place: what ``aemrs figures RUN ...`` and ``compare`` use.

:func:`find_runs` turns the folders a user names into run folders: a run folder (it holds
``config.json``) is itself, any other folder stands for every GA run folder below it (a
sweep's, a reproduce's, a folder of seeds). :func:`read_runs` reads each into a
:class:`RunRecord`: its config, its history (up to its last generation, for a run that was
interrupted) and, for a finished run, its test scores per room, the room named by its
content key (as ``config.json`` records it), so runs are compared room by room whatever
their room lists.
Figures and statistics then take these records' numbers, never a folder.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.evolve.cma import CmaConfig
from aemrs.evolve.config import TrainConfig
from aemrs.runs import files
from aemrs.runs.genome import load_genome
from aemrs.runs.run_dir import read_run_config
from aemrs.scoring.best_of import GENERATIONS_CSV, read_generation_tests
from aemrs.scoring.scores import RunScores, read_scores
from aemrs.sim.errors import ConfigError

__all__ = ["RunRecord", "find_runs", "read_run", "read_runs", "room_names"]

_SEED = re.compile(r"-s\d+$")


@dataclass(frozen=True)
class RunRecord:
    """One run folder's data.

    ``label`` is the folder as given (or found below a folder given); ``group`` the label
    without its ``-s<seed>`` tail, so the seeds of one experiment form one group.
    """

    path: Path
    label: str
    group: str
    config: TrainConfig
    history: tuple[dict[str, Any], ...]
    tested: RunScores
    """Its row of the score table (``aemrs.scoring.scores``): scores with sd and trials,
    seconds, settings."""
    genome: np.ndarray | None
    """The chosen individual (``best.json``) of a finished run, else ``None``."""
    generation_tests: tuple[np.ndarray, np.ndarray] | None = None
    """A finished random search's ``(fitness, test)`` per generation best
    (``scoring/best_of.py``'s ``generations.csv``), else ``None``."""

    @property
    def scores(self) -> dict[str, float] | None:
        """Test room content key -> the run's mean exploration % there (``None``: unfinished)."""
        if self.tested.scores is None:
            return None
        return {s.room: s.mean_pct for s in self.tested.scores}

    @property
    def rooms(self) -> dict[str, str]:
        """Test room content key -> the room's label, in the run's order."""
        return {self.tested.rooms[s]: self.tested.labels[s] for s in self.config.test_rooms}

    @property
    def finished(self) -> bool:
        """Whether the run ended and was tested (``best.json`` and ``table.csv`` written)."""
        return self.tested.finished

    @property
    def stage_starts(self) -> tuple[int, ...]:
        """The first generation of each schedule stage."""
        return tuple(self.config.stage_start(i) for i in range(len(self.config.schedule)))

    @property
    def status(self) -> str:
        """``""`` when finished, else e.g. ``interrupted at generation 7 of 180``."""
        if self.finished:
            return ""
        return f"interrupted at generation {len(self.history)} of {self.config.generations}"


def _is_run(path: Path) -> bool:
    return (path / files.CONFIG).is_file()


def _is_cmaes(config: Path) -> bool:
    """Whether ``config`` is a CMA-ES run's ``config.json`` (left out below a folder)."""
    try:
        doc = files.read_json(config)
    except (OSError, ConfigError):
        return False  # read, and refused by name, with the run
    return isinstance(doc, dict) and doc.get("strategy") == CmaConfig.STRATEGY


def find_runs(paths: Iterable[str | Path]) -> list[Path]:
    """The run folders of ``paths``: a run folder itself, or every run folder below a folder.

    Raises:
        ConfigError: a path is no folder, or holds no run folder; a run is named twice.

    """
    out: list[Path] = []
    for given in paths:
        p = Path(given)
        if not p.is_dir():
            raise ConfigError(f"{given}: not a folder (expected a run folder or a folder of runs)")
        below = (c.parent for c in p.rglob(files.CONFIG) if not _is_cmaes(c))
        found = [p] if _is_run(p) else sorted(below)
        if not found:
            raise ConfigError(f"{given}: holds no run folder (no {files.CONFIG} below it)")
        out += found
    seen: set[Path] = set()
    for run in out:
        if run.resolve() in seen:
            raise ConfigError(f"{run}: named twice")
        seen.add(run.resolve())
    return out


def _read(run: Path) -> RunRecord:
    config = read_run_config(run)
    history_path = run / files.HISTORY
    if not history_path.is_file():
        raise ConfigError(f"{run}: no {files.HISTORY} (the run has not started)")
    try:
        history = tuple(files.read_history(history_path))
    except (KeyError, ValueError) as exc:
        raise ConfigError(f"{history_path}: malformed ({exc!r})") from None
    if not history:
        raise ConfigError(f"{history_path}: no generation yet")
    tested = read_scores(run)
    genome = load_genome(run / files.BEST)[0] if tested.finished else None
    bests = run / GENERATIONS_CSV
    generation_tests = read_generation_tests(bests) if tested.finished and bests.is_file() else None
    label = str(run)
    return RunRecord(
        path=run, label=label, group=_SEED.sub("", label), config=config,
        history=history, tested=tested, genome=genome, generation_tests=generation_tests,
    )  # fmt: skip


def read_run(run_dir: str | Path) -> RunRecord:
    """One run folder (it holds ``config.json``), read.

    Raises:
        ConfigError: no run folder, or one that cannot be read (the file named).

    """
    return _read(Path(run_dir))


def read_runs(paths: Iterable[str | Path]) -> list[RunRecord]:
    """Every run of ``paths`` (see :func:`find_runs`), read; the first error names its file.

    Raises:
        ConfigError: as :func:`find_runs`, or a run folder that cannot be read.

    """
    return [_read(run) for run in find_runs(paths)]


def room_names(records: Sequence[RunRecord]) -> dict[str, str]:
    """Room key -> label over ``records``, in the order the runs list their rooms."""
    out: dict[str, str] = {}
    for r in records:
        for key, label in r.rooms.items():
            out.setdefault(key, label)
    return out
