"""The one runner: a strategy evolved, checkpointed by time, resumed exactly, tested.

``train(config)`` runs a GA run (``TrainConfig``) or a CMA-ES run (``CmaConfig``) generation
by generation: the strategy (``aemrs.evolve.strategy``) asks a population, the run's
episodes score it (``training/plan.py``: a GA generation ``g`` one ``aemrs.evaluate`` per
trial ``t`` on ``seeding.derive(seed, EVAL, g, t)``), and the strategy is told the fitness.
Every stream is keyed by the seed and the generation (the GA's step draws from
``seeding.generator(seed, GA, g)``, its initial population from ``generator(seed, INIT)``),
so the checkpoint (the strategy's state, the best individuals, with the history appended
to ``history.csv``) is enough to continue bit for bit. A run checkpoints at most every
``CHECKPOINT_SECONDS`` within a stage, at the end of every stage and of the run, and on
Ctrl-C.

Validate, then act: ``train`` checks the whole config and loads every training and test room
before it creates or changes anything in the run directory, so a refused start leaves
nothing behind. ``config.json`` records the world the run is made in: the simulator's model
version (``_core.MODEL_VERSION``) and each training and test room's content key
(:func:`room_id`); ``resume`` refuses, before it touches a file, a run whose rooms have
changed or that another model version made (:func:`check_resume`).

"Best so far" is per schedule stage: the rooms of a schedule differ in difficulty, so
fitness is only compared within one stage. The history's ``best_so_far`` restarts at each
stage's first generation. Which individual is handed on (``config.select``: the best of the
last generation, of the last stage, of the whole run, or the last elites re-tested) is
``training/handon.py``'s.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core
from aemrs.evolve import ga
from aemrs.evolve.callbacks import GenerationRecord, TrainCallback
from aemrs.evolve.config import TrainConfig
from aemrs.evolve.strategy import Strategy
from aemrs.runs import files
from aemrs.runs.genome import genome_document
from aemrs.runs.run_dir import RunConfig, check_start, run_document
from aemrs.scoring.best_of import (
    GENERATIONS_CSV,
    test_generation_bests,
    write_generation_tests,
)
from aemrs.scoring.table import write_tables
from aemrs.scoring.trials import RoomTest, test_genome
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import model_kwargs
from aemrs.training.checkpoint import RunState, Writer
from aemrs.training.handon import hand_on
from aemrs.training.plan import Evaluator, RunPlan, plan_of
from aemrs.training.start import check_arguments, prepare_dir, remove_strays

__all__ = [
    "CHECKPOINT_SECONDS",
    "TrainInterrupted",
    "TrainResult",
    "train",
]


@dataclass(frozen=True, kw_only=True)
class TrainResult:
    """A finished, tested run.

    ``best_genome`` is the individual handed on (``config.select``, ``training/handon.py``),
    with its training fitness ``best_fitness`` from generation ``best_generation``: with
    ``"last"`` the best of the last generation, with ``"best-ever"`` the best seen in the
    last schedule stage (the highest training fitness over that stage's generations, the
    earliest on a tie; earlier stages trained in other rooms and are not compared), with
    ``"best-of-run"`` the best of all generations (each scored in its own room), with
    ``"retest"`` the last generation's elite with the best re-test mean. ``history`` holds one
    dict per generation with the keys of ``runs.HISTORY_FIELDS`` (its ``best_so_far`` is
    the best within the generation's stage, restarting at each stage); ``tests`` the chosen
    individual's test trials in ``config.test_rooms``.
    """

    config: RunConfig
    seed: int
    best_genome: np.ndarray
    best_fitness: float
    best_generation: int
    history: list[dict[str, Any]]
    out_dir: Path | None
    tests: tuple[RoomTest, ...]
    resumed_from: int = 0


class TrainInterrupted(KeyboardInterrupt):
    """Ctrl-C during ``train``: the last checkpoint is on disk (when there is a run dir)."""

    def __init__(self, out_dir: Path | None, completed: int) -> None:
        super().__init__(f"interrupted after {completed} generations")
        self.out_dir = out_dir
        self.completed = completed


CHECKPOINT_SECONDS = 1.0
"""Least time between two checkpoints within a schedule stage, seconds: a run also
checkpoints at the end of each stage, at its end and when it is interrupted."""


def train(
    config: RunConfig | None,
    *,
    out_dir: str | Path | None = None,
    callbacks: Iterable[TrainCallback] = (),
    resume: bool = False,
    threads: int | None = None,
    checkpoint_seconds: float = CHECKPOINT_SECONDS,
) -> TrainResult:
    """Run (or resume) a training run, test its chosen individual and save everything.

    Args:
        config: the run's config (a GA run's ``TrainConfig`` or a CMA-ES run's
            ``CmaConfig``); with ``resume`` it may be ``None`` (the saved one is used).
        out_dir: the run directory (config, history, checkpoint, best genome, tables), or
            ``None`` to keep everything in memory.
        callbacks: observers (``aemrs.evolve.callbacks.TrainCallback``); they never change the run.
        resume: continue the run in ``out_dir`` from its last checkpoint.
        threads: worker threads for ``evaluate`` (the results do not depend on it).
        checkpoint_seconds: least time between checkpoints within a stage (0: every
            generation); stage ends, the run's end and Ctrl-C always checkpoint.

    Raises:
        ConfigError: bad config (``None`` without ``resume``), a room that cannot be
            loaded, an existing run without ``resume``, a broken run dir, (``resume``) a run
            whose rooms changed or that another model version made, or a bad ``callbacks``
            entry, ``threads`` or ``checkpoint_seconds`` (named). Raised before any file is
            created or changed.
        RoomError / OSError: a room file is invalid or unreadable (also before any file).
        TrainInterrupted: Ctrl-C; with ``out_dir`` the last generation is checkpointed.

    """
    out = Path(out_dir) if out_dir is not None else None
    if resume and out is None:
        raise ConfigError("resume: needs the run directory (out_dir)")
    cbs = check_arguments(callbacks, threads, checkpoint_seconds)
    if out is not None:
        config, rooms = prepare_dir(config, out, resume)
    else:
        rooms = check_start(config, None)  # type: ignore[arg-type]
    assert config is not None
    plan = plan_of(config)
    state = RunState(plan.strategy, config.seed, keep=plan.elites)
    if resume and out is not None and (out / files.CHECKPOINT).exists():
        with plan.strategy.session():  # CMA-ES replays its told fitness
            state.load(out, plan)
    # Everything is checked: now act.
    if out is not None:
        if resume:
            remove_strays(out)
        else:
            out.mkdir(parents=True, exist_ok=True)
            files.write_json(out / files.CONFIG, run_document(config, rooms))
        # the checkpoint's rows only (a hard kill may have left more, or a partial line)
        files.write_history(out / files.HISTORY, state.history)
    resumed_from = state.next_generation
    writer = Writer()
    try:
        for cb in cbs:
            cb.on_start(config, resumed_from=resumed_from)
        with plan.strategy.session():
            _evolve(plan, state, out, cbs, threads, rooms, checkpoint_seconds, writer)
        return _finish(plan, state, out, cbs, threads, resumed_from, rooms, writer)
    except KeyboardInterrupt:
        if out is not None:
            writer.wait()  # a write under way ends first: Ctrl-C does not cut it short
            state.save(out, rewrite=True)  # the last finished generation
        raise TrainInterrupted(out, state.saved if out is not None else 0) from None
    finally:
        writer.close()


def _evolve(
    plan: RunPlan,
    state: RunState,
    out: Path | None,
    cbs: tuple[TrainCallback, ...],
    threads: int | None,
    rooms: dict[str, _core.Room],
    checkpoint_seconds: float,
    writer: Writer,
) -> None:
    last_save = time.monotonic()
    current_stage = -1
    total = plan.generations
    evaluator = plan.evaluator(rooms, threads)
    for g in range(state.next_generation, total):
        t0 = time.perf_counter()
        stage = plan.stage_of(g)
        spec = plan.stages[stage]
        room = rooms[spec.rooms[0]]
        if g == spec.start:  # best so far and best-ever are per stage
            state.best_ever = (-np.inf, -1, np.zeros(_core.GENOME_SIZE))
        if stage != current_stage:
            current_stage = stage
            for cb in cbs:
                cb.on_room(stage, room, spec.label, g)
        seeds, rng = evaluator.streams(g)
        fit, order, b, best_genome = _step(state, g, g + 1 < total, evaluator, room, rng)
        seconds = time.perf_counter() - t0
        row = _history_row(g, spec.label, fit, order, state.strategy, state, seconds)
        state.history.append(row)
        state.next_generation = g + 1
        state.commit()
        stage_end = g + 1 == spec.start + spec.generations
        if out is not None and (stage_end or time.monotonic() - last_save >= checkpoint_seconds):
            state.save(out, writer=writer)
            last_save = time.monotonic()
        if cbs:
            record = _record(plan.config, row, stage, room, best_genome, b, seeds)
            for cb in cbs:
                cb.on_generation(record)


def _step(
    state: RunState,
    g: int,
    more: bool,
    evaluator: Evaluator,
    room: _core.Room,
    rng: np.random.Generator | None,
) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
    """Generation ``g``: ask, evaluate, tell (``more``: another generation follows).

    Returns its fitness, ranking, best index and best genome.
    """
    strategy = state.strategy
    population, search = strategy.ask(state.search)
    # the pool evaluates this generation (the GA's random rows begun during the last step)
    # while this thread makes the next step's draws, then joins in
    evaluation = evaluator.rest(g, population, room)
    early = None
    if more:
        search, early = strategy.prepare(search, rng)
    fit = evaluation()
    if early is not None and len(early):
        evaluator.begin(g + 1, early)  # the pool's work while this thread breeds
    order, b, best_genome = _rank(state, g, population, fit)
    if more:
        search = strategy.tell(search, fit)
    state.search = search
    return fit, order, b, best_genome


def _history_row(
    g: int,
    label: str,
    fit: np.ndarray,
    order: np.ndarray,
    strategy: Strategy[Any],
    state: RunState,
    seconds: float,
) -> dict[str, Any]:
    """Generation ``g``'s ``history.csv`` row (``order``: its ranking, best first)."""
    best_so_far = state.best_ever[0]
    return {
        "generation": g,
        "room": label,
        "best": float(fit[order[0]]),
        "elite_mean": strategy.elite_mean(fit, order),
        "mean": float(np.mean(fit)),
        "worst": float(fit[order[-1]]),
        "best_so_far": best_so_far,
        "seconds": seconds,
    }


