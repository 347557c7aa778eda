"""The ensemble's analysis: case 1 - case 2 over many room sets, pure over their scores.

Each room set (:class:`SetScores`) gives, per seed, both cases' test % in its six rooms and
their single test episodes. :func:`analyse` computes what docs/ensemble.md reports (its
prose ``templates/ensemble.md.j2``, its context :func:`ensemble_context`), against the
paper's case 1 - case 2 on the six-room average (+14.8 points: 76.5 against 61.7):

* per set, the paired difference: per seed the six-room average of each case, then case 1
  minus case 2; its mean, 95 % Student-t CI and two-sided paired t-test
  (``stats.paired_difference``, ``paired_t_test``), Benjamini-Hochberg q-values across sets;
* the primary endpoint: a random-effects summary over the sets (``meta_analysis.py``:
  Paule-Mandel tau^2, DerSimonian-Laird as a sensitivity line), the between-set SD tau, I^2
  and a 95 % prediction interval for a new set;
* sets sharing a room-1 variant share their case-2 robots, so they are not independent: a
  summary per variant, Cochran's Q between the variants, and the random-effects summary of
  the variants' summaries (the variant as the unit);
* the share of sets where case 1 wins, how many are significantly better / worse (BH);
* the single-pair chances, one test episode per room as in the paper (``ensemble_draws.py``);
* the distributions of each case's six-room average over the sets' seeds against the paper;
* the room features' regression (``ensemble_features.py``).

Nothing here formats a number: the template does.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.experiments.ensemble_draws import SinglePair, single_pair
from aemrs.experiments.ensemble_features import (
    MIN_RESIDUAL_DF,
    Regression,
    regress,
    set_features,
)
from aemrs.experiments.meta_analysis import (
    ESTIMATORS,
    RandomEffects,
    SubgroupTest,
    random_effects,
    subgroup_q,
)
from aemrs.experiments.stats import benjamini_hochberg, paired_difference, paired_t_test
from aemrs.scoring.paper import PAPER_TABLE
from aemrs.sim.rooms import BUNDLED_ROOMS
from aemrs.viz.ensemble import distributions_figure, forest_figure

__all__ = [
    "ABOUT",
    "ALPHA",
    "PAPER_AVERAGE",
    "PAPER_EFFECT",
    "Distribution",
    "EnsembleResult",
    "SetEffect",
    "SetScores",
    "VariantEffect",
    "analyse",
    "ensemble_context",
    "write_figures",
]

PAPER_AVERAGE = {c: float(np.mean(list(PAPER_TABLE[c].values()))) for c in (1, 2)}
"""The paper's six-room averages (76.5 and 61.7 %)."""
PAPER_EFFECT = PAPER_AVERAGE[1] - PAPER_AVERAGE[2]
"""The paper's case 1 - case 2 on the six-room average (+14.8 points)."""
ALPHA = 0.05
"""The level of every test and the complement of every interval's coverage."""
ROOMS = BUNDLED_ROOMS


@dataclass(frozen=True, kw_only=True)
class SetScores:
    """One room set's scores (the integrator's input to :func:`analyse`)."""

    name: str
    """E.g. ``"v2-s017"``."""
    variant: int
    """Which room-1 variant the set's room 1 is."""
    seeds: tuple[int, ...]
    case1: np.ndarray
    """(seeds, 6): each seed's test % per room (mean over its trials)."""
    case2: np.ndarray
    case1_episodes: np.ndarray
    """(seeds, 6, trials): single test episodes, %."""
    case2_episodes: np.ndarray
    features: Mapping[str, Mapping[str, float]]
    """Room slot ``"1"``..``"6"`` -> its ``GeneratedRoom.features``."""

    def __post_init__(self) -> None:
        n = len(self.seeds)
        for field in ("case1", "case2"):
            if np.shape(getattr(self, field)) != (n, ROOMS):
                raise ValueError(f"set {self.name}: {field} must be ({n}, {ROOMS})")
            ep = np.shape(getattr(self, f"{field}_episodes"))
            if len(ep) != 3 or ep[:2] != (n, ROOMS) or ep[2] < 1:
                raise ValueError(f"set {self.name}: {field}_episodes must be ({n}, {ROOMS}, T)")


