"""Case 1 against case 2 as effect sizes beside the paper's, and the paper within our spread.

Pure over one reading's per-seed scores (``ReadingResult``) and its test episodes (each
run's trials, :func:`reading_episodes`, from ``experiments/episodes.py``):

* the paired difference case 1 - case 2 per seed (the seed is the unit: both cases share
  their streams up to generation 59), its mean and 95 % Student-t interval, the two-sided
  paired t-test; per room, on the six-room average and on rooms 4-6, beside the paper's
  difference (+14.8 and +16.7 points on the averages);
* per room, the two-sided p-values Holm-corrected across the rooms (:func:`effects`);
* where the paper's value falls among our single test episodes (its percentile): the
  paper's Table 1 is one test episode per room of one run, so a room's unit is one episode
  and an average's the mean of one episode per room (trial ``j`` of each room);
* across rows, :func:`with_q` adds Benjamini-Hochberg q-values to the rows' tests.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.experiments.episodes import episode_scores
from aemrs.experiments.readings import (
    CASES,
    UNSEEN,
    ReadingResult,
    _room_keys,
    unseen_rooms,
)
from aemrs.experiments.stats import (
    benjamini_hochberg,
    fmt_ci,
    fmt_p,
    fmt_pct,
    holm,
    paired_difference,
    paired_t_test,
    percentile_of,
)
from aemrs.scoring.paper import paper_average, paper_pct
from aemrs.scoring.table import AVERAGE

__all__ = ["Episodes", "average_effect", "effects", "reading_episodes", "run_episodes",
           "with_q"]  # fmt: skip

Episodes = dict[int, dict[str, np.ndarray]]
"""Case -> room key -> the exploration % of every test episode, shape (seeds, trials)."""


def _spec_of(specs: Sequence[str]) -> dict[str, str]:
    """Room key -> the first of ``specs`` with that content."""
    key_of = _room_keys(specs)
    out: dict[str, str] = {}
    for s in specs:
        out.setdefault(key_of[s], s)
    return out


def run_episodes(
    run_dirs: Sequence[Path], specs: Sequence[str], threads: int | None = None
) -> dict[str, np.ndarray]:
    """Room key -> (runs, trials) test episodes of ``run_dirs`` (each tested in ``specs``)."""
    spec_of = _spec_of(specs)
    got = [episode_scores(d, threads=threads) for d in run_dirs]
    return {k: np.stack([g[s] for g in got]) for k, s in spec_of.items()}


def reading_episodes(reading: ReadingResult, threads: int | None = None) -> Episodes:
    """Both cases' test episodes of a reading's runs (seed order, as its scores)."""
    return {int(c[-1]): run_episodes(reading.run_dirs[c], reading.specs, threads) for c in CASES}


def _diff(a: Sequence[float], b: Sequence[float], paper: float | None = None) -> dict[str, Any]:
    """The paired difference ``a - b``: text, interval, two-sided p, against ``paper``."""
    mean, lo, hi = paired_difference(a, b)
    p = paired_t_test(a, b)[2]
    none = math.isnan(lo)
    text = f"{mean:+.1f}" if none else f"{mean:+.1f} [{lo:+.1f}, {hi:+.1f}]"
    got = {"text": text, "mean": mean, "lo": lo, "hi": hi, "p": p, "p_text": fmt_p(p),
           "none": none, "significant": not none and p < 0.05}  # fmt: skip
    if paper is not None:
        got |= {
            "paper": paper,
            "excludes_paper": not none and not lo <= paper <= hi,
            "excludes_zero": not none and not lo <= 0.0 <= hi,
        }
    return got


def _side(values: Sequence[float], episodes: np.ndarray, paper: float) -> dict[str, Any]:
    """One case beside the paper: mean ± CI, |ours - paper|, the paper's percentile."""
    mean = float(np.mean(values))
    pct = percentile_of(episodes.ravel(), paper)
    return {"ci": fmt_ci(values), "mean": mean, "paper": paper, "distance": abs(mean - paper),
            "pct": pct, "pct_text": fmt_pct(pct)}  # fmt: skip


def average_effect(reading: ReadingResult, episodes: Episodes, key: str) -> dict[str, Any]:
    """Case 1 - case 2 on ``key`` (``AVERAGE``, ``UNSEEN``) beside the paper's difference.

    A case's episode-level values are the mean over the rooms of trial ``j``'s scores.
    """
    specs = reading.specs if key == AVERAGE else unseen_rooms(reading.specs)
    keys = list(_spec_of(specs))
    got: dict[str, Any] = {"label": key, "unseen": key == UNSEEN}
    paper = {}
    for case in (1, 2):
        paper[case] = float(paper_average(case, specs) or 0.0)
        per_trial = np.mean([episodes[case][k] for k in keys], axis=0)
        got[f"c{case}"] = _side(reading.averages[key][f"case{case}"], per_trial, paper[case])
    avg = reading.averages[key]
    got["diff"] = _diff(avg["case1"], avg["case2"], paper[1] - paper[2])
    return got


def effects(reading: ReadingResult, episodes: Episodes) -> dict[str, Any]:
    """Per room (Holm across the rooms), the six-room average and rooms 4-6."""
    rooms = []
    for key, spec in _spec_of(reading.specs).items():
        row: dict[str, Any] = {"label": reading.names[key]}
        for case in (1, 2):
            values = reading.scores[f"case{case}"][key]
            row[f"c{case}"] = _side(values, episodes[case][key], float(paper_pct(case, spec) or 0))
        row["diff"] = _diff(reading.scores["case1"][key], reading.scores["case2"][key])
        rooms.append(row)
    for row, p in zip(rooms, holm([r["diff"]["p"] for r in rooms]), strict=True):
        row["holm"] = {"p": p, "text": fmt_p(p), "significant": p < 0.05}
    return {
        "rooms": rooms,
        "average": average_effect(reading, episodes, AVERAGE),
        "unseen": average_effect(reading, episodes, UNSEEN),
    }


def with_q(tests: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """``tests`` (each a :func:`_diff` dict) with their Benjamini-Hochberg q-values added."""
    qs = benjamini_hochberg([t["p"] for t in tests])
    return [dict(t) | {"q": q, "q_text": fmt_p(q), "q_significant": q < 0.05}
            for t, q in zip(tests, qs, strict=True)]  # fmt: skip
