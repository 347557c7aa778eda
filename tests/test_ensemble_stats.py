"""The ensemble's analysis, every number recomputed independently on small synthetic ensembles.

experiments/ensemble_stats.py (and its helpers meta_analysis, ensemble_draws,
ensemble_features), templates/ensemble.md.j2 and viz/ensemble.py, from numbers only: no run.
"""

import itertools
import math

import numpy as np
import pytest
from scipy import stats as sps

from aemrs.experiments import ensemble_stats as es
from aemrs.experiments.ensemble_draws import single_pair
from aemrs.experiments.ensemble_features import FEATURES, regress, set_features
from aemrs.experiments.meta_analysis import random_effects, subgroup_q
from aemrs.experiments.report import render

ABOUT = {"command": "aemrs ensemble --out X", "version": "0.0", "preregistration": "abc1234",
         "design": "paper-text", "forest": "img/forest.png",
         "distributions": "img/distributions.png"}  # fmt: skip


def _features(rng):
    return {str(k): {"walls": float(rng.integers(0, 5)),
                     "wall_length_mm": float(rng.uniform(0, 3000)),
                     "pillars": float(rng.integers(0, 4)),
                     "free_area_m2": float(rng.uniform(6, 7.5)),
                     "narrowest_passage_mm": float(rng.uniform(150, 600))}
            for k in range(1, 7)}  # fmt: skip


