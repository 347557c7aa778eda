"""Room designs: documented distributions over room layouts, one per room slot.

A design says, for each slot, how many shapes of each kind a room gets and how large they
are; :mod:`aemrs.sim.generate` draws rooms from it. Only what the paper's text allows is
used: a square of ``size_mm`` (its four outer walls are the room's own), inner walls as
straight segments, obstacles as circles ("pillars"), the start in the lower-left corner
(the core's default start, (55, 55) mm facing +x). Every range is ``(low, high)``,
inclusive, drawn uniformly: counts as integers, lengths in mm as reals (rounded to 0.1 mm).

The placement rules, the same for every slot (``RoomDesign``'s fields): every two shapes
(pillars, inner walls, outer walls) are at least ``clear_mm`` apart, except that a divider
(below) touches the two outer walls it runs between; no shape comes within
``start_clear_mm`` of the start corner (0, 0).
"""

from __future__ import annotations

from dataclasses import dataclass

from aemrs import _core
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import BUNDLED_ROOMS

__all__ = ["DESIGNS", "PAPER_TEXT", "SLOTS", "Divider", "PillarGroup", "RoomDesign", "SlotDesign"]

SLOTS = BUNDLED_ROOMS
"""A design has a slot per room of a set (six: the paper's rooms), numbered from 1."""


def _check_range(name: str, span: tuple[float, float], low: float = 0.0) -> None:
    lo, hi = span
    if not low <= lo <= hi:
        raise ConfigError(f"{name}: expected {low} <= low <= high, got {span!r}")


@dataclass(frozen=True, kw_only=True)
class PillarGroup:
    """Pillars (circles) of one kind."""

    count: tuple[int, int]
    """How many pillars, integers low..high (uniform)."""
    radius_mm: tuple[float, float]
    """Each pillar's radius, mm (uniform, drawn per pillar)."""

    def __post_init__(self) -> None:
        """Check the ranges (ConfigError)."""
        _check_range("pillar count", self.count)
        _check_range("pillar radius_mm", self.radius_mm, low=1.0)


@dataclass(frozen=True, kw_only=True)
class Divider:
    """A long wall across the whole room, parallel to a side, with one opening in it.

    Horizontal or vertical with probability 1/2 each (the room is symmetric about its
    diagonal through the start). It runs from one outer wall to the opposite one, touching
    both; the opening is a gap of the drawn width at a uniform place along it (an opening
    whose edge comes within ``clear_mm`` of an outer wall is moved against that wall), so
    the wall is one segment (an opening at an end) or two.
    """

    position_mm: tuple[float, float]
    """Distance of the wall from the parallel side through the start (the bottom wall for
    a horizontal divider, the left for a vertical one), mm."""
    opening_mm: tuple[float, float]
    """Width of the opening, mm; more than a robot's diameter (Khepera: 55 mm)."""

    def __post_init__(self) -> None:
        """Check the ranges (ConfigError): an opening wider than the robot."""
        _check_range("divider position_mm", self.position_mm, low=1.0)
        _check_range("divider opening_mm", self.opening_mm, low=2 * _core.ROBOT_RADIUS + 1)


@dataclass(frozen=True, kw_only=True)
class SlotDesign:
    """The distribution of one slot's rooms: pillar groups, short walls, a divider."""

    about: str
    """One line: what the slot's rooms are."""
    pillars: tuple[PillarGroup, ...] = ()
    """Pillar groups, placed in this order (after the walls)."""
    walls: tuple[int, int] = (0, 0)
    """How many short free-standing walls: integers low..high (uniform). Each is horizontal
    or vertical (probability 1/2), at least ``clear_mm`` from every other shape."""
    wall_length_mm: tuple[float, float] = (0.0, 0.0)
    """Each short wall's length, mm (uniform)."""
    divider: Divider | None = None
    """A long wall across the room with one opening (placed first), or none."""

    def __post_init__(self) -> None:
        """Check the ranges (ConfigError)."""
        _check_range("walls", self.walls)
        if self.walls[1] > 0:
            _check_range("wall_length_mm", self.wall_length_mm, low=1.0)


@dataclass(frozen=True, kw_only=True)
class RoomDesign:
    """A design: six slot distributions and the placement rules they share."""

    name: str
    version: int
    """Bumped whenever a draw may change: every room's name (hence key) carries it."""
    about: str
    slots: tuple[SlotDesign, ...]
    """Slot k's distribution is ``slots[k - 1]``."""
    size_mm: float = 2750.0
    """Side of the square room, mm (the paper's)."""
    clear_mm: float = 80.0
    """Least gap between two shapes, mm (more than a robot's diameter, 55 mm)."""
    start_clear_mm: float = 400.0
    """No shape within this distance of the start corner (0, 0), mm."""

    def __post_init__(self) -> None:
        """Six slots, a gap wider than the robot (ConfigError)."""
        if len(self.slots) != SLOTS:
            raise ConfigError(f"design {self.name}: expected {SLOTS} slots, got {len(self.slots)}")
        if self.clear_mm <= 2 * _core.ROBOT_RADIUS:
            raise ConfigError(f"design {self.name}: clear_mm must exceed the robot's diameter")


_PILLARS = (90.0, 150.0)
"""The radius of a plain pillar, mm (the paper set's rooms 2 and 3)."""

PAPER_TEXT = RoomDesign(
    name="paper-text",
    version=2,
    about="Rooms from the paper's text (2750 mm squares, walls as segments, obstacles as "
    "circles, the start in the lower-left corner), room 1 the simplest (the longest straight "
    "runs, the mean free path), room 6 the hardest (a divided room, the shortest runs); the "
    "kinds of the paper set (scripts/paper_rooms.py) as distributions. Version 2: slots 4 and "
    "5 as the paper set's rooms 4 and 5 (version 1's many obstacles left 1 of 400 slot-5 "
    "candidates acceptable to the ensemble's screening).",
    slots=(
        SlotDesign(
            about="an open room with a few pillars",
            pillars=(PillarGroup(count=(0, 5), radius_mm=(100.0, 160.0)),),
        ),
        SlotDesign(
            about="more pillars",
            pillars=(PillarGroup(count=(4, 7), radius_mm=_PILLARS),),
        ),
        SlotDesign(
            about="a short free-standing wall and pillars",
            pillars=(PillarGroup(count=(4, 6), radius_mm=_PILLARS),),
            walls=(1, 1),
            wall_length_mm=(400.0, 800.0),
        ),
        SlotDesign(
            about="one large pillar and up to two plain ones",
            pillars=(
                PillarGroup(count=(1, 1), radius_mm=(250.0, 400.0)),
                PillarGroup(count=(0, 2), radius_mm=_PILLARS),
            ),
        ),
        SlotDesign(
            about="a few small pillars and maybe a short wall",
            pillars=(PillarGroup(count=(3, 8), radius_mm=(40.0, 70.0)),),
            walls=(0, 1),
            wall_length_mm=(300.0, 700.0),
        ),
        SlotDesign(
            about="a long wall across the room with one opening, and many pillars",
            divider=Divider(position_mm=(700.0, 2050.0), opening_mm=(110.0, 250.0)),
            pillars=(PillarGroup(count=(15, 25), radius_mm=(60.0, 110.0)),),
        ),
    ),
)
"""The ``paper-text`` design, version 2 (docs/rooms.md, "Generated rooms")."""

DESIGNS: dict[str, RoomDesign] = {PAPER_TEXT.name: PAPER_TEXT}
"""The designs by name."""
