"""A run started from a finished shorter run that is its exact prefix (``start_from``).

Every stream of a GA run is keyed by its seed and the generation, so case 1 (rooms 1, 2, 3
x 60) and a run of room 1 x 60 with the same seed and training settings share their first
60 generations bit for bit. :func:`train_from_prefix` starts run folder ``out`` for
``config`` from such a finished prefix run: it checks the prefix (:func:`check_prefix`),
writes ``out`` as the run interrupted after the prefix's last generation would have left it
(``config``'s ``config.json``, the prefix's history rows, the checkpoint of
:func:`continued_state`), then resumes it the normal way (``train(None, out_dir=out,
resume=True)``). The result is the run trained from scratch, bit for bit: ``config.json``,
``best.json``, the tables, ``checkpoint.npz`` and ``history.csv`` (whose prefix rows keep the
prefix's ``seconds``).

A prefix is a finished GA or random-search run whose config is ``config`` but for

* its schedule: ``config``'s first stages, the same generations (its last stage may stop
  short: room 1 x 60 is a prefix of case 2's room 1 x 180 too), each room the same by
  content key (its spec may differ: the history's room labels are ``config``'s);
* the settings only the hand-on and the test read: ``select``, ``test_rooms``,
  ``test_trials``, ``case``.

Every other setting (seed, strategy, GA settings, trials, steps, noise, noise model,
fitness, model options) must be equal. Every ``select`` continues exactly: the state a run
carries from one generation to the next (``RunState``: the strategy's state, the best of the
stage, of the last generation, every generation's best, the last elites, the history) is the
prefix's, whatever its ``select``. A CMA-ES run is neither a prefix nor started from one.

The one step the prefix did not take: a run's last generation is evaluated but not bred
(nothing follows it), so the prefix's checkpoint holds its last generation's population.
:func:`continued_state` evaluates that generation again on its own streams, checks the
fitness against the prefix's history and last elites (a prefix another build made is
refused), and takes the step (``prepare`` on ``generator(seed, GA, g)``, ``tell``) as the
longer run does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core
from aemrs.evolve import ga
from aemrs.evolve.callbacks import TrainCallback
from aemrs.evolve.config import GAConfig, TrainConfig
from aemrs.runs import files
from aemrs.runs.run_dir import RunConfig, check_resume, check_start, is_finished, run_document
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import room_id
from aemrs.training.checkpoint import RunState
from aemrs.training.loop import CHECKPOINT_SECONDS, TrainResult, train
from aemrs.training.plan import RunPlan, plan_of
from aemrs.training.start import check_arguments

__all__ = ["FREE_SETTINGS", "Prefix", "check_prefix", "continued_state", "train_from_prefix"]

FREE_SETTINGS = ("select", "test_rooms", "test_trials", "case")
"""The settings a prefix may have others of: only the hand-on and the test read them."""


@dataclass(frozen=True, kw_only=True)
class Prefix:
    """A checked prefix run: its folder, config, rooms (spec -> Room) and loaded state."""

    path: Path
    config: TrainConfig
    rooms: dict[str, _core.Room]
    state: RunState

    @property
    def where(self) -> str:
        """How errors name it."""
        return f"start_from {self.path}"


def train_from_prefix(
    config: RunConfig,
    out_dir: str | Path,
    prefix_dir: str | Path,
    *,
    callbacks: Iterable[TrainCallback] = (),
    threads: int | None = None,
    checkpoint_seconds: float = CHECKPOINT_SECONDS,
) -> TrainResult:
    """Start the run of ``config`` in ``out_dir`` from the finished prefix run ``prefix_dir``.

    Validate, then act: the arguments, ``out_dir`` (``runs.run_dir.check_start``), the
    prefix (:func:`check_prefix`) and its last generation (:func:`continued_state`) are
    checked before a file is written; then ``out_dir`` is written as an interrupted run
    and resumed (``train``'s other arguments as ``train``'s). A cut start (a hard kill before
    the checkpoint is written) leaves a ``config.json`` alone, which resumes from
    generation 0: the same run, only longer.

    Raises:
        ConfigError: the prefix is not this run's (one message naming the first setting that
            differs, e.g. ``start_from runs/x: its seed 3 differs from this run's 4``), not
            finished, a CMA-ES run, or ``out_dir`` holds a run; and ``train``'s errors.
        TrainInterrupted: Ctrl-C once ``out_dir`` is written (resume it as any run).

    """
    out = Path(out_dir)
    check_arguments(callbacks, threads, checkpoint_seconds)
    rooms = check_start(config, out)
    prefix = check_prefix(config, prefix_dir, rooms)
    assert isinstance(config, TrainConfig)  # check_prefix refuses a CMA-ES run
    state = continued_state(config, prefix, rooms, threads)
    # Everything is checked: now act.
    out.mkdir(parents=True, exist_ok=True)
    files.write_json(out / files.CONFIG, run_document(config, rooms))
    state.save(out, rewrite=True)  # the history, then the checkpoint that counts it
    return train(
        None, out_dir=out, callbacks=callbacks, resume=True, threads=threads,
        checkpoint_seconds=checkpoint_seconds,
    )  # fmt: skip


def check_prefix(
    config: RunConfig, prefix_dir: str | Path, rooms: Mapping[str, _core.Room] | None = None
) -> Prefix:
    """Check that ``prefix_dir`` holds a finished prefix of the run of ``config``, touching nothing.

    ``rooms`` holds ``config``'s rooms already loaded (spec -> Room), else they are loaded.
    The prefix must continue in its own world (``check_resume``: its model version, its
    rooms unchanged), be finished (``best.json``, ``table.csv``), agree with ``config`` as
    the module docstring says, and its checkpoint be at the end of its schedule.

    Raises:
        ConfigError: one message, ``start_from PREFIX: ...``, naming what differs.

    """
    path = Path(prefix_dir)
    where = f"start_from {path}"
    if not isinstance(config, TrainConfig):
        raise ConfigError(f"{where}: a {config.strategy} run cannot start from a prefix")
    try:
        saved, prefix_rooms = check_resume(path)
    except ConfigError as exc:
        raise ConfigError(f"start_from {exc}") from None
    if not isinstance(saved, TrainConfig):
        raise ConfigError(
            f"{where}: a {saved.strategy} run; only a GA or random-search run is a prefix"
        )
    if not is_finished(path, saved):
        raise ConfigError(
            f"{where}: not finished (no {files.BEST} and {files.TABLE_CSV}); finish it first "
            f"(aemrs train --resume {path})"
        )
    _check_settings(saved, config, where)
    _check_schedule(saved, config, where, prefix_rooms, rooms or config.load_rooms())
    plan = plan_of(saved)
    state = RunState(plan.strategy, saved.seed, keep=plan.elites)
    if not (path / files.CHECKPOINT).is_file():
        raise ConfigError(f"{where}: no {files.CHECKPOINT}")
    try:
        state.load(path, plan)
    except ConfigError as exc:
        raise ConfigError(f"start_from {exc}") from None
    if state.next_generation != plan.generations:
        raise ConfigError(
            f"{where}: its checkpoint is at generation {state.next_generation}, not at the "
            f"end of its schedule ({plan.generations})"
        )
    return Prefix(path=path, config=saved, rooms=prefix_rooms, state=state)


def _settings(config: TrainConfig) -> dict[str, Any]:
    """The settings that fix the training, by name (the GA's by their own names)."""
    out = {
        f.name: getattr(config, f.name)
        for f in dataclasses.fields(TrainConfig)
        if f.name not in (*FREE_SETTINGS, "schedule", "ga")
    }
    out.update({f.name: getattr(config.ga, f.name) for f in dataclasses.fields(GAConfig)})
    return out


def _check_settings(prefix: TrainConfig, config: TrainConfig, where: str) -> None:
    """ConfigError naming the first training setting in which ``prefix`` differs."""
    mine = _settings(config)
    for name, value in _settings(prefix).items():
        if value != mine[name]:
            raise ConfigError(
                f"{where}: its {name} {value!r} differs from this run's {mine[name]!r}"
            )


def _check_schedule(
    prefix: TrainConfig,
    config: TrainConfig,
    where: str,
    prefix_rooms: Mapping[str, _core.Room],
    rooms: Mapping[str, _core.Room],
) -> None:
    """ConfigError unless the prefix's stages are ``config``'s first ones (rooms by content).

    The prefix's last stage may stop short of the run's (a best so far runs on within a
    stage, as in the longer run); every other stage has the run's generations.
    """
    last = len(prefix.schedule)
    if last > len(config.schedule):
        raise ConfigError(
            f"{where}: its schedule has {last} stages, this run's "
            f"{len(config.schedule)}: a prefix has at most the run's stages"
        )
    for i, (p, c) in enumerate(zip(prefix.schedule, config.schedule, strict=False), 1):
        if p.generations > c.generations or (i < last and p.generations != c.generations):
            why = (
                "longer than"
                if p.generations > c.generations
                else "only its last stage may stop short of"
            )
            raise ConfigError(
                f"{where}: its stage {i} trains {p.generations} generations, this run's "
                f"stage {i} {c.generations} ({why} the run's)"
            )
        was, now = room_id(prefix_rooms[p.room]), room_id(rooms[c.room])
        if was != now:
            raise ConfigError(
                f"{where}: its stage {i} room {p.room} (content key {was}) is not this run's "
                f"stage {i} room {c.room} (content key {now})"
            )


def continued_state(
    config: TrainConfig, prefix: Prefix, rooms: dict[str, _core.Room], threads: int | None
) -> RunState:
    """The ``RunState`` of ``config``'s run after the prefix's last generation, as it runs on.

    The prefix's state, its history's room labels ``config``'s, and (when ``config`` goes on)
    its last generation's step taken (:func:`_last_step`).
    """
    plan = plan_of(config)
    src = prefix.state
    n = src.next_generation
    state = RunState(plan.strategy, config.seed, keep=plan.elites)
    state.search = src.search if n == plan.generations else _last_step(plan, prefix, rooms, threads)
    state.next_generation = n
    state.history = [
        {**row, "room": plan.stages[plan.stage_of(row["generation"])].label} for row in src.history
    ]
    state.best_ever, state.last_best = src.best_ever, src.last_best
    state.generation_best = list(src.generation_best)
    state.last_elites = src.last_elites
    state.commit()
    return state


def _last_step(
    plan: RunPlan, prefix: Prefix, rooms: dict[str, _core.Room], threads: int | None
) -> Any:
    """The strategy's state after the prefix's last generation is bred (its fitness checked)."""
    src = prefix.state
    g = src.next_generation - 1
    strategy = plan.strategy
    population, search = strategy.ask(src.search)
    evaluator = plan.evaluator(rooms, threads)
    _, rng = evaluator.streams(g)
    fit = evaluator.rest(g, population, rooms[plan.stages[plan.stage_of(g)].rooms[0]])()
    order = ga.rank(fit)
    row = src.history[g]
    got = {"best": float(fit[order[0]]), "mean": float(np.mean(fit)),
           "worst": float(fit[order[-1]])}  # fmt: skip
    fitness, elites = src.last_elites
    top = order[: len(elites)]
    for name, value in got.items():
        if value != row[name]:
            raise ConfigError(
                f"{prefix.where}: its last generation ({g}) evaluates to {name} {value!r} "
                f"here, its {files.HISTORY} says {row[name]!r}: not made by this aemrs; re-run it"
            )
    if not (np.array_equal(fit[top], fitness) and np.array_equal(population[top], elites)):
        raise ConfigError(
            f"{prefix.where}: its last generation ({g}) does not rank as its checkpoint's "
            "last elites: not made by this aemrs; re-run it"
        )
    search, _ = strategy.prepare(search, rng)
    return strategy.tell(search, fit)
