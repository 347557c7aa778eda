"""The ceiling's CMA-ES runs: their folders, their configs, the checks, running them.

Run ``(room, seed)`` lives in ``OUT/<set>-<n>-<key>/<settings>/s<seed>`` (:func:`run_dir`;
``<key>``: the first 8 hex digits of the room's content key, ``room_id``). :class:`Counter`
hands them to the sweep's executor as planned runs (``experiments/sweep.py`` ``execute``:
every folder checked first, a finished run reused, an unfinished one resumed; local or Ray).
"""

from __future__ import annotations

import dataclasses
import hashlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from aemrs import runs
from aemrs.evolve.options import setting
from aemrs.experiments.executors import Executor, LocalExecutor
from aemrs.experiments.planned import PlannedRun
from aemrs.experiments.sweep import execute
from aemrs.runs.run_dir import check_run, finished_scores, is_finished
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import bundled_ref, load_room, room_id, room_label
from aemrs.training import cmaes
from aemrs.viz.progress import SweepProgress

__all__ = [
    "CEILING_DEFAULTS",
    "CEILING_SETTINGS",
    "EPISODES",
    "GENERALIST",
    "Counter",
    "check_rooms",
    "check_seeds",
    "room_dir",
    "run_config",
    "run_dir",
]

GENERALIST = "generalist"
"""The row of the controller trained on every room."""
EPISODES = 72_000
"""``aemrs ceiling``'s budget per run unless ``--episodes`` gives one."""
CEILING_SETTINGS = tuple(
    setting(n)
    for n in ("room_set", "fitness", "episodes", "noise_model", "noise", "steps", "test_trials",
              "trials", "rooms")
)  # fmt: skip
"""The run settings ``aemrs ceiling`` takes (its options are theirs), in the order its
command line is written (``schema.command_line``)."""
CEILING_DEFAULTS = {"episodes": EPISODES, "fitness": None, "room_set": None}
"""``aemrs ceiling``'s own defaults, where not the settings' (``None``: always written)."""


def room_dir(spec: str) -> str:
    """A room's folder name: ``<set>-<n>-<key>`` (a room file: ``<stem>-<key>``)."""
    key = room_id(load_room(spec))[:8]  # as config.json records it, and sha256sum prints it
    ref = bundled_ref(spec)
    name = f"{ref[0]}-{ref[1]}" if ref is not None else Path(spec).stem
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "room"
    return f"{safe}-{key}"


def _generalist_dir(specs: Sequence[str]) -> str:
    keys = ",".join(f"{k:016x}" for s in specs for k in seeding.room_key(load_room(s)))
    return f"{GENERALIST}-{hashlib.sha256(keys.encode()).hexdigest()[:8]}"


def _settings_dir(config: cmaes.CmaConfig) -> str:
    noise = config.noise_model if config.noise else f"{config.noise_model}-off"
    streams = f"-x{config.trials}" if config.trials > 1 else ""  # one trial: the old folder
    return (
        f"e{config.episodes}{streams}-{config.fitness}-{noise}-{config.steps}steps-"
        f"{config.test_trials}trials"
    )


def run_dir(out_dir: str | Path, config: cmaes.CmaConfig) -> Path:
    """The run directory of a ceiling run (a specialist: one training room) in ``out_dir``."""
    where = room_dir(config.rooms[0]) if len(config.rooms) == 1 else _generalist_dir(config.rooms)
    return Path(out_dir) / where / _settings_dir(config) / f"s{config.seed}"


def run_config(
    rooms: tuple[str, ...],
    seed: int,
    *,
    episodes: int,
    fitness: str,
    noise: bool,
    noise_model: str,
    steps: int,
    test_trials: int,
    trials: int = 1,
) -> cmaes.CmaConfig:
    """The CmaConfig of a ceiling run in ``rooms`` with ``seed``."""
    # The run tests in its training rooms only, so its settings (and folder) do not depend
    # on the other rooms of a matrix: a specialist is reused by every matrix that holds it.
    return cmaes.CmaConfig(
        seed=seed, rooms=rooms, test_rooms=rooms, episodes=episodes, fitness=fitness,
        noise=noise, noise_model=noise_model, steps=steps, test_trials=test_trials,
        trials=trials,
    )  # fmt: skip


