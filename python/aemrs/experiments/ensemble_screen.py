"""The ensemble's calibration: room-1 variants and candidate rooms screened by case 2.

Case 2 trains in room 1 only, so a candidate for slots 2..6 is screened by testing alone:
the screening seeds' case-2 robots of a variant are tested in it (each robot's run test,
``test_trials`` episodes on its own test stream) and the candidate is accepted when the
paper's case-2 value for its slot lies in the central ``coverage`` band of those outcomes
(:func:`~aemrs.experiments.ensemble_plan.accepts`): rejection sampling, drawn in order,
never a search for the closest. Room-1 draws are accepted by the same rule on the
screening runs' own room-1 tests. Only the screening seeds screen anything.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import runs
from aemrs.evolve.config import TrainConfig
from aemrs.experiments.ensemble_plan import (
    EnsembleSpec,
    accepts,
    band,
    case2_run,
    room_seed,
)
from aemrs.experiments.executors import Executor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.sweep import execute
from aemrs.runs.run_dir import finished_scores
from aemrs.scoring.trials import test_genome
from aemrs.sim.errors import ConfigError
from aemrs.sim.generate import GeneratedRoom, generate_room
from aemrs.sim.rooms import BUNDLED_ROOMS, room_id

__all__ = [
    "SLOTS",
    "Candidate",
    "Variant",
    "room_path",
    "screen",
    "screening_runs",
    "variants",
    "write_room",
]

SLOTS = tuple(range(2, BUNDLED_ROOMS + 1))
"""The slots screened against a variant's case-2 robots (slot 1 is the variant itself)."""


@dataclass(frozen=True, kw_only=True)
class Candidate:
    """One screened draw: its slot and seed, room key, band of outcomes, and the verdict."""

    slot: int
    seed: int
    key: str
    low: float
    high: float
    median: float
    accepted: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return dict(self.__dict__)


@dataclass(frozen=True, kw_only=True)
class Variant:
    """A room-1 draw: its screening runs' room-1 outcomes, band and verdict.

    An accepted one also holds the candidates screened for it, in draw order.
    """

    seed: int
    room: GeneratedRoom
    path: Path
    runs: tuple[Path, ...]
    scores: tuple[float, ...]
    accepted: bool
    candidates: tuple[Candidate, ...] = ()

    def band(self, coverage: float) -> tuple[float, float]:
        """The band of its screening runs' room-1 outcomes."""
        return band(self.scores, coverage)

    def chosen(self, slot: int) -> list[GeneratedRoom]:
        """The accepted candidates of ``slot``, in draw order, as rooms."""
        return [
            generate_room(self.room.design, slot, c.seed)
            for c in self.candidates
            if c.slot == slot and c.accepted
        ]


def room_path(out: Path, room: GeneratedRoom) -> Path:
    """Where the ensemble keeps a generated room's file: ``rooms/<key>.toml``."""
    return out / "rooms" / f"{room.key}.toml"


def write_room(out: Path, room: GeneratedRoom) -> Path:
    """Write ``room``'s file once (atomically); its path. The name is its content key."""
    path = room_path(out, room)
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        runs.atomic_write_text(path, room.toml)
    return path


def screening_runs(spec: EnsembleSpec, room: GeneratedRoom, path: Path) -> list[PlannedRun]:
    """A room-1 draw's screening runs: case 2 there on every screening seed."""
    return [
        replace(
            case2_run(spec, f"screening/room1-{room.seed}/case2-s{s}", path, s),
            experiment="screening",
        )
        for s in spec.screen_seeds
    ]


