"""A run's settings as the command line and a sweep spell them: ``SETTINGS``, :func:`build_config`.

``SETTINGS`` is every run setting (``evolve/schema.py``) in the order ``aemrs train`` lists
them: the fields' own (``GAConfig``, ``TrainConfig``) and the three that only shape a config
(``--room``, ``--generations``, ``--set``), declared here. :func:`build_config`'s messages name
the options (``--case``, ``--test-trials``, ...), since both ``aemrs train`` and the settings
of ``aemrs sweep`` are written in those words.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from aemrs.evolve.config import GAConfig, Stage, TrainConfig, parse_schedule
from aemrs.evolve.schema import Setting, as_typed, field_settings
from aemrs.sim.errors import ConfigError, check_int
from aemrs.sim.rooms import (
    DEFAULT_ROOM_SET,
    ROOM_SETS,
    bundled_rooms_text,
    bundled_spec,
    check_room_set,
    default_test_rooms,
    parse_rooms,
    room_spec,
)

__all__ = [
    "CASE2_BUDGET",
    "SETTINGS",
    "build_config",
    "config_from_settings",
    "setting",
    "settings_by_key",
]

_SHAPING = (
    Setting(name="room", flag="--room", kind="text", target="build",
            help=f"Single training room: {bundled_rooms_text()} or a room TOML file."),
    Setting(name="generations", flag="--generations", kind="int", low=1, target="build",
            help="Generations per room [case 1: 60, else 180]."),
    Setting(name="room_set", flag="--set", kind="choice", choices=ROOM_SETS, target="build",
            help="Bundled room set of the case's rooms, of plain room numbers and of the "
            f"default test rooms [{DEFAULT_ROOM_SET}]."),
)  # fmt: skip
CASE2_BUDGET = 3
"""In a sweep (and so reproduce and the study), ``--generations N`` is per room of case 1
and a case-2 run trains ``CASE2_BUDGET x N``: the same budget, as the paper compares its
3 x 60 with 180."""
_ORDER = (
    "case", "schedule", "room", "generations", "population", "seed", "trials", "test_trials",
    "test_rooms", "room_set", "steps", "noise", "noise_model", "fitness", "crossover", "scheme",
    "select", "elites", "partners", "mutation_rate",
    "contacts", "sensor_range", "start_heading", "actuator_noise",  # the model options
)  # fmt: skip
_ALL = {s.name: s for s in (*field_settings(TrainConfig, "field"), *field_settings(GAConfig, "ga"),
                            *_SHAPING)}  # fmt: skip
SETTINGS: tuple[Setting, ...] = tuple(_ALL[n] for n in _ORDER)
"""Every setting of a run that has an option, in ``aemrs train``'s order."""


def setting(name: str) -> Setting:
    """The setting of ``build_config`` keyword ``name`` (``room_set``, ``mutation_rate``)."""
    return _ALL[name]


def settings_by_key() -> dict[str, Setting]:
    """Option name (grid key, ``set``, ``mutation-rate``) -> setting."""
    return {s.key: s for s in SETTINGS}


def config_from_settings(values: Mapping[str, Any], **fields: Any) -> TrainConfig:
    """The config of settings ``values`` (name -> value; a missing one is its default).

    What ``aemrs train`` makes of its options and a sweep of a run's settings; ``fields``
    are further TrainConfig fields (``seed``). ``case`` may be ``"1"`` as click gives it.
    """
    build = {s.name: values[s.name] for s in SETTINGS if s.target == "build" and s.name in values}
    if build.get("case") is not None:
        try:
            build["case"] = int(build["case"])
        except (TypeError, ValueError):
            raise ConfigError(f"--case: expected 1 or 2, got {build['case']!r}") from None
    ga = {s.name: values[s.name] for s in SETTINGS if s.target == "ga" and s.name in values}
    fields |= {s.name: values[s.name] for s in SETTINGS if s.target == "field" and s.name in values}
    try:
        return build_config(**build, ga=ga, **fields)
    except TypeError as exc:  # e.g. a string where a number goes, before a check names it
        raise ConfigError(f"malformed setting ({exc})") from None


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
    try:
        return _build(case, schedule, room, generations, ga, test_rooms, room_set, fields)
    except ConfigError as exc:
        raise as_typed(exc, SETTINGS) from None


def _build(
    case: int | None,
    schedule: str | None,
    room: str | None,
    generations: int | None,
    ga: Mapping[str, Any] | None,
    test_rooms: str | None,
    room_set: str | None,
    fields: dict[str, Any],
) -> TrainConfig:
    if generations is not None:
        check_int("--generations", generations, 1)
    if room_set is not None:
        setting("room_set").check(room_set, "--set")
    room_set = check_room_set(room_set)
    if schedule is not None:
        if case is not None or room is not None:
            raise ConfigError("--schedule replaces --case and --room: give only one of them")
        if generations is not None:
            raise ConfigError(
                "--generations cannot be combined with --schedule (give ROOM:GENERATIONS)"
            )
        stages = parse_schedule(schedule, default_set=room_set, where="--schedule")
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
        spec = room_spec(room, where="--room", default_set=room_set) if room else first
        stages = (Stage(room=spec, generations=generations or 180),)
        paper_case = 2 if spec == first else None
    else:
        raise ConfigError(f"--case: expected 1 or 2, got {case!r}")
    if test_rooms is not None:
        fields["test_rooms"] = parse_rooms(test_rooms, where="--test-rooms", default_set=room_set)
    else:
        fields["test_rooms"] = default_test_rooms(room_set)
    return TrainConfig(schedule=stages, ga=GAConfig(**(ga or {})), case=paper_case, **fields)
