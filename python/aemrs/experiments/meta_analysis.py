"""Random-effects meta-analysis of per-set effects: the summary, tau, I^2, a prediction interval.

Pure over numbers: each study (here a room set) gives an effect ``y_i`` (its mean paired
difference) and the variance of that mean ``v_i`` (the squared standard error). The
random-effects model is ``y_i = mu + u_i + e_i``, ``u_i ~ N(0, tau^2)`` between sets,
``e_i ~ N(0, v_i)`` within; ``mu`` is estimated with the weights ``1 / (v_i + tau^2)``.

* ``tau^2`` by Paule-Mandel (``"pm"``, the iterated moment estimator, recommended for
  continuous effects by Veroniki et al. 2016) or DerSimonian-Laird (``"dl"``, one step),
  both by ``statsmodels.stats.meta_analysis.combine_effects``;
* the 95 % CI of ``mu`` from the normal quantile and ``se(mu) = 1 / sqrt(sum w*)``;
* ``I^2 = max(0, (Q - (k - 1)) / Q)`` from Cochran's Q of the fixed-effect fit (the same
  for both estimators);
* the 95 % prediction interval for the effect in a new set (Higgins, Thompson and
  Spiegelhalter 2009): ``mu +- t_{k-2, 0.975} sqrt(tau^2 + se(mu)^2)``, defined for k >= 3;
* :func:`subgroup_q`: Cochran's Q between subgroup means (are the subgroups different?).

statsmodels and scipy are imported by the functions that run them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["ESTIMATORS", "RandomEffects", "SubgroupTest", "random_effects", "subgroup_q"]

ESTIMATORS = {"pm": "Paule-Mandel", "dl": "DerSimonian-Laird"}
"""The estimators of tau^2 (statsmodels' ``method_re``) and their names in a report."""


@dataclass(frozen=True, kw_only=True)
class RandomEffects:
    """A random-effects summary of ``k`` effects (bounds NaN where undefined)."""

    estimator: str
    """``"pm"`` or ``"dl"`` (:data:`ESTIMATORS`)."""
    k: int
    mean: float
    se: float
    lo: float
    hi: float
    """The 95 % CI of the mean (normal quantile)."""
    p: float
    """Two-sided p of mean = 0 (normal)."""
    tau2: float
    tau: float
    i2: float
    """I^2 from Cochran's Q, a share in [0, 1]."""
    q: float
    q_p: float
    """Cochran's Q (fixed-effect) and its chi-squared p on k - 1 degrees of freedom."""
    pi_lo: float
    pi_hi: float
    """The 95 % prediction interval for a new set (NaN when k < 3)."""


@dataclass(frozen=True, kw_only=True)
class SubgroupTest:
    """Cochran's Q between subgroup means: do the subgroups differ?"""

    q: float
    df: int
    p: float


def _prediction(mean: float, se: float, tau2: float, k: int) -> tuple[float, float]:
    """Higgins et al. (2009): ``mean +- t_{k-2} sqrt(tau^2 + se^2)``; NaN for k < 3."""
    if k < 3:
        return math.nan, math.nan
    from scipy import stats  # 0.3-2 s to import: not at the start of every command

    half = float(stats.t.ppf(0.975, k - 2)) * math.sqrt(tau2 + se * se)
    return mean - half, mean + half


def random_effects(
    effects: Sequence[float], variances: Sequence[float], *, estimator: str = "pm"
) -> RandomEffects:
    """The random-effects summary of ``effects`` with within-study ``variances``.

    Raises:
        ValueError: an unknown estimator, fewer than two effects, unequal lengths, or a
            variance not finite and > 0.

    """
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator: expected one of {sorted(ESTIMATORS)}, got {estimator!r}")
    y = np.asarray(effects, dtype=np.float64)
    v = np.asarray(variances, dtype=np.float64)
    if y.shape != v.shape or y.size < 2:
        raise ValueError(f"random_effects: needs 2 or more effects, got {y.size} and {v.size}")
    if not np.all(np.isfinite(v) & (v > 0)):
        raise ValueError("random_effects: every variance must be finite and > 0")
    from scipy import stats  # 0.3-2 s to import: not at the start of every command
    from statsmodels.stats.meta_analysis import combine_effects  # 1-3 s to import

    got = combine_effects(y, v, method_re=estimator)
    k = int(y.size)
    mean, se, tau2 = float(got.mean_effect_re), float(got.sd_eff_w_re), float(got.tau2)
    tau2 = max(tau2, 0.0)
    q = float(got.q)
    z = float(stats.norm.ppf(0.975))
    pi_lo, pi_hi = _prediction(mean, se, tau2, k)
    return RandomEffects(
        estimator=estimator, k=k, mean=mean, se=se, lo=mean - z * se, hi=mean + z * se,
        p=float(2 * stats.norm.sf(abs(mean) / se)), tau2=tau2, tau=math.sqrt(tau2),
        i2=max(0.0, (q - (k - 1)) / q) if q > 0 else 0.0, q=q,
        q_p=float(stats.chi2.sf(q, k - 1)), pi_lo=pi_lo, pi_hi=pi_hi,
    )  # fmt: skip


def subgroup_q(means: Sequence[float], ses: Sequence[float]) -> SubgroupTest:
    """Cochran's Q between subgroup summaries ``means`` with standard errors ``ses``.

    ``Q = sum w_j (m_j - m)^2``, ``w_j = 1 / se_j^2``, ``m`` their weighted mean, against
    chi-squared on (groups - 1) degrees of freedom (Borenstein et al. 2009, ch. 19, with a
    separate tau^2 per subgroup); NaN p with fewer than two groups.
    """
    m = np.asarray(means, dtype=np.float64)
    w = 1.0 / np.square(np.asarray(ses, dtype=np.float64))
    if m.size < 2:
        return SubgroupTest(q=math.nan, df=0, p=math.nan)
    from scipy import stats  # 0.3-2 s to import: not at the start of every command

    pooled = float(np.sum(w * m) / np.sum(w))
    q = float(np.sum(w * np.square(m - pooled)))
    return SubgroupTest(q=q, df=int(m.size - 1), p=float(stats.chi2.sf(q, m.size - 1)))
