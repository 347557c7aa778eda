"""Training configuration: frozen keyword-only dataclasses, the paper's presets, schedules.

A run is fixed by a :class:`TrainConfig` (which includes its seed): the schedule of
training rooms, the GA settings (:class:`GAConfig`), the trials per individual, which
individual is handed on, and how it is tested. ``preset("case1")`` and ``preset("case2")``
are the paper's two experiments; :func:`parse_schedule` reads ``"4:60,5:60,6:60"`` where a
room is a bundled room (``N`` of the default set or ``SET:N``, ``N`` in ``1..BUNDLED_ROOMS``)
or a room TOML file.

Every fact about the bundled rooms and the paper's Table 1 lives here once: the sets
(``ROOM_SETS``, ``DEFAULT_ROOM_SET``) and their size (``BUNDLED_ROOMS``, the core's), the
canonical spec of a bundled room (``SET:N``, :func:`bundled_spec`, :func:`bundled_ref`), the
default test rooms (:func:`default_test_rooms`), the paper's values (``PAPER_TABLE``,
:func:`paper_pct`, :func:`paper_average`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aemrs import _core
from aemrs.seeding import check_seed

__all__ = [
    "BUNDLED_ROOMS",
    "CROSSOVERS",
    "DEFAULT_FITNESS",
    "DEFAULT_NOISE_MODEL",
    "DEFAULT_ROOM_SET",
    "FITNESS_RULES",
    "NOISE_MODELS",
    "PAPER_TABLE",
    "ROOM_SETS",
    "SCHEMES",
    "SELECTIONS",
    "ConfigError",
    "GAConfig",
    "Stage",
    "TrainConfig",
    "build_config",
    "bundled_ref",
    "bundled_rooms_text",
    "bundled_spec",
    "canonical_spec",
    "check_room_set",
    "default_test_rooms",
    "load_room",
    "load_rooms",
    "paper_average",
    "paper_pct",
    "parse_rooms",
    "parse_schedule",
    "preset",
    "room_label",
    "saved_room_keys",
    "saved_spec",
]

BUNDLED_ROOMS: int = _core.BUNDLED_ROOMS
"""Each bundled set's rooms are numbered 1 to BUNDLED_ROOMS (the core's constant)."""
ROOM_SETS: tuple[str, ...] = _core.ROOM_SETS
"""The bundled room sets (the core's): ``structured`` and ``paper``."""
DEFAULT_ROOM_SET: str = _core.DEFAULT_ROOM_SET
"""The set a plain room number (``"3"``) refers to."""
LEGACY_ROOM_SET = "structured"
"""The set a plain room number in a saved config means: configs written before room sets
existed stored ``"3"`` for what is now ``structured:3``; new configs store ``SET:N``."""
CROSSOVERS = ("uniform", "one-point")
SCHEMES = ("paper", "literal")
"""``paper``: elites kept + E*K children + the rest random; ``literal``: E*K children + the
rest random, elites not kept."""
SELECTIONS = ("last", "best-ever")
"""``last``: the best of the last generation (the paper); ``best-ever``: the best seen in the
last schedule stage (fitness is compared within one stage's room only)."""
DEFAULT_FITNESS = "centre"
"""The fitness reading of a run unless told otherwise: the one the fidelity study
(docs/fidelity.md) finds closer to the paper's Table 1. The core's functions keep
``footprint`` as their own default."""
DEFAULT_NOISE_MODEL = "additive-all"
"""The sensor noise model of a run unless told otherwise: the one the fidelity study finds
closer to the paper's Table 1. The core's functions keep ``multiplicative``."""
LEGACY_FITNESS = "footprint"
LEGACY_NOISE_MODEL = "multiplicative"
"""What a saved genome or run without these fields was made with (older aemrs)."""
FITNESS_RULES: tuple[str, ...] = _core.FITNESS_RULES
"""``footprint``: zones the swept body overlaps, Z_max = zones the body can reach;
``centre``: the centre's zone after each step, Z_max = min(steps + 1, reachable centre zones)."""
NOISE_MODELS: tuple[str, ...] = _core.NOISE_MODELS
"""``multiplicative``: v * (1 + u) and ``additive``: v + u on the non-zero readings;
``additive-all``: v + u on every reading, zero included; u ~ U[-0.05, 0.05)."""

PAPER_TABLE: dict[int, dict[int, float]] = {
    1: {1: 77.0, 2: 82.5, 3: 81.4, 4: 75.0, 5: 74.0, 6: 69.0},
    2: {1: 71.0, 2: 65.0, 3: 66.0, 4: 71.0, 5: 68.0, 6: 29.0},
}
"""The paper's Table 1: exploration % of the best individual, case -> room -> value."""


def bundled_rooms_text() -> str:
    """``"1..N or SET:N"``: the bundled room numbers, for messages and help texts."""
    return f"1..{BUNDLED_ROOMS} or SET:N ({'/'.join(ROOM_SETS)})"


def bundled_spec(n: int, room_set: str | None = None) -> str:
    """The canonical spec ``SET:N`` of bundled room ``n`` (default set: DEFAULT_ROOM_SET)."""
    return f"{room_set or DEFAULT_ROOM_SET}:{n}"


def bundled_ref(spec: str, *, default_set: str | None = None) -> tuple[str, int] | None:
    """``(set, n)`` when ``spec`` names a bundled room (``N`` or ``SET:N``), else ``None``.

    A plain number means ``default_set`` (DEFAULT_ROOM_SET unless given). The number is not
    range-checked here; :func:`load_room` and the parsers do.
    """
    room_set, sep, number = spec.rpartition(":")
    if not number.isdigit() or not number.isascii():
        return None
    if not sep:
        return default_set or DEFAULT_ROOM_SET, int(number)
    if room_set in ROOM_SETS:
        return room_set, int(number)
    return None


def default_test_rooms(room_set: str | None = None) -> tuple[str, ...]:
    """The default test rooms: every room of a bundled set (``SET:1`` ... ``SET:6``)."""
    return tuple(bundled_spec(n, room_set) for n in range(1, BUNDLED_ROOMS + 1))


def paper_pct(case: int | None, spec: str) -> float | None:
    """The paper's Table 1 value (%) of ``case`` in room ``spec``; ``None`` if it has none.

    Room N of every bundled set stands for the paper's room N.
    """
    ref = bundled_ref(spec)
    if case in PAPER_TABLE and ref is not None:
        return PAPER_TABLE[case].get(ref[1])
    return None


def paper_average(case: int | None, specs: Sequence[str]) -> float | None:
    """The mean of the paper's values over ``specs``; ``None`` unless every room has one."""
    values = [paper_pct(case, s) for s in specs]
    if not values or any(v is None for v in values):
        return None
    return sum(v for v in values if v is not None) / len(values)


class ConfigError(_core.AemrsError, ValueError):
    """A training configuration, schedule, option or run directory is invalid."""


def _check_int(name: str, value: object, minimum: int, maximum: int | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ConfigError(
            f"{name}: expected an integer in {minimum}..{maximum} (the simulator's limit, "
            f"docs/limits.md), got {value!r}"
        )


def _check_choice(name: str, value: object, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ConfigError(f"{name}: expected one of {', '.join(choices)}, got {value!r}")


def room_label(spec: str) -> str:
    """Return a short label for a room spec.

    ``"Room 3"`` for room 3 of the default set, ``"Room 3 (paper)"`` for another set's, else
    the file name.
    """
    ref = bundled_ref(spec)
    if ref is None:
        return Path(spec).name
    room_set, n = ref
    return f"Room {n}" if room_set == DEFAULT_ROOM_SET else f"Room {n} ({room_set})"


@functools.cache
def _bundled(room_set: str, n: int) -> _core.Room:
    # Rooms are immutable and computing Z_max takes ~0.1 s: load each bundled one once.
    return _core.Room.bundled(n, room_set)


def load_room(spec: str) -> _core.Room:
    """Load a room from its spec: a bundled room (``N`` or ``SET:N``) or a TOML file path.

    Raises:
        ConfigError: a number outside ``1..BUNDLED_ROOMS``.
        RoomError / OSError: the file is invalid or unreadable.

    """
    ref = bundled_ref(spec)
    if ref is not None:
        room_set, n = ref
        if not 1 <= n <= BUNDLED_ROOMS:
            raise ConfigError(f"room {spec}: bundled rooms are numbered {bundled_rooms_text()}")
        return _bundled(room_set, n)
    path = Path(spec)
    if not path.is_file():
        raise ConfigError(
            f"room {spec!r}: expected a bundled room number {bundled_rooms_text()} "
            "or an existing room TOML file"
        )
    return _core.Room.load(path)


def canonical_spec(spec: str, *, default_set: str | None = None) -> str:
    """``spec`` with a bundled room written ``SET:N`` (a plain number: ``default_set``)."""
    ref = bundled_ref(spec, default_set=default_set)
    return spec if ref is None else bundled_spec(ref[1], ref[0])


def load_rooms(specs: Sequence[str]) -> dict[str, _core.Room]:
    """Load every room of ``specs`` once: spec -> Room, in order (errors name the room)."""
    rooms: dict[str, _core.Room] = {}
    for spec in specs:
        if spec not in rooms:
            rooms[spec] = load_room(spec)
    return rooms


def _room_spec(text: str, *, where: str, default_set: str | None = None) -> str:
    """The canonical spec of a room given on the command line or in a spec file."""
    text = text.strip()
    if not text:
        raise ConfigError(f"{where}: empty room (expected {bundled_rooms_text()} or a TOML file)")
    ref = bundled_ref(text, default_set=default_set)
    if ref is not None:
        if not 1 <= ref[1] <= BUNDLED_ROOMS:
            raise ConfigError(f"{where}: room {text}: bundled rooms are {bundled_rooms_text()}")
        return bundled_spec(ref[1], ref[0])
    path = Path(text).expanduser()
    if not path.is_file():
        raise ConfigError(
            f"{where}: room {text!r} is neither a bundled room number {bundled_rooms_text()} "
            "nor an existing file"
        )
    return str(path.resolve())


def parse_rooms(
    text: str, *, where: str = "rooms", default_set: str | None = None
) -> tuple[str, ...]:
    """Parse a comma-separated list of room specs (``"1,paper:2,rooms/x.toml"``).

    A plain number is room N of ``default_set`` (DEFAULT_ROOM_SET unless given).
    """
    return tuple(_room_spec(p, where=where, default_set=default_set) for p in text.split(","))


@dataclass(frozen=True, kw_only=True)
class Stage:
    """One schedule entry: train in ``room`` (a spec) for ``generations`` generations."""

    room: str
    generations: int

    def __post_init__(self) -> None:
        if not isinstance(self.room, str) or not self.room:
            raise ConfigError(f"schedule room: expected a room spec, got {self.room!r}")
        object.__setattr__(self, "room", canonical_spec(self.room))
        _check_int("schedule generations", self.generations, 1)

    @property
    def label(self) -> str:
        """``"Room N"`` or the room file's name."""
        return room_label(self.room)


def parse_schedule(text: str, *, default_set: str | None = None) -> tuple[Stage, ...]:
    """Parse ``"ROOM:GENERATIONS,..."``, e.g. ``"4:60,paper:5:60"`` or ``"my.toml:100"``.

    A plain room number is room N of ``default_set`` (DEFAULT_ROOM_SET unless given).
    """
    stages = []
    for i, part in enumerate(text.split(",")):
        room, sep, gens = part.strip().rpartition(":")
        where = f"schedule entry {i + 1} ({part.strip()!r})"
        if not sep or not gens.strip().isdigit():
            raise ConfigError(f"{where}: expected ROOM:GENERATIONS, e.g. 1:60")
        if int(gens) < 1:
            raise ConfigError(f"{where}: generations must be >= 1")
        spec = _room_spec(room, where=where, default_set=default_set)
        stages.append(Stage(room=spec, generations=int(gens)))
    return tuple(stages)


@dataclass(frozen=True, kw_only=True)
class GAConfig:
    """The genetic algorithm's settings (defaults: the paper's, see docs/domain.md §4)."""

    population: int = 200
    elites: int = 10
    partners: int = 10
    """Mates per elite, drawn without replacement from the non-elite rest."""
    crossover: str = "uniform"
    scheme: str = "paper"
    mutation_rate: float = 0.01
    init_range: float = 1.0
    """Genes are drawn uniformly in [-init_range, init_range] (initial and random ones)."""

    def __post_init__(self) -> None:
        _check_int("population", self.population, 2, _core.MAX_POPULATION)
        _check_int("elites", self.elites, 1)
        _check_int("partners", self.partners, 0)
        _check_choice("crossover", self.crossover, CROSSOVERS)
        _check_choice("scheme", self.scheme, SCHEMES)
        rate = self.mutation_rate
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 <= rate <= 1:
            raise ConfigError(f"mutation_rate: expected a number in [0, 1], got {rate!r}")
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
class TrainConfig:
    """Everything that fixes a training run, its seed included.

    ``case`` is 1 or 2 when the run is one of the paper's experiments (it selects the
    paper's column of Table 1 for comparison), else ``None``.
    """

    schedule: tuple[Stage, ...]
    ga: GAConfig = field(default_factory=GAConfig)
    seed: int = 0
    trials: int = 1
    """Episodes per individual per generation (noise streams); fitness is their mean."""
    select: str = "last"
    steps: int = 1000
    noise: bool = True
    noise_model: str = DEFAULT_NOISE_MODEL
    """How sensor noise enters a reading (``NOISE_MODELS``), when ``noise`` is on."""
    fitness: str = DEFAULT_FITNESS
    """The fitness reading (``FITNESS_RULES``), in training and in the test."""
    test_rooms: tuple[str, ...] = field(default_factory=default_test_rooms)
    test_trials: int = 10
    case: int | None = None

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
        _check_int("trials", self.trials, 1, _core.MAX_TRIALS)
        _check_choice("select", self.select, SELECTIONS)
        _check_int("steps", self.steps, 1)
        if self.steps > _core.MAX_STEPS:
            raise ConfigError(
                f"steps: expected an integer in 1..{_core.MAX_STEPS} (the simulator's longest "
                f"episode), got {self.steps}"
            )
        if not isinstance(self.noise, bool):
            raise ConfigError(f"noise: expected true or false, got {self.noise!r}")
        _check_choice("noise_model", self.noise_model, NOISE_MODELS)
        _check_choice("fitness", self.fitness, FITNESS_RULES)
        if not isinstance(self.test_rooms, tuple) or not self.test_rooms:
            raise ConfigError("test_rooms: expected at least one room")
        if not all(isinstance(s, str) and s for s in self.test_rooms):
            raise ConfigError("test_rooms: expected room specs")
        object.__setattr__(self, "test_rooms", tuple(canonical_spec(s) for s in self.test_rooms))
        _check_int("test_trials", self.test_trials, 1, _core.MAX_TEST_TRIALS)
        if self.case not in (None, 1, 2):
            raise ConfigError(f"case: expected 1, 2 or null, got {self.case!r}")

    @property
    def episode_kwargs(self) -> dict[str, Any]:
        """The episode settings as ``aemrs.rollout`` / ``evaluate`` keyword arguments."""
        return {
            "steps": self.steps,
            "noise": self.noise,
            "noise_model": self.noise_model,
            "fitness": self.fitness,
        }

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
        if not isinstance(data, Mapping):
            raise ConfigError("config: expected a JSON object")
        data = dict(data)
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ConfigError(f"config: unknown field {unknown[0]!r}")
        try:
            sched = data.get("schedule")
            if not isinstance(sched, list):
                raise ConfigError("schedule: expected a list of {room, generations}")
            data["schedule"] = tuple(
                Stage(room=saved_spec(e["room"]), generations=e["generations"]) for e in sched
            )
            ga = data.get("ga", {})
            if not isinstance(ga, Mapping):
                raise ConfigError("ga: expected an object")
            ga_names = {f.name for f in dataclasses.fields(GAConfig)}
            bad = sorted(set(ga) - ga_names)
            if bad:
                raise ConfigError(f"ga: unknown field {bad[0]!r}")
            data["ga"] = GAConfig(**ga)
            if "test_rooms" in data:
                if not isinstance(data["test_rooms"], list):
                    raise ConfigError("test_rooms: expected a list of room specs")
                data["test_rooms"] = tuple(saved_spec(s) for s in data["test_rooms"])
            return cls(**data)
        except (KeyError, TypeError) as exc:
            raise ConfigError(f"config: malformed field ({exc})") from None


def saved_spec(spec: Any) -> Any:
    """A saved room spec: a plain number is a ``structured`` room (see LEGACY_ROOM_SET)."""
    if isinstance(spec, str):
        return canonical_spec(spec, default_set=LEGACY_ROOM_SET)
    return spec


def saved_room_keys(recorded: Any) -> Any:
    """A saved ``{spec: room key}`` map with its specs as a config reads them (``saved_spec``).

    A run saved before room sets existed recorded ``{"1": key}``; its config now reads
    ``structured:1``, so the map is keyed the same way. Anything else is returned as is.
    """
    if not isinstance(recorded, Mapping):
        return recorded
    return {saved_spec(k): v for k, v in recorded.items()}


def check_room_set(room_set: str | None) -> str:
    """``room_set`` if it names a bundled set (``None``: DEFAULT_ROOM_SET), else ConfigError."""
    if room_set is None:
        return DEFAULT_ROOM_SET
    _check_choice("room set", room_set, ROOM_SETS)
    return room_set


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


def build_config(
    *,
    case: int | None = None,
    schedule: str | None = None,
    room: str | None = None,
    generations: int | None = None,
    ga: Mapping[str, Any] | None = None,
    test_rooms: str | None = None,
    room_set: str | None = None,
    **fields: Any,
) -> TrainConfig:
    """Build a config from command-line style choices (what ``aemrs train`` does).

    Args:
        case: 1 or 2, the paper's experiment (the default is case 1 when no schedule or
            room is given).
        schedule: ``"ROOM:GENERATIONS,..."``; replaces ``case`` and ``room``.
        room: the single training room (a case-2 style run); case 1 has its own rooms.
        generations: generations per room of the case / room (not with ``schedule``).
        ga: GAConfig fields to change (e.g. ``{"population": 50}``).
        test_rooms: comma-separated room specs to test in (default: every room of the set).
        room_set: the bundled set of the case's rooms, of plain room numbers and of the
            default test rooms (default: DEFAULT_ROOM_SET).
        **fields: other TrainConfig fields (``seed``, ``trials``, ``select``, ...).

    """
    if generations is not None:
        _check_int("--generations", generations, 1)
    room_set = check_room_set(room_set)
    if schedule is not None:
        if case is not None or room is not None:
            raise ConfigError("--schedule replaces --case and --room: give only one of them")
        if generations is not None:
            raise ConfigError(
                "--generations cannot be combined with --schedule (give ROOM:GENERATIONS)"
            )
        stages = parse_schedule(schedule, default_set=room_set)
        paper_case = None
    elif case == 1 or (case is None and room is None):
        if room is not None:
            raise ConfigError("--room: case 1 trains in rooms 1, 2, 3; use --schedule instead")
        stages = tuple(
            Stage(room=bundled_spec(n, room_set), generations=generations or 60) for n in (1, 2, 3)
        )
        paper_case = 1
    elif case in (2, None):
        first = bundled_spec(1, room_set)
        spec = _room_spec(room, where="--room", default_set=room_set) if room else first
        stages = (Stage(room=spec, generations=generations or 180),)
        paper_case = 2 if spec == first else None
    else:
        raise ConfigError(f"--case: expected 1 or 2, got {case!r}")
    if test_rooms is not None:
        fields["test_rooms"] = parse_rooms(test_rooms, where="--test-rooms", default_set=room_set)
    else:
        fields["test_rooms"] = default_test_rooms(room_set)
    return TrainConfig(schedule=stages, ga=GAConfig(**(ga or {})), case=paper_case, **fields)
