"""Statistics that say when they cannot speak: with one seed no interval, no t, no p."""

import math

import numpy as np
import pytest
from scipy import stats as scipy_stats

from aemrs.experiments import stats
from clirun import TINY, ok


def test_one_value_gives_no_interval_and_no_test():
    assert math.isnan(stats.mean_ci([40.0])[1])
    assert stats.fmt_ci([40.0]) == "40.0"
    assert all(math.isnan(v) for v in stats.paired_t_test([40.0], [30.0]))
    assert all(math.isnan(v) for v in stats.welch_t_test([40.0], [30.0, 31.0]))
    assert stats.fmt_p(math.nan) == "n/a"


def test_no_test_says_why_below_two_seeds_and_nothing_from_two():
    assert stats.no_test(1) == "a t-test needs at least 2 seeds per side, got 1"
    assert stats.no_test(3, 1) == "a t-test needs at least 2 seeds per side, got 3 and 1"
    assert stats.no_test(2) is None and stats.no_test(2, 5) is None
    assert "at least 2 seeds" in stats.ci_note(1) and stats.ci_note(2) == ""


def test_welch_matches_scipy_and_handles_constant_sides():
    rng = np.random.default_rng(0)
    a, b = rng.normal(50, 5, 7), rng.normal(45, 9, 4)
    t, one, two = stats.welch_t_test(a, b)
    ref = scipy_stats.ttest_ind(a, b, equal_var=False)
    assert t == pytest.approx(ref.statistic, rel=1e-12)
    assert two == pytest.approx(ref.pvalue, rel=1e-12)
    assert one == pytest.approx(ref.pvalue / 2, rel=1e-12)  # t > 0 here
    assert stats.welch_t_test([2.0, 2.0], [1.0, 1.0, 1.0]) == (math.inf, 0.0, 0.0)
    assert stats.welch_t_test([1.0, 1.0], [1.0, 1.0]) == (0.0, 0.5, 1.0)


def test_reproduce_with_one_seed_says_a_test_needs_two(tmp_path):
    out = ok("reproduce", "--seeds", 1, "--fitness", "centre", *TINY, "--out", tmp_path / "r",
             "--quiet").output  # fmt: skip
    assert "t = nan" not in out and "p = n/a" not in out
    verdicts = [ln for ln in out.splitlines() if ln.startswith("Case 1 (")]
    assert len(verdicts) == 2, out
    for line in verdicts:
        assert line.endswith(": no test (a t-test needs at least 2 seeds per side, got 1)."), line
    assert "with 1 seed, means alone and no p" in out


def test_a_one_seed_sweep_says_its_cells_are_means_alone(tmp_path):
    out = ok("sweep", "--case", 1, "--seeds", 1, *TINY, "--out", tmp_path / "s", "--quiet").output
    assert "with 1 seed, means alone: an interval needs at least 2 seeds" in out
    two = ok("sweep", "--case", 1, "--seeds", 2, *TINY, "--out", tmp_path / "s2", "--quiet")
    assert "means alone" not in two.output and "±" in two.output
