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
import threading
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from aemrs import _core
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

__all__ = ["CmaConfig", "CmaES", "CmaState", "one_blas_thread"]


@dataclass(frozen=True, slots=True)
class CmaState:
    """CMA-ES between two calls: the ``cma`` object, the candidates asked, the fitness told."""

    es: Any
    asked: npt.NDArray[np.float64] | None = None
    told: tuple[npt.NDArray[np.float64], ...] = ()
    """Each told generation's fitness, in order (a checkpoint keeps them)."""


class _BlasLimit:
    """The one BLAS limit of the process, held while any CMA-ES run is under way.

    ``threadpoolctl``'s limit is process-wide: two runs at once (a sweep's local executor)
    each setting and restoring it would restore it under the other. Here the first run in
    sets it and the last one out restores it.
    """

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.users = 0
        self.limiter: Any = None

    def enter(self) -> None:
        from threadpoolctl import threadpool_limits

        with self.lock:
            if self.users == 0:
                self.limiter = threadpool_limits(limits=1, user_api="blas")
            self.users += 1

    def exit(self) -> None:
        with self.lock:
            self.users -= 1
            if self.users == 0:
                self.limiter.restore_original_limits()
                self.limiter = None


_BLAS = _BlasLimit()


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run CMA's linear algebra on one BLAS thread (``threadpoolctl``, when installed).

    numpy and scipy each bundle an OpenBLAS; with both loaded, their thread pools fight over
    the cores the simulator has just used, and CMA's GENOME_SIZE x GENOME_SIZE
    eigendecompositions slow down by 30x or more. Results do not depend on it. Runs at once
    in threads share the one limit (set by the first, restored by the last).
    """
    try:
        import threadpoolctl  # noqa: F401  (optional: without it nothing is limited)
    except ImportError:  # pragma: no cover - depends on the environment
        yield
        return
    _BLAS.enter()
    try:
        yield
    finally:
        _BLAS.exit()


class CmaES:
    """CMA-ES over GENOME_SIZE weights (population ``popsize``, step size ``sigma0``)."""

    name = "cma-es"

    def __init__(self, *, popsize: int, sigma0: float, init_range: float) -> None:
        self.popsize, self.sigma0, self.init_range = popsize, sigma0, init_range

    def session(self) -> contextlib.AbstractContextManager[None]:
        """What a run of this strategy runs inside (one BLAS thread)."""
        return one_blas_thread()

    def init(self, seed: int) -> CmaState:
        """The start point and CMA's normal stream, from the run's seed."""
        import cma

        r = self.init_range
        x0 = seeding.generator(seed, seeding.CMAES, 0).uniform(-r, r, _core.GENOME_SIZE)
        normal = seeding.generator(seed, seeding.CMAES, 1)
        options = {
            "popsize": self.popsize,
            "seed": np.nan,  # never touch numpy's global RNG: every draw comes from `normal`
            "randn": lambda *shape: normal.standard_normal(shape),
            "CMA_mirrors": 0,
            "verbose": -9,
            "verb_disp": 0,
            "verb_log": 0,
        }
        return CmaState(cma.CMAEvolutionStrategy(x0, self.sigma0, options))

    def ask(self, state: CmaState) -> tuple[npt.NDArray[np.float64], CmaState]:
        """The generation's candidates (CMA's ``ask``)."""
        asked = np.ascontiguousarray(state.es.ask(), dtype=np.float64)
        return asked, CmaState(state.es, asked, state.told)

    def prepare(self, state: CmaState, rng: np.random.Generator | None) -> tuple[CmaState, None]:
        """Nothing: CMA's draws are in ``ask``, from its own stream."""
        return state, None

    def tell(self, state: CmaState, fitness: npt.NDArray[np.float64]) -> CmaState:
        """CMA's ``tell`` (it minimises: the fitness negated)."""
        if state.asked is None:
            raise ValueError("CmaES.tell: no candidates asked")
        state.es.tell(list(state.asked), [-float(f) for f in fitness])
        told = np.array(fitness, dtype=np.float64)
        return CmaState(state.es, None, (*state.told, told))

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
    the best candidate of its last generation (``select`` is ``"last"``).
    """

    STRATEGY: ClassVar[str] = "cma-es"
    strategy: ClassVar[str] = "cma-es"
    select: ClassVar[str] = "last"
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

    def __post_init__(self) -> None:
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
        return d

    @classmethod
    def from_dict(cls, data: object) -> CmaConfig:
        """Rebuild a config from ``to_dict`` output (bad fields raise ConfigError)."""
        d = known_fields(data, (s.name for s in field_settings(cls, "cma")), "cma config")
        for name in ("rooms", "test_rooms"):
            if name in d:
                if not isinstance(d[name], list):
                    raise ConfigError(f"cma {name}: expected a list of room specs")
                d[name] = tuple(d[name])
        try:
            return cls(**d)
        except TypeError as exc:
            raise ConfigError(f"cma config: malformed field ({exc})") from None
