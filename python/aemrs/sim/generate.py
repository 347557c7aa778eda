"""Rooms drawn from a design: ``generate_room(design, slot, seed)``, valid and reachable.

A draw of slot ``k`` of a design (:mod:`aemrs.sim.designs`) with ``seed`` is made from the
stream ``seeding.generator(seed, ROOMGEN, text_key(design), k, attempt)``, read only through
``Generator.random()`` (the doubles of PCG64, the same on every machine): first the
divider, then the short walls, then the pillar groups in order, each shape placed by
rejection sampling (at most :data:`PLACE_TRIES` positions) under the design's clearance
rules, every number rounded to 0.1 mm. The layout is then written as a room file (schema
1), loaded by the core (``Room.from_toml``, which validates it and computes Z_max from the
exact free set), and checked for reachability: a draw with a sealed zone
(``room_features.sealed_zones``: a zone the robot fits in that the start does not reach)
is rejected. A rejected draw (a shape that found no place, the core refusing the room, a
sealed zone) is drawn again from the next ``attempt``; after :data:`MAX_ATTEMPTS`
rejections ``ConfigError`` says why. So the same design, slot and seed give the same text
and the same room key everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aemrs import _core
from aemrs.sim import seeding
from aemrs.sim.designs import DESIGNS, SLOTS, RoomDesign, SlotDesign
from aemrs.sim.errors import ConfigError, check_choice
from aemrs.sim.room_features import point_segment, room_features, sealed_zones, segment_gap
from aemrs.sim.rooms import room_id

__all__ = [
    "DEFAULT_DESIGN",
    "DESIGNS",
    "MAX_ATTEMPTS",
    "PLACE_TRIES",
    "SLOTS",
    "GeneratedRoom",
    "check_slot",
    "generate_room",
    "layout_text",
]

DEFAULT_DESIGN = "paper-text"
"""The design ``aemrs rooms generate`` draws from unless told."""
MAX_ATTEMPTS = 100
"""Rejected draws of one room before ``generate_room`` gives up."""
PLACE_TRIES = 500
"""Positions tried for one shape before its draw is rejected."""

Wall = tuple[float, float, float, float]
Circle = tuple[float, float, float]


@dataclass(frozen=True, kw_only=True)
class GeneratedRoom:
    """A room drawn from a design: where it came from, its text, the loaded room, its key."""

    design: str
    slot: int
    seed: int
    toml: str
    """The room file's text (schema 1): a comment naming the draw, then ``room.to_toml()``."""
    room: _core.Room
    """The room, loaded and validated by the core."""
    key: str
    """``sim.rooms.room_id(room)``: 32 hex digits of the SHA-256 of its canonical TOML."""
    features: dict[str, float]
    """``room_features.room_features(room)`` (the keys ``room_features.FEATURES``)."""
    attempt: int
    """The draw that was kept (0: the first; each rejected one before it adds 1)."""


def check_slot(slot: object) -> int:
    """``slot`` if it is an integer from 1 to ``SLOTS``, else ConfigError."""
    if isinstance(slot, bool) or not isinstance(slot, int) or not 1 <= slot <= SLOTS:
        raise ConfigError(f"slot: expected an integer 1..{SLOTS} (a room of the set), got {slot!r}")
    return slot


class _Stream:
    """Uniform draws from ``rng.random()`` only (stable across numpy versions)."""

    def __init__(self, rng: np.random.Generator) -> None:
        self._rng = rng

    def real(self, span: tuple[float, float]) -> float:
        lo, hi = span
        return lo + (hi - lo) * float(self._rng.random())

    def mm(self, span: tuple[float, float]) -> float:
        return round(self.real(span), 1)

    def count(self, span: tuple[int, int]) -> int:
        lo, hi = span
        return min(hi, lo + math.floor(float(self._rng.random()) * (hi - lo + 1)))


class _Rejected(Exception):
    """A draw that breaks a rule (its message says which)."""


def _divider(d: RoomDesign, s: SlotDesign, draw: _Stream) -> list[Wall]:
    if s.divider is None:
        return []
    size, clear = d.size_mm, d.clear_mm
    vertical = draw.real((0.0, 1.0)) >= 0.5
    at = draw.mm(s.divider.position_mm)
    width = draw.mm(s.divider.opening_mm)
    start = draw.mm((0.0, size - width))
    if start < clear:
        start = 0.0
    if size - start - width < clear:
        start = round(size - width, 1)
    spans = [(0.0, start), (round(start + width, 1), size)]
    walls = [(a, at, b, at) for a, b in spans if b - a > 0]
    return [(y0, x0, y1, x1) for x0, y0, x1, y1 in walls] if vertical else walls


def _wall_fits(d: RoomDesign, w: Wall, walls: list[Wall]) -> bool:
    seg = np.array(w)
    corner = np.zeros((1, 2))
    if point_segment(corner, seg)[0] < d.start_clear_mm:
        return False
    return all(segment_gap(seg, np.array(o)) >= d.clear_mm for o in walls)


