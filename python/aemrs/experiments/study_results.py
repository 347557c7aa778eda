"""What the fidelity study measured: a row's runs (``RowResult``), a set's (``SetResult``).

``aemrs.experiments.study`` makes them; ``fidelity.py``, ``causes.py`` and ``manifest.py``
read them (pure).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aemrs.experiments.ceiling import Ceiling
from aemrs.experiments.effects import Episodes
from aemrs.experiments.readings import ReadingResult
from aemrs.experiments.study_plan import Row
from aemrs.training.cmaes import CmaRun

__all__ = ["RowResult", "SetResult", "cma_average"]


@dataclass(frozen=True, kw_only=True)
class RowResult:
    """A row's runs and Table 1 (``reading``), with the ``aemrs reproduce`` command it is."""

    row: Row
    reading: ReadingResult
    out_dir: Path
    command: str


@dataclass(frozen=True, kw_only=True)
class SetResult:
    """What the study measured in one room set."""

    room_set: str
    base: str
    """The reading closer to the paper in this set (the variant rows' reading)."""
    mean_distance: dict[str, float]
    """Reading -> mean over rooms and both cases of ``|ours - paper|`` (points)."""
    rows: tuple[RowResult, ...]
    cma: tuple[CmaRun, ...] | None
    """The CMA-ES generalist of each seed (trained on case 1's rooms); None: not run."""
    confirmation: ReadingResult | None
    """The fresh seeds' case 1 against case 2; None: not run (``--rows``)."""
    ceiling: Ceiling | None
    out_dir: Path
    figure: Path
    """The set's rows figure (six-room averages per row)."""
    flags: str
    """The ``aemrs reproduce`` options every row of the set shares."""
    episodes: dict[str, Episodes]
    """Row slug (or ``"confirmation"``) -> its runs' single test episodes."""
    cma_episodes: dict[str, np.ndarray] | None = None
    """The CMA-ES generalists' single test episodes (room key -> (seeds, trials))."""

    def row(self, title: str) -> RowResult:
        """The row titled ``title`` (``"fitness centre"``, ``"trials 3"``, ...)."""
        return next(r for r in self.rows if r.row.title == title)

    @property
    def base_row(self) -> RowResult:
        """The row of the base reading."""
        return next(r for r in self.rows if r.row.fitness == self.base)


def cma_average(cma_runs: Sequence[CmaRun]) -> list[float]:
    """Each CMA-ES run's six-room average (its mean over its test rooms)."""
    return [float(np.mean(list(r.scores.values()))) for r in cma_runs]