@dataclass(frozen=True, kw_only=True)
class SetEffect:
    """One set's case 1 - case 2 on the six-room average (NaN bounds with one seed)."""

    name: str
    variant: int
    n: int
    """Seeds."""
    case1: float
    case2: float
    """Each case's six-room average, mean over the seeds."""
    mean: float
    lo: float
    hi: float
    """The 95 % Student-t CI of the mean difference."""
    se: float
    p: float
    """Two-sided paired t-test."""
    q: float
    """Benjamini-Hochberg across the sets."""
    features: Mapping[str, float]
    """The set's feature summaries (``ensemble_features.FEATURES``)."""


@dataclass(frozen=True, kw_only=True)
class VariantEffect:
    """The sets of one room-1 variant summarised (a random-effects summary from two sets)."""

    variant: int
    k: int
    mean: float
    se: float
    lo: float
    hi: float
    tau: float
    """NaN with one set."""


@dataclass(frozen=True, kw_only=True)
class Distribution:
    """One case's six-room averages over every set and seed, against the paper's."""

    case: int
    paper: float
    n: int
    median: float
    lo: float
    hi: float
    """The central 90 %: the 5th and 95th percentiles (numpy's linear interpolation)."""
    share: float
    """The share at or above the paper's value."""
    values: tuple[float, ...]
    """Every (set, seed) value, sets in order (the figure's)."""


@dataclass(frozen=True, kw_only=True)
class EnsembleResult:
    """Everything :func:`analyse` measured (``summary`` None: see ``no_summary``)."""

    sets: tuple[SetEffect, ...]
    estimator: str
    summary: RandomEffects | None
    """The primary endpoint: the random-effects summary over the sets."""
    sensitivity: RandomEffects | None
    """The same with DerSimonian-Laird's tau^2."""
    no_summary: str | None
    """Why there is no summary: ``"sets"`` (fewer than 2), ``"seeds"`` (a set with one seed),
    ``"constant"`` (a set whose differences are all equal: no within-set variance)."""
    variants: tuple[VariantEffect, ...]
    between_variants: SubgroupTest | None
    variant_level: RandomEffects | None
    """The random-effects summary of the variants' summaries (the variant as the unit)."""
    wins: int
    """Sets whose mean difference is > 0."""
    wins_ci: tuple[float, float]
    """The 95 % Clopper-Pearson interval of the share ``wins / sets``."""
    better: int
    worse: int
    single_pair: SinglePair
    distributions: Mapping[int, Distribution]
    regression: Regression
    paper_average: Mapping[int, float]
    paper_effect: float
    seed: int


def _six_room(values: np.ndarray) -> np.ndarray:
    return np.asarray(values, dtype=np.float64).mean(axis=1)


def _set_effect(s: SetScores) -> SetEffect:
    a, b = _six_room(s.case1), _six_room(s.case2)
    mean, lo, hi = paired_difference(a.tolist(), b.tolist())
    d = a - b
    se = float(d.std(ddof=1)) / math.sqrt(d.size) if d.size > 1 else math.nan
    p = paired_t_test(a.tolist(), b.tolist())[2]
    return SetEffect(
        name=s.name, variant=s.variant, n=int(d.size), case1=float(a.mean()),
        case2=float(b.mean()), mean=mean, lo=lo, hi=hi, se=se, p=p,
        q=math.nan, features=set_features(s.features),
    )  # fmt: skip


def _no_summary(effects: Sequence[SetEffect]) -> str | None:
    if len(effects) < 2:
        return "sets"
    if any(e.n < 2 for e in effects):
        return "seeds"
    if any(not e.se > 0 for e in effects):
        return "constant"
    return None


