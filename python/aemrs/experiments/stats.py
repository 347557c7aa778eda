"""Statistics across seeds: the 95 % confidence interval, paired and Welch t-tests, their text.

Also the paired difference with its interval (:func:`paired_difference`), the corrections
for many tests (:func:`holm`, family-wise; :func:`benjamini_hochberg`, false discovery
rate) and where a single value falls in a sample (:func:`percentile_of`).

With fewer than two seeds there is no interval and no test: the functions return NaN, and
:func:`no_test` / :func:`ci_note` give the sentence a report prints instead of a number.
scipy is imported by the functions that need it, so that commands that compute no
statistics (``aemrs rooms list``, ``aemrs train``) start without it.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np

__all__ = [
    "MIN_SEEDS",
    "benjamini_hochberg",
    "ci_note",
    "fmt_ci",
    "fmt_mean_ci",
    "fmt_p",
    "fmt_pct",
    "holm",
    "mean_ci",
    "no_test",
    "paired_difference",
    "paired_t_test",
    "percentile_of",
    "welch_t_test",
]

MIN_SEEDS = 2
"""The fewest values per side for a confidence interval or a t-test (one degree of freedom)."""


def no_test(*sizes: int) -> str | None:
    """Why no t-test can be made on samples of ``sizes`` values, or ``None`` when one can.

    Returns:
        E.g. ``"a t-test needs at least 2 seeds per side, got 1"``.

    """
    if sizes and min(sizes) >= MIN_SEEDS:
        return None
    got = " and ".join(str(n) for n in sizes) or "none"
    return f"a t-test needs at least {MIN_SEEDS} seeds per side, got {got}"


def ci_note(n: int) -> str:
    """The words a table of mean ± CI adds when ``n`` values give no interval ("" otherwise)."""
    if n >= MIN_SEEDS:
        return ""
    return f" (with {n} seed, means alone: an interval needs at least {MIN_SEEDS} seeds)"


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


def welch_t_test(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """Welch's t-test of ``a`` against ``b``: (t, one-sided p for a > b, two-sided p).

    For two independent samples of any sizes (``scipy.stats.ttest_ind``, unequal
    variances). With fewer than two values on a side everything is NaN; when both sides
    are constant the statistic is degenerate as in :func:`paired_t_test`.
    """
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if min(x.size, y.size) < MIN_SEEDS:
        return math.nan, math.nan, math.nan
    if np.all(x == x[0]) and np.all(y == y[0]):
        diff = float(x[0] - y[0])
        if diff == 0.0:
            return 0.0, 0.5, 1.0
        return math.copysign(math.inf, diff), (0.0 if diff > 0 else 1.0), 0.0
    from scipy import stats  # 0.3-2 s to import: not at the start of every command

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        one = stats.ttest_ind(x, y, equal_var=False, alternative="greater")
        two = stats.ttest_ind(x, y, equal_var=False, alternative="two-sided")
    return float(one.statistic), float(one.pvalue), float(two.pvalue)


def paired_difference(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float]:
    """The mean of ``a - b`` (pairs) and its 95 % Student-t interval: (mean, low, high).

    The interval is :func:`mean_ci` of the differences; NaN bounds with fewer than two pairs.
    """
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if x.shape != y.shape:
        raise ValueError(f"paired_difference: {x.size} against {y.size} values")
    mean, half = mean_ci(list(x - y))
    return mean, mean - half, mean + half


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values (family-wise error), in the order given.

    The i-th smallest of m p-values becomes ``max over j <= i of min(1, (m - j + 1) p_(j))``.
    NaN values (no test) stay NaN and do not count in m.
    """
    p = np.asarray(pvalues, dtype=np.float64)
    out = np.full(p.shape, math.nan)
    known = np.flatnonzero(~np.isnan(p))
    m = known.size
    running = 0.0
    for rank, i in enumerate(known[np.argsort(p[known], kind="stable")]):
        running = max(running, min(1.0, (m - rank) * float(p[i])))
        out[i] = running
    return [float(v) for v in out]


def benjamini_hochberg(pvalues: Sequence[float]) -> list[float]:
    """Benjamini-Hochberg adjusted p-values (q-values, false discovery rate), in order given.

    The i-th smallest of m p-values becomes ``min over j >= i of min(1, m p_(j) / j)``. NaN
    values (no test) stay NaN and do not count in m.
    """
    p = np.asarray(pvalues, dtype=np.float64)
    out = np.full(p.shape, math.nan)
    known = np.flatnonzero(~np.isnan(p))
    m = known.size
    running = 1.0
    order = known[np.argsort(p[known], kind="stable")]
    for rank in range(m - 1, -1, -1):
        i = order[rank]
        running = min(running, m * float(p[i]) / (rank + 1))
        out[i] = running
    return [float(v) for v in out]


def percentile_of(values: Sequence[float] | np.ndarray, x: float) -> float:
    """The percentile of ``x`` in ``values``: the % of values below it, ties counted half.

    (``scipy.stats.percentileofscore(values, x, kind="mean")``; NaN for no values.)
    """
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return math.nan
    below, equal = float(np.sum(v < x)), float(np.sum(v == x))
    return 100.0 * (below + equal / 2) / v.size


def fmt_pct(x: float) -> str:
    """A percentile as a whole number of percent, its extremes kept apart (``<1``, ``>99``)."""
    if math.isnan(x):
        return "n/a"
    if 0 < x < 1:
        return "<1"
    if 99 < x < 100:
        return ">99"
    return f"{x:.0f}"
