"""``aemrs ceiling``: what the 8-5-2 controller class reaches in each room (a lower bound).

For each given room a **specialist** is optimised with CMA-ES (:mod:`aemrs.cmaes`: population
24, sigma0 0.5, a candidate's fitness is one episode in its training room, the run stops when
the episode budget is spent) on that room alone, and optionally one **generalist** over all
the given rooms, for seeds ``0..N-1``. Each handed-on genome is then tested in every given
room (``aemrs.test_genome``: 10 trials per room, the run seed's test stream, which depends on
the room alone, so the specialist's own-room cell is exactly its run's ``table.csv``). The
**transfer matrix** has one row per training set (each room, then the generalist) and one
column per test room; a cell is the mean ± 95 % Student-t CI half-width over seeds of the
exploration %. Beside it: the paper's Table 1 values (case 1 / case 2), the best scripted
baseline (``aemrs.BASELINES``, the best per room by its mean over the seeds, each seed's
value the mean of ``test_trials`` trials, ``aemrs.test_baseline``) and an open-loop
boustrophedon (:func:`boustrophedon`, one deterministic episode).

What it is: a LOWER BOUND on the class's true ceiling in each room, what one optimiser
found with one budget; :func:`growth` shows how a specialist's own-room score grows with the
budget.

Runs are kept and reused: run ``(room, seed)`` lives in
``OUT/<set>-<n>-<key>/<settings>/s<seed>`` (``<key>``: the first 8 hex digits of the room's
content key, ``room_id``, i.e. of the SHA-256 of its canonical TOML as ``sha256sum`` prints
it, so an edited room is a new folder; a room file
gives ``<file stem>-<key>``; the generalist ``generalist-<key of the rooms>``; ``<settings>``
the budget, reading, noise, steps and test trials, e.g. ``e72000-centre-additive-all-1000steps
-10trials``), a CMA-ES run folder (``config.json`` with strategy ``cma-es``, the model
version and the rooms' content keys, which ``cmaes.run`` checks before reusing a finished
run or resuming an unfinished one). ``OUT/ceiling.md`` and
``OUT/ceiling.csv`` (``OUT/growth-<room>.md`` / ``.csv``) are written atomically.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.experiments.boustrophedon import FORWARD_MM, boustrophedon, boustrophedons
from aemrs.experiments.ceiling_runs import (
    GENERALIST,
    Counter,
    check_rooms,
    check_seeds,
    run_config,
    run_dir,
)
from aemrs.experiments.executors import Executor
from aemrs.experiments.growth import DEFAULT_BUDGETS, Growth, growth
from aemrs.experiments.transfer import (
    CEILING_CSV,
    CEILING_FIELDS,
    CEILING_MD,
    Ceiling,
    MatrixRow,
    ceiling_csv,
    ceiling_document,
    format_matrix,
)
from aemrs.scoring.trials import test_baseline, test_genome
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.sim.rooms import room_label

__all__ = [
    "CEILING_CSV",
    "CEILING_FIELDS",
    "CEILING_MD",
    "DEFAULT_BUDGETS",
    "FORWARD_MM",
    "GENERALIST",
    "Ceiling",
    "Growth",
    "MatrixRow",
    "boustrophedon",
    "ceiling",
    "ceiling_csv",
    "ceiling_document",
    "format_matrix",
    "growth",
    "run_dir",
]


def ceiling(
    rooms: Sequence[str],
    *,
    episodes: int = 72_000,
    seeds: int = 3,
    generalist: bool = False,
    fitness: str = DEFAULT_FITNESS,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    steps: int = 1000,
    test_trials: int = 10,
    trials: int = 1,
    out_dir: str | Path | None = "runs/ceiling",
    threads: int | None = None,
    log: Callable[[str], None] | None = None,
    command: str = "",
    executor: Executor | None = None,
) -> Ceiling:
    """Optimise a specialist per room (and a generalist), test each everywhere, write the matrix.

    Args:
        rooms: room specs (``SET:N`` or TOML paths); the rows' training rooms and the columns.
        episodes: the CMA-ES episode budget of each run (specialist and generalist alike).
        seeds: runs per row, seeds ``0..seeds-1``.
        generalist: also optimise one controller on all ``rooms`` at once (a candidate's
            fitness: the mean of one episode per room).
        fitness: the fitness reading, in training and in the tests.
        noise: sensor noise on or off.
        noise_model: how the noise enters a reading (``aemrs.NOISE_MODELS``).
        steps: steps per episode.
        test_trials: test episodes per room and seed (and per baseline).
        trials: training episodes (noise streams) per candidate and room; a candidate's
            fitness is their mean, and each counts against ``episodes``.
        out_dir: where runs are kept and reused and ``ceiling.md`` / ``ceiling.csv`` are
            written; ``None``: nothing is kept.
        threads: worker threads (results do not depend on it).
        log: called with one line per run (``None``: quiet).
        command: the command line to quote in ``ceiling.md``.
        executor: where the runs run (``experiments/executors``; default: in this process,
            as many at once as fill the cores); results do not depend on it.

    Raises:
        ConfigError: a bad room or setting (checked before anything runs), or a run folder
            holding a run with other settings or of another model version.

    """
    t0 = time.perf_counter()
    specs, labels = check_rooms(rooms)
    seed_list = check_seeds(seeds)
    kw: dict[str, Any] = {
        "episodes": episodes, "fitness": fitness, "noise": noise, "noise_model": noise_model,
        "steps": steps, "test_trials": test_trials, "trials": trials,
    }  # fmt: skip
    groups: list[tuple[str, tuple[str, ...]]] = [(room_label(s), (s,)) for s in specs]
    if generalist:
        groups.append((GENERALIST, specs))
    plan = [[run_config(group, seed, **kw) for seed in seed_list] for _, group in groups]
    out = Path(out_dir) if out_dir is not None else None
    episode = plan[0][0].episode_kwargs
    counter = Counter(total=sum(len(p) for p in plan), log=log)
    done = iter(counter.run_all([c for p in plan for c in p], out, threads, executor))
    rows: list[MatrixRow] = []
    for (label, group), configs in zip(groups, plan, strict=True):
        got = tuple(next(done) for _ in configs)
        scores: dict[str, list[float]] = {lb: [] for lb in labels}
        for run in got:
            tests = test_genome(
                run.genome, specs, trials=test_trials, seed=run.config.seed, threads=threads,
                **episode,
            )  # fmt: skip
            for t in tests:
                scores[t.label].append(t.mean_pct)
        rows.append(MatrixRow(label=label, trained=group, scores=scores, runs=got))
    baseline = _best_baselines(specs, seed_list, test_trials, episode)
    mower = boustrophedons(specs, steps, fitness)
    result = Ceiling(
        specs=specs, labels=labels, seeds=seed_list, rows=tuple(rows), baseline=baseline,
        boustrophedon=mower, config=plan[0][0], trained=counter.trained,
        seconds=time.perf_counter() - t0, table="", out_dir=out,
    )  # fmt: skip
    result = dataclasses.replace(result, table=format_matrix(result))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        runs.atomic_write_text(out / CEILING_MD, ceiling_document(result, command=command))
        runs.atomic_write_text(out / CEILING_CSV, ceiling_csv(result))
    return result


def _best_baselines(
    specs: Sequence[str], seeds: Sequence[int], trials: int, episode: dict[str, Any]
) -> dict[str, tuple[str, list[float]]]:
    per: dict[str, dict[str, list[float]]] = {name: {} for name in _core.BASELINES}
    for name in _core.BASELINES:
        for seed in seeds:
            for t in test_baseline(name, specs, trials=trials, seed=seed, **episode):
                per[name].setdefault(t.label, []).append(t.mean_pct)
    best: dict[str, tuple[str, list[float]]] = {}
    for s in specs:
        lb = room_label(s)
        name = max(_core.BASELINES, key=lambda n: float(np.mean(per[n][lb])))
        best[lb] = (name, per[name][lb])
    return best
