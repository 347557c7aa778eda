"""A run's settings as the command line and a sweep spell them: ``SETTINGS``, :func:`build_config`.

``SETTINGS`` is every run setting (``evolve/schema.py``) in the order ``aemrs train`` lists
them: the fields' own (``GAConfig``, ``TrainConfig``) and the three that only shape a config
(``--room``, ``--generations``, ``--set``), declared here. :func:`build_config`'s messages name
the options (``--case``, ``--test-trials``, ...), since both ``aemrs train`` and the settings
of ``aemrs sweep`` are written in those words. ``SWEEP_SETTINGS`` adds what a sweep also
spells: ``--strategy`` and CMA-ES's own settings (``CMA_SETTINGS``, declared on ``CmaConfig``);
:func:`run_config_from_settings` makes either strategy's config.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from aemrs.evolve.cma import CmaConfig
from aemrs.evolve.config import STRATEGIES as TRAIN_STRATEGIES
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
    "CMA_SETTINGS",
    "SETTINGS",
    "STRATEGIES",
    "SWEEP_SETTINGS",
    "SWEEP_STRATEGY",
    "build_config",
    "config_from_settings",
    "run_config_from_settings",
    "setting",
    "settings_by_key",
    "takes",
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
    "case", "strategy", "schedule", "room", "generations", "population", "seed", "trials",
    "test_trials", "test_rooms", "room_set", "steps", "noise", "noise_model", "fitness",
    "crossover", "scheme", "select", "elites", "partners", "mutation_rate",
    "contacts", "sensor_range", "start_heading", "actuator_noise",  # the model options
)  # fmt: skip
_ALL = {s.name: s for s in (*field_settings(TrainConfig, "field"), *field_settings(GAConfig, "ga"),
                            *_SHAPING)}  # fmt: skip
SETTINGS: tuple[Setting, ...] = tuple(_ALL[n] for n in _ORDER)
"""Every setting of a run that has an option, in ``aemrs train``'s order."""
STRATEGIES = (*TRAIN_STRATEGIES, CmaConfig.STRATEGY)
"""The strategies of a sweep's runs: ``ga`` and ``random`` (a ``TrainConfig``, whose
``--strategy`` it is), ``cma-es`` (a ``CmaConfig``)."""
CMA_SETTINGS: tuple[Setting, ...] = tuple(s for s in field_settings(CmaConfig, "cma") if s.flag)
"""CMA-ES's own settings (``--rooms``, ``--episodes``, ...); a ``CmaConfig`` field without a
flag is the train setting of its name (``steps``: ``--steps``)."""
SWEEP_STRATEGY = Setting(
    name="strategy", flag="--strategy", kind="choice", choices=STRATEGIES, default="ga",
    target="build",
    help="ga: the paper's GA (--case, --schedule, --population, ...); random: the "
    "random-search control with the GA's settings and budget; cma-es: CMA-ES in all of "
    "--rooms at once (--episodes, --popsize, ...). Settings of the other strategy are left "
    "to its runs.",
)  # fmt: skip
SWEEP_SETTINGS: tuple[Setting, ...] = (
    *(s for s in SETTINGS if s.name != "strategy"),
    SWEEP_STRATEGY,
    *CMA_SETTINGS,
)
"""Every setting a sweep spells: ``train``'s, then ``--strategy`` (``train``'s choices and
``cma-es``) and CMA-ES's own."""
_ALL |= {s.name: s for s in CMA_SETTINGS}  # train's --strategy stays its own: setting()
_CMA_NAMES = {f.name for f in field_settings(CmaConfig, "cma")} | {"room_set", "strategy"}
_GA_NAMES = {s.name for s in SETTINGS} | {"strategy"}


def setting(name: str) -> Setting:
    """The setting of ``build_config`` keyword ``name`` (``room_set``, ``mutation_rate``)."""
    return _ALL[name]


def settings_by_key() -> dict[str, Setting]:
    """Option name (grid key, ``set``, ``mutation-rate``, ``episodes``) -> setting."""
    return {s.key: s for s in SWEEP_SETTINGS}


def takes(strategy: str, name: str) -> bool:
    """Whether a run of ``strategy`` takes setting ``name`` (``cma-es`` takes no ``population``)."""
    return name in (_CMA_NAMES if strategy == CmaConfig.STRATEGY else _GA_NAMES)


def run_config_from_settings(values: Mapping[str, Any], **fields: Any) -> TrainConfig | CmaConfig:
    """The config of a run of settings ``values`` (name -> value), of its ``strategy``.

    ``strategy`` (default ``ga``) picks :func:`config_from_settings` or a ``CmaConfig``
    (its rooms and test rooms: specs as ``--rooms`` takes them, plain numbers in ``--set``;
    default every room of the set). A setting the strategy does not take is refused, named
    by its option; so is a bad value (``--episodes: ...``).
    """
    strategy = values.get("strategy")
    strategy = TrainConfig.STRATEGY if strategy is None else strategy
    SWEEP_STRATEGY.check(strategy, "--strategy")
    given = {k: v for k, v in values.items() if k != "strategy" and v is not None}
    other = next((k for k in given if not takes(strategy, k)), None)
    if other is not None:
        raise ConfigError(f"{_ALL[other].flag or other}: not a setting of a {strategy} run")
    if strategy in TRAIN_STRATEGIES:
        return config_from_settings({**given, "strategy": strategy}, **fields)
    return _cma_config(given, fields)


def _cma_config(values: Mapping[str, Any], fields: Mapping[str, Any]) -> CmaConfig:
    room_set = values.get("room_set")
    if room_set is not None:
        setting("room_set").check(room_set, "--set")
    room_set = check_room_set(room_set)
    d = {k: v for k, v in values.items() if k != "room_set"} | dict(fields)
    for name in ("rooms", "test_rooms"):
        where = _ALL[name].flag or name
        if name not in d:
            d[name] = default_test_rooms(room_set)
        elif isinstance(d[name], str):
            d[name] = parse_rooms(d[name], where=where, default_set=room_set)
        else:
            d[name] = tuple(room_spec(r, where=where, default_set=room_set) for r in d[name])
    try:
        return CmaConfig(**d)
    except ConfigError as exc:  # "cma steps: ..." -> "--steps: ..."
        m = re.match(r"cma (\w+)\b", str(exc))
        flag = _ALL[m[1]].flag if m and m[1] in _ALL else None
        raise (ConfigError(flag + str(exc)[m.end() :]) if m and flag else exc) from None
    except TypeError as exc:
        raise ConfigError(f"malformed setting ({exc})") from None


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