def _rank(
    state: RunState, g: int, population: np.ndarray, fit: np.ndarray
) -> tuple[np.ndarray, int, np.ndarray]:
    """Rank generation ``g``'s fitness: (ranking, best index, its genome); the best kept.

    ``order[0]`` is argmax's (first) best.
    """
    order = ga.rank(fit)
    b = int(order[0])
    best = float(fit[b])
    best_genome = population[b].copy()
    if best > state.best_ever[0]:
        state.best_ever = (best, g, best_genome)
    state.last_best = (best, g, best_genome)
    state.generation_best.append(best_genome)
    top = order[: state.keep]
    state.last_elites = (fit[top].copy(), population[top])
    return order, b, best_genome


def _record(
    config: RunConfig,
    row: dict[str, Any],
    stage: int,
    room: _core.Room,
    best_genome: np.ndarray,
    best_index: int,
    seeds: tuple[int, ...],
) -> GenerationRecord:
    """What the callbacks see of generation ``row["generation"]`` (its history row and more)."""
    return GenerationRecord(
        generation=row["generation"],
        stage=stage,
        room=room,
        room_label=row["room"],
        best=row["best"],
        mean=row["mean"],
        worst=row["worst"],
        best_so_far=row["best_so_far"],
        seconds=row["seconds"],
        best_genome=best_genome,
        best_index=best_index,
        eval_seeds=seeds,
        steps=config.steps,
        noise=config.noise,
        noise_model=config.noise_model,
        fitness=config.fitness,
        model=model_kwargs(config),
    )