def synthetic(n_sets=12, variants=3, seeds=6, trials=4, seed=1, effect=5.0, tau=4.0):
    """Sets whose case-1 episodes sit ``effect + N(0, tau)`` above case 2's, noisy."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_sets):
        mu = effect + tau * rng.standard_normal()
        base = rng.normal(60, 5, (seeds, 1, 1)) + rng.normal(0, 3, (1, 6, 1))
        ep2 = np.clip(base + rng.normal(0, 8, (seeds, 6, trials)), 0, 100)
        ep1 = np.clip(base + mu + rng.normal(0, 5, (seeds, 1, 1))
                      + rng.normal(0, 8, (seeds, 6, trials)), 0, 100)  # fmt: skip
        out.append(es.SetScores(
            name=f"v{i % variants}-s{i:03d}", variant=i % variants, seeds=tuple(range(seeds)),
            case1=ep1.mean(axis=2), case2=ep2.mean(axis=2), case1_episodes=ep1,
            case2_episodes=ep2, features=_features(rng)))  # fmt: skip
    return out


@pytest.fixture(scope="module")
def ensemble():
    sets = synthetic()
    return sets, es.analyse(sets, seed=7)


def _dl_by_hand(y, v):
    """DerSimonian-Laird, written out: (mu, se, tau2, Q)."""
    y, v = np.asarray(y, float), np.asarray(v, float)
    w = 1 / v
    fe = np.sum(w * y) / np.sum(w)
    q = np.sum(w * (y - fe) ** 2)
    c = np.sum(w) - np.sum(w**2) / np.sum(w)
    tau2 = max(0.0, (q - (y.size - 1)) / c)
    ws = 1 / (v + tau2)
    return np.sum(ws * y) / np.sum(ws), 1 / math.sqrt(np.sum(ws)), tau2, q


def test_dersimonian_laird_on_a_hand_computed_example():
    # y = 1, 3, 5, 2; v = 1, 1/2, 2, 1: w = 1, 2, 1/2, 1 (sum 9/2), the fixed-effect mean
    # 23/9, Q = 55/9, C = 9/2 - (25/4)/(9/2) = 28/9, tau^2 = (55/9 - 3) / (28/9) = 1;
    # w* = 1/2, 2/3, 1/3, 1/2 (sum 2): mu = (1/2 + 2 + 5/3 + 1) / 2 = 31/12, se = 1/sqrt(2)
    got = random_effects([1, 3, 5, 2], [1, 0.5, 2, 1], estimator="dl")
    assert got.tau2 == pytest.approx(1.0, abs=1e-12)
    assert got.mean == pytest.approx(31 / 12, abs=1e-12)
    assert got.se == pytest.approx(1 / math.sqrt(2), abs=1e-12)
    assert got.q == pytest.approx(55 / 9, abs=1e-12)
    assert got.i2 == pytest.approx(28 / 55, abs=1e-12)
    z = 1.959963984540054
    assert (got.lo, got.hi) == pytest.approx(
        (31 / 12 - z / math.sqrt(2), 31 / 12 + z / math.sqrt(2))
    )
    # Higgins et al. 2009: mu +- t_{k-2} sqrt(tau^2 + se^2), t_2(0.975) = 4.302652729911275
    half = 4.302652729911275 * math.sqrt(1 + 0.5)
    assert (got.pi_lo, got.pi_hi) == pytest.approx((31 / 12 - half, 31 / 12 + half), abs=1e-9)
    assert got.p == pytest.approx(2 * sps.norm.sf((31 / 12) * math.sqrt(2)))
    assert got.q_p == pytest.approx(sps.chi2.sf(55 / 9, 3))


def test_paule_mandel_solves_its_estimating_equation():
    y, v = np.array([1.0, 3, 5, 2, -1]), np.array([1.0, 0.5, 2, 1, 0.8])
    got = random_effects(y, v, estimator="pm")
    w = 1 / (v + got.tau2)
    mu = np.sum(w * y) / np.sum(w)
    assert got.mean == pytest.approx(mu, rel=1e-9)
    assert np.sum(w * (y - mu) ** 2) == pytest.approx(y.size - 1, rel=1e-6)  # generalised Q
    assert got.tau == pytest.approx(math.sqrt(got.tau2))


def test_homogeneous_effects_give_tau_zero_and_a_fixed_effect_mean():
    got = random_effects([2.0, 2.1, 1.9], [1.0, 1.0, 1.0])
    assert got.tau2 == 0.0 and got.i2 == 0.0
    assert got.mean == pytest.approx(2.0) and got.se == pytest.approx(1 / math.sqrt(3))
    half = sps.t.ppf(0.975, 1) * got.se
    assert (got.pi_lo, got.pi_hi) == pytest.approx((2.0 - half, 2.0 + half))


def test_random_effects_refuses_what_it_cannot_pool():
    with pytest.raises(ValueError, match="2 or more"):
        random_effects([1.0], [1.0])
    with pytest.raises(ValueError, match="finite and > 0"):
        random_effects([1.0, 2.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="estimator"):
        random_effects([1.0, 2.0], [1.0, 1.0], estimator="reml")
    two = random_effects([1.0, 2.0], [1.0, 1.0])
    assert math.isnan(two.pi_lo) and math.isnan(two.pi_hi)  # t_{k-2} needs k >= 3


def test_each_set_is_its_seeds_paired_difference_recomputed(ensemble):
    sets, r = ensemble
    for s, e in zip(sets, r.sets, strict=True):
        a, b = s.case1.mean(axis=1), s.case2.mean(axis=1)
        d = a - b
        half = sps.t.ppf(0.975, d.size - 1) * d.std(ddof=1) / math.sqrt(d.size)
        assert e.mean == pytest.approx(d.mean()) and e.se == pytest.approx(
            d.std(ddof=1) / math.sqrt(d.size)
        )
        assert (e.lo, e.hi) == pytest.approx((d.mean() - half, d.mean() + half))
        assert e.p == pytest.approx(sps.ttest_rel(a, b).pvalue)
        assert (e.case1, e.case2) == pytest.approx((a.mean(), b.mean()))


def test_q_values_are_benjamini_hochberg_by_its_definition(ensemble):
    _, r = ensemble
    p = np.array([e.p for e in r.sets])
    m = p.size
    order = np.argsort(p)
    expected = np.empty(m)
    for rank, i in enumerate(order):  # q_(i) = min over j >= i of m p_(j) / j
        expected[i] = min(1.0, min(m * p[order[j]] / (j + 1) for j in range(rank, m)))
    assert [e.q for e in r.sets] == pytest.approx(list(expected))
    assert r.better == sum(e.q < 0.05 and e.mean > 0 for e in r.sets)
    assert r.worse == sum(e.q < 0.05 and e.mean < 0 for e in r.sets)
    assert r.wins == sum(e.mean > 0 for e in r.sets)
    ci = sps.binomtest(r.wins, m).proportion_ci(method="exact")
    assert r.wins_ci == pytest.approx((ci.low, ci.high))


def test_the_summary_is_the_random_effects_model_of_the_sets(ensemble):
    sets, _ = ensemble
    r = es.analyse(sets, seed=7, estimator="dl")
    y = [s.case1.mean(axis=1).mean() - s.case2.mean(axis=1).mean() for s in sets]
    v = [np.var(s.case1.mean(axis=1) - s.case2.mean(axis=1), ddof=1) / len(s.seeds) for s in sets]
    mu, se, tau2, q = _dl_by_hand(y, v)
    assert (r.summary.mean, r.summary.se, r.summary.tau2, r.summary.q) == pytest.approx(
        (mu, se, tau2, q)
    )
    half = sps.t.ppf(0.975, len(sets) - 2) * math.sqrt(tau2 + se**2)
    assert (r.summary.pi_lo, r.summary.pi_hi) == pytest.approx((mu - half, mu + half))
    assert r.sensitivity.estimator == "pm" and r.estimator == "dl"
    assert es.analyse(sets, seed=7).summary.estimator == "pm"  # the primary's default


def test_variants_are_summarised_apart_and_compared(ensemble):
    _, r = ensemble
    assert [g.variant for g in r.variants] == [0, 1, 2]
    for g in r.variants:
        mine = [e for e in r.sets if e.variant == g.variant]
        want = random_effects([e.mean for e in mine], [e.se**2 for e in mine])
        assert (g.k, g.mean, g.se, g.tau) == pytest.approx(
            (len(mine), want.mean, want.se, want.tau)
        )
    m, w = np.array([g.mean for g in r.variants]), 1 / np.array([g.se for g in r.variants]) ** 2
    q = np.sum(w * (m - np.sum(w * m) / np.sum(w)) ** 2)
    assert r.between_variants.q == pytest.approx(q) and r.between_variants.df == 2
    assert r.between_variants.p == pytest.approx(sps.chi2.sf(q, 2))
    assert r.variant_level.k == 3
    assert subgroup_q([1.0], [1.0]).df == 0


def test_the_distributions_of_both_cases_against_the_paper(ensemble):
    sets, r = ensemble
    assert es.PAPER_AVERAGE[1] == pytest.approx(458.9 / 6) and es.PAPER_EFFECT == pytest.approx(
        88.9 / 6
    )
    for case in (1, 2):
        v = np.concatenate([getattr(s, f"case{case}").mean(axis=1) for s in sets])
        d = r.distributions[case]
        assert d.n == v.size and d.median == pytest.approx(np.median(v))
        assert (d.lo, d.hi) == pytest.approx(tuple(np.percentile(v, [5, 95])))
        assert d.share == pytest.approx(np.mean(v >= es.PAPER_AVERAGE[case]))


def _constant_set(name, variant, c1, c2):
    """A set whose every episode equals its seed's value: a single run is its seed."""
    a, b = np.asarray(c1, float), np.asarray(c2, float)
    n = a.size
    ep = (np.broadcast_to(a[:, None, None], (n, 6, 3)).copy(),
          np.broadcast_to(b[:, None, None], (n, 6, 3)).copy())  # fmt: skip
    return es.SetScores(name=name, variant=variant, seeds=tuple(range(n)),
                        case1=ep[0].mean(axis=2), case2=ep[1].mean(axis=2),
                        case1_episodes=ep[0], case2_episodes=ep[1],
                        features=_features(np.random.default_rng(0)))  # fmt: skip


