"""One seed drives every random stream: the strict seeding utility of aemrs.

Every stream is named by a key path below the run's seed, never by a global RNG:

* ``generator(seed, GA, g)``: the GA's choices in generation ``g``;
* ``derive(seed, EVAL, g, t)``: the simulator seed of generation ``g``, trial ``t``
  (individual ``i`` then draws from the simulator's own ``(seed, i)`` stream);
* ``test_seed(seed, room)`` = ``derive(seed, TEST, *room_key(room))``: the test trials of
  the chosen individual in ``room``, keyed by the room's content (not its position in a
  list), so train's test, ``eval``, ``replay`` and ``figures`` agree on every room;
* ``baseline_seed(seed, b, room)`` = ``derive(seed, BASELINE, b, *room_key(room))``:
  baseline controller ``b`` (its position in ``aemrs.BASELINES``) in ``room``;
* ``generator(seed, INIT)``: the initial population;
* ``derive(seed, RETEST, t)``: episode ``t`` of the last generation's elites re-tested before
  hand-on (``select="retest"``; elite ``e`` of the ranking on the simulator's ``(seed, e)``);
* ``generator(seed, RANDOM, g)``: generation ``g > 0`` of a random search
  (``strategy="random"``; its generation 0 is ``INIT``'s, the GA's first), individual ``i``
  its row ``i``;
* ``CMAES`` (the CMA-ES reference, ``aemrs.cmaes``): ``generator(seed, CMAES, 0)`` its start
  point, ``generator(seed, CMAES, 1)`` its normal draws, ``derive(seed, CMAES, 2, g, r)``
  the simulator seed of (runner) generation ``g`` in training room ``r``; BIPOP restart
  ``k > 0`` (``evolve/bipop.py``): ``generator(seed, CMAES, 0, k)`` its start point,
  ``generator(seed, CMAES, 1, k)`` its normal draws, ``generator(seed, CMAES, 3, k)`` its
  regime's two uniforms; ``derive(seed, CMAES, 4, r, t)`` episode ``t`` in training room
  ``r`` of the re-test before hand-on (``retest_episodes``; every candidate on stream 0);
* ``generator(seed, GYM)``: an ``aemrs.envs`` environment reset with ``seed`` (a vector
  environment's sub-environment ``i`` with ``seed + i``, Gymnasium's convention); each of
  its episodes runs on the simulator seed of the generator's next draw (``draw_seed``);
* ``generator(seed, ROOMGEN, design, slot, attempt)``: draw ``attempt`` (0, 1, ... while
  draws are rejected) of a generated room of slot ``slot`` of a room design
  (``aemrs.sim.generate``; ``design`` the first 64 bits of the SHA-256 of its name,
  :func:`text_key`).

Because each generation has its own stream, a resumed run needs no saved RNG state.
"""

from __future__ import annotations

import hashlib
from typing import TYPE_CHECKING

import numpy as np

from aemrs._core import ArgumentError

if TYPE_CHECKING:
    from aemrs._core import Room

__all__ = [
    "BASELINE",
    "CMAES",
    "EVAL",
    "GA",
    "GYM",
    "INIT",
    "RANDOM",
    "RETEST",
    "ROOMGEN",
    "TEST",
    "baseline_seed",
    "check_seed",
    "check_seeds",
    "derive",
    "draw_seed",
    "generator",
    "room_key",
    "test_seed",
    "text_key",
]

INIT = 0
GA = 1
EVAL = 2
TEST = 3
BASELINE = 4
CMAES = 5
GYM = 6
RETEST = 7
RANDOM = 8
ROOMGEN = 9

_MAX_SEED = 2**64 - 1


def check_seed(seed: object, *, name: str = "seed") -> int:
    """Return ``seed`` as an int in [0, 2**64), or raise ``ArgumentError`` naming it.

    ``aemrs.ArgumentError`` is an ``AemrsError`` and a ``ValueError``.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ArgumentError(f"{name} must be an integer in [0, 2**64), got {seed!r}")
    value = int(seed)
    if not 0 <= value <= _MAX_SEED:
        raise ArgumentError(f"{name} must be an integer in [0, 2**64), got {value}")
    return value


def check_seeds(seeds: object, *, name: str = "seeds") -> tuple[int, ...]:
    """The run seeds of ``seeds``: a count N (seeds 0..N-1) or the seeds themselves.

    Raises:
        ArgumentError: naming ``name``: a count below 1, no seed, a seed given twice, or a
            seed out of range.

    """
    if isinstance(seeds, bool) or isinstance(seeds, (int, np.integer)):
        if seeds < 1:
            raise ArgumentError(f"{name}: expected an integer >= 1, got {seeds!r}")
        return tuple(range(int(seeds)))
    if not isinstance(seeds, (list, tuple, range)) or not seeds:
        raise ArgumentError(f"{name}: expected at least one seed, got {seeds!r}")
    out = tuple(check_seed(s, name=name) for s in seeds)
    if len(set(out)) != len(out):
        raise ArgumentError(f"{name}: a seed is given twice ({list(out)})")
    return out


def _sequence(seed: int, key: tuple[int, ...]) -> np.random.SeedSequence:
    seed = check_seed(seed)
    for k in key:
        check_seed(k, name="stream key")
    return np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))


def derive(seed: int, *key: int) -> int:
    """A 64-bit seed for the stream ``key`` below ``seed`` (for the simulator)."""
    return int(_sequence(seed, key).generate_state(1, np.uint64)[0])


def generator(seed: int, *key: int) -> np.random.Generator:
    """A fresh numpy ``Generator`` (PCG64) for the stream ``key`` below ``seed``."""
    return np.random.Generator(np.random.PCG64(_sequence(seed, key)))


def draw_seed(rng: np.random.Generator) -> int:
    """The next 64-bit simulator seed from ``rng`` (one draw)."""
    return int(rng.integers(2**64, dtype=np.uint64))


def room_key(room: Room) -> tuple[int, int]:
    """Return the room's identity as a stream key: 128 bits of the SHA-256 of its TOML.

    The text is the canonical ``room.to_toml()``, so the key depends on the room's content
    alone, not on the file, its formatting or the room's position in a list.
    """
    digest = hashlib.sha256(room.to_toml().encode("utf-8")).digest()
    return int.from_bytes(digest[:8], "little"), int.from_bytes(digest[8:16], "little")


def text_key(text: str) -> int:
    """A stream key for a name: the first 64 bits of the SHA-256 of its UTF-8 bytes."""
    return int.from_bytes(hashlib.sha256(text.encode("utf-8")).digest()[:8], "little")


def test_seed(seed: int, room: Room) -> int:
    """The simulator seed of the test trials in ``room`` of the run with ``seed``."""
    return derive(seed, TEST, *room_key(room))


def baseline_seed(seed: int, baseline: int, room: Room) -> int:
    """The simulator seed of baseline number ``baseline`` in ``room`` (run ``seed``)."""
    return derive(seed, BASELINE, baseline, *room_key(room))


test_seed.__test__ = False  # type: ignore[attr-defined]  # not a pytest test
