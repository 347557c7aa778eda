"""The GA step against its specification (docs/domain.md §4)."""

import numpy as np
import pytest

from aemrs.evolve import ga
from aemrs.evolve.config import GAConfig
from aemrs.sim.errors import ConfigError

PAPER = GAConfig()


def _evaluated(seed=0, n=200):
    rng = np.random.default_rng(seed)
    pop = rng.uniform(-1, 1, size=(n, 57))  # all genes distinct with probability 1
    fit = rng.random(n)
    return pop, fit


def _origin(child, pop):
    """For each gene of ``child``: the set of population rows having that exact value there."""
    return [set(np.flatnonzero(pop[:, j] == child[j])) for j in range(child.size)]


def test_paper_layout_counts_and_elites():
    pop, fit = _evaluated()
    order = np.argsort(-fit)
    cfg = GAConfig(mutation_rate=0.0)
    new = ga.next_generation(pop, fit, np.random.default_rng(1), cfg)
    assert new.shape == (200, 57) and new.dtype == np.float64
    assert (cfg.n_kept, cfg.n_children, cfg.n_random) == (10, 100, 90)
    np.testing.assert_array_equal(new[:10], pop[order[:10]])  # elites, best first
    elite_set = set(order[:10].tolist())
    for c in range(100):
        child, elite = new[10 + c], order[c // 10]
        partners = set(range(200))
        for j, rows in enumerate(_origin(child, pop)):
            assert rows, f"child {c} gene {j} comes from no parent"
            if elite not in rows:
                partners &= rows
        # every gene is the elite's or one single partner's, a non-elite
        assert len(partners) == 1 and not partners & elite_set
    for r in range(110, 200):  # new random individuals share no gene with anyone
        assert not any(_origin(new[r], pop))
        assert np.all(np.abs(new[r]) <= 1.0)


def test_partners_are_distinct_per_elite():
    pop, fit = _evaluated(3)
    order = np.argsort(-fit)
    new = ga.next_generation(
        pop, fit, np.random.default_rng(5), GAConfig(mutation_rate=0.0, crossover="one-point")
    )
    for e in range(10):
        partners = []
        for c in range(10):
            child = new[10 + 10 * e + c]
            # one-point: elite genes first, partner genes after the cut (1..56)
            from_elite = child == pop[order[e]]
            cut = int(np.argmin(from_elite))
            assert 1 <= cut <= 56 and from_elite[:cut].all()
            rows = np.flatnonzero((pop[:, cut:] == child[cut:]).all(axis=1))
            assert rows.size == 1 and rows[0] not in order[:10]
            partners.append(int(rows[0]))
        assert len(set(partners)) == 10


def test_elites_unchanged_under_full_mutation():
    pop, fit = _evaluated(4)
    order = np.argsort(-fit)
    new = ga.next_generation(pop, fit, np.random.default_rng(0), GAConfig(mutation_rate=1.0))
    np.testing.assert_array_equal(new[:10], pop[order[:10]])
    assert not any(_origin(new[10], pop))  # every gene of a child replaced


def test_mutation_rate_and_only_non_elites():
    changed = total = 0
    for seed in range(40):
        pop, fit = _evaluated(seed)
        base = ga.next_generation(pop, fit, np.random.default_rng(seed), GAConfig(mutation_rate=0))
        mut = ga.next_generation(pop, fit, np.random.default_rng(seed), PAPER)
        np.testing.assert_array_equal(base[:10], mut[:10])
        diff = base[10:] != mut[10:]
        assert np.all(np.abs(mut[10:][diff]) <= 1.0)
        changed += int(diff.sum())
        total += diff.size
    rate = changed / total  # 433k genes: sd of the rate ~1.5e-4
    assert abs(rate - 0.01) < 8e-4, rate


def test_mutate_rate_large_sample():
    genomes = np.zeros((10_000, 57))
    out = ga.mutate(np.random.default_rng(7), genomes, 0.05, init_range=0.5)
    frac = np.mean(out != 0)
    assert abs(frac - 0.05) < 0.002
    assert np.all(np.abs(out) <= 0.5)
    assert np.all(genomes == 0)  # input untouched


def test_uniform_crossover_takes_half_from_each_parent():
    a, b = np.zeros((2000, 57)), np.ones((2000, 57))
    child = ga.crossover(np.random.default_rng(0), a, b, "uniform")
    assert set(np.unique(child)) == {0.0, 1.0}
    assert abs(child.mean() - 0.5) < 0.01


def test_literal_scheme_keeps_no_elites():
    pop, fit = _evaluated(2)
    cfg = GAConfig(scheme="literal", mutation_rate=0.0)
    assert (cfg.n_kept, cfg.n_children, cfg.n_random) == (0, 100, 100)
    new = ga.next_generation(pop, fit, np.random.default_rng(0), cfg)
    assert new.shape == (200, 57)
    origins = [any(_origin(row, pop)) for row in new]
    assert all(origins[:100]) and not any(origins[100:])
    top = pop[np.argmax(fit)]
    assert not (new == top).all(axis=1).any()


def test_step_is_deterministic_and_pure():
    pop, fit = _evaluated(9)
    pop0, fit0 = pop.copy(), fit.copy()
    a = ga.next_generation(pop, fit, np.random.default_rng(42), PAPER)
    b = ga.next_generation(pop, fit, np.random.default_rng(42), PAPER)
    c = ga.next_generation(pop, fit, np.random.default_rng(43), PAPER)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[10:], c[10:])
    np.testing.assert_array_equal(pop, pop0)
    np.testing.assert_array_equal(fit, fit0)