def test_single_pair_is_exact_when_episodes_are_degenerate():
    # set A: case 1 ahead by 15 or more on every seed, whichever seeds; set B: behind by 5
    sets = [_constant_set("a", 0, [80, 81, 75], [60, 60, 59]),
            _constant_set("b", 1, [55, 56, 54], [60, 61, 59])]  # fmt: skip
    sp = es.analyse(sets, seed=0).single_pair
    assert sp.paired.ordering.p == 0.5 and sp.paired.gap.p == 0.5  # sets weighted equally
    assert sp.paired.ordering.se == 0.0
    assert sp.reach[1].p == pytest.approx((2 / 3) / 2, abs=0.02)  # 75 < 76.5 < 80, 81
    # independent seeds: set A ahead by >= 75 - 60 = 15 > 14.8 too
    assert sp.independent.ordering.p == 0.5 and sp.independent.gap.p == 0.5


def test_single_pair_matches_exact_enumeration_within_its_monte_carlo_error():
    rng = np.random.default_rng(3)
    ep1 = rng.uniform(50, 90, (2, 6, 2))
    ep2 = rng.uniform(40, 80, (2, 6, 2))
    got = single_pair([(ep1, ep2)], paper={1: 76.5, 2: 61.7}, seed=11, draws=20_000)

    def runs(ep, s):  # every single-episode six-room average of seed s, equally likely
        return np.array([np.mean([ep[s, r, j] for r, j in enumerate(js)])
                         for js in itertools.product(range(2), repeat=6)])  # fmt: skip

    a = [runs(ep1, s) for s in range(2)]
    b = [runs(ep2, s) for s in range(2)]
    paired = np.mean([np.mean(a[s][:, None] > b[s][None, :]) for s in range(2)])
    gap = np.mean([np.mean(a[s][:, None] - b[s][None, :] >= 76.5 - 61.7) for s in range(2)])
    indep = np.mean([np.mean(a[s][:, None] > b[t][None, :]) for s in range(2) for t in range(2)])
    assert abs(got.paired.ordering.p - paired) < 5 * got.paired.ordering.se
    assert abs(got.paired.gap.p - gap) < 5 * got.paired.gap.se + 1e-12
    assert abs(got.independent.ordering.p - indep) < 5 * got.independent.ordering.se
    se = math.sqrt(paired * (1 - paired) / 20_000)
    assert got.paired.ordering.se == pytest.approx(se, rel=0.05)


