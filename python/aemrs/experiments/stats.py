"""Statistics across seeds: the 95 % confidence interval, a paired t-test, their text.

scipy is imported by the two functions that need it, so that commands that compute no
statistics (``aemrs rooms list``, ``aemrs train``) start without it.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np

__all__ = ["fmt_ci", "fmt_mean_ci", "fmt_p", "mean_ci", "paired_t_test"]


def mean_ci(values: Sequence[float]) -> tuple[float, float]:
    """Mean and half-width of the 95 % Student-t confidence interval (NaN for one value)."""
    v = np.asarray(values, dtype=np.float64)
    if v.size < 2:
        return float(v.mean()), math.nan
    from scipy import stats  # 0.3-2 s to import: not at the start of every command

    half = float(stats.t.ppf(0.975, v.size - 1)) * float(v.std(ddof=1)) / math.sqrt(v.size)
    return float(v.mean()), half


def fmt_mean_ci(mean: float, half: float) -> str:
    """``"mean ± half"`` with one decimal (``"mean"`` alone when ``half`` is NaN)."""
    return f"{mean:.1f}" if math.isnan(half) else f"{mean:.1f} ± {half:.1f}"


def fmt_ci(values: Sequence[float]) -> str:
    """``"mean ± half"`` (one decimal) of the 95 % CI across ``values``."""
    return fmt_mean_ci(*mean_ci(values))


def fmt_p(x: float) -> str:
    """A p-value with two significant digits (``n/a`` for NaN)."""
    return "n/a" if math.isnan(x) else (f"{x:.2g}" if x >= 1e-4 else f"{x:.1e}")


def paired_t_test(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Paired t-test of ``a`` against ``b``: (t, one-sided p for a > b, two-sided p).

    ``scipy.stats.ttest_rel``; with fewer than two pairs everything is NaN. When all the
    differences are equal the t statistic is degenerate: (0, 0.5, 1) if they are all 0,
    else (±inf, 0 or 1, 0).
    """
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if x.shape != y.shape:
        raise ValueError(f"paired_t_test: {x.size} against {y.size} values")
    d = x - y
    if d.size < 2:
        return math.nan, math.nan, math.nan
    if np.all(d == d[0]):
        mean = float(d[0])
        if mean == 0.0:
            return 0.0, 0.5, 1.0
        return math.copysign(math.inf, mean), (0.0 if mean > 0 else 1.0), 0.0
    from scipy import stats  # 0.3-2 s to import: not at the start of every command

    with warnings.catch_warnings():  # nearly equal differences: scipy warns, the value holds
        warnings.simplefilter("ignore", RuntimeWarning)
        one = stats.ttest_rel(x, y, alternative="greater")
        two = stats.ttest_rel(x, y, alternative="two-sided")
    return float(one.statistic), float(one.pvalue), float(two.pvalue)
