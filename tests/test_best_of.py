"""The best of B random genomes: the generation bests' tests, the curve, its figure."""

import itertools

import numpy as np
import pytest
from matplotlib.image import imread

from aemrs import _core, runs
from aemrs.evolve.options import build_config
from aemrs.experiments.compare import BEST_OF_B, best_of_b_curves
from aemrs.scoring import collect
from aemrs.scoring.best_of import (
    GENERATIONS_CSV,
    best_of_b,
    best_of_weights,
    read_generation_tests,
    write_generation_tests,
)
from aemrs.scoring.trials import test_genome
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room
from aemrs.training.loop import train
from aemrs.viz.best_of import ProgressCurve, best_of_b_figure
from clirun import TINY_GA, fails, ok
from recompute import recompute_random

ARGS = {"room": "1", "generations": 5, "ga": TINY_GA, "steps": 60, "test_rooms": "1,4",
        "test_trials": 2, "seed": 3}  # fmt: skip


@pytest.fixture(scope="module")
def runs_dir(tmp_path_factory):
    """A tiny random search and a tiny GA run with its settings, both finished."""
    out = tmp_path_factory.mktemp("best-of")
    for strategy in ("random", "ga"):
        train(build_config(**ARGS, strategy=strategy), out_dir=out / f"{strategy}-s3")
    return out


def test_the_weights_are_the_chance_that_each_rank_is_the_best():
    np.testing.assert_allclose(best_of_weights(5, 1), [0.2] * 5)
    assert best_of_weights(5, 5).tolist() == [1.0, 0, 0, 0, 0]
    for m in range(1, 8):
        w = best_of_weights(7, m)
        assert w.sum() == pytest.approx(1.0)
        assert np.all(np.diff(w) <= 0)
    with pytest.raises(ValueError, match=r"m: expected 1 \.\. 4"):
        best_of_weights(4, 5)


def test_the_curve_is_the_mean_over_every_choice_of_generations():
    rng = np.random.default_rng(1)
    fitness = rng.choice([0.2, 0.4, 0.5, 0.7], size=6)  # ties: the earlier generation wins
    test = rng.uniform(0, 1, size=6)
    curve = best_of_b(fitness, test, population=200)
    assert curve.budgets.tolist() == [200, 400, 600, 800, 1000, 1200]
    for m in range(1, 7):
        picks = [
            min(c, key=lambda g: (-fitness[g], g)) for c in itertools.combinations(range(6), m)
        ]
        assert curve.test[m - 1] == pytest.approx(np.mean(test[picks]))
        assert curve.train[m - 1] == pytest.approx(np.mean(fitness[picks]))


def test_a_random_search_tests_every_generation_best_as_the_run_tests(runs_dir):
    run = runs_dir / "random-s3"
    config = runs.read_config(run)
    fitness, test = read_generation_tests(run / GENERATIONS_CSV)
    history = runs.read_history(run / runs.HISTORY)
    assert fitness.tolist() == [row["best"] for row in history]
    rooms = {spec: load_room(spec) for spec in config.test_rooms}
    for g, (pop, fit) in enumerate(recompute_random(config)):
        tests = test_genome(pop[int(np.argmax(fit))], config.test_rooms,
                            trials=config.test_trials, seed=config.seed, loaded=rooms,
                            **config.episode_kwargs)  # fmt: skip
        assert test[g] == np.mean([np.mean(t.fitness) for t in tests])
    record = collect.read_run(run)
    handed_on = int(runs.read_json(run / runs.BEST)["generation"])
    table = np.mean(list(record.scores.values())) / 100
    assert test[handed_on] == pytest.approx(table, abs=1e-12)
    curve = best_of_b(fitness, test, population=config.ga.population)
    assert curve.test[-1] == test[handed_on]  # B = the whole budget: the run's own hand-on
    assert not (runs_dir / "ga-s3" / GENERATIONS_CSV).exists()


def test_the_figure_is_drawn_from_data(runs_dir, tmp_path):
    random, ga = best_of_b_curves(collect.read_runs([runs_dir]))
    assert len(random) == len(ga) == 1
    assert ga[0].evaluations.tolist() == [12, 24, 36, 48, 60]
    path = best_of_b_figure(random, ga, tmp_path / "b.png")
    assert imread(path).shape[2] == 4
    alone = best_of_b_figure(random, [ProgressCurve(np.array([12]), np.array([0.5]), None)],
                             tmp_path / "c.png")  # fmt: skip
    assert alone.is_file()
    with pytest.raises(_core.AemrsError, match="no finished random-search run"):
        best_of_b_figure([], ga, tmp_path / "d.png")


def test_figures_best_of_b_writes_its_png(runs_dir, tmp_path):
    result = ok("figures", runs_dir, "--best-of-b", "--out", tmp_path / "fig")
    assert f"wrote {tmp_path / 'fig' / BEST_OF_B}" in result.output
    assert imread(tmp_path / "fig" / BEST_OF_B).shape[0] > 100
    fails("figures", runs_dir / "ga-s3", "--best-of-b", message="no finished random-search run")
    fails("figures", "--best-of-b", "--gallery", tmp_path / "g.png", message="--best-of-b")


def test_generations_csv_reads_back_and_refuses_a_broken_file(tmp_path):
    path = tmp_path / GENERATIONS_CSV
    write_generation_tests(path, [0.5, 0.25], [0.125, 1 / 3])
    fitness, test = read_generation_tests(path)
    assert fitness.tolist() == [0.5, 0.25] and test.tolist() == [0.125, 1 / 3]
    path.write_text("generation,fitness,test\n1,0.5,0.5\n")
    with pytest.raises(ConfigError, match="malformed"):
        read_generation_tests(path)
