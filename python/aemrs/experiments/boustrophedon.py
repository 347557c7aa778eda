"""An open-loop reference: a lawn-mower action list, blind to walls (``aemrs ceiling``'s)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room, room_label

__all__ = ["FORWARD_MM", "boustrophedon", "boustrophedons"]

FORWARD_MM = 55.0
"""How far one forward action moves the robot (mm; ``aemrs.Episode.actions``)."""
_FORWARD, _LEFT, _RIGHT = 0, 1, 2
_QUARTER = 3
"""Turns of 30 degrees in a quarter turn."""
_LANE_STEPS = 2
"""Forward steps from one lane to the next (110 mm: two zone rows)."""


def boustrophedon(room: _core.Room, steps: int = 1000) -> npt.NDArray[np.int8]:
    """An open-loop lawn-mower action list of ``steps`` actions for ``room``.

    From the room's start pose (lower-left corner, facing along a wall): forward for a lane
    of ``L`` steps, a quarter turn (3 x 30 degrees) towards the room, two steps forward (the
    next lane, 110 mm over: lanes along zone boundaries, so under the ``footprint`` reading
    the 55 mm body sweeps two zone rows per lane without overlap, and under ``centre`` every
    forward step enters a new zone), a quarter turn the same way, ``L`` steps back, then the
    same with turns the other way, and so on until ``steps`` actions. ``L`` is the whole
    number of 55 mm steps from the start to the facing wall of the empty square (the robot's
    radius short of it): 48 in a 2750 mm room started at (55, 55), so a lane and its turn take
    56 actions and 1000 actions mow 17 lanes and most of an 18th (72 % of the empty room
    under ``footprint``, 89.8 % under ``centre``). The list is blind (``rollout_actions``
    replays it with no sensing): walls and obstacles inside the room stop forward moves and
    shift every later lane, which is what the reference shows.
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ConfigError(f"boustrophedon steps: expected an integer >= 1, got {steps!r}")
    x, y, heading = room.start
    size, r = room.size, _core.ROBOT_RADIUS
    c, s = math.cos(heading), math.sin(heading)

    def free(px: float, py: float, dx: float, dy: float) -> float:
        """Distance the centre can travel from (px, py) along (dx, dy) in the empty square."""
        out = math.inf
        for p, d in ((px, dx), (py, dy)):
            if d > 1e-9:
                out = min(out, (size - r - p) / d)
            elif d < -1e-9:
                out = min(out, (p - r) / -d)
        return out

    lane = max(1, int(free(x, y, c, s) // FORWARD_MM + 1e-9))
    turn = _LEFT if free(x, y, -s, c) >= free(x, y, s, -c) else _RIGHT
    actions: list[int] = []
    while len(actions) < steps:
        actions += [_FORWARD] * lane + [turn] * _QUARTER + [_FORWARD] * _LANE_STEPS
        actions += [turn] * _QUARTER
        turn = _RIGHT if turn == _LEFT else _LEFT
    return np.array(actions[:steps], dtype=np.int8)


def boustrophedons(specs: Sequence[str], steps: int, fitness: str) -> dict[str, float]:
    """Room label -> exploration % of the open-loop boustrophedon in that room."""
    mower = {}
    for s in specs:
        room = load_room(s)
        mower[room_label(s)] = (
            100.0 * _core.rollout_actions(boustrophedon(room, steps), room, fitness=fitness).fitness
        )
    return mower
