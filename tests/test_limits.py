"""The Python configuration's limits at their edges (docs/limits.md): the edge accepted, one
past it a ConfigError naming the field; the constants are the core's."""

import pytest

import aemrs
from aemrs import _core
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.sim.errors import ConfigError
from aemrs.training.cmaes import CmaConfig

SCHEDULE = (Stage(room="1", generations=1),)


def test_the_core_exposes_its_limits():
    assert (_core.MAX_THREADS, _core.MAX_POPULATION, _core.MAX_TRIALS) == (1024, 100_000, 1000)
    assert _core.MAX_TEST_TRIALS == _core.MAX_POPULATION
    assert _core.MAX_ENVS == 100_000


def test_population_at_most_max_population():
    assert GAConfig(population=_core.MAX_POPULATION).population == _core.MAX_POPULATION
    with pytest.raises(ConfigError, match=r"population: expected an integer in 2\.\.100000"):
        GAConfig(population=_core.MAX_POPULATION + 1)


@pytest.mark.parametrize(
    ("field", "limit"), [("trials", _core.MAX_TRIALS), ("test_trials", _core.MAX_TEST_TRIALS)]
)
def test_trials_at_most_the_core_limit(field, limit):
    assert getattr(TrainConfig(schedule=SCHEDULE, **{field: limit}), field) == limit
    with pytest.raises(ConfigError, match=rf"^{field}: expected an integer in 1\.\.{limit} "):
        TrainConfig(schedule=SCHEDULE, **{field: limit + 1})


def test_cma_popsize_and_test_trials_at_most_the_core_limits():
    big = {"episodes": 10**9, "rooms": ("1",)}
    assert CmaConfig(popsize=_core.MAX_POPULATION, **big).popsize == _core.MAX_POPULATION
    with pytest.raises(ConfigError, match=r"cma popsize: expected an integer in 2\.\.100000"):
        CmaConfig(popsize=_core.MAX_POPULATION + 1, **big)
    limit = _core.MAX_TEST_TRIALS
    assert CmaConfig(test_trials=limit).test_trials == limit
    with pytest.raises(ConfigError, match=r"cma test_trials: expected an integer in 1\.\."):
        CmaConfig(test_trials=limit + 1)


def test_the_core_refuses_one_past_its_limits():
    room = aemrs.Room.bundled(1)
    with pytest.raises(aemrs.ArgumentError, match="threads must be from 1 to 1024, got 1025"):
        aemrs.evaluate([[0.0] * aemrs.GENOME_SIZE], room, threads=_core.MAX_THREADS + 1)
    with pytest.raises(aemrs.ArgumentError, match=r"seeds must hold 1 to 1000 seeds"):
        _core.Evaluation([[0.0] * aemrs.GENOME_SIZE], room, seeds=list(range(_core.MAX_TRIALS + 1)))
    with pytest.raises(aemrs.ArgumentError, match="a batch needs 1 to 100000 environments"):
        _core.Batch([room], [0] * (_core.MAX_ENVS + 1))
