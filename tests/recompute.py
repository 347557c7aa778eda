"""A run's generations recomputed by hand for the tests: the documented streams, the
strategy interface and ``aemrs.evaluate``, not the runner."""

import numpy as np

import aemrs
from aemrs import _core
from aemrs.evolve.ga import GA
from aemrs.sim import seeding
from aemrs.sim.rooms import load_room


def _fitness(config, g, population):
    room = load_room(config.schedule[config.stage_of(g)].room)
    total = np.zeros(len(population))
    for t in range(config.trials):
        seed = seeding.derive(config.seed, seeding.EVAL, g, t)
        total += aemrs.evaluate(population, room, seed=seed, **config.episode_kwargs)
    return total / config.trials


def recompute_ga(config):
    """Each generation's (population, fitness), the GA driven by hand."""
    ga = GA(config.ga)
    state, out = ga.init(config.seed), []
    for g in range(config.generations):
        fit = _fitness(config, g, state.population)
        out.append((state.population, fit))
        state, _ = ga.prepare(state, seeding.generator(config.seed, seeding.GA, g))
        state = ga.tell(state, fit)
    return out


def recompute_random(config):
    """Each generation's (genomes, fitness): the GA's first, then (seed, RANDOM, g)'s rows."""
    r, out = config.ga.init_range, []
    shape = (config.ga.population, _core.GENOME_SIZE)
    for g in range(config.generations):
        key = (seeding.INIT,) if g == 0 else (seeding.RANDOM, g)
        pop = seeding.generator(config.seed, *key).uniform(-r, r, shape)
        out.append((pop, _fitness(config, g, pop)))
    return out