def _short_walls(d: RoomDesign, s: SlotDesign, draw: _Stream, walls: list[Wall]) -> None:
    size, clear = d.size_mm, d.clear_mm
    for _ in range(draw.count(s.walls)):
        length = draw.mm(s.wall_length_mm)
        vertical = draw.real((0.0, 1.0)) >= 0.5
        for _ in range(PLACE_TRIES):
            a = draw.mm((clear, size - clear - length))
            b = draw.mm((clear, size - clear))
            w = (b, a, b, round(a + length, 1)) if vertical else (a, b, round(a + length, 1), b)
            if _wall_fits(d, w, walls):
                walls.append(w)
                break
        else:
            raise _Rejected(f"no place for a {length:g} mm wall")


def _circle_fits(d: RoomDesign, c: Circle, walls: list[Wall], circles: list[Circle]) -> bool:
    x, y, r = c
    if math.hypot(x, y) < d.start_clear_mm + r:
        return False
    if any(math.hypot(x - cx, y - cy) < r + cr + d.clear_mm for cx, cy, cr in circles):
        return False
    p = np.array([[x, y]])
    return all(point_segment(p, np.array(w))[0] >= r + d.clear_mm for w in walls)


def _pillars(d: RoomDesign, s: SlotDesign, draw: _Stream, walls: list[Wall]) -> list[Circle]:
    circles: list[Circle] = []
    for group in s.pillars:
        for _ in range(draw.count(group.count)):
            r = draw.mm(group.radius_mm)
            box = (r + d.clear_mm, d.size_mm - r - d.clear_mm)
            for _ in range(PLACE_TRIES):
                c = (draw.mm(box), draw.mm(box), r)
                if _circle_fits(d, c, walls, circles):
                    circles.append(c)
                    break
            else:
                raise _Rejected(f"no place for a pillar of radius {r:g} mm")
    return circles


def layout_text(name: str, walls: list[Wall], circles: list[Circle]) -> str:
    """A room file (schema 1) of the 2750 mm room ``name`` with these walls and circles."""
    lines = ["schema = 1", f'name = "{name}"', ""]
    for x0, y0, x1, y1 in walls:
        lines += ["[[walls]]", f"from = [{x0!r}, {y0!r}]", f"to = [{x1!r}, {y1!r}]", ""]
    for x, y, r in circles:
        lines += ["[[obstacles]]", f"center = [{x!r}, {y!r}]", f"radius = {r!r}", ""]
    return "\n".join(lines)


def _attempt(d: RoomDesign, slot: int, seed: int, attempt: int) -> _core.Room:
    """Draw ``attempt`` of the room (raises ``_Rejected`` saying why it breaks a rule)."""
    s = d.slots[slot - 1]
    rng = seeding.generator(seed, seeding.ROOMGEN, seeding.text_key(d.name), slot, attempt)
    draw = _Stream(rng)
    walls = _divider(d, s, draw)
    _short_walls(d, s, draw, walls)
    circles = _pillars(d, s, draw, walls)
    name = f"{d.name} v{d.version}, slot {slot}, seed {seed}"
    try:
        room = _core.Room.from_toml(layout_text(name, walls, circles), source=name)
    except _core.RoomError as exc:  # pragma: no cover - the rules above keep rooms valid
        raise _Rejected(f"the core refuses it: {exc}") from None
    sealed = sealed_zones(room)
    if sealed:
        raise _Rejected(f"{sealed} zones the robot fits in are not reachable from the start")
    return room


def generate_room(design: str, slot: int, seed: int) -> GeneratedRoom:
    """Room ``slot`` (1 to ``SLOTS``) of ``design`` (a key of ``DESIGNS``), drawn with ``seed``.

    Raises:
        ConfigError: an unknown design, a slot outside 1..SLOTS, a bad seed, or no valid room
            in :data:`MAX_ATTEMPTS` draws (naming the last draw's reason).

    """
    check_choice("design", design, tuple(DESIGNS))
    check_slot(slot)
    try:
        seed = seeding.check_seed(seed)
    except _core.ArgumentError as exc:
        raise ConfigError(str(exc)) from None
    d = DESIGNS[design]
    why = ""
    for attempt in range(MAX_ATTEMPTS):
        try:
            room = _attempt(d, slot, seed, attempt)
        except _Rejected as exc:
            why = str(exc)
            continue
        header = (
            f"# Generated by aemrs: design {d.name} v{d.version}, slot {slot}, seed {seed} "
            f"(draw {attempt}).\n# {d.slots[slot - 1].about}\n"
        )
        return GeneratedRoom(
            design=design, slot=slot, seed=seed, toml=header + room.to_toml(), room=room,
            key=room_id(room), features=room_features(room), attempt=attempt,
        )  # fmt: skip
    raise ConfigError(
        f"design {design}, slot {slot}, seed {seed}: no valid room in {MAX_ATTEMPTS} draws "
        f"(the last: {why})"
    )