def _finish(
    plan: RunPlan,
    state: RunState,
    out: Path | None,
    cbs: tuple[TrainCallback, ...],
    threads: int | None,
    resumed_from: int,
    rooms: dict[str, _core.Room],
    writer: Writer,
) -> TrainResult:
    config = plan.config
    fitness, generation, genome = hand_on(plan, state, rooms, threads)
    tests = test_genome(
        genome,
        config.test_rooms,
        trials=config.test_trials,
        seed=config.seed,
        case=config.case,
        threads=threads,
        loaded=rooms,
        **config.episode_kwargs,
    )
    writer.wait()  # the last checkpoint is on disk (or its error raised) before the results
    if out is not None:
        _generation_tests(plan, state, out, rooms, threads)
        doc = genome_document(
            genome,
            fitness=fitness,
            generation=generation,
            seed=config.seed,
            config=plan.best_config,
        )
        files.write_json(out / files.BEST, doc)
        write_tables(out, tests, case=config.case)
    result = TrainResult(
        config=config,
        seed=config.seed,
        best_genome=np.array(genome, dtype=np.float64),
        best_fitness=float(fitness),
        best_generation=int(generation),
        history=[dict(r) for r in state.history],
        out_dir=out,
        tests=tests,
        resumed_from=resumed_from,
    )
    for cb in cbs:
        cb.on_finish(result)
    return result


def _generation_tests(
    plan: RunPlan,
    state: RunState,
    out: Path,
    rooms: dict[str, _core.Room],
    threads: int | None,
) -> None:
    """A random search's ``generations.csv``: each generation's best tested (its best-of-B)."""
    config = plan.config
    if isinstance(config, TrainConfig) and config.strategy == "random":
        test = test_generation_bests(config, state.generation_best, rooms=rooms, threads=threads)
        fitness = [row["best"] for row in state.history]
        write_generation_tests(out / GENERATIONS_CSV, fitness, test)
