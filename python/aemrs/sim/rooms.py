"""Rooms by spec: the bundled sets, canonical specs (``SET:N``), loading and labels.

A room spec is a bundled room (``N`` of the default set, or ``SET:N``, ``N`` in
``1..BUNDLED_ROOMS``) or a room TOML file. Every fact about the bundled rooms lives here
once: the sets (``ROOM_SETS``, ``DEFAULT_ROOM_SET``) and their size (``BUNDLED_ROOMS``, the
core's), the canonical spec (:func:`bundled_spec`, :func:`bundled_ref`), the default test
rooms (:func:`default_test_rooms`) and a room's content key (:func:`room_id`).
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Sequence
from pathlib import Path

from aemrs import _core
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError, check_choice

__all__ = [
    "BUNDLED_ROOMS",
    "DEFAULT_ROOM_SET",
    "ROOM_SETS",
    "bundled_ref",
    "bundled_rooms_text",
    "bundled_sets",
    "bundled_spec",
    "canonical_spec",
    "check_room_set",
    "default_test_rooms",
    "load_room",
    "load_rooms",
    "parse_rooms",
    "room_id",
    "room_label",
    "room_spec",
]

BUNDLED_ROOMS: int = _core.BUNDLED_ROOMS
"""Each bundled set's rooms are numbered 1 to BUNDLED_ROOMS (the core's constant)."""
ROOM_SETS: tuple[str, ...] = _core.ROOM_SETS
"""The bundled room sets (the core's): ``structured`` and ``paper``."""
DEFAULT_ROOM_SET: str = _core.DEFAULT_ROOM_SET
"""The set a plain room number (``"3"``) refers to."""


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


def bundled_sets(specs: Sequence[str]) -> list[str]:
    """The bundled sets the rooms ``specs`` are of, sorted (files name none)."""
    return sorted({ref[0] for ref in map(bundled_ref, specs) if ref is not None})


def default_test_rooms(room_set: str | None = None) -> tuple[str, ...]:
    """The default test rooms: every room of a bundled set (``SET:1`` ... ``SET:6``)."""
    return tuple(bundled_spec(n, room_set) for n in range(1, BUNDLED_ROOMS + 1))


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


_BUNDLED: dict[tuple[str, int], _core.Room] = {}
"""Bundled rooms loaded so far, by (set, number): rooms are immutable, and preparing one
(its Z_max) takes milliseconds, so each is loaded once per process."""


def _bundled(room_set: str, n: int) -> _core.Room:
    room = _BUNDLED.get((room_set, n))
    if room is None:
        room = _BUNDLED.setdefault((room_set, n), _core.Room.bundled(n, room_set))
    return room


def _prepare_bundled(refs: Sequence[tuple[str, int]]) -> None:
    """Load the bundled rooms of ``refs`` not loaded yet side by side, a thread per core.

    The core releases the GIL while it prepares a room. A room that fails is left for the
    caller's own load, which raises in the specs' order.
    """
    todo = [ref for ref in dict.fromkeys(refs) if ref not in _BUNDLED]
    workers = min(len(todo), os.cpu_count() or 1)
    if workers < 2:
        return

    def load(part: Sequence[tuple[str, int]]) -> None:
        for room_set, n in part:
            with contextlib.suppress(Exception):
                _bundled(room_set, n)

    threads = [threading.Thread(target=load, args=(todo[k::workers],)) for k in range(1, workers)]
    for t in threads:
        t.start()
    load(todo[::workers])
    for t in threads:
        t.join()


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
    """Load every room of ``specs`` once: spec -> Room, in order.

    Errors name the room (the first bad one in order); the bundled rooms are prepared side
    by side first.
    """
    refs = [ref for spec in specs if (ref := bundled_ref(spec)) is not None]
    _prepare_bundled([(room_set, n) for room_set, n in refs if 1 <= n <= BUNDLED_ROOMS])
    rooms: dict[str, _core.Room] = {}
    for spec in specs:
        if spec not in rooms:
            rooms[spec] = load_room(spec)
    return rooms


def room_spec(text: str, *, where: str, default_set: str | None = None) -> str:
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
    return tuple(room_spec(p, where=where, default_set=default_set) for p in text.split(","))


def check_room_set(room_set: str | None) -> str:
    """``room_set`` if it names a bundled set (``None``: DEFAULT_ROOM_SET), else ConfigError."""
    if room_set is None:
        return DEFAULT_ROOM_SET
    check_choice("room set", room_set, ROOM_SETS)
    return room_set


def room_id(room: _core.Room) -> str:
    """A room's content key as 32 hex digits: ``seeding.room_key`` of the room.

    That is the first 128 bits of the SHA-256 of its canonical TOML (what ``aemrs rooms
    show N --toml | sha256sum`` prints first).
    """
    k1, k2 = seeding.room_key(room)
    return (k1.to_bytes(8, "little") + k2.to_bytes(8, "little")).hex()