def test_rank_is_stable_on_ties():
    np.testing.assert_array_equal(ga.rank([0.5, 0.9, 0.5, 0.9]), [1, 3, 0, 2])


def test_random_population_range():
    p = ga.random_population(np.random.default_rng(0), 500, init_range=0.25)
    assert p.shape == (500, 57)
    assert p.min() >= -0.25 and p.max() <= 0.25 and p.min() < -0.24 and p.max() > 0.24


def test_shape_errors():
    pop, fit = _evaluated(0, n=50)
    with pytest.raises(ValueError, match="population"):
        ga.next_generation(pop, fit, np.random.default_rng(0), PAPER)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"population": 1}, "population"),
        ({"population": 100}, "population"),  # 10 elites + 100 children > 100
        ({"elites": 0}, "elites"),
        ({"partners": 300}, "partners"),
        ({"mutation_rate": 1.5}, "mutation_rate"),
        ({"crossover": "two-point"}, "crossover"),
        ({"scheme": "steady"}, "scheme"),
        ({"init_range": 0}, "init_range"),
    ],
)
def test_gaconfig_rejects_bad_values(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        GAConfig(**kwargs)


def test_small_population_config():
    cfg = GAConfig(population=20, elites=2, partners=5)
    assert (cfg.n_kept, cfg.n_children, cfg.n_random) == (2, 10, 8)
    pop, fit = _evaluated(1, n=20)
    assert ga.next_generation(pop, fit, np.random.default_rng(0), cfg).shape == (20, 57)


def test_partners_are_uniform_over_the_rest():
    pop, fit = _evaluated(6)
    order = np.argsort(-fit)
    counts = np.zeros(200)
    cfg = GAConfig(mutation_rate=0.0, crossover="one-point")
    for seed in range(150):
        new = ga.next_generation(pop, fit, np.random.default_rng(seed), cfg)
        # the last gene of a one-point child always comes from the partner
        tails = new[10:110, -1]
        for t in tails:
            counts[np.flatnonzero(pop[:, -1] == t)[0]] += 1
    assert counts[order[:10]].sum() == 0
    rest = counts[order[10:]]
    assert rest.sum() == 150 * 100
    expected = rest.sum() / 190  # ~79 each
    assert rest.min() > 0.5 * expected and rest.max() < 1.5 * expected


def test_no_partners_means_no_children():
    pop, fit = _evaluated(7, n=20)
    cfg = GAConfig(population=20, elites=2, partners=0, mutation_rate=0.0)
    new = ga.next_generation(pop, fit, np.random.default_rng(0), cfg)
    np.testing.assert_array_equal(new[:2], pop[np.argsort(-fit)[:2]])
    assert not any(any(_origin(row, pop)) for row in new[2:])


@pytest.mark.parametrize("n", [200, 600])
def test_partner_order_is_key_order_not_numpys_selection_order(n, monkeypatch):
    # each elite's k partners are the rest's k smallest keys in key order (ties by
    # position). The step used argpartition, whose order within the k is the CPU's: its
    # SIMD path (this machine's float64) sorts them, its scalar path (other CPUs; here
    # long doubles) does not, and the children differed. With the scalar path forced:
    original = np.argpartition
    monkeypatch.setattr(
        np,
        "argpartition",
        lambda a, *args, **kw: original(np.asarray(a, np.longdouble), *args, **kw),
    )
    pop, fit = _evaluated(11, n=n)
    order = np.argsort(-fit, kind="stable")
    cfg = GAConfig(population=n, mutation_rate=0.0, crossover="one-point")
    new = ga.next_generation(pop, fit, np.random.default_rng(4), cfg)
    keys = np.random.default_rng(4).random((10, n - 10))  # the step's first draw
    for e in range(10):
        smallest = sorted(range(n - 10), key=lambda j: (keys[e, j], j))[:10]
        expected = [order[10 + j] for j in smallest]
        # the last gene of a one-point child is its partner's
        tails = new[10 + 10 * e : 20 + 10 * e, -1]
        got = [int(np.flatnonzero(pop[:, -1] == t)[0]) for t in tails]
        assert got == expected, f"elite {e}"
