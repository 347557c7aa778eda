"""``aemrs ensemble``: case 1 against case 2 over many calibrated room sets.

The pre-registered procedure of docs/preregistration.md, in phases, each resumable (a
finished run is reused, an interrupted one resumed; the screening is recomputed, it is
deterministic and takes seconds):

1. room-1 draws screened by their case-2 runs (``ensemble_screen.variants``);
2. candidates for slots 2..6 screened per accepted variant (``ensemble_screen.screen``):
   the sets are its accepted candidates in draw order;
3. the fresh seeds' case-2 runs and case-1 prefixes (room 1 x ``generations``) per variant;
4. case 1 in every set from its variant's prefix (bit for bit the run from scratch);
5. every fresh robot tested in its set's six rooms (case 2: its best genome tested in the
   set's rooms on its own test streams; case 1: its run's test, episodes recovered by
   ``episodes.episode_scores``), the analysis (``ensemble_stats``), ``ensemble.json``,
   the report, its figures and its run manifest.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.experiments.ensemble_plan import EnsembleSpec, case1_run, case2_run, prefix_run
from aemrs.experiments.ensemble_screen import (
    SLOTS,
    Variant,
    screen,
    screening_runs,
    variants,
    write_room,
)
from aemrs.experiments.ensemble_stats import SetScores
from aemrs.experiments.episodes import episode_scores
from aemrs.experiments.executors import Executor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.sweep import execute
from aemrs.scoring.trials import test_genome
from aemrs.sim.generate import GeneratedRoom

__all__ = ["EnsembleRun", "SetPlan", "collect", "plan_sets", "run"]


@dataclass(frozen=True, kw_only=True)
class SetPlan:
    """One room set: its name, variant (room-1 draw seed), rooms and their files."""

    name: str
    variant: int
    rooms: tuple[GeneratedRoom, ...]
    paths: tuple[Path, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the rooms by design, slot, seed and key (enough to rebuild them)."""
        return {
            "name": self.name, "variant": self.variant,
            "rooms": [{"design": r.design, "slot": r.slot, "seed": r.seed, "key": r.key,
                       "features": r.features} for r in self.rooms],
        }  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class EnsembleRun:
    """What one call ran: the variants screened, the sets, their runs and scores."""

    spec: EnsembleSpec
    variants: tuple[Variant, ...]
    sets: tuple[SetPlan, ...]
    scores: tuple[SetScores, ...]
    runs: tuple[PlannedRun, ...]


def plan_sets(spec: EnsembleSpec, out: Path, accepted: Sequence[Variant]) -> list[SetPlan]:
    """The sets of each accepted variant: its j-th accepted candidate of every slot."""
    sets = []
    for v in accepted:
        chosen = {slot: v.chosen(slot) for slot in SLOTS}
        for j in range(len(chosen[SLOTS[0]])):
            rooms = (v.room, *(chosen[slot][j] for slot in SLOTS))
            paths = tuple(write_room(out, r) for r in rooms)
            sets.append(SetPlan(name=f"v{v.seed}-{j + 1:02d}", variant=v.seed, rooms=rooms,
                                paths=paths))  # fmt: skip
    return sets


def _prefixes(spec: EnsembleSpec, accepted: Sequence[Variant]) -> list[PlannedRun]:
    """Per variant and test seed: room 1 x ``generations``, what both cases start from."""
    return [
        prefix_run(spec, _prefix_key(v.seed, s), v.path, s) for v in accepted for s in spec.seeds
    ]


def _prefix_key(variant: int, seed: int) -> str:
    return f"fresh/room1-{variant}/prefix-s{seed}"


def _case2(spec: EnsembleSpec, accepted: Sequence[Variant]) -> list[PlannedRun]:
    """Per variant and test seed: case 2 in room 1, from the prefix (its first 60 of 180)."""
    return [
        case2_run(
            spec, f"fresh/room1-{v.seed}/case2-s{s}", v.path, s, prefix=_prefix_key(v.seed, s)
        )
        for v in accepted
        for s in spec.seeds
    ]


