"""What a single pair of runs shows, as in the paper: one test episode per room, by Monte Carlo.

The paper's Table 1 is one case-1 run and one case-2 run, each tested with one episode per
room. In one set, a single run's six-room average is the mean over the six rooms of one
episode per room, each drawn uniformly from that run's test episodes in that room, the run
drawn uniformly from the set's seeds. The chances are over sets weighted equally:

* ``paired``: case 1 and case 2 of the same seed (the ensemble pairs its runs by seed: case 1
  resumes from the seed's case-2 generation 60);
* ``independent``: the two runs of independently drawn seeds;

each the chance of the paper's ordering (case 1 > case 2) and of a gap at least the paper's;
``reach``: the chance that a single run's six-room average is at or above the paper's.

Fixed-seed Monte Carlo: set ``i`` (its place in the list) draws from
``seeding.generator(seed, i)``; the standard error of a chance ``p = mean_i p_i`` is
``sqrt(sum_i p_i (1 - p_i) / draws) / sets``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aemrs.sim.seeding import generator

__all__ = ["DRAWS", "Chance", "PairChances", "SinglePair", "single_pair"]

DRAWS = 40_000
"""Monte Carlo draws per set (a chance near 1/2 over 50 sets: standard error about 0.0004)."""


@dataclass(frozen=True, kw_only=True)
class Chance:
    """A Monte Carlo probability and its standard error."""

    p: float
    se: float


@dataclass(frozen=True, kw_only=True)
class PairChances:
    """A single pair of runs: the paper's ordering, and a gap at least the paper's."""

    ordering: Chance
    gap: Chance


@dataclass(frozen=True, kw_only=True)
class SinglePair:
    """The single-pair chances of an ensemble (sets weighted equally)."""

    draws: int
    """Draws per set."""
    seed: int
    paired: PairChances
    independent: PairChances
    reach: Mapping[int, Chance]
    """Case -> the chance that one run's single-episode six-room average >= the paper's."""


def _single_runs(episodes: np.ndarray, rng: np.random.Generator, draws: int) -> np.ndarray:
    """``draws`` single-episode six-room averages: (draws, seeds) of runs, one per seed."""
    _, rooms, trials = episodes.shape
    j = rng.integers(trials, size=(draws, rooms))
    # every seed sees the same episode indices: a draw then picks its seed
    return episodes[:, np.arange(rooms)[None, :], j].mean(axis=2).T


def _set_draws(
    ep1: np.ndarray, ep2: np.ndarray, rng: np.random.Generator, draws: int
) -> dict[str, np.ndarray]:
    """One set's single runs of both cases: paired and independent case-2 runs."""
    a1 = _single_runs(ep1, rng, draws)
    a2 = _single_runs(ep2, rng, draws)
    rows = np.arange(draws)
    s = rng.integers(ep1.shape[0], size=draws)
    t = rng.integers(ep2.shape[0], size=draws)
    return {"c1": a1[rows, s], "c2_paired": a2[rows, s], "c2": a2[rows, t]}


def _chance(per_set: Sequence[float], draws: int) -> Chance:
    p = np.asarray(per_set, dtype=np.float64)
    se = math.sqrt(float(np.sum(p * (1 - p))) / draws) / p.size
    return Chance(p=float(p.mean()), se=se)


def single_pair(
    episodes: Sequence[tuple[np.ndarray, np.ndarray]],
    *,
    paper: Mapping[int, float],
    seed: int,
    draws: int = DRAWS,
) -> SinglePair:
    """The single-pair chances of sets given as (case-1, case-2) episodes (seeds, 6, trials).

    ``paper`` holds the paper's six-room averages of case 1 and case 2; the gap is theirs.
    """
    gap = paper[1] - paper[2]
    got: dict[str, list[float]] = {k: [] for k in ("po", "pg", "io", "ig", "r1", "r2")}
    for i, (ep1, ep2) in enumerate(episodes):
        d = _set_draws(ep1, ep2, generator(seed, i), draws)
        paired, indep = d["c1"] - d["c2_paired"], d["c1"] - d["c2"]
        for key, hit in (("po", paired > 0), ("pg", paired >= gap), ("io", indep > 0),
                         ("ig", indep >= gap), ("r1", d["c1"] >= paper[1]),
                         ("r2", d["c2"] >= paper[2])):  # fmt: skip
            got[key].append(float(np.mean(hit)))
    c = {k: _chance(v, draws) for k, v in got.items()}
    return SinglePair(
        draws=draws, seed=seed,
        paired=PairChances(ordering=c["po"], gap=c["pg"]),
        independent=PairChances(ordering=c["io"], gap=c["ig"]),
        reach={1: c["r1"], 2: c["r2"]},
    )  # fmt: skip
