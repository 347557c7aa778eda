"""The hand-on (``--select``) and the random-search control (``--strategy random``).

Every expectation is recomputed here from the documented streams, through the strategy
interface and ``aemrs.evaluate``, not read back from the runner.
"""

from unittest.mock import ANY

import numpy as np
import pytest

import aemrs
from aemrs import runs
from aemrs.evolve.config import RETEST_EPISODES
from aemrs.evolve.options import build_config
from aemrs.runs.run_dir import config_from_document
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room
from aemrs.training import evaluation
from aemrs.training.handon import retest_seeds
from aemrs.training.loop import TrainInterrupted, train
from clirun import TINY_GA, fails, ok, options
from recompute import recompute_ga, recompute_random
from stops import StopAt

GA_NO_ELITES_KEPT = {**TINY_GA, "elites": 4, "partners": 2, "scheme": "literal"}
"""Elites not kept, so that the generations' bests are different genomes."""
ARGS = {"schedule": "1:4,2:4", "ga": GA_NO_ELITES_KEPT, "steps": 60, "test_rooms": "1",
        "test_trials": 2, "seed": 9}  # fmt: skip
"""A tiny two-stage run on which the four selections pick four genomes."""


def strip(history):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in history]


def expected(config, generations):
    """(genome, training fitness, generation) that ``config.select`` names, recomputed."""
    bests = [float(f.max()) for _, f in generations]
    last = len(generations) - 1
    if config.select == "last":
        g = last
    elif config.select == "best-ever":
        start = config.stage_start(config.stage_of(last))
        g = start + int(np.argmax(bests[start:]))
    elif config.select == "best-of-run":
        g = int(np.argmax(bests))
    else:  # retest: the last elites, each on RETEST_EPISODES episodes in the last room
        pop, fit = generations[last]
        top = np.argsort(-fit, kind="stable")[: config.ga.elites]
        room = load_room(config.schedule[-1].room)
        means = np.zeros(len(top))
        for t in range(RETEST_EPISODES):
            seed = seeding.derive(config.seed, seeding.RETEST, t)
            means += aemrs.evaluate(pop[top], room, seed=seed, **config.episode_kwargs)
        e = int(np.argmax(means))
        return pop[top[e]], float(fit[top[e]]), last
    pop, fit = generations[g]
    return pop[int(np.argmax(fit))], bests[g], g


@pytest.mark.parametrize("select", ["last", "best-ever", "best-of-run", "retest"])
def test_each_select_hands_on_the_genome_its_definition_names(select):
    config = build_config(**ARGS, select=select)
    generations = recompute_ga(config)
    result = train(config)
    assert [row["best"] for row in result.history] == [float(f.max()) for _, f in generations]
    genome, fitness, g = expected(config, generations)
    np.testing.assert_array_equal(result.best_genome, genome)
    assert (result.best_fitness, result.best_generation) == (fitness, g)


def test_the_four_selections_differ_on_the_test_run():
    """The run above tells the modes apart: each picks another genome."""
    generations = recompute_ga(build_config(**ARGS))
    picks = [expected(build_config(**ARGS, select=s), generations)[0].tobytes()
             for s in ("last", "best-ever", "best-of-run", "retest")]  # fmt: skip
    assert len(set(picks)) == 4
    bests = [float(f.max()) for _, f in generations]
    assert max(bests[:4]) > max(bests[4:])  # best-of-run reaches back into stage 1


def test_the_retest_streams_are_keyed_by_the_run_seed():
    assert RETEST_EPISODES >= 20
    assert retest_seeds(5) == tuple(
        seeding.derive(5, seeding.RETEST, t) for t in range(RETEST_EPISODES)
    )
    assert retest_seeds(5) != retest_seeds(6)


