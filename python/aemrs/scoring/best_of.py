"""The best of B random genomes: a random search's generation bests tested, and the curve.

A random-search run (``strategy="random"``) writes ``generations.csv`` at its end: each
generation's best (the highest training fitness of its ``population`` genomes, the first
on a tie) with that fitness and its test score, the mean over the run's test rooms of its
``test_trials`` tests there, on the streams of the run's own test (``scoring/trials.py``:
the handed-on genome's row is its ``table.csv``, to the bit).

:func:`best_of_b` turns those rows into the expected test score of the best of ``B = m x
population`` random genomes, ``m = 1 .. G``: the best of ``m`` of the run's generations drawn
at random without replacement is their generation best of highest training fitness, and
the generation of fitness rank ``k`` (1 = best; ties: the earlier first) is it with
probability ``C(G - k, m - 1) / C(G, m)``. So the curve is an exact average over every
choice of ``m`` generations (a U-statistic), not one draw; at ``m = G`` it is the run's own
hand-on. The same weights over the training fitness give the fitness the best of B shows
in training, which its test falls short of (the winner's curse).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.evolve.config import TrainConfig
from aemrs.runs import files
from aemrs.scoring.trials import test_genome
from aemrs.sim.errors import ConfigError

__all__ = [
    "GENERATIONS_CSV",
    "BestOfCurve",
    "best_of_b",
    "best_of_weights",
    "read_generation_tests",
    "test_generation_bests",
    "write_generation_tests",
]

GENERATIONS_CSV = "generations.csv"
"""A random-search run's generation bests: ``generation,fitness,test`` (fractions)."""


def test_generation_bests(
    config: TrainConfig,
    genomes: Sequence[npt.NDArray[np.float64]],
    *,
    rooms: dict[str, _core.Room],
    threads: int | None = None,
) -> npt.NDArray[np.float64]:
    """Each genome's test score: its mean over ``config.test_rooms`` as the run's test has it."""
    out = []
    for genome in genomes:
        tests = test_genome(
            genome, config.test_rooms, trials=config.test_trials, seed=config.seed,
            case=config.case, threads=threads, loaded=rooms, **config.episode_kwargs,
        )  # fmt: skip
        out.append(float(np.mean([float(np.mean(t.fitness)) for t in tests])))
    return np.array(out)


test_generation_bests.__test__ = False  # type: ignore[attr-defined]  # not a pytest test


def write_generation_tests(path: str | Path, fitness: npt.ArrayLike, test: npt.ArrayLike) -> None:
    """Write ``generations.csv`` (atomically): one row per generation, its best's numbers."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(("generation", "fitness", "test"))
    for g, (f, t) in enumerate(zip(np.asarray(fitness), np.asarray(test), strict=True)):
        writer.writerow((g, repr(float(f)), repr(float(t))))
    files.atomic_write_text(path, buf.getvalue())


def read_generation_tests(
    path: str | Path,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``(fitness, test)`` per generation of a ``generations.csv`` (ConfigError: malformed)."""
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            rows: list[dict[str, Any]] = list(csv.DictReader(fh))
        if [int(r["generation"]) for r in rows] != list(range(len(rows))) or not rows:
            raise ValueError("expected generations 0, 1, ...")
        return (
            np.array([float(r["fitness"]) for r in rows]),
            np.array([float(r["test"]) for r in rows]),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: malformed ({exc})") from None


def best_of_weights(generations: int, m: int) -> npt.NDArray[np.float64]:
    """``P(rank k is the best of m generations drawn from G)``, ``k = 1 .. G``."""
    g = generations
    if not 1 <= m <= g:
        raise ValueError(f"m: expected 1 .. {g}, got {m}")
    w = np.zeros(g)
    w[0] = m / g
    for k in range(1, g - m + 1):  # P(k + 1) / P(k) = (G - k - m + 1) / (G - k)
        w[k] = w[k - 1] * (g - k - m + 1) / (g - k)
    return w


@dataclass(frozen=True, kw_only=True)
class BestOfCurve:
    """One random-search run's best-of-B curve: per budget ``B``, the expected scores."""

    budgets: npt.NDArray[np.int64]
    """``B = m x population``, ``m = 1 .. G``."""
    test: npt.NDArray[np.float64]
    """The expected test score of the best of ``B`` (a fraction)."""
    train: npt.NDArray[np.float64]
    """The expected training fitness of the best of ``B``: what training shows of it."""


def best_of_b(fitness: npt.ArrayLike, test: npt.ArrayLike, *, population: int) -> BestOfCurve:
    """The best-of-B curve of a run's generation bests (``fitness``, ``test`` per generation)."""
    f, t = np.asarray(fitness, dtype=np.float64), np.asarray(test, dtype=np.float64)
    if f.shape != t.shape or f.ndim != 1 or not len(f):
        raise ValueError(f"fitness and test: expected equal 1-d shapes, got {f.shape}, {t.shape}")
    order = np.argsort(-f, kind="stable")  # best first, the earlier generation on a tie
    m = np.arange(1, len(f) + 1)
    weights = np.array([best_of_weights(len(f), int(k)) for k in m])
    return BestOfCurve(budgets=m * population, test=weights @ t[order], train=weights @ f[order])