def check_rooms(rooms: Sequence[str]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The rooms once each and their labels (ConfigError: none, two labels alike, a bad room)."""
    specs = tuple(dict.fromkeys(rooms))
    if not specs:
        raise ConfigError("ceiling rooms: expected at least one room")
    labels = tuple(room_label(s) for s in specs)
    if len(set(labels)) != len(labels):
        dup = next(lb for lb in labels if labels.count(lb) > 1)
        raise ConfigError(f"ceiling rooms: two rooms are both labelled {dup!r}; rename one")
    for s in specs:
        load_room(s)  # a bad room fails here, before anything runs
    return specs, labels


def check_seeds(seeds: int) -> tuple[int, ...]:
    """Seeds ``0..seeds-1`` (ConfigError: not an integer >= 1)."""
    if not isinstance(seeds, int) or isinstance(seeds, bool):
        raise ConfigError(f"ceiling seeds: expected an integer >= 1, got {seeds!r}")
    try:
        return seeding.check_seeds(seeds, name="ceiling seeds")
    except ValueError as exc:
        raise ConfigError(str(exc)) from None


@dataclass(kw_only=True)
class Counter:
    """Runs the runs (the sweep's executor), counting those optimised now; a log line each."""

    total: int
    log: Callable[[str], None] | None
    done: int = 0
    trained: int = 0

    def run(self, config: cmaes.CmaConfig, out: Path | None, threads: int | None) -> cmaes.CmaRun:
        """Run (or reuse) the run of ``config`` in its folder below ``out``; log one line."""
        return self.run_all([config], out, threads)[0]

    def run_all(
        self,
        configs: Sequence[cmaes.CmaConfig],
        out: Path | None,
        threads: int | None,
        executor: Executor | None = None,
    ) -> list[cmaes.CmaRun]:
        """Run (or reuse) every run of ``configs``, each in its folder below ``out``.

        The runs are a sweep's planned runs: every existing folder is checked before any
        runs, finished ones are kept, and the rest are handed to ``executor`` (default: in
        this process, as many at once as fill the cores), with one log line as each ends.
        ``out`` None: nothing kept, each run in memory, one after the other.
        """
        if out is None:
            return [self._in_memory(c, threads) for c in configs]
        keys = [run_dir(out, c).relative_to(out).as_posix() for c in configs]
        by_key = dict(zip(keys, configs, strict=True))  # each folder once (a generalist of
        # one room is its specialist)
        planned = [PlannedRun(key=key, cell=(), experiment=c.STRATEGY, seed=c.seed, config=c)
                   for key, c in by_key.items()]  # fmt: skip
        ex = executor if executor is not None else LocalExecutor(threads=threads)
        ex.check()
        for key, config in by_key.items():  # the reused ones first: the executor skips them
            folder = out / key
            if (folder / runs.CONFIG).exists():
                check_run(folder, config)
                if is_finished(folder, config):
                    self._line(config, folder, trained=False)
        progress = _Logged(lambda key: self._line(by_key[key], out / key, trained=True))
        trained = execute(planned, out, executor=ex, progress=progress)
        got = {}
        for key, config in by_key.items():
            done = cmaes.finished_run(config, out / key)
            assert done is not None  # execute returned: every run has finished
            got[key] = dataclasses.replace(done, trained=trained[key])
        self.done += len(keys) - len(by_key)  # a folder given again: reused
        return [got[key] for key in keys]

    def _in_memory(self, config: cmaes.CmaConfig, threads: int | None) -> cmaes.CmaRun:
        t0 = time.perf_counter()
        run = cmaes.run(config, out_dir=None, threads=threads)
        self._log(config, run.scores, f"optimised, {config.generations} generations in "
                  f"{time.perf_counter() - t0:.1f} s", trained=True)  # fmt: skip
        return run

    def _line(self, config: cmaes.CmaConfig, folder: Path, *, trained: bool) -> None:
        """Count the finished run in ``folder`` and log its line."""
        scores = finished_scores(folder, test_rooms=config.test_rooms,
                                 test_trials=config.test_trials) or {}  # fmt: skip
        seconds = runs.history_seconds([folder])
        what = f"optimised, {config.generations} generations in {seconds:.1f} s"
        self._log(config, scores, what if trained else "reused", trained=trained)

    def _log(
        self, config: cmaes.CmaConfig, scores: Mapping[str, float], what: str, *, trained: bool
    ) -> None:
        self.done += 1
        self.trained += trained
        if self.log is None:
            return
        own = ", ".join(f"{spec} {pct:.1f} %" for spec, pct in scores.items())
        name = room_label(config.rooms[0]) if len(config.rooms) == 1 else GENERALIST
        self.log(
            f"ceiling [{self.done}/{self.total}] {name} seed {config.seed}: {what}; "
            f"in its own room(s): {own}"
        )


class _Logged(SweepProgress):
    """The sweep's progress as the ceiling's log: ``line(key)`` as each run finishes."""

    def __init__(self, line: Callable[[str], None]) -> None:
        super().__init__(tty=False)
        self.line = line

    def start(self, *, total: int, done: int) -> None:
        """Nothing: the reused runs are logged before."""

    def advance(self, key: str) -> None:
        """Run ``key`` has finished: its line."""
        self.line(key)

    def close(self) -> None:
        """Nothing to end."""
