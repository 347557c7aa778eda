"""A finished run's test episodes, one score each: its handed-on genome tested again.

A run folder keeps, per test room, the mean and sd over the test trials (``table.csv``), not
the trials' own scores. The test is deterministic (trial ``j`` in a room is the room's test
stream ``j`` of the run seed, ``scoring/trials.py``), so testing ``best.json`` again with
the run's settings gives the trials back exactly; :func:`episode_scores` checks that their
mean is the one ``table.csv`` holds. Either strategy's runs (GA, CMA-ES) are read alike.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from aemrs.runs import files
from aemrs.runs.genome import load_genome
from aemrs.runs.run_dir import read_config, tested_rooms
from aemrs.scoring.trials import test_genome
from aemrs.sim.errors import ConfigError

__all__ = ["episode_scores"]


def episode_scores(run_dir: str | Path, *, threads: int | None = None) -> dict[str, np.ndarray]:
    """Test room spec -> the exploration % of each test trial of a finished run, in order.

    Raises:
        ConfigError: the run has not finished, or the trials' mean differs from its
            ``table.csv`` (a run of another world: its rooms or model changed).

    """
    run = Path(run_dir)
    config = read_config(run)
    table = tested_rooms(run, test_rooms=config.test_rooms, test_trials=config.test_trials)
    if table is None:
        raise ConfigError(f"{run}: the run has not finished")
    genome, _ = load_genome(run / files.BEST)
    tests = test_genome(
        genome, config.test_rooms, trials=config.test_trials, seed=config.seed,
        threads=threads, **config.episode_kwargs,
    )  # fmt: skip
    out = {}
    for t, row in zip(tests, table, strict=True):
        if not math.isclose(t.mean_pct, row.mean_pct, rel_tol=1e-12, abs_tol=1e-9):
            raise ConfigError(
                f"{run / files.TABLE_CSV}: room {t.spec}: the best genome tests at "
                f"{t.mean_pct!r} % now, the run recorded {row.mean_pct!r} % (another world)"
            )
        out[t.spec] = 100.0 * np.asarray(t.fitness, dtype=np.float64)
    return out
