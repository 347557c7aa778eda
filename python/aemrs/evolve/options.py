"""A run's options as the command line and a sweep spell them: :func:`build_config`.

Its messages name the options (``--case``, ``--schedule``, ``--room``, ...), since both
``aemrs train`` and the settings of ``aemrs sweep`` are written in those words.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from aemrs.evolve.config import GAConfig, Stage, TrainConfig, parse_schedule
from aemrs.sim.errors import ConfigError, check_int
from aemrs.sim.rooms import bundled_spec, check_room_set, default_test_rooms, parse_rooms, room_spec

__all__ = ["build_config"]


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
        check_int("--generations", generations, 1)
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
