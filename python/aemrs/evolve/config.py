"""Training configuration: frozen keyword-only dataclasses, the paper's presets, schedules.

A run is fixed by a :class:`TrainConfig` (which includes its seed): the schedule of
training rooms, the GA settings (:class:`GAConfig`), the trials per individual, which
individual is handed on, and how it is tested. ``preset("case1")`` and ``preset("case2")``
are the paper's two experiments; :func:`parse_schedule` reads ``"4:60,5:60,6:60"`` where a
room is a room spec (``aemrs.sim.rooms``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

from aemrs import _core
from aemrs.evolve.model_options import ModelOptions
from aemrs.evolve.schema import declare, field_settings, known_fields
from aemrs.sim.errors import ConfigError, check_choice, check_int
from aemrs.sim.model import (
    DEFAULT_FITNESS,
    DEFAULT_NOISE_MODEL,
    FITNESS_RULES,
    NOISE_MODELS,
    episode_kwargs,
)
from aemrs.sim.rooms import (
    bundled_rooms_text,
    bundled_spec,
    canonical_spec,
    check_room_set,
    default_test_rooms,
    load_rooms,
    room_label,
    room_spec,
)
from aemrs.sim.seeding import check_seed

__all__ = [
    "CROSSOVERS",
    "FITNESS_HELP",
    "NOISE_MODEL_HELP",
    "RETEST_EPISODES",
    "SCHEMES",
    "SELECTIONS",
    "SELECT_DEFAULT",
    "STRATEGIES",
    "GAConfig",
    "Stage",
    "TrainConfig",
    "parse_schedule",
    "preset",
]

FITNESS_HELP = (
    "Fitness reading: footprint = zones the swept body covers / zones it can reach; "
    "centre = the centre's zone after each step / min(steps + 1, zones it can reach)."
)
NOISE_MODEL_HELP = (
    "How the ±5 % sensor noise enters a reading: additive-all: ±5 % of full scale added to "
    "every reading, zero included; additive: the same, non-zero readings only; "
    "multiplicative: ±5 % of the reading itself, non-zero readings only."
)
CROSSOVERS = ("uniform", "one-point")
SCHEMES = ("paper", "literal")
"""``paper``: elites kept + E*K children + the rest random; ``literal``: E*K children + the
rest random, elites not kept."""
SELECTIONS = ("last", "best-ever", "best-of-run", "retest")
"""``last``: the best of the last generation (the paper's case 2); ``best-ever``: the best seen
in the last schedule stage (fitness is compared within one stage's room only);
``best-of-run``: the best of all generations, each scored in its own generation's room (the
paper's case 1: "the best individual of the 180 generations"); ``retest``: the last
generation's elites each re-tested on ``RETEST_EPISODES`` episodes in its room, the best
mean handed on (``aemrs.training.handon``)."""
STRATEGIES = ("ga", "random")
"""``ga``: the genetic algorithm (``aemrs.evolve.ga``); ``random``: the random-search control
(``aemrs.evolve.random_search``): genomes from the GA's initial distribution, the GA's
budget (population x generations), the best handed on."""
RETEST_EPISODES = 20
"""Episodes each of the last generation's elites is re-tested on with ``select="retest"``."""
SELECT_DEFAULT = {"ga": "last", "random": "best-of-run"}
"""``select`` when not given, per strategy."""


@dataclass(frozen=True, kw_only=True)
class Stage:
    """One schedule entry: train in ``room`` (a spec) for ``generations`` generations."""

    room: str
    generations: int

    def __post_init__(self) -> None:
        if not isinstance(self.room, str) or not self.room:
            raise ConfigError(f"schedule room: expected a room spec, got {self.room!r}")
        object.__setattr__(self, "room", canonical_spec(self.room))
        check_int("schedule generations", self.generations, 1)

    @property
    def label(self) -> str:
        """``"Room N"`` or the room file's name."""
        return room_label(self.room)


def parse_schedule(
    text: str, *, default_set: str | None = None, where: str = "schedule"
) -> tuple[Stage, ...]:
    """Parse ``"ROOM:GENERATIONS,..."``, e.g. ``"4:60,paper:5:60"`` or ``"my.toml:100"``.

    A plain room number is room N of ``default_set`` (DEFAULT_ROOM_SET unless given); errors
    name ``where`` (the option, ``--schedule``, from the CLI) and the entry.
    """
    stages = []
    for i, part in enumerate(text.split(",")):
        room, sep, gens = part.strip().rpartition(":")
        where_entry = f"{where} entry {i + 1} ({part.strip()!r})"
        if not sep or not gens.strip().isdigit():
            raise ConfigError(f"{where_entry}: expected ROOM:GENERATIONS, e.g. 1:60")
        if int(gens) < 1:
            raise ConfigError(f"{where_entry}: generations must be >= 1")
        spec = room_spec(room, where=where_entry, default_set=default_set)
        stages.append(Stage(room=spec, generations=int(gens)))
    return tuple(stages)


@dataclass(frozen=True, kw_only=True)
class GAConfig:
    """The genetic algorithm's settings (defaults: the paper's, see docs/domain.md §4)."""

    population: int = declare(
        200,
        flag="--population",
        kind="int",
        low=2,
        high=_core.MAX_POPULATION,
        help="Individuals per generation.",
    )
    elites: int = declare(
        10,
        flag="--elites",
        kind="int",
        low=1,
        help="The best individuals, each mated with --partners others.",
    )
    partners: int = declare(10, flag="--partners", kind="int", low=0, help="Mates per elite.")
    """Mates per elite, drawn without replacement from the non-elite rest."""
    crossover: str = declare(
        "uniform",
        flag="--crossover",
        kind="choice",
        choices=CROSSOVERS,
        help="How two parents' genes mix.",
    )
    scheme: str = declare(
        "paper",
        flag="--scheme",
        kind="choice",
        choices=SCHEMES,
        help="paper: 10 elites kept + 100 children + 90 random; "
        "literal: 100 children + 100 random.",
    )
    mutation_rate: float = declare(
        0.01,
        flag="--mutation-rate",
        kind="float",
        low=0,
        high=1,
        help="Chance that a gene is mutated.",
    )
    init_range: float = 1.0
    """Genes are drawn uniformly in [-init_range, init_range] (initial and random ones); the
    API's only, no option."""  # fmt: skip

    def __post_init__(self) -> None:
        for setting in field_settings(GAConfig, "ga"):
            setting.check(getattr(self, setting.name))
        r = self.init_range
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not 0 < r < math.inf:
            raise ConfigError(f"init_range: expected a positive number, got {r!r}")
        if self.elites >= self.population:
            raise ConfigError(
                f"elites: expected fewer than the population ({self.population}), got {self.elites}"
            )
        if self.partners > self.population - self.elites:
            raise ConfigError(
                f"partners: expected at most population - elites "
                f"({self.population - self.elites}), got {self.partners}"
            )
        if self.n_random < 0:
            kept = self.elites if self.scheme == "paper" else 0
            raise ConfigError(
                f"population: {self.population} is too small for {self.elites} elites x "
                f"{self.partners} partners ({self.n_children} children + {kept} elites)"
            )

    @property
    def n_children(self) -> int:
        """Children per generation: elites x partners."""
        return self.elites * self.partners

    @property
    def n_kept(self) -> int:
        """Individuals passed on unchanged (the elites, or none in the literal scheme)."""
        return self.elites if self.scheme == "paper" else 0

    @property
    def n_random(self) -> int:
        """New random individuals per generation."""
        return self.population - self.n_kept - self.n_children


@dataclass(frozen=True, kw_only=True)
class TrainConfig(ModelOptions):
    """Everything that fixes a training run, its seed included.

    ``case`` is 1 or 2 when the run is one of the paper's experiments (it selects the
    paper's column of Table 1 for comparison), else ``None``.
    """

    STRATEGY: ClassVar[str] = "ga"
    """The default strategy (``aemrs.evolve.ga.GA``); ``config.json`` names a run's
    ``strategy`` field, ``ga`` or ``random``."""

    schedule: tuple[Stage, ...] = declare(
        flag="--schedule", kind="text", target="build", sweep=False,
        help="Rooms and generations, e.g. 4:60,5:60,6:60 or my.toml:100.",
    )  # fmt: skip
    ga: GAConfig = field(default_factory=GAConfig)
    seed: int = declare(0, flag="--seed", kind="seed", sweep=False, help="The run's one seed.")
    trials: int = declare(1, flag="--trials", kind="int", low=1, high=_core.MAX_TRIALS,
                          help="Episodes/individual.")  # fmt: skip
    """Episodes per individual per generation (noise streams); fitness is their mean."""
    select: str = declare(
        None,
        flag="--select",
        kind="choice",
        choices=SELECTIONS,
        help="Hand on the best of the last generation (last), the fittest of the last "
        "schedule stage (best-ever), of all generations, each in its own room (best-of-run), "
        f"or the last generation's elites re-tested on {RETEST_EPISODES} episodes (retest) "
        "[ga: last, random: best-of-run].",
    )
    steps: int = declare(1000, flag="--steps", kind="int", low=1, high=_core.MAX_STEPS,
                         help="Steps per episode.")  # fmt: skip
    noise: bool = declare(True, flag="--noise", secondary="--no-noise", kind="bool",
                          help="Sensor noise.")  # fmt: skip
    noise_model: str = declare(DEFAULT_NOISE_MODEL, flag="--noise-model", kind="choice",
                               choices=NOISE_MODELS, help=NOISE_MODEL_HELP)  # fmt: skip
    """How sensor noise enters a reading (``NOISE_MODELS``), when ``noise`` is on."""
    fitness: str = declare(DEFAULT_FITNESS, flag="--fitness", kind="choice",
                           choices=FITNESS_RULES, help=FITNESS_HELP)  # fmt: skip
    """The fitness reading (``FITNESS_RULES``), in training and in the test."""
    test_rooms: tuple[str, ...] = declare(
        default_test_rooms, flag="--test-rooms", kind="text", target="build",
        help=f"Rooms to test in, e.g. 1,2,my.toml [{bundled_rooms_text()}].",
    )  # fmt: skip
    test_trials: int = declare(
        10,
        flag="--test-trials",
        kind="int",
        low=1,
        high=_core.MAX_TEST_TRIALS,
        help="Episodes per test room.",
    )
    case: int | None = declare(
        None,
        flag="--case",
        kind="choice",
        choices=(1, 2),
        target="build",
        sweep=False,
        help="The paper's experiment [1].",
    )
    strategy: str = declare(
        "ga",
        flag="--strategy",
        kind="choice",
        choices=STRATEGIES,
        help="ga: the genetic algorithm; random: the random-search control, population x "
        "generations genomes drawn as the GA's first generation, one episode each.",
    )

    def __post_init__(self) -> None:
        if not isinstance(self.schedule, tuple) or not self.schedule:
            raise ConfigError("schedule: expected at least one ROOM:GENERATIONS entry")
        if not all(isinstance(s, Stage) for s in self.schedule):
            raise ConfigError("schedule: expected Stage entries")
        if not isinstance(self.ga, GAConfig):
            raise ConfigError("ga: expected a GAConfig")
        try:
            check_seed(self.seed)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
        self._resolve_select()
        for setting in field_settings(TrainConfig, "field"):
            if setting.kind not in ("text", "seed") and setting.name != "case":
                setting.check(getattr(self, setting.name))
        if not isinstance(self.test_rooms, tuple) or not self.test_rooms:
            raise ConfigError("test_rooms: expected at least one room")
        if not all(isinstance(s, str) and s for s in self.test_rooms):
            raise ConfigError("test_rooms: expected room specs")
        object.__setattr__(self, "test_rooms", tuple(canonical_spec(s) for s in self.test_rooms))
        if self.case not in (None, 1, 2):
            raise ConfigError(f"case: expected 1, 2 or null, got {self.case!r}")

    def _resolve_select(self) -> None:
        """``select`` not given (``None``): the strategy's default (``SELECT_DEFAULT``)."""
        check_choice("strategy", self.strategy, STRATEGIES)
        if self.select is None:
            object.__setattr__(self, "select", SELECT_DEFAULT[self.strategy])

    @property
    def episode_kwargs(self) -> dict[str, Any]:
        """The episode settings as ``aemrs.rollout`` / ``evaluate`` keyword arguments."""
        return episode_kwargs(self)

    @property
    def training_rooms(self) -> tuple[str, ...]:
        """The schedule's room specs, each once, in order."""
        return tuple(dict.fromkeys(s.room for s in self.schedule))

    def load_rooms(self) -> dict[str, _core.Room]:
        """Load every training and test room (spec -> Room); raises naming a bad room."""
        return load_rooms((*self.training_rooms, *self.test_rooms))

    @property
    def generations(self) -> int:
        """Total generations over the schedule."""
        return sum(s.generations for s in self.schedule)

    def stage_of(self, generation: int) -> int:
        """Index of the schedule entry that ``generation`` (0-based) belongs to."""
        end = 0
        for i, stage in enumerate(self.schedule):
            end += stage.generations
            if generation < end:
                return i
        raise IndexError(f"generation {generation} is past the schedule ({end})")

    def stage_start(self, stage: int) -> int:
        """First generation of schedule entry ``stage``."""
        return sum(s.generations for s in self.schedule[:stage])

    def replace(self, **changes: Any) -> TrainConfig:
        """Return a copy with ``changes`` applied (validated)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-ready dict (``from_dict`` reads it back)."""
        d = dataclasses.asdict(self)
        d["schedule"] = [{"room": s.room, "generations": s.generations} for s in self.schedule]
        d["test_rooms"] = list(self.test_rooms)
        return d

    @classmethod
    def from_dict(cls, data: object) -> TrainConfig:
        """Rebuild a config from ``to_dict`` output; unknown or bad fields raise ConfigError."""
        data = known_fields(data, (f.name for f in dataclasses.fields(cls)), "config")
        try:
            sched = data.get("schedule")
            if not isinstance(sched, list):
                raise ConfigError("schedule: expected a list of {room, generations}")
            data["schedule"] = tuple(
                Stage(room=e["room"], generations=e["generations"]) for e in sched
            )
            ga = known_fields(
                data.get("ga", {}), (f.name for f in dataclasses.fields(GAConfig)), "ga"
            )
            data["ga"] = GAConfig(**ga)
            if "test_rooms" in data:
                if not isinstance(data["test_rooms"], list):
                    raise ConfigError("test_rooms: expected a list of room specs")
                data["test_rooms"] = tuple(data["test_rooms"])
            return cls(**data)
        except (KeyError, TypeError) as exc:
            raise ConfigError(f"config: malformed field ({exc})") from None


def preset(name: str, *, room_set: str | None = None, **overrides: Any) -> TrainConfig:
    """Return one of the paper's experiments: ``"case1"`` (rooms 1, 2, 3 x 60) or ``"case2"``.

    The rooms are those of the bundled set ``room_set`` (default: DEFAULT_ROOM_SET), and so
    are the test rooms unless ``overrides`` give them; ``overrides`` are TrainConfig fields
    (e.g. ``seed=3``).
    """
    unknown = sorted(set(overrides) - {f.name for f in dataclasses.fields(TrainConfig)})
    if unknown:
        raise ConfigError(f"preset {name!r}: unknown TrainConfig field {unknown[0]!r}")
    room_set = check_room_set(room_set)
    overrides.setdefault("test_rooms", default_test_rooms(room_set))
    key = name.replace(" ", "").replace("_", "").lower()
    if key in ("case1", "1"):
        schedule = tuple(Stage(room=bundled_spec(n, room_set), generations=60) for n in (1, 2, 3))
        return TrainConfig(schedule=schedule, case=1, **overrides)
    if key in ("case2", "2"):
        stage = Stage(room=bundled_spec(1, room_set), generations=180)
        return TrainConfig(schedule=(stage,), case=2, **overrides)
    raise ConfigError(f"preset {name!r}: expected case1 or case2")
