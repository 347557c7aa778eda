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


def test_holm_and_benjamini_hochberg_on_hand_computed_cases():
    # sorted: 0.005, 0.01, 0.03, 0.04 (m = 4)
    # Holm: 4 x 0.005 = 0.02; 3 x 0.01 = 0.03; 2 x 0.03 = 0.06; 1 x 0.04 = 0.04 -> kept at 0.06
    # BH: 4 x 0.005 / 1 = 0.02, 4 x 0.01 / 2 = 0.02, 4 x 0.03 / 3 = 0.04, 4 x 0.04 / 4 = 0.04
    p = [0.01, 0.04, 0.03, 0.005]
    assert stats.holm(p) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert stats.benjamini_hochberg(p) == pytest.approx([0.02, 0.04, 0.04, 0.02])
    # the case: p = 0.02 in one of six rooms does not survive Holm (6 x 0.02 = 0.12)
    six = [0.02, 0.5, 0.3, 0.9, 0.6, 0.7]
    assert stats.holm(six)[0] == pytest.approx(0.12) and stats.holm(six)[0] > 0.05
    # capped at 1, NaN (no test) kept and not counted in m
    assert stats.holm([0.6, 0.7]) == [1.0, 1.0]
    got = stats.benjamini_hochberg([0.01, math.nan, 0.04])
    assert got[0] == pytest.approx(0.02) and math.isnan(got[1]) and got[2] == pytest.approx(0.04)
    assert math.isnan(stats.holm([math.nan, 0.01])[0]) and stats.holm([math.nan, 0.01])[1] == 0.01
    assert stats.holm([]) == [] and stats.benjamini_hochberg([]) == []


def test_the_paired_difference_and_its_interval():
    # d = 2, 3, 4: mean 3, sd 1, half-width t(0.975, 2) / sqrt(3) = 4.3027 / 1.7321 = 2.4841
    mean, lo, hi = stats.paired_difference([3.0, 5.0, 7.0], [1.0, 2.0, 3.0])
    assert mean == pytest.approx(3.0)
    assert (lo, hi) == pytest.approx((3.0 - 2.48414, 3.0 + 2.48414), abs=1e-5)
    one = stats.paired_difference([3.0], [1.0])
    assert one[0] == 2.0 and math.isnan(one[1]) and math.isnan(one[2])
    with pytest.raises(ValueError):
        stats.paired_difference([1.0, 2.0], [1.0])


def test_percentile_of_counts_ties_half_as_scipy_does():
    # 2 of 4 below 3, one equal: (2 + 0.5) / 4 = 62.5 %
    assert stats.percentile_of([1.0, 2.0, 3.0, 4.0], 3.0) == 62.5
    assert stats.percentile_of([1.0, 2.0], 0.5) == 0.0 and stats.percentile_of([1.0], 9) == 100
    rng = np.random.default_rng(3)
    values = rng.integers(0, 20, 50).astype(float)
    for x in (-1.0, 4.0, 7.5, 19.0, 30.0):
        ref = scipy_stats.percentileofscore(values, x, kind="mean")
        assert stats.percentile_of(values, x) == pytest.approx(ref)
    assert math.isnan(stats.percentile_of([], 1.0))
    assert [stats.fmt_pct(x) for x in (0.0, 0.4, 50.2, 99.5, 100.0)] == ["0", "<1", "50", ">99",
                                                                         "100"]  # fmt: skip