def _summaries(effects: Sequence[SetEffect], estimator: str) -> dict[str, Any]:
    """The random-effects summaries: all sets, per variant, between and over the variants."""
    why = _no_summary(effects)
    got: dict[str, Any] = {"no_summary": why, "summary": None, "sensitivity": None,
                           "between_variants": None, "variant_level": None}  # fmt: skip
    if why is None:
        y, v = [e.mean for e in effects], [e.se**2 for e in effects]
        got["summary"] = random_effects(y, v, estimator=estimator)
        other = "dl" if estimator != "dl" else "pm"
        got["sensitivity"] = random_effects(y, v, estimator=other)
    variants = []
    for variant in sorted({e.variant for e in effects}):
        mine = [e for e in effects if e.variant == variant]
        variants.append(_variant(variant, mine, estimator, why is None))
    got["variants"] = tuple(variants)
    if why is None and len(variants) >= 2:
        got["between_variants"] = subgroup_q([g.mean for g in variants], [g.se for g in variants])
        got["variant_level"] = random_effects(
            [g.mean for g in variants], [g.se**2 for g in variants], estimator=estimator
        )
    return got


def _variant(variant: int, mine: Sequence[SetEffect], estimator: str, ok: bool) -> VariantEffect:
    """One variant's sets: their random-effects summary, or the one set's own mean and CI."""
    if len(mine) >= 2 and ok:
        re = random_effects([e.mean for e in mine], [e.se**2 for e in mine], estimator=estimator)
        return VariantEffect(variant=variant, k=re.k, mean=re.mean, se=re.se, lo=re.lo,
                             hi=re.hi, tau=re.tau)  # fmt: skip
    if len(mine) == 1:
        e = mine[0]
        return VariantEffect(variant=variant, k=1, mean=e.mean, se=e.se, lo=e.lo, hi=e.hi,
                             tau=math.nan)  # fmt: skip
    m = float(np.mean([e.mean for e in mine]))
    return VariantEffect(variant=variant, k=len(mine), mean=m, se=math.nan, lo=math.nan,
                         hi=math.nan, tau=math.nan)  # fmt: skip


def _distribution(sets: Sequence[SetScores], case: int) -> Distribution:
    values = np.concatenate([_six_room(getattr(s, f"case{case}")) for s in sets])
    lo, median, hi = (float(x) for x in np.quantile(values, [0.05, 0.5, 0.95]))
    paper = PAPER_AVERAGE[case]
    return Distribution(case=case, paper=paper, n=int(values.size), median=median, lo=lo,
                        hi=hi, share=float(np.mean(values >= paper)),
                        values=tuple(float(v) for v in values))  # fmt: skip


def _share_ci(hits: int, n: int) -> tuple[float, float]:
    """The 95 % Clopper-Pearson (exact binomial) interval of ``hits / n``."""
    from scipy import stats  # 0.3-2 s to import: not at the start of every command

    ci = stats.binomtest(hits, n).proportion_ci(confidence_level=1 - ALPHA, method="exact")
    return float(ci.low), float(ci.high)


def analyse(sets: Sequence[SetScores], *, seed: int, estimator: str = "pm") -> EnsembleResult:
    """The ensemble's analysis of ``sets`` (deterministic: ``seed`` drives the Monte Carlo).

    Args:
        sets: The room sets, in the report's order (set ``i`` draws on stream ``i``).
        seed: The Monte Carlo's seed (``seeding.generator(seed, i)``).
        estimator: tau^2's estimator of the primary summary (``meta_analysis.ESTIMATORS``).

    Raises:
        ValueError: no sets, two with one name, an unknown estimator, or a set's feature
            missing.

    """
    if not sets:
        raise ValueError("analyse: no sets")
    if len({s.name for s in sets}) != len(sets):
        raise ValueError("analyse: two sets have the same name")
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator: expected one of {sorted(ESTIMATORS)}, got {estimator!r}")
    raw = [_set_effect(s) for s in sets]
    qs = benjamini_hochberg([e.p for e in raw])
    effects = tuple(SetEffect(**{**e.__dict__, "q": q}) for e, q in zip(raw, qs, strict=True))
    significant = [e for e in effects if e.q < ALPHA]
    wins = sum(e.mean > 0 for e in effects)
    return EnsembleResult(
        sets=effects, estimator=estimator, **_summaries(effects, estimator),
        wins=wins, wins_ci=_share_ci(wins, len(effects)),
        better=sum(e.mean > 0 for e in significant), worse=sum(e.mean < 0 for e in significant),
        single_pair=single_pair([(s.case1_episodes, s.case2_episodes) for s in sets],
                                paper=PAPER_AVERAGE, seed=seed),
        distributions={c: _distribution(sets, c) for c in (1, 2)},
        regression=regress([e.mean for e in effects], [e.features for e in effects]),
        paper_average=PAPER_AVERAGE, paper_effect=PAPER_EFFECT, seed=seed,
    )  # fmt: skip


