"""Which room features predict a set's case 1 - case 2 difference: a small OLS regression.

Each set's six rooms are summarised (:func:`set_features`): the sums over the six rooms of
the inner wall segments, their length (m) and the pillars, the mean free area (m^2), the
smallest narrowest passage (mm). The per-set difference is regressed on them by ordinary
least squares (``statsmodels``), each predictor standardised (minus its mean over the sets,
over its sample SD), so that a coefficient is the change of the difference, in points, per
SD of its feature; 95 % CIs from the t distribution. A feature constant over the sets is
left out (it has no SD); with fewer than ``predictors + 1 + MIN_RESIDUAL_DF`` sets no
regression is made.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aemrs.sim.rooms import BUNDLED_ROOMS

__all__ = ["FEATURES", "MIN_RESIDUAL_DF", "Coefficient", "Regression", "regress", "set_features"]

FEATURES = ("walls", "wall_length_m", "pillars", "free_area_m2", "narrowest_passage_mm")
"""The per-set summaries, in the report's order."""

MIN_RESIDUAL_DF = 5
"""The fewest residual degrees of freedom a regression is made with."""

SLOTS = tuple(str(k + 1) for k in range(BUNDLED_ROOMS))
"""A set's room slots, ``"1"`` to ``"6"``."""


def set_features(features: Mapping[str, Mapping[str, float]]) -> dict[str, float]:
    """One set's summaries from its rooms' features (slot ``"1"``..``"6"`` -> features).

    Raises:
        ValueError: a slot or a feature is missing.

    """
    missing = [s for s in SLOTS if s not in features]
    if missing:
        raise ValueError(f"set features: no room in slot(s) {', '.join(missing)}")
    rooms = [features[s] for s in SLOTS]

    def each(key: str) -> list[float]:
        try:
            return [float(r[key]) for r in rooms]
        except KeyError as exc:
            raise ValueError(f"set features: a room has no {key!r}") from exc

    return {
        "walls": sum(each("walls")),
        "wall_length_m": sum(each("wall_length_mm")) / 1000.0,
        "pillars": sum(each("pillars")),
        "free_area_m2": float(np.mean(each("free_area_m2"))),
        "narrowest_passage_mm": min(each("narrowest_passage_mm")),
    }


@dataclass(frozen=True, kw_only=True)
class Coefficient:
    """One term: points of difference per SD of its feature, its 95 % CI and two-sided p."""

    name: str
    estimate: float
    lo: float
    hi: float
    p: float
    mean: float
    """The feature's mean over the sets (NaN for the intercept)."""
    sd: float
    """The feature's SD over the sets: the unit of its coefficient (NaN for the intercept)."""


@dataclass(frozen=True, kw_only=True)
class Regression:
    """The OLS fit of the per-set difference on the standardised features."""

    n: int
    needs: int
    """The fewest sets for a fit with these predictors."""
    fitted: bool
    intercept: Coefficient | None
    coefficients: tuple[Coefficient, ...]
    dropped: tuple[str, ...]
    """Features constant over the sets, left out."""
    r2: float
    adj_r2: float
    f_p: float
    df_resid: int
    max_correlation: tuple[str, str, float] | None
    """The most correlated pair of predictors and their Pearson r (None: fewer than two)."""


def _most_correlated(x: np.ndarray, names: Sequence[str]) -> tuple[str, str, float] | None:
    if len(names) < 2:
        return None
    r = np.corrcoef(x, rowvar=False)
    np.fill_diagonal(r, 0.0)
    i, j = np.unravel_index(int(np.argmax(np.abs(r))), r.shape)
    a, b = sorted((int(i), int(j)))
    return names[a], names[b], float(r[a, b])


def _fit(
    y: np.ndarray, x: np.ndarray, names: tuple[str, ...], dropped: tuple[str, ...]
) -> Regression:
    import statsmodels.api as sm  # 1-3 s to import: not at the start of every command

    mean, sd = x.mean(axis=0), x.std(axis=0, ddof=1)
    fit = sm.OLS(y, sm.add_constant((x - mean) / sd, has_constant="add")).fit()
    ci = np.asarray(fit.conf_int(0.05))
    terms = [
        Coefficient(name=n, estimate=float(fit.params[i]), lo=float(ci[i, 0]),
                    hi=float(ci[i, 1]), p=float(fit.pvalues[i]),
                    mean=float(mean[i - 1]) if i else math.nan,
                    sd=float(sd[i - 1]) if i else math.nan)
        for i, n in enumerate(["intercept", *names])
    ]  # fmt: skip
    return Regression(
        n=int(y.size), needs=len(names) + 1 + MIN_RESIDUAL_DF, fitted=True, intercept=terms[0],
        coefficients=tuple(terms[1:]), dropped=dropped, r2=float(fit.rsquared),
        adj_r2=float(fit.rsquared_adj), f_p=float(fit.f_pvalue), df_resid=round(fit.df_resid),
        max_correlation=_most_correlated(x, names),
    )  # fmt: skip


def regress(differences: Sequence[float], per_set: Sequence[Mapping[str, float]]) -> Regression:
    """OLS of ``differences`` on the :data:`FEATURES` of ``per_set`` (one mapping per set)."""
    y = np.asarray(differences, dtype=np.float64)
    raw = np.array([[float(f[k]) for k in FEATURES] for f in per_set], dtype=np.float64)
    raw = raw.reshape(len(per_set), len(FEATURES))
    keep = [i for i in range(len(FEATURES)) if y.size > 1 and np.ptp(raw[:, i]) > 0]
    names = tuple(FEATURES[i] for i in keep)
    dropped = tuple(f for f in FEATURES if f not in names) if y.size > 1 else ()
    needs = len(names) + 1 + MIN_RESIDUAL_DF
    if y.size < needs or not names:
        return Regression(n=int(y.size), needs=needs, dropped=dropped, fitted=False,
                          intercept=None, coefficients=(), r2=math.nan, adj_r2=math.nan,
                          f_p=math.nan, df_resid=0, max_correlation=None)  # fmt: skip
    return _fit(y, raw[:, keep], names, dropped)
