"""CMA-ES runs: a controller optimised on all its training rooms at once, by the one runner.

The fidelity study's reference row and the ceiling's specialists. CMA-ES (the ``cma``
package, ``pip install 'aemrs[cma]'``; the strategy is ``aemrs.evolve.cma.CmaES``) searches
the network's GENOME_SIZE weights directly; a candidate's fitness is the mean over the
training rooms of one episode each (``trials`` streams each), and the run stops when the
episode budget (a paper run's: 200 individuals x 180 generations = 36 000 episodes, so
6 000 candidates, 250 generations of 24) is spent. All candidates of one CMA generation
are scored with one ``aemrs.evaluate`` call per room (``training/plan.py``). The individual
handed on is the best candidate of the last generation (as the paper's GA hands on the
best of its last), and it is tested exactly like a trained individual
(``aemrs.test_genome``, the run seed's test seeds).

A CMA-ES run is a run like a GA run (``aemrs.train``): its folder holds ``config.json``
(strategy ``cma-es``, the ``CmaConfig``, the model version and every room's content key),
``history.csv``, ``checkpoint.npz`` (every generation's told fitness: the state is
replayed from them), ``best.json`` (``aemrs replay`` / ``aemrs eval`` read it),
``table.csv`` and ``table.md``, and an interrupted one resumes exactly. :func:`run` reuses a
finished folder with the same settings in the same world and resumes an unfinished one.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aemrs import runs
from aemrs.evolve.callbacks import TrainCallback
from aemrs.evolve.cma import CmaConfig
from aemrs.runs import files
from aemrs.runs.run_dir import check_run, finished_scores
from aemrs.training.loop import train

__all__ = ["CmaConfig", "CmaRun", "finished_run", "run"]


@dataclass(frozen=True, kw_only=True)
class CmaRun:
    """A finished (or reused) CMA-ES run: the handed-on genome and its test scores."""

    config: CmaConfig
    genome: np.ndarray
    fitness: float
    """Its training fitness (mean over the training rooms, one episode each)."""
    generation: int
    scores: dict[str, float]
    """Test room spec -> mean exploration % over the test trials (``table.csv``)."""
    out_dir: Path | None
    trained: bool
    """False when a finished run directory was reused."""


def finished_run(config: CmaConfig, out: Path) -> CmaRun | None:
    """The finished run of ``config`` in ``out``, or None (ConfigError: another run there)."""
    done = finished_scores(out, test_rooms=config.test_rooms, test_trials=config.test_trials)
    if done is None:
        return None
    genome, doc = runs.load_genome(out / runs.BEST)
    return CmaRun(
        config=config,
        genome=genome,
        fitness=float(doc["fitness"]),
        generation=int(doc["generation"]),
        scores=done,
        out_dir=out,
        trained=False,
    )


def run(
    config: CmaConfig,
    *,
    out_dir: str | Path | None = None,
    threads: int | None = None,
    callbacks: Iterable[TrainCallback] = (),
) -> CmaRun:
    """Optimise and test a CMA-ES run; reuse the finished one in ``out_dir``, or resume it.

    Raises:
        ConfigError: ``out_dir`` holds a run with other settings, of another model
            version, or whose rooms have changed since (the room named).
        TrainInterrupted: Ctrl-C (the last generation is checkpointed: run again to resume).

    """
    out = Path(out_dir) if out_dir is not None else None
    resume = out is not None and (out / files.CONFIG).exists()
    if resume:
        assert out is not None
        check_run(out, config)  # the same settings in the same world, or refused
        reused = finished_run(config, out)
        if reused is not None:
            return reused
    result = train(config, out_dir=out, resume=resume, threads=threads, callbacks=callbacks)
    return CmaRun(
        config=config,
        genome=result.best_genome,
        fitness=result.best_fitness,
        generation=result.best_generation,
        scores={t.spec: t.mean_pct for t in result.tests},
        out_dir=out,
        trained=True,
    )
