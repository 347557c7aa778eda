"""The ensemble of room sets declared: its spec, seeds, run folders and the screening rule.

An ensemble (``aemrs ensemble``, docs/preregistration.md) asks whether case 1 beats case 2
over many room sets drawn from one design (``sim/generate.py``), each calibrated on the
paper's case-2 column. :class:`EnsembleSpec` fixes everything a call runs; the functions
here plan its runs (:class:`~aemrs.experiments.planned.PlannedRun`, one folder each, below
the ensemble folder) and hold the acceptance rule (:func:`band`, :func:`accepts`). Folders:

* ``rooms/<key>.toml``: every room a run trains or is tested in (written from its draw);
* ``screening/room1-<v>/case2-s<seed>``: the screening seeds' case-2 runs in room-1 draw ``v``;
* ``fresh/room1-<v>/case2-s<seed>``, ``fresh/room1-<v>/prefix-s<seed>``: the test seeds'
  case-2 runs and the generation-``G`` populations (room 1 x ``G``) case 1 starts from;
* ``sets/<set>/case1-s<seed>``: case 1 in set ``<set>``'s rooms 1-3, from its prefix.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.evolve.config import TrainConfig
from aemrs.evolve.options import CASE2_BUDGET, build_config
from aemrs.experiments.planned import PlannedRun
from aemrs.scoring.paper import PAPER_TABLE
from aemrs.sim.errors import ConfigError, check_int
from aemrs.sim.generate import DEFAULT_DESIGN, DESIGNS

__all__ = [
    "PAPER_CASE2",
    "ROOM_SEED_STRIDE",
    "EnsembleSpec",
    "accepts",
    "band",
    "case1_run",
    "case2_run",
    "prefix_run",
    "room_seed",
]

ROOM_SEED_STRIDE = 100_000
"""Candidate ``i`` for slot 2..6 of room-1 variant ``v`` is the design's draw of seed
``v * ROOM_SEED_STRIDE + i``: each variant screens its own candidates."""


def room_seed(variant: int, index: int) -> int:
    """The generator seed of a variant's candidate ``index`` (slots 2..6)."""
    return variant * ROOM_SEED_STRIDE + index


PAPER_CASE2: tuple[float, ...] = tuple(float(PAPER_TABLE[2][k]) for k in sorted(PAPER_TABLE[2]))
"""The paper's case-2 column (Table 1), room by room, %: what the sets are calibrated on."""


@dataclass(frozen=True, kw_only=True)
class EnsembleSpec:
    """One ensemble: the design, the acceptance rule, the seeds, the sets, the run settings.

    ``variants`` room-1 draws are accepted (of seeds 1, 2, ... at most ``max_variants``),
    each with ``sets // variants`` sets (the first ones get the remainder). ``screen_seeds``
    train case 2 in each room-1 draw and screen its candidates; ``seeds`` (fresh: they
    screen nothing) train the runs the analysis uses. ``settings`` are the run settings
    every run shares (``build_config`` fields, e.g. ``{"ga": {"population": 50}}``).
    """

    design: str = DEFAULT_DESIGN
    variants: int = 5
    max_variants: int = 12
    sets: int = 50
    screen_seeds: tuple[int, ...] = tuple(range(1000, 1030))
    seeds: tuple[int, ...] = tuple(range(2000, 2010))
    coverage: float = 0.90
    """The central share of the screening runs' outcomes a paper value must fall in."""
    max_candidates: int = 400
    """Candidates drawn at most per variant and slot."""
    generations: int = 60
    """Generations per room of case 1 (case 2: ``CASE2_BUDGET`` times as many)."""
    targets: tuple[float, ...] = PAPER_CASE2
    """The case-2 value of each slot a room is calibrated on (the API's only: another
    paper's column, or a test's)."""
    settings: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.design not in DESIGNS:
            raise ConfigError(f"design: expected one of {', '.join(DESIGNS)}, got {self.design!r}")
        check_int("variants", self.variants, 1)
        check_int("max_variants", self.max_variants, self.variants)
        check_int("sets", self.sets, self.variants)
        check_int("generations", self.generations, 1)
        check_int("max_candidates", self.max_candidates, 1)
        if not 0.0 < self.coverage < 1.0:
            raise ConfigError(f"coverage: expected a share in (0, 1), got {self.coverage!r}")
        if len(self.targets) != len(PAPER_CASE2):
            raise ConfigError(f"targets: expected {len(PAPER_CASE2)} values, one per slot")
        if len(self.screen_seeds) < 2 or len(self.seeds) < 2:
            raise ConfigError("seeds: the screening and the test seeds need two or more each")
        shared = sorted(set(self.screen_seeds) & set(self.seeds))
        if shared:
            raise ConfigError(f"seeds: the test seeds must be fresh; {shared} also screen")

    def sets_of(self, variant_index: int) -> int:
        """How many sets the ``variant_index``-th accepted variant (0-based) gets."""
        base, extra = divmod(self.sets, self.variants)
        return base + (1 if variant_index < extra else 0)

    def to_dict(self) -> dict[str, Any]:
        """The spec as JSON-ready data (what ``ensemble.json`` records)."""
        return {
            "design": self.design, "variants": self.variants,
            "max_variants": self.max_variants, "sets": self.sets,
            "screen_seeds": list(self.screen_seeds), "seeds": list(self.seeds),
            "coverage": self.coverage, "max_candidates": self.max_candidates,
            "generations": self.generations, "settings": dict(self.settings),
            "targets": list(self.targets),
        }  # fmt: skip


