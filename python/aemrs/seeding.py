"""One seed drives every random stream: the strict seeding utility of aemrs.

Every stream is named by a key path below the run's seed, never by a global RNG:

* ``generator(seed, GA, g)``: the GA's choices in generation ``g``;
* ``derive(seed, EVAL, g, t)``: the simulator seed of generation ``g``, trial ``t``
  (individual ``i`` then draws from the simulator's own ``(seed, i)`` stream);
* ``derive(seed, TEST, r)``: the test trials of the chosen individual in room ``r``;
* ``derive(seed, BASELINE, b, r)``: baseline controller ``b`` in room ``r``;
* ``generator(seed, INIT)``: the initial population;
* ``CMAES`` (the CMA-ES reference, ``aemrs.cmaes``): ``generator(seed, CMAES, 0)`` its start
  point, ``generator(seed, CMAES, 1)`` its normal draws, ``derive(seed, CMAES, 2, g, r)``
  the simulator seed of CMA generation ``g`` in training room ``r``.

Because each generation has its own stream, a resumed run needs no saved RNG state.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BASELINE", "CMAES", "EVAL", "GA", "INIT", "TEST", "check_seed", "derive", "generator"]

INIT = 0
GA = 1
EVAL = 2
TEST = 3
BASELINE = 4
CMAES = 5

_MAX_SEED = 2**64 - 1


def check_seed(seed: object, *, name: str = "seed") -> int:
    """Return ``seed`` as an int in [0, 2**64), or raise ``ValueError`` naming it."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ValueError(f"{name} must be an integer in [0, 2**64), got {seed!r}")
    value = int(seed)
    if not 0 <= value <= _MAX_SEED:
        raise ValueError(f"{name} must be an integer in [0, 2**64), got {value}")
    return value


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
