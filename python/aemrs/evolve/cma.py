"""CMA-ES as a strategy (``aemrs.evolve.strategy``): the ``cma`` package's ask / tell.

Optional: ``pip install 'aemrs[cma]'``; ``cma`` is imported when a state is made. Seeding
(``aemrs.sim.seeding``, no global RNG): the start point is uniform in ``[-init_range,
init_range]`` from ``generator(seed, CMAES, 0)``; CMA's normal draws come from
``generator(seed, CMAES, 1)`` (its ``randn`` option, mirrors off).

The state owns the ``cma`` object, which ``ask`` and ``tell`` change in place: a state once
passed to either is spent (use the one returned). It also keeps every fitness told, so that
:meth:`CmaES.replay` rebuilds the state of any generation exactly from the seed and those
numbers alone, with no simulation (what a resumed run does; no pickled object is read).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.bipop import MAX_RESTARTS, NextRun, Restarts
from aemrs.evolve.blas import one_blas_thread
from aemrs.evolve.schema import declare, field_settings, known_fields
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import (
    CONTACTS,
    DEFAULT_CONTACTS,
    DEFAULT_FITNESS,
    DEFAULT_NOISE_MODEL,
    DEFAULT_START_HEADING,
    FITNESS_RULES,
    NOISE_MODELS,
    START_HEADINGS,
    episode_kwargs,
)
from aemrs.sim.rooms import canonical_spec, default_test_rooms, load_rooms

__all__ = ["RETEST_POOL", "CmaConfig", "CmaES", "CmaState", "one_blas_thread"]

RETEST_POOL = 10
"""How many of a run's best candidates (by training fitness) a re-test scores again."""


@dataclass(frozen=True, slots=True)
class CmaState:
    """CMA-ES between two calls: the ``cma`` object, the candidates asked, the fitness told."""

    es: Any
    asked: npt.NDArray[np.float64] | None = None
    told: tuple[npt.NDArray[np.float64], ...] = ()
    """Each told generation's fitness, in order (a checkpoint keeps them)."""
    run: _Run | None = None
    """A CMA generation asked over several runner generations, the restarts, the pool."""
    seed: int = 0


@dataclass(kw_only=True)
class _Run:
    """The mutable rest of a state: spent with it, rebuilt exactly by ``replay``."""

    pending: npt.NDArray[np.float64] | None = None
    """The CMA generation's candidates, asked ``popsize`` rows at a time."""
    scored: list[npt.NDArray[np.float64]] = field(default_factory=list)
    """The fitness told of the pending generation's rows so far, ``popsize`` at a time."""
    restarts: Restarts | None = None
    pool: list[tuple[float, int, npt.NDArray[np.float64]]] = field(default_factory=list)
    """The ``keep`` best candidates told, ``(fitness, generation, genome)``, best first."""