@pytest.mark.parametrize(
    ("select", "strategy"), [("best-of-run", "ga"), ("retest", "ga"), (None, "random")]
)
def test_resume_across_the_stage_boundary_equals_uninterrupted(tmp_path, select, strategy):
    config = build_config(**ARGS, select=select, strategy=strategy)
    full = train(config, out_dir=tmp_path / "full")
    out = tmp_path / "cut"
    for stop in (2, 4, 6):  # inside stage 1, at the boundary's first generation, in stage 2
        with pytest.raises(TrainInterrupted):
            train(config if stop == 2 else None, out_dir=out, resume=stop > 2,
                  callbacks=[StopAt(stop)])  # fmt: skip
    resumed = train(None, out_dir=out, resume=True)
    assert resumed.resumed_from == 7
    assert strip(resumed.history) == strip(full.history)
    np.testing.assert_array_equal(resumed.best_genome, full.best_genome)
    assert (resumed.best_generation, resumed.best_fitness) == (
        full.best_generation, full.best_fitness,
    )  # fmt: skip
    assert [t.fitness.tolist() for t in resumed.tests] == [t.fitness.tolist() for t in full.tests]
    assert (out / runs.BEST).read_text() == (tmp_path / "full" / runs.BEST).read_text()


def test_select_defaults_per_strategy():
    assert build_config(**ARGS).select == "last"
    assert build_config(**ARGS, strategy="random").select == "best-of-run"
    assert build_config(**ARGS, strategy="random", select="last").select == "last"
    with pytest.raises(ConfigError, match=r"^--strategy: expected one of"):
        build_config(**ARGS, strategy="cma")


def test_random_search_hands_on_the_argmax_of_everything_it_evaluated():
    config = build_config(**ARGS, strategy="random")
    generations = recompute_random(config)
    result = train(config)
    assert [row["best"] for row in result.history] == [float(f.max()) for _, f in generations]
    everything = np.concatenate([pop for pop, _ in generations])
    fitness = np.concatenate([f for _, f in generations])
    assert np.all(np.abs(everything) <= config.ga.init_range)  # the GA's initial range
    best = int(np.argmax(fitness))  # the first of the best, in draw order
    np.testing.assert_array_equal(result.best_genome, everything[best])
    assert result.best_fitness == fitness[best]
    assert result.best_generation == best // config.ga.population
    assert train(config).best_genome.tobytes() == result.best_genome.tobytes()  # deterministic
    ga = recompute_ga(build_config(**ARGS))
    np.testing.assert_array_equal(generations[0][0], ga[0][0])  # generation 0 is the GA's
    assert result.history[0] == {**train(build_config(**ARGS)).history[0], "seconds": ANY}


def test_random_search_evaluates_the_ga_budget(monkeypatch):
    config = build_config(**ARGS, strategy="random")
    rows = []
    real = evaluation._core.Evaluation

    def counted(genomes, *args, **kwargs):
        rows.append(len(genomes))
        return real(genomes, *args, **kwargs)

    monkeypatch.setattr(evaluation._core, "Evaluation", counted)
    train(config)
    assert sum(rows) == config.ga.population * config.generations
    paper = build_config(case=2, strategy="random")
    assert paper.ga.population * paper.generations == 36_000


def test_a_random_search_folder_names_its_strategy(tmp_path):
    config = build_config(**ARGS, strategy="random")
    train(config, out_dir=tmp_path / "run")
    doc = runs.read_json(tmp_path / "run" / runs.CONFIG)
    assert doc["strategy"] == "random" and doc["config"]["strategy"] == "random"
    assert runs.read_config(tmp_path / "run") == config
    with pytest.raises(ConfigError, match="field 'strategy': 'ga', but the config's is 'random'"):
        config_from_document({**doc, "strategy": "ga"})


def test_train_runs_a_random_search_and_a_retest_from_the_command_line(tmp_path):
    small = options(**TINY_GA, schedule="1:2", steps=40, test_rooms=1, test_trials=1)
    result = ok("train", "--strategy", "random", *small, "--out", tmp_path / "random")
    assert "training custom schedule, random search, seed 0" in result.stderr
    config = runs.read_config(tmp_path / "random")
    assert (config.strategy, config.select) == ("random", "best-of-run")
    ok("train", "--select", "retest", *small, "--quiet", "--out", tmp_path / "retest")
    assert runs.read_config(tmp_path / "retest").select == "retest"
    fails("train", "--strategy", "cma", *small, message="'--strategy'")