def test_the_same_seed_gives_the_same_result_another_seed_other_draws(ensemble):
    sets, r = ensemble
    again = es.analyse(sets, seed=7)
    assert again.single_pair == r.single_pair
    text = render("ensemble.md.j2", es.ensemble_context(r, **ABOUT))
    assert render("ensemble.md.j2", es.ensemble_context(again, **ABOUT)) == text
    assert es.analyse(sets, seed=8).single_pair != r.single_pair


def test_the_features_regression_is_ols_on_standardised_features():
    sets = synthetic(n_sets=16, variants=4, seeds=3)
    r = es.analyse(sets, seed=1)
    g = r.regression
    assert g.fitted and [c.name for c in g.coefficients] == list(FEATURES)
    x = np.array([[set_features(s.features)[k] for k in FEATURES] for s in sets])
    y = np.array([e.mean for e in r.sets])
    z = np.column_stack([np.ones(len(y)), (x - x.mean(0)) / x.std(0, ddof=1)])
    beta, *_ = np.linalg.lstsq(z, y, rcond=None)
    resid = y - z @ beta
    df = len(y) - z.shape[1]
    se = np.sqrt(np.diag(resid @ resid / df * np.linalg.inv(z.T @ z)))
    t = sps.t.ppf(0.975, df)
    got = [g.intercept, *g.coefficients]
    assert [c.estimate for c in got] == pytest.approx(list(beta))
    assert [c.lo for c in got] == pytest.approx(list(beta - t * se))
    assert [c.hi for c in got] == pytest.approx(list(beta + t * se))
    assert g.r2 == pytest.approx(1 - resid @ resid / np.sum((y - y.mean()) ** 2))
    assert g.df_resid == df


def test_set_features_sum_the_rooms_and_a_constant_feature_is_left_out():
    rooms = {str(k): {"walls": k, "wall_length_mm": 1000.0, "pillars": 1, "free_area_m2": k,
                      "narrowest_passage_mm": 100.0 * k} for k in range(1, 7)}  # fmt: skip
    assert set_features(rooms) == {"walls": 21, "wall_length_m": 6.0, "pillars": 6,
                                   "free_area_m2": 3.5, "narrowest_passage_mm": 100.0}  # fmt: skip
    with pytest.raises(ValueError, match="slot"):
        set_features({k: v for k, v in rooms.items() if k != "4"})
    rng = np.random.default_rng(0)
    per_set = [dict(set_features(rooms), walls=float(i), pillars=6.0) for i in range(12)]
    for f in per_set:
        f["free_area_m2"] = rng.uniform(6, 7)
        f["wall_length_m"] = rng.uniform(3, 9)
        f["narrowest_passage_mm"] = rng.uniform(100, 500)
    g = regress(list(rng.normal(size=12)), per_set)
    assert (
        g.fitted and g.dropped == ("pillars",) and "pillars" not in [c.name for c in g.coefficients]
    )