class CmaES:
    """CMA-ES over GENOME_SIZE weights (population ``popsize``, step size ``sigma0``).

    ``x0``: the start mean (a warm start, e.g. a GA robot's genome; ``None``: uniform in
    ``±init_range``). ``restarts``: BIPOP restarts (``evolve/bipop.py``; 0: one run, its
    stop ignored). ``keep``: how many of the best candidates told the state keeps (the
    re-test's pool). A CMA generation larger than ``popsize`` is asked ``popsize`` rows at a
    time (one runner generation each) and told when all its rows are scored.
    """

    name = "cma-es"

    def __init__(
        self, *, popsize: int, sigma0: float, init_range: float,
        x0: Sequence[float] | None = None, restarts: int = 0, restart_generations: int = 0,
        keep: int = 0,
    ) -> None:  # fmt: skip
        self.popsize, self.sigma0, self.init_range = popsize, sigma0, init_range
        self.x0 = None if x0 is None or not len(x0) else np.array(x0, dtype=np.float64)
        self.restarts, self.keep = restarts, keep
        self.maxiter = restart_generations if restarts else 0

    def session(self) -> contextlib.AbstractContextManager[None]:
        """What a run of this strategy runs inside (one BLAS thread)."""
        return one_blas_thread()

    def _es(self, seed: int, k: int, popsize: int, sigma: float, maxiter: float | None) -> Any:
        """Run ``k``'s ``cma`` object (run 0: the streams of a run without restarts)."""
        import cma

        tail = (k,) if k else ()
        if self.x0 is not None:
            x0 = self.x0.copy()
        else:
            r = self.init_range
            gen = seeding.generator(seed, seeding.CMAES, 0, *tail)
            x0 = gen.uniform(-r, r, _core.GENOME_SIZE)
        normal = seeding.generator(seed, seeding.CMAES, 1, *tail)
        options: dict[str, Any] = {
            "popsize": popsize,
            "seed": np.nan,  # never touch numpy's global RNG: every draw comes from `normal`
            "randn": lambda *shape: normal.standard_normal(shape),
            "CMA_mirrors": 0,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
        }
        if maxiter is not None:
            options["maxiter"] = max(1, math.floor(maxiter))
        return cma.CMAEvolutionStrategy(x0, sigma, options)

    def init(self, seed: int) -> CmaState:
        """The start point and CMA's normal stream, from the run's seed."""
        restarts = None
        if self.restarts:
            restarts = Restarts(restarts=self.restarts, popsize=self.popsize, sigma0=self.sigma0,
                                maxiter=self.maxiter)  # fmt: skip
        es = self._es(seed, 0, self.popsize, self.sigma0, self.maxiter or None)
        return CmaState(es, run=_Run(restarts=restarts), seed=seed)

    def ask(self, state: CmaState) -> tuple[npt.NDArray[np.float64], CmaState]:
        """The generation's candidates (CMA's ``ask``, ``popsize`` rows of it at a time)."""
        run = state.run
        assert run is not None
        if run.pending is None:
            run.pending = np.ascontiguousarray(state.es.ask(), dtype=np.float64)
            run.scored = []
        start = len(run.scored) * self.popsize
        asked = run.pending[start : start + self.popsize]
        return asked, dataclasses.replace(state, asked=asked)

    def prepare(self, state: CmaState, rng: np.random.Generator | None) -> tuple[CmaState, None]:
        """Nothing: CMA's draws are in ``ask``, from its own stream."""
        return state, None

    def tell(self, state: CmaState, fitness: npt.NDArray[np.float64]) -> CmaState:
        """CMA's ``tell`` once a CMA generation is scored (it minimises: fitness negated)."""
        run = state.run
        if state.asked is None or run is None or run.pending is None:
            raise ValueError("CmaES.tell: no candidates asked")
        told = np.array(fitness, dtype=np.float64)
        self._keep(run, len(state.told), state.asked, told)
        run.scored.append(told)
        es = state.es
        if len(run.scored) * self.popsize == len(run.pending):
            es.tell(list(run.pending), [-float(f) for f in np.concatenate(run.scored)])
            run.pending = None
            es = self._restart(state.seed, es, run)
        return CmaState(es, None, (*state.told, told), run, state.seed)

    def _keep(
        self, run: _Run, g: int, asked: npt.NDArray[np.float64], fitness: npt.NDArray[np.float64]
    ) -> None:
        """Keep the ``keep`` best candidates told (the better, then the earlier, first)."""
        if not self.keep:
            return
        got = [(float(f), g, asked[i].copy()) for i, f in enumerate(fitness)]
        run.pool = sorted([*run.pool, *got], key=lambda c: (-c[0], c[1]))[: self.keep]

    def _restart(self, seed: int, es: Any, run: _Run) -> Any:
        """The next run's ``cma`` object if ``es`` stopped and a restart is left, else ``es``."""
        if run.restarts is None or not es.stop():
            return es
        nxt: NextRun | None = run.restarts.next_run(seed, int(es.countevals), es.mean)
        if nxt is None:
            return es
        return self._es(seed, nxt.index, nxt.popsize, nxt.sigma, nxt.maxiter)

    def candidates(self, state: CmaState) -> list[tuple[float, int, npt.NDArray[np.float64]]]:
        """The re-test's pool: the best candidates told, then every run's final mean.

        A mean was never scored: its training fitness is NaN, its generation the number of
        runner generations told.
        """
        run = state.run
        assert run is not None
        ends = [*(run.restarts.ends if run.restarts else ()), np.array(state.es.mean)]
        g = len(state.told)
        return [*run.pool, *((math.nan, g, np.array(m, dtype=np.float64)) for m in ends)]

    def replay(self, seed: int, told: Sequence[npt.NDArray[np.float64]]) -> CmaState:
        """The state after telling ``told`` (one fitness row per generation), exactly."""
        state = self.init(seed)
        for fitness in told:
            _, state = self.ask(state)
            state = self.tell(state, np.asarray(fitness, dtype=np.float64))
        return state

    def save(self, state: CmaState) -> dict[str, npt.NDArray[Any]]:
        """Every generation's told fitness, ``(generations, popsize)``."""
        return {"told": np.array(state.told, dtype=np.float64).reshape(-1, self.popsize)}

    def load(self, seed: int, arrays: Mapping[str, npt.NDArray[Any]]) -> CmaState:
        """The state after the saved generations, replayed (ValueError: another shape)."""
        told = arrays["told"]
        if told.ndim != 2 or told.shape[1] != self.popsize:
            raise ValueError(f"told fitness shape {told.shape}")
        return self.replay(seed, list(told))

    def elite_mean(self, fitness: npt.NDArray[np.float64], order: npt.NDArray[np.intp]) -> float:
        """The mean fitness of CMA's parents (the better half, ``mu``)."""
        return float(np.mean(np.sort(fitness)[len(fitness) // 2 :]))


@dataclass(frozen=True, kw_only=True)
class CmaConfig:
    """Everything that fixes a CMA-ES run, its seed included (``config.json``'s ``config``).

    Each field is a setting declared once (``evolve/schema.py`` ``declare``, target ``cma``):
    its check and its ``config.json`` key come from the declaration. The five of CMA-ES alone
    (``rooms``, ``episodes``, ``popsize``, ``sigma0``, ``init_range``) have options of their
    own (``aemrs sweep --strategy cma-es``, grid keys); a field without a flag is the train
    setting of its name (``--steps``, ``--fitness``, ...: same option, same default; the seed
    is the sweep's).

    One stage: every generation scores each candidate in all ``rooms``; the run hands on
    the best candidate of its last generation (``select`` is ``"last"``), or with
    ``retest_episodes`` the best re-tested of its pool (``"retest"``, ``training/handon.py``).
    ``x0`` (a warm start) and ``restarts`` (BIPOP, ``evolve/bipop.py``) shape the search.
    """

    STRATEGY: ClassVar[str] = "cma-es"
    strategy: ClassVar[str] = "cma-es"
    case: ClassVar[int | None] = None

    seed: int = declare(0, flag=None, kind="seed", sweep=False, help="The run's one seed.")
    rooms: tuple[str, ...] = declare(
        default_test_rooms, flag="--rooms", kind="text",
        help="CMA-ES: training rooms, e.g. 1,4,my.toml; a candidate's fitness is the mean "
        "over them [every room of --set].",
    )  # fmt: skip
    episodes: int = declare(
        36_000, flag="--episodes", kind="int", low=1,
        help="CMA-ES: episode budget; generations = episodes // (popsize x rooms x trials).",
    )  # fmt: skip
    popsize: int = declare(24, flag="--popsize", kind="int", low=2, high=_core.MAX_POPULATION,
                           help="CMA-ES: candidates per generation.")  # fmt: skip
    sigma0: float = declare(0.5, flag="--sigma0", kind="float", low=0, low_open=True,
                            help="CMA-ES: initial step size.")  # fmt: skip
    init_range: float = declare(1.0, flag="--init-range", kind="float", low=0, low_open=True,
                                help="CMA-ES: start point uniform in ±this.")  # fmt: skip
    steps: int = declare(1000, flag=None, kind="int", low=1, sweep=False,
                         help="Steps per episode.")  # fmt: skip
    noise: bool = declare(True, flag=None, kind="bool", sweep=False, help="Sensor noise.")
    noise_model: str = declare(DEFAULT_NOISE_MODEL, flag=None, kind="choice",
                               choices=NOISE_MODELS, sweep=False,
                               help="How sensor noise enters a reading.")  # fmt: skip
    fitness: str = declare(DEFAULT_FITNESS, flag=None, kind="choice", choices=FITNESS_RULES,
                           sweep=False, help="The fitness reading.")  # fmt: skip
    contacts: str = declare(DEFAULT_CONTACTS, flag=None, kind="choice", choices=CONTACTS,
                            sweep=False, help="What a blocked forward move does.")  # fmt: skip
    sensor_range: float = declare(_core.SENSOR_RANGE, flag=None, kind="float", low=0,
                                  low_open=True, high=_core.MAX_SENSOR_RANGE, sweep=False,
                                  help="The length of every sensor ray, mm.")  # fmt: skip
    start_heading: str = declare(DEFAULT_START_HEADING, flag=None, kind="choice",
                                 choices=START_HEADINGS, sweep=False,
                                 help="The start heading of every episode.")  # fmt: skip
    actuator_noise: float = declare(0.0, flag=None, kind="float", low=0,
                                    high=_core.MAX_ACTUATOR_NOISE, sweep=False,
                                    help="The relative error of each step and turn.")  # fmt: skip
    test_rooms: tuple[str, ...] = declare(default_test_rooms, flag=None, kind="text",
                                          sweep=False, help="Rooms to test in.")  # fmt: skip
    test_trials: int = declare(10, flag=None, kind="int", low=1, high=_core.MAX_TEST_TRIALS,
                               sweep=False, help="Episodes per test room.")  # fmt: skip
    trials: int = declare(
        1, flag=None, kind="int", low=1, high=_core.MAX_TEST_TRIALS, sweep=False,
        help="Episodes (noise streams) per candidate and training room; its fitness is "
        "their mean.",
    )  # fmt: skip

    restarts: int = declare(
        0, flag="--restarts", kind="int", low=0, high=MAX_RESTARTS,
        help="CMA-ES: BIPOP restarts (large-population runs; small ones interleaved), 0: one "
        "run.",
    )  # fmt: skip
    restart_generations: int = declare(
        0, flag="--restart-generations", kind="int", low=0, high=10**6,
        help="CMA-ES with --restarts: a run also stops after this many CMA generations; 0: "
        "only cma's own stop criteria.",
    )  # fmt: skip
    retest_episodes: int = declare(
        0, flag="--retest-episodes", kind="int", low=0, high=_core.MAX_TEST_TRIALS,
        help=f"CMA-ES: re-test the {RETEST_POOL} best candidates and every run's final mean on "
        "this many episodes per training room and hand on the best mean; 0: the best of the "
        "last generation.",
    )  # fmt: skip
    x0: tuple[float, ...] = declare(
        (), flag=None, kind="text", sweep=False,
        help="CMA-ES: the start mean (a genome: a warm start); empty: uniform in ±init_range.",
    )  # fmt: skip

    def __post_init__(self) -> None:
        self._check_x0()
        try:
            seeding.check_seed(self.seed)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        for name in ("rooms", "test_rooms"):
            value = getattr(self, name)
            if not isinstance(value, tuple) or not value:
                raise ConfigError(f"cma {name}: expected at least one room")
            if not all(isinstance(s, str) and s for s in value):
                raise ConfigError(f"cma {name}: expected room specs")
            object.__setattr__(self, name, tuple(canonical_spec(s) for s in value))
        for setting in field_settings(CmaConfig, "cma"):
            if setting.kind not in ("text", "seed"):
                setting.check(getattr(self, setting.name), f"cma {setting.name}")
        if self.generations < 1:
            trials = f" x {self.trials} trials" if self.trials > 1 else ""
            raise ConfigError(
                f"cma episodes: {self.episodes} is less than one CMA generation "
                f"({self.popsize} candidates x {len(self.rooms)} rooms{trials} = "
                f"{self._per_generation} episodes)"
            )

    def _check_x0(self) -> None:
        x0 = self.x0
        if not isinstance(x0, tuple) or len(x0) not in (0, _core.GENOME_SIZE):
            raise ConfigError(f"cma x0: expected {_core.GENOME_SIZE} weights or none")
        ok = all(not isinstance(v, bool) and isinstance(v, (int, float)) for v in x0)
        if not ok or not all(math.isfinite(v) for v in x0):
            raise ConfigError("cma x0: expected finite numbers")
        object.__setattr__(self, "x0", tuple(float(v) for v in x0))

    @property
    def retest_pool(self) -> int:
        """How many of the best candidates a re-test scores (``RETEST_POOL``)."""
        return RETEST_POOL

    @property
    def select(self) -> str:
        """The hand-on: ``retest`` with ``retest_episodes``, else ``last``."""
        return "retest" if self.retest_episodes else "last"

    @property
    def _per_generation(self) -> int:
        return self.popsize * len(self.rooms) * self.trials

    @property
    def generations(self) -> int:
        """CMA generations the budget pays for."""
        return self.episodes // self._per_generation

    @property
    def episodes_used(self) -> int:
        """Episodes actually run (the budget rounded down to whole generations)."""
        return self.generations * self._per_generation

    @property
    def training_rooms(self) -> tuple[str, ...]:
        """The training rooms' specs, each once, in order."""
        return tuple(dict.fromkeys(self.rooms))

    def load_rooms(self) -> dict[str, _core.Room]:
        """Load every training and test room (spec -> Room); raises naming a bad room."""
        return load_rooms((*self.training_rooms, *self.test_rooms))

    @property
    def episode_kwargs(self) -> dict[str, Any]:
        """The episode settings as ``aemrs.evaluate`` keyword arguments."""
        return episode_kwargs(self)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict, keyed by the settings' names (``from_dict`` reads it back)."""
        d = {s.name: getattr(self, s.name) for s in field_settings(CmaConfig, "cma")}
        d["rooms"] = list(self.rooms)
        d["test_rooms"] = list(self.test_rooms)
        d["x0"] = list(self.x0)
        return d

    @classmethod
    def from_dict(cls, data: object) -> CmaConfig:
        """Rebuild a config from ``to_dict`` output (bad fields raise ConfigError)."""
        d = known_fields(data, (s.name for s in field_settings(cls, "cma")), "cma config")
        for name in ("rooms", "test_rooms", "x0"):
            if name in d:
                if not isinstance(d[name], list):
                    raise ConfigError(f"cma {name}: expected a list")
                d[name] = tuple(d[name])
        try:
            return cls(**d)
        except TypeError as exc:
            raise ConfigError(f"cma config: malformed field ({exc})") from None