ABOUT: dict[str, Any] = {
    "command": ..., "version": ..., "preregistration": ..., "design": ...,
    "forest": ..., "distributions": ...,
    "screening_seeds": None, "test_seeds": None, "acceptance": None, "wall_seconds": None,
    "preregistered_at": None, "first_case1": None, "manifest": None, "departures": None,
}  # fmt: skip
"""The facts :func:`ensemble_context` takes beside the result (``...``: required).

``command`` the command line, ``version`` aemrs's, ``preregistration`` the commit of
docs/preregistration.md, ``design`` the generator's design, ``forest`` and
``distributions`` the figures' paths as the doc links them; optional: ``screening_seeds`` and
``test_seeds`` (each a (first, last) pair), ``acceptance`` (slot -> (accepted, screened)
candidates), ``wall_seconds`` (the whole run's wall time), ``preregistered_at`` (the
pre-registration commit's time) and ``first_case1`` (the first case-1 run's start; both
ISO 8601 UTC), ``manifest`` (the run manifest's path as the doc links it), ``departures``
(what the run did otherwise than the pre-registration says: a list of sentences).
"""


def _by_variant(e: SetEffect) -> tuple[int, float, str]:
    """Sets grouped by variant, each group by its difference, largest first."""
    return e.variant, -e.mean, e.name


def _acceptance(got: Mapping[Any, tuple[int, int]] | None) -> list[dict[str, Any]] | None:
    if got is None:
        return None
    return [{"slot": slot, "accepted": a, "screened": n, "rate": a / n if n else math.nan}
            for slot, (a, n) in sorted(got.items(), key=lambda kv: int(kv[0]))]  # fmt: skip


def ensemble_context(result: EnsembleResult, **about: Any) -> dict[str, Any]:
    """The context of ``templates/ensemble.md.j2``: the result and the :data:`ABOUT` facts.

    Raises:
        TypeError: a required fact missing or an unknown one given.

    """
    unknown = sorted(set(about) - set(ABOUT))
    missing = sorted(k for k, v in ABOUT.items() if v is ... and k not in about)
    if unknown or missing:
        raise TypeError(f"ensemble_context: unknown {unknown}, missing {missing}")
    facts = {k: v for k, v in ABOUT.items() if v is not ...} | about
    facts["acceptance"] = _acceptance(facts["acceptance"])
    ns = [e.n for e in result.sets]
    return {
        "r": result, "about": facts, "alpha": ALPHA, "min_residual_df": MIN_RESIDUAL_DF,
        "estimator": ESTIMATORS[result.estimator],
        "sensitivity": ESTIMATORS["dl" if result.estimator != "dl" else "pm"],
        "variants": len(result.variants), "seeds_min": min(ns), "seeds_max": max(ns),
        "by_variant": sorted(result.sets, key=_by_variant),
    }  # fmt: skip


def write_figures(result: EnsembleResult, folder: Path) -> dict[str, Path]:
    """The ensemble's two PNGs in ``folder``: ``forest.png``, ``distributions.png``.

    The forest plot's sets grouped by variant, each group sorted by its difference (the
    order of the context's ``by_variant``).
    """
    rows = [(e.name, e.variant, e.mean, e.lo, e.hi)
            for e in sorted(result.sets, key=_by_variant)]  # fmt: skip
    s = result.summary
    forest = forest_figure(
        rows, folder / "forest.png", paper=result.paper_effect,
        summary=None if s is None else (s.mean, s.lo, s.hi),
        prediction=None if s is None else (s.pi_lo, s.pi_hi),
        title="Case 1 - case 2 per room set (six-room average)",
    )  # fmt: skip
    spread = distributions_figure(
        {c: d.values for c, d in result.distributions.items()}, folder / "distributions.png",
        paper=result.paper_average, title="Six-room averages over the sets' seeds",
    )  # fmt: skip
    return {"forest": forest, "distributions": spread}