def test_the_report_renders_with_and_without_the_regression(ensemble):
    _, r = ensemble
    assert r.regression.fitted
    full = render("ensemble.md.j2", es.ensemble_context(r, **ABOUT, acceptance={2: (3, 40)},
                                                        wall_seconds=7200.0))  # fmt: skip
    s = r.summary
    assert f"**{s.mean:+.1f} [{s.lo:+.1f}, {s.hi:+.1f}]**" in full
    assert f"**[{s.pi_lo:+.1f}, {s.pi_hi:+.1f}]**" in full
    assert "points per SD" in full and "No regression" not in full
    assert "| 2 | 40 | 3 | 7.5 % |" in full and "in 2.0 h of wall time" in full
    assert (
        full.index("## Primary endpoint")
        < full.index("## Secondary endpoints")
        < full.index("## Per set")
    )
    small = es.analyse(synthetic(n_sets=3, variants=2, seeds=2, trials=2), seed=1)
    assert not small.regression.fitted
    text = render("ensemble.md.j2", es.ensemble_context(small, **ABOUT))
    assert "**No regression**: 3 sets" in text and "needs 11" in text
    assert "{{" not in text and "nan" not in text.lower().replace("n/a", "")


def test_conclusions_follow_the_numbers():
    big = es.analyse(synthetic(n_sets=12, effect=15.0, tau=0.5, seeds=8), seed=1)
    text = render("ensemble.md.j2", es.ensemble_context(big, **ABOUT))
    assert big.summary.lo > 0 and "Its CI lies above 0" in text
    assert big.summary.lo <= es.PAPER_EFFECT <= big.summary.hi
    assert "It contains the paper's +14.8: the mean effect is consistent" in text
    none = es.analyse(synthetic(n_sets=12, effect=0.0, tau=0.0, seeds=8), seed=1)
    text = render("ensemble.md.j2", es.ensemble_context(none, **ABOUT))
    assert none.summary.lo <= 0 <= none.summary.hi and "Its CI contains 0" in text
    assert "The interval contains 0" in text


def test_no_summary_with_one_seed_says_why():
    r = es.analyse(synthetic(n_sets=3, seeds=1, trials=2), seed=0)
    assert r.summary is None and r.no_summary == "seeds"
    text = render("ensemble.md.j2", es.ensemble_context(r, **ABOUT))
    assert "**No random-effects summary**: a set with one seed" in text


def test_the_context_names_missing_and_unknown_facts(ensemble):
    _, r = ensemble
    with pytest.raises(TypeError, match=r"missing \['design'\]"):
        es.ensemble_context(r, **{k: v for k, v in ABOUT.items() if k != "design"})
    with pytest.raises(TypeError, match=r"unknown \['colour'\]"):
        es.ensemble_context(r, **ABOUT, colour="red")


def test_inputs_are_checked():
    s = synthetic(n_sets=2)
    with pytest.raises(ValueError, match="same name"):
        es.analyse([s[0], s[0]], seed=0)
    with pytest.raises(ValueError, match="no sets"):
        es.analyse([], seed=0)
    with pytest.raises(ValueError, match=r"case1 must be \(6, 6\)"):
        es.SetScores(name="x", variant=0, seeds=tuple(range(6)), case1=np.zeros((6, 5)),
                     case2=s[0].case2, case1_episodes=s[0].case1_episodes,
                     case2_episodes=s[0].case2_episodes, features=s[0].features)  # fmt: skip


def test_the_figures_are_written_readable_and_the_same_twice(ensemble, tmp_path):
    from matplotlib import image

    _, r = ensemble
    paths = es.write_figures(r, tmp_path / "a")
    again = es.write_figures(r, tmp_path / "b")
    for key in ("forest", "distributions"):
        png = image.imread(paths[key])
        assert png.ndim == 3 and png.shape[0] > 200 and png.shape[1] > 400
        assert paths[key].read_bytes() == again[key].read_bytes()
    assert not list(tmp_path.glob("a/*.tmp*"))