def variants(
    spec: EnsembleSpec,
    out: Path,
    *,
    executor: Executor | None,
    log: Callable[[str], None],
) -> list[Variant]:
    """Room-1 draws 1, 2, ... screened until ``spec.variants`` are accepted (all returned)."""
    got: list[Variant] = []
    seed = 0
    while sum(v.accepted for v in got) < spec.variants:
        need = spec.variants - sum(v.accepted for v in got)
        batch = range(seed + 1, min(seed + need, spec.max_variants) + 1)
        if not batch:
            raise ConfigError(
                f"ensemble: {sum(v.accepted for v in got)} of {spec.max_variants} room-1 draws "
                f"accepted, {spec.variants} needed (raise --max-variants)"
            )
        rooms = [generate_room(spec.design, 1, s) for s in batch]
        planned = [r for room in rooms for r in screening_runs(spec, room, write_room(out, room))]
        execute(planned, out, executor=executor)
        for room in rooms:
            got.append(_variant(spec, out, room))
            v = got[-1]
            lo, hi = v.band(spec.coverage)
            log(f"room-1 draw {room.seed} ({room.key[:8]}): band {lo:.1f}-{hi:.1f}, "
                f"{'accepted' if v.accepted else 'rejected'}")  # fmt: skip
        seed = batch[-1]
    return got


def _variant(spec: EnsembleSpec, out: Path, room: GeneratedRoom) -> Variant:
    path = room_path(out, room)
    dirs = tuple(out / r.key for r in screening_runs(spec, room, path))
    scores = []
    for d in dirs:
        config = runs.read_run_config(d)
        got = finished_scores(d, test_rooms=config.test_rooms, test_trials=config.test_trials)
        if got is None:
            raise ConfigError(f"{d}: the screening run has not finished")
        scores.append(got[config.test_rooms[0]])
    return Variant(seed=room.seed, room=room, path=path, runs=dirs, scores=tuple(scores),
                   accepted=accepts(scores, spec.targets[0], spec.coverage))  # fmt: skip


def _outcomes(genomes: Sequence[np.ndarray], seeds: Sequence[int], config: TrainConfig,
              room: GeneratedRoom) -> list[float]:  # fmt: skip
    """Each screening robot's run test in ``room`` (its test stream, ``test_trials`` trials)."""
    spec = f"<{room.key}>"
    return [
        test_genome(
            g,
            [spec],
            trials=config.test_trials,
            seed=s,
            loaded={spec: room.room},
            **config.episode_kwargs,
        )[0].mean_pct
        for g, s in zip(genomes, seeds, strict=True)
    ]


def screen(spec: EnsembleSpec, variant: Variant, sets: int,
           log: Callable[[str], None]) -> Variant:  # fmt: skip
    """``variant`` with candidates drawn for each slot until ``sets`` are accepted."""
    genomes = [runs.load_genome(d / runs.BEST)[0] for d in variant.runs]
    config = runs.read_run_config(variant.runs[0])
    found: list[Candidate] = []
    for slot in SLOTS:
        accepted = 0
        for i in range(spec.max_candidates):
            room = generate_room(spec.design, slot, room_seed(variant.seed, i))
            if room.key != room_id(room.room):  # the generator's key is the content's
                raise ConfigError(f"design {spec.design}: slot {slot} seed {room.seed}: key")
            scores = _outcomes(genomes, spec.screen_seeds, config, room)
            lo, hi = band(scores, spec.coverage)
            ok = accepts(scores, spec.targets[slot - 1], spec.coverage)
            found.append(Candidate(slot=slot, seed=room.seed, key=room.key, low=lo, high=hi,
                                   median=float(np.median(scores)), accepted=ok))  # fmt: skip
            accepted += ok
            if accepted == sets:
                break
        else:
            raise ConfigError(
                f"ensemble: room-1 draw {variant.seed}, slot {slot}: {accepted} of "
                f"{spec.max_candidates} candidates accepted, {sets} needed "
                "(raise --max-candidates)"
            )
        n = sum(c.slot == slot for c in found)
        log(f"room-1 draw {variant.seed}, slot {slot}: {accepted} of {n} accepted")
    return Variant(**{**variant.__dict__, "candidates": tuple(found)})