def band(scores: Sequence[float], coverage: float) -> tuple[float, float]:
    """The central ``coverage`` share of ``scores``: its (lower, upper) quantiles."""
    tail = (1.0 - coverage) / 2.0
    lo, hi = np.quantile(np.asarray(scores, dtype=np.float64), [tail, 1.0 - tail])
    return float(lo), float(hi)


def accepts(scores: Sequence[float], target: float, coverage: float) -> bool:
    """Whether ``target`` (a slot's paper case-2 value) lies in the scores' central band."""
    lo, hi = band(scores, coverage)
    return lo <= target <= hi


def _config(spec: EnsembleSpec, schedule: Sequence[tuple[Path, int]], seed: int,
            test_rooms: Sequence[Path], **extra: Any) -> TrainConfig:  # fmt: skip
    text = ",".join(f"{room}:{g}" for room, g in schedule)
    return build_config(schedule=text, seed=seed, test_rooms=",".join(map(str, test_rooms)),
                        **{**spec.settings, **extra})  # fmt: skip


def case2_run(spec: EnsembleSpec, key: str, room1: Path, seed: int,
              prefix: str | None = None) -> PlannedRun:  # fmt: skip
    """Case 2 in ``room1`` (``CASE2_BUDGET`` x ``generations``), tested there.

    From ``prefix`` (its first ``generations``) when given: bit for bit the same run.
    """
    config = _config(spec, [(room1, CASE2_BUDGET * spec.generations)], seed, [room1])
    return PlannedRun(key=key, cell=(), experiment="case2", seed=seed, config=config,
                      start_from=prefix)  # fmt: skip


def prefix_run(spec: EnsembleSpec, key: str, room1: Path, seed: int) -> PlannedRun:
    """Case 1's first stage (room 1 x ``generations``): the population case 1 starts from."""
    config = _config(spec, [(room1, spec.generations)], seed, [room1], test_trials=1)
    return PlannedRun(key=key, cell=(), experiment="prefix", seed=seed, config=config)


def case1_run(spec: EnsembleSpec, key: str, rooms: Sequence[Path], seed: int,
              prefix: str) -> PlannedRun:  # fmt: skip
    """Case 1 in ``rooms[0:3]`` (``generations`` each) from ``prefix``, tested in all six."""
    schedule = [(room, spec.generations) for room in rooms[:3]]
    config = _config(spec, schedule, seed, rooms)
    return PlannedRun(key=key, cell=(), experiment="case1", seed=seed, config=config,
                      start_from=prefix)  # fmt: skip
