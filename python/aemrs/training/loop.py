"""The training loop: evolve, checkpoint by time, resume exactly, test the result.

``train(config)`` runs the schedule of ``config`` generation by generation. Generation
``g`` evaluates its population with one ``aemrs.evaluate`` call per trial ``t`` (seed
``seeding.derive(seed, EVAL, g, t)``), then draws the next population from
``seeding.generator(seed, GA, g)``. The initial population comes from
``seeding.generator(seed, INIT)``. A run therefore needs no saved RNG state: the checkpoint
(population, best individuals, with the history appended to ``history.csv``) is enough to
continue bit for bit. A run checkpoints at most every ``CHECKPOINT_SECONDS`` within a stage,
at the end of every stage and of the run, and on Ctrl-C.

Validate, then act: ``train`` checks the whole config and loads every training and test room
before it creates or changes anything in the run directory, so a refused start leaves
nothing behind. ``config.json`` records the world the run is made in: the simulator's model
version (``_core.MODEL_VERSION``) and each training and test room's content key
(:func:`room_id`); ``resume`` refuses, before it touches a file, a run whose rooms have
changed or that another model version made (:func:`check_resume`).

"Best so far" is per schedule stage: the rooms of a schedule differ in difficulty, so
fitness is only compared within one stage. The history's ``best_so_far`` restarts at each
stage's first generation, and ``select="best-ever"`` hands on the best individual seen in
the last stage.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve import ga
from aemrs.evolve.callbacks import GenerationRecord, TrainCallback
from aemrs.evolve.config import TrainConfig
from aemrs.runs import files
from aemrs.runs.genome import genome_document
from aemrs.runs.run_dir import check_resume, check_start, run_document
from aemrs.scoring.table import write_tables
from aemrs.scoring.trials import RoomTest, room_labels, test_genome
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError

if TYPE_CHECKING:
    from concurrent.futures import Future, ThreadPoolExecutor

__all__ = [
    "CHECKPOINT_SECONDS",
    "TrainInterrupted",
    "TrainResult",
    "train",
]


@dataclass(frozen=True, kw_only=True)
class TrainResult:
    """A finished, tested run.

    ``best_genome`` is the individual handed on (``config.select``), with its training
    fitness ``best_fitness`` from generation ``best_generation``: with ``"last"`` the best
    of the last generation, with ``"best-ever"`` the best seen in the last schedule stage
    (the highest training fitness over that stage's generations, the earliest on a tie;
    earlier stages trained in other rooms and are not compared). ``history`` holds one
    dict per generation with the keys of ``runs.HISTORY_FIELDS`` (its ``best_so_far`` is
    the best within the generation's stage, restarting at each stage); ``tests`` the chosen
    individual's test trials in ``config.test_rooms``.
    """

    config: TrainConfig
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


class _State:
    """What a checkpoint holds: everything needed to continue the run.

    ``best_ever`` is ``(fitness, generation, genome)`` of the best individual seen in the
    current schedule stage (reset when a stage starts); ``last_best`` that of the last
    evaluated generation. ``committed`` is the last finished generation's
    ``(next_generation, population, best_ever, last_best)``, set in one assignment, so
    that a Ctrl-C at any moment finds a consistent state to checkpoint; ``saved`` is the
    ``next_generation`` of the checkpoint on disk.

    The history is not in the checkpoint: its rows are appended to ``history.csv`` before
    the checkpoint that counts them is written, and a resume reads the first
    ``next_generation`` rows back (a hard kill may leave more, or a partial line).
    """

    def __init__(self, config: TrainConfig) -> None:
        self.next_generation = 0
        self.saved = 0
        self.population = ga.random_population(
            seeding.generator(config.seed, seeding.INIT),
            config.ga.population,
            init_range=config.ga.init_range,
            genes=_core.GENOME_SIZE,
        )
        self.history: list[dict[str, Any]] = []
        self.best_ever = (-np.inf, -1, np.zeros(_core.GENOME_SIZE))
        self.last_best = (-np.inf, -1, np.zeros(_core.GENOME_SIZE))
        self.commit()

    def commit(self) -> None:
        self.committed = (self.next_generation, self.population, self.best_ever, self.last_best)

    def save(self, out: Path, *, rewrite: bool = False, writer: _Writer | None = None) -> None:
        """Append the committed generations' history rows, then write the checkpoint.

        ``rewrite`` (on Ctrl-C, which may have cut a ``save`` short) writes the whole
        history afresh instead, so that it holds exactly the checkpoint's rows. With a
        ``writer``, the files are written on its thread (``saved`` counts them at once).
        """
        nxt, population, best_ever, last_best = self.committed
        rows = self.history[:nxt] if rewrite else self.history[self.saved : nxt]
        checkpoint = nxt > self.saved  # else nothing new (none before the first generation)
        state = {
            "next_generation": nxt,
            "best_ever": [best_ever[0], best_ever[1]],
            "last_best": [last_best[0], last_best[1]],
        }
        arrays = {
            "population": population,
            "best_ever_genome": best_ever[2],
            "last_best_genome": last_best[2],
        }

        def write() -> None:
            if rewrite:
                files.write_history(out / files.HISTORY, rows)
            elif rows:
                files.append_history(out / files.HISTORY, rows)
            if checkpoint:
                files.save_checkpoint(out / files.CHECKPOINT, state, arrays)

        self.saved = max(self.saved, nxt)
        if writer is None:
            write()
        else:
            writer.submit(write)

    def load(self, out: Path, config: TrainConfig) -> None:
        path = out / files.CHECKPOINT
        state, arrays = files.load_checkpoint(path)
        try:
            pop = arrays["population"]
            if pop.shape != (config.ga.population, _core.GENOME_SIZE):
                raise ValueError(f"population shape {pop.shape}")
            nxt = int(state["next_generation"])
            history = files.read_history(out / files.HISTORY)[:nxt]
            if not 1 <= nxt <= config.generations or len(history) != nxt:
                raise ValueError(f"next_generation {nxt} with {len(history)} history rows")
            self.next_generation = nxt
            self.population = pop
            self.history = history
            fe, ge = state["best_ever"]
            fl, gl = state["last_best"]
            self.best_ever = (float(fe), int(ge), arrays["best_ever_genome"])
            self.last_best = (float(fl), int(gl), arrays["last_best_genome"])
            _check_stage_best(config, self.history, self.best_ever)
        except (KeyError, TypeError, ValueError, OSError) as exc:
            raise ConfigError(f"{path}: checkpoint does not match the run ({exc})") from None
        self.saved = nxt
        self.commit()


def _check_stage_best(
    config: TrainConfig, history: list[dict[str, Any]], best: tuple[float, int, Any]
) -> None:
    """Check that a loaded checkpoint keeps its best so far per stage, as ``_evolve`` does.

    A history whose best so far compares across stages would not continue the run this
    version makes, so it is refused (ValueError).
    """
    top = -np.inf
    for g, row in enumerate(history):
        if int(row["generation"]) != g:
            raise ValueError(f"history row {g} is generation {row['generation']}")
        stage = config.stage_of(g)
        if g == config.stage_start(stage):
            top = -np.inf
        top = max(top, float(row["best"]))
        if float(row["best_so_far"]) != top:
            raise ValueError(
                f"best_so_far of generation {g} is not the best of its stage so far "
                "(across stages? re-run it)"
            )
    start = config.stage_start(config.stage_of(len(history) - 1))
    if best[0] != top or not start <= best[1] < len(history):
        raise ValueError(f"best_ever (generation {best[1]}) is not the best of the current stage")


def _prepare_dir(
    config: TrainConfig | None, out: Path, resume: bool
) -> tuple[TrainConfig, dict[str, _core.Room]]:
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
    return cast(TrainConfig, config), rooms


def _remove_strays(out: Path) -> None:
    for name in (files.CONFIG, files.HISTORY, files.CHECKPOINT, files.BEST, files.TABLE_CSV,
                 files.TABLE_MD):  # fmt: skip
        for stray in out.glob(f".{name}.*.tmp"):  # left by a hard kill mid-write
            stray.unlink(missing_ok=True)


def train(
    config: TrainConfig | None,
    *,
    out_dir: str | Path | None = None,
    callbacks: Iterable[TrainCallback] = (),
    resume: bool = False,
    threads: int | None = None,
    checkpoint_seconds: float = CHECKPOINT_SECONDS,
) -> TrainResult:
    """Run (or resume) a training run, test its chosen individual and save everything.

    Args:
        config: the run's config; with ``resume`` it may be ``None`` (the saved one is used).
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
    cbs = _check_arguments(callbacks, threads, checkpoint_seconds)
    if out is not None:
        config, rooms = _prepare_dir(config, out, resume)
    else:
        rooms = check_start(config, None)  # type: ignore[arg-type]
    assert isinstance(config, TrainConfig)
    state = _State(config)
    if resume and out is not None and (out / files.CHECKPOINT).exists():
        state.load(out, config)
    # Everything is checked: now act.
    if out is not None:
        if resume:
            _remove_strays(out)
        else:
            out.mkdir(parents=True, exist_ok=True)
            files.write_json(out / files.CONFIG, run_document(config, rooms))
        # the checkpoint's rows only (a hard kill may have left more, or a partial line)
        files.write_history(out / files.HISTORY, state.history)
    resumed_from = state.next_generation
    writer = _Writer()
    try:
        for cb in cbs:
            cb.on_start(config, resumed_from=resumed_from)
        _evolve(config, state, out, cbs, threads, rooms, checkpoint_seconds, writer)
        return _finish(config, state, out, cbs, threads, resumed_from, rooms, writer)
    except KeyboardInterrupt:
        if out is not None:
            writer.wait()  # a write under way ends first: Ctrl-C does not cut it short
            state.save(out, rewrite=True)  # the last finished generation
        raise TrainInterrupted(out, state.saved if out is not None else 0) from None
    finally:
        writer.close()


_CALLBACK_METHODS = ("on_start", "on_room", "on_generation", "on_finish")


def _check_arguments(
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


class _Writer:
    """Checkpoints written on a helper thread, in order, one at a time.

    Writing one is mostly waiting for the disk (two fsyncs: the history, then the
    checkpoint, ~4 ms here, 1 % of a case-1 run): the run goes on meanwhile. The next
    ``submit`` waits for the write before it; a write's error is raised by the next
    ``submit`` or ``wait``.
    """

    def __init__(self) -> None:
        self._pool: ThreadPoolExecutor | None = None  # started by the first write
        self._pending: Future[None] | None = None

    def submit(self, write: Callable[[], None]) -> None:
        """Start ``write`` once the write before it has ended."""
        self.wait()
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor  # 5 ms: not for `import aemrs`

            self._pool = ThreadPoolExecutor(1, thread_name_prefix="aemrs-checkpoint")
        self._pending = self._pool.submit(write)

    def wait(self) -> None:
        """Wait for the write under way, if any; raise its error."""
        if self._pending is not None:
            self._pending.result()  # a Ctrl-C here leaves it pending, for the next wait
            self._pending = None

    def close(self) -> None:
        """Let the write under way end (its error, if any, is dropped) and stop the thread."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)


class _Streams:
    """Each generation's evaluation seeds and GA generator, derived a block ahead.

    The same streams, but derived in a tight loop rather than each right after the
    simulator ran, when numpy's code and data are out of the caches (~0.17 ms a generation,
    2 % of one).
    """

    BLOCK = 64

    def __init__(self, seed: int, trials: int) -> None:
        self.seed, self.trials = seed, trials
        self.start = -1
        self.block: list[tuple[tuple[int, ...], np.random.Generator]] = []

    def of(self, g: int) -> tuple[tuple[int, ...], np.random.Generator]:
        """Generation ``g``'s ``derive(seed, EVAL, g, t)`` per trial, ``generator(seed, GA, g)``."""
        if not self.start <= g < self.start + len(self.block):
            trials = range(self.trials)
            self.start = g
            self.block = [
                (
                    tuple(seeding.derive(self.seed, seeding.EVAL, h, t) for t in trials),
                    seeding.generator(self.seed, seeding.GA, h),
                )
                for h in range(g, g + self.BLOCK)
            ]
        return self.block[g - self.start]


def _evolve(
    config: TrainConfig,
    state: _State,
    out: Path | None,
    cbs: tuple[TrainCallback, ...],
    threads: int | None,
    rooms: dict[str, _core.Room],
    checkpoint_seconds: float,
    writer: _Writer,
) -> None:
    last_save = time.monotonic()
    streams = _Streams(config.seed, config.trials)
    current_stage = -1
    total = config.generations
    ahead = _EvaluationAhead(config, rooms, streams, threads)
    labels = room_labels(config.training_rooms)  # display names, distinct per room
    for g in range(state.next_generation, total):
        t0 = time.perf_counter()
        stage = config.stage_of(g)
        spec = config.schedule[stage]
        room = rooms[spec.room]
        if g == config.stage_start(stage):  # best so far and best-ever are per stage
            state.best_ever = (-np.inf, -1, np.zeros(_core.GENOME_SIZE))
        if stage != current_stage:
            current_stage = stage
            for cb in cbs:
                cb.on_room(stage, room, labels[spec.room], g)
        seeds, ga_rng = streams.of(g)
        # the pool evaluates this generation (its random rows begun during the last step)
        # while this thread makes the next step's draws, then joins in
        evaluation = ahead.rest(g, state.population, room, seeds)
        draws = ga.draw(ga_rng, config.ga) if g + 1 < total else None
        fit = evaluation()
        if draws is not None:
            ahead.begin(g + 1, draws.randoms)  # the pool's work while this thread breeds
        order, b, _, best_genome = _rank(state, g, fit)
        evaluated = state.population
        if draws is not None:
            state.population = ga.breed(evaluated, order, draws, config.ga)
        seconds = time.perf_counter() - t0
        row = _history_row(g, labels[spec.room], fit, order, config.ga.elites, state, seconds)
        state.history.append(row)
        state.next_generation = g + 1
        state.commit()
        stage_end = g + 1 == config.stage_start(stage) + config.schedule[stage].generations
        if out is not None and (stage_end or time.monotonic() - last_save >= checkpoint_seconds):
            state.save(out, writer=writer)
            last_save = time.monotonic()
        if cbs:
            record = _record(config, row, stage, room, best_genome, b, seeds)
            for cb in cbs:
                cb.on_generation(record)


def _history_row(
    g: int,
    label: str,
    fit: np.ndarray,
    order: np.ndarray,
    elites: int,
    state: _State,
    seconds: float,
) -> dict[str, Any]:
    """Generation ``g``'s ``history.csv`` row (``order``: its ranking, best first)."""
    best_so_far = state.best_ever[0]
    return {
        "generation": g,
        "room": label,
        "best": float(fit[order[0]]),
        "elite_mean": float(np.mean(fit[order[:elites]])),
        "mean": float(np.mean(fit)),
        "worst": float(fit[order[-1]]),
        "best_so_far": best_so_far,
        "seconds": seconds,
    }


def _rank(state: _State, g: int, fit: np.ndarray) -> tuple[np.ndarray, int, float, np.ndarray]:
    """Rank generation ``g``'s fitness: (ranking, best index, best, its genome); the best kept.

    One ranking serves the statistics and the GA step; ``order[0]`` is argmax's (first) best.
    """
    order = ga.rank(fit)
    b = int(order[0])
    best = float(fit[b])
    best_genome = state.population[b].copy()
    if best > state.best_ever[0]:
        state.best_ever = (best, g, best_genome)
    state.last_best = (best, g, best_genome)
    return order, b, best, best_genome


def _record(
    config: TrainConfig,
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
    )


class _EvaluationAhead:
    """A generation's evaluation begun before its population is whole.

    The GA's new random individuals need no fitness, so the pool's threads evaluate them
    (``begin``) while this thread ranks and breeds, and the step's Python does not leave a
    core idle. ``rest`` evaluates the other rows. The results are those of one
    ``evaluate`` per trial of the whole population, bit for bit: row r runs as individual
    r whenever it runs, and the trials are summed in order.
    """

    def __init__(
        self,
        config: TrainConfig,
        rooms: dict[str, _core.Room],
        streams: _Streams,
        threads: int | None,
    ) -> None:
        self.config, self.rooms, self.streams, self.threads = config, rooms, streams, threads
        self.pending: tuple[int, int, _core.Evaluation] | None = None  # generation, row, job

    def _start(
        self, genomes: npt.NDArray[np.float64], room: _core.Room, seeds: Sequence[int], row: int
    ) -> _core.Evaluation:
        kw = self.config.episode_kwargs
        return _core.Evaluation(
            genomes, room, seeds=seeds, first_index=row, threads=self.threads, **kw
        )

    def begin(self, g: int, randoms: npt.NDArray[np.float64]) -> None:
        """Start evaluating generation ``g``'s random individuals, its last rows."""
        if len(randoms):
            room = self.rooms[self.config.schedule[self.config.stage_of(g)].room]
            row = self.config.ga.population - len(randoms)
            self.pending = (g, row, self._start(randoms, room, self.streams.of(g)[0], row))

    def rest(
        self,
        g: int,
        population: npt.NDArray[np.float64],
        room: _core.Room,
        seeds: Sequence[int],
    ) -> Callable[[], npt.NDArray[np.float64]]:
        """Start evaluating the rest of generation ``g``; the returned function joins both."""
        pending, self.pending = self.pending, None
        if pending is None or pending[0] != g:
            return self._start(population, room, seeds, 0).join
        _, row, tail = pending
        head = self._start(population[:row], room, seeds, 0)

        def join() -> npt.NDArray[np.float64]:
            # this thread takes the head while the pool's threads go on with the tail, then
            # helps with the tail: one wait for the others' last rows, as in one evaluate
            first = head.join()
            return np.concatenate([first, tail.join()])

        return join


def _finish(
    config: TrainConfig,
    state: _State,
    out: Path | None,
    cbs: tuple[TrainCallback, ...],
    threads: int | None,
    resumed_from: int,
    rooms: dict[str, _core.Room],
    writer: _Writer,
) -> TrainResult:
    fitness, generation, genome = state.last_best if config.select == "last" else state.best_ever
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
        doc = genome_document(
            genome,
            fitness=fitness,
            generation=generation,
            seed=config.seed,
            config=config.to_dict(),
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