def _case1(spec: EnsembleSpec, sets: Sequence[SetPlan]) -> list[PlannedRun]:
    return [
        case1_run(
            spec,
            f"sets/{p.name}/case1-s{s}",
            p.paths,
            s,
            prefix=f"fresh/room1-{p.variant}/prefix-s{s}",
        )
        for p in sets
        for s in spec.seeds
    ]


def collect(spec: EnsembleSpec, out: Path, sets: Sequence[SetPlan],
            threads: int | None = None) -> list[SetScores]:  # fmt: skip
    """Every set's per-seed scores and single episodes (%), both cases, in its six rooms."""
    got = []
    for p in sets:
        specs = [str(path) for path in p.paths]
        c1, c2 = [], []
        for s in spec.seeds:
            eps = episode_scores(out / f"sets/{p.name}/case1-s{s}", threads=threads)
            c1.append([eps[x] for x in specs])
            run2 = out / f"fresh/room1-{p.variant}/case2-s{s}"
            config = runs.read_run_config(run2)
            genome, _ = runs.load_genome(run2 / runs.BEST)
            tests = test_genome(genome, specs, trials=config.test_trials, seed=s,
                                threads=threads, **config.episode_kwargs)  # fmt: skip
            c2.append([100.0 * np.asarray(t.fitness, dtype=np.float64) for t in tests])
        e1, e2 = np.array(c1), np.array(c2)
        got.append(SetScores(
            name=p.name, variant=p.variant, seeds=tuple(spec.seeds),
            case1=e1.mean(axis=2), case2=e2.mean(axis=2), case1_episodes=e1,
            case2_episodes=e2, features={str(r.slot): dict(r.features) for r in p.rooms},
        ))  # fmt: skip
    return got


def run(
    spec: EnsembleSpec,
    *,
    out_dir: str | Path,
    executor: Executor | None = None,
    threads: int | None = None,
    log: Callable[[str], None] = lambda _: None,
) -> EnsembleRun:
    """Run (or resume) the whole ensemble of ``spec`` below ``out_dir``; its scores."""
    out = Path(out_dir).resolve()  # the rooms' paths in every config are absolute
    out.mkdir(parents=True, exist_ok=True)
    drawn = variants(spec, out, executor=executor, log=log)
    accepted = [
        screen(spec, v, spec.sets_of(i), log) for i, v in enumerate(v for v in drawn if v.accepted)
    ]
    screened = {v.seed: v for v in accepted}
    drawn = [screened.get(v.seed, v) for v in drawn]
    sets = plan_sets(spec, out, accepted)
    prefixes = _prefixes(spec, accepted)
    log(f"{len(sets)} sets; {len(prefixes)} prefixes (room 1 x {spec.generations})")
    execute(prefixes, out, executor=executor)
    runs_from = _case2(spec, accepted) + _case1(spec, sets)
    log(f"{len(runs_from)} case-2 and case-1 runs from the prefixes")
    execute(runs_from, out, executor=executor)
    scores = collect(spec, out, sets, threads)
    all_runs = (
        [r for v in drawn for r in screening_runs(spec, v.room, v.path)] + prefixes + runs_from
    )
    return EnsembleRun(spec=spec, variants=tuple(drawn), sets=tuple(sets),
                       scores=tuple(scores), runs=tuple(all_runs))  # fmt: skip


def document(result: EnsembleRun) -> dict[str, Any]:
    """``ensemble.json``: the spec, every variant and candidate screened, the sets, the scores."""
    coverage = result.spec.coverage
    return {
        "format": "aemrs-ensemble", "version": 1, "aemrs_version": _core.__version__,
        "model_version": _core.MODEL_VERSION, "spec": result.spec.to_dict(),
        "variants": [
            {"seed": v.seed, "key": v.room.key, "scores": list(v.scores),
             "band": list(v.band(coverage)), "accepted": v.accepted,
             "candidates": [c.to_dict() for c in v.candidates]}
            for v in result.variants
        ],
        "sets": [p.to_dict() for p in result.sets],
        "scores": [
            {"set": s.name, "seeds": list(s.seeds), "case1": s.case1.tolist(),
             "case2": s.case2.tolist()}
            for s in result.scores
        ],
    }  # fmt: skip
