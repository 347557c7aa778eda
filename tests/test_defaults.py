"""One set of defaults: the fitness reading and noise model are the core's, everywhere.

The core sets them once (``aem_core::DEFAULT_FITNESS`` / ``DEFAULT_NOISE_MODEL``, exported as
``aemrs._core.DEFAULT_FITNESS`` / ``DEFAULT_NOISE_MODEL``). Every entry point must take the
same: the bindings' signatures, the stub, what each call does when given no settings, the
package's functions and configs, the gym env and the CLI. So ``aemrs.evaluate(g, room,
seed=s)`` scores what a run scored on the same stream.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pkgutil
from pathlib import Path

import click
import numpy as np
import pytest

import aemrs
from aemrs import _core
from aemrs.cli import cli
from aemrs.evolve.callbacks import TrainCallback
from aemrs.evolve.options import build_config
from aemrs.sim import model

FITNESS, NOISE = _core.DEFAULT_FITNESS, _core.DEFAULT_NOISE_MODEL
OTHER = {"fitness": "footprint", "noise_model": "multiplicative"}
"""Settings that are not the defaults (the old defaults of the core's functions)."""
DEFAULTS = {"fitness": FITNESS, "noise_model": NOISE}
STUB = Path(aemrs.__file__).with_name("_core.pyi")

CORE_CALLS = {
    "evaluate": _core.evaluate,
    "rollout": _core.rollout,
    "rollout_actions": _core.rollout_actions,
    "rollout_baseline": _core.rollout_baseline,
    "sense": _core.sense,
    "Evaluation": _core.Evaluation,
    "Batch": _core.Batch,
    "Room.max_zones_for": _core.Room.max_zones_for,
    "Room.zone_map": _core.Room.zone_map,
}


def test_the_core_defaults_are_a_runs_and_are_re_exported():
    assert (FITNESS, NOISE) == ("centre", "additive-all")
    assert FITNESS in _core.FITNESS_RULES and NOISE in _core.NOISE_MODELS
    assert (aemrs.DEFAULT_FITNESS, aemrs.DEFAULT_NOISE_MODEL) == (FITNESS, NOISE)
    assert (model.DEFAULT_FITNESS, model.DEFAULT_NOISE_MODEL) == (FITNESS, NOISE)


@pytest.mark.parametrize("name", CORE_CALLS)
def test_every_binding_signature_defaults_to_the_core(name):
    params = inspect.signature(CORE_CALLS[name]).parameters
    given = {k: params[k].default for k in DEFAULTS if k in params}
    assert given, f"{name} takes neither setting"
    assert given == {k: DEFAULTS[k] for k in given}, name


def _stub_defaults() -> dict[str, dict[str, object]]:
    """Per function or method of ``_core.pyi``, the literal defaults of its settings."""
    out: dict[str, dict[str, object]] = {}

    def visit(body, prefix=""):
        for node in body:
            if isinstance(node, ast.ClassDef):
                visit(node.body, f"{node.name}.")
            elif isinstance(node, ast.FunctionDef):
                args = node.args
                pairs = list(zip(args.args[::-1], args.defaults[::-1], strict=False))
                pairs += list(zip(args.kwonlyargs, args.kw_defaults, strict=True))
                for arg, default in pairs:
                    if arg.arg in DEFAULTS and isinstance(default, ast.Constant):
                        out.setdefault(prefix + node.name, {})[arg.arg] = default.value

    visit(ast.parse(STUB.read_text()).body)
    return out


def test_the_stub_states_the_core_defaults():
    stub = _stub_defaults()
    names = {n.replace(".__new__", "") for n in stub}
    assert names == set(CORE_CALLS)
    for name, given in stub.items():
        assert given == {k: DEFAULTS[k] for k in given}, name


@pytest.fixture(scope="module")
def genomes():
    return np.random.default_rng(7).uniform(-1, 1, (12, aemrs.GENOME_SIZE))


def noise(settings: dict) -> dict:
    """The noise model of ``settings`` only (``sense`` takes no reading)."""
    return {k: v for k, v in settings.items() if k == "noise_model"}


def _differs(a, b) -> bool:
    return not np.array_equal(np.asarray(a), np.asarray(b))


def test_each_call_without_settings_is_the_call_with_the_defaults(genomes):
    room = aemrs.Room.bundled(3)
    kw = {"seed": 4, "steps": 300}
    calls = {
        "evaluate": lambda **s: aemrs.evaluate(genomes, room, **kw, **s),
        "Evaluation": lambda **s: _core.Evaluation(genomes, room, seeds=[4], steps=300, **s).join(),
        "rollout": lambda **s: aemrs.rollout(genomes[0], room, **kw, **s).sensors,
        "rollout fitness": lambda **s: aemrs.rollout(genomes[0], room, **kw, **s).fitness,
        "rollout_baseline": lambda **s: aemrs.rollout_baseline("random", room, **kw, **s).sensors,
        "sense": lambda **s: aemrs.sense(room, (300.0, 300.0, 0.0), noise=True, seed=4, **noise(s)),
    }
    for name, call in calls.items():
        default = call()
        assert np.array_equal(default, call(**DEFAULTS)), name
        assert _differs(default, call(**OTHER)), f"{name}: the settings make no difference here"
    actions = np.random.default_rng(1).choice(4, 300, p=[0.7, 0.1, 0.1, 0.1])
    episode = aemrs.rollout_actions(actions, room)
    assert episode.fitness_rule == FITNESS
    assert episode.visited == aemrs.rollout_actions(actions, room, fitness=FITNESS).visited
    assert aemrs.rollout(genomes[0], room).fitness_rule == FITNESS
    assert room.max_zones_for() == room.max_zones_for(FITNESS, 1000)
    assert room.max_zones_for() != room.max_zones_for(OTHER["fitness"], 1000)
    assert np.array_equal(room.zone_map(), room.zone_map(FITNESS))
    assert _differs(room.zone_map(), room.zone_map(OTHER["fitness"]))


def test_a_batch_without_settings_is_a_batch_with_the_defaults():
    room = aemrs.Room.bundled(3)
    actions = np.random.default_rng(2).choice(4, (120, 4), p=[0.7, 0.1, 0.1, 0.1])

    def episode(**settings):
        batch = aemrs.Batch([room], [0] * 4, steps=120, **settings)
        first = batch.reset([(i, 5, i) for i in range(4)])
        steps = [batch.step(a) for a in actions]
        obs = np.stack([first.observations, *(s.observations for s in steps)])
        return obs, np.stack([s.rewards for s in steps]), batch.max_zones

    default = episode()
    for got in zip(default, episode(**DEFAULTS), strict=True):
        assert np.array_equal(*got)
    other = episode(**OTHER)
    assert _differs(default[0], other[0]) and _differs(default[2], other[2])


def _package_functions():
    """Every function, method and dataclass of ``aemrs`` with a ``fitness`` or ``noise_model``
    parameter (the CLI's commands are checked below)."""
    seen = set()
    for info in pkgutil.walk_packages(aemrs.__path__, "aemrs."):
        if info.name.startswith(("aemrs.cli", "aemrs._moved")):
            continue
        try:
            mod = importlib.import_module(info.name)
        except ImportError:  # an optional dependency (ray) missing
            continue
        for obj in vars(mod).values():
            targets = [obj]
            if inspect.isclass(obj):
                targets += [v for v in vars(obj).values() if inspect.isfunction(v)]
            for f in targets:
                if getattr(f, "__module__", None) != info.name or id(f) in seen:
                    continue
                if not (inspect.isfunction(f) or inspect.isclass(f)):
                    continue
                seen.add(id(f))
                try:
                    params = inspect.signature(f).parameters
                except (TypeError, ValueError):
                    continue
                given = {k: params[k].default for k in DEFAULTS if k in params}
                given = {k: v for k, v in given.items() if v is not inspect.Parameter.empty}
                if given:
                    yield f"{info.name}.{getattr(f, '__qualname__', f)}", given


# `reproduce` runs both readings unless told one: "both" is its default, not a reading
BOTH = {"aemrs.experiments.reproduce.reproduce", "aemrs reproduce"}
FROM_THE_RUN = (None, click.core.UNSET) if hasattr(click.core, "UNSET") else (None,)
"""A default of "the saved run's setting" (``aemrs eval``, ``replay``, a study row)."""


def test_every_package_default_is_the_cores():
    found = dict(_package_functions())
    # the entry points the issue names are among them
    for must in (
        "aemrs.evolve.config.TrainConfig",
        "aemrs.evolve.cma.CmaConfig",
        "aemrs.scoring.trials.test_genome",
        "aemrs.envs.explore.ExploreEnv.__init__",
        "aemrs.envs.explore.ExploreVectorEnv.__init__",
    ):
        assert must in found, must
    for name, given in found.items():
        if name in BOTH:
            assert given.get("noise_model", NOISE) == NOISE, name
            continue
        given = {k: v for k, v in given.items() if v not in FROM_THE_RUN}
        assert given == {k: DEFAULTS[k] for k in given}, name


def test_configs_and_a_runs_settings_are_the_defaults():
    config = build_config(room="1", generations=1)
    assert (config.fitness, config.noise_model) == (FITNESS, NOISE)
    episode = config.episode_kwargs
    assert (episode["fitness"], episode["noise_model"]) == (FITNESS, NOISE)
    fields = {f.name: f.default for f in dataclasses.fields(aemrs.TrainConfig)}
    assert (fields["fitness"], fields["noise_model"]) == (FITNESS, NOISE)


def _commands(group: click.Group, prefix: str = "aemrs"):
    for name, cmd in group.commands.items():
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, f"{prefix} {name}")
        else:
            yield f"{prefix} {name}", cmd


def test_every_cli_option_defaults_to_the_core():
    checked = set()
    for name, cmd in _commands(cli):
        for p in cmd.params:
            if p.name not in DEFAULTS or p.default in FROM_THE_RUN:
                continue
            checked.add(name)
            if name in BOTH and p.name == "fitness":
                assert p.default == "both", name
                continue
            assert p.default == DEFAULTS[p.name], f"{name} --{p.name.replace('_', '-')}"
    assert {"aemrs train", "aemrs reproduce", "aemrs sweep", "aemrs ceiling"} <= checked


class _Records(TrainCallback):
    def __init__(self):
        self.records = []

    def on_generation(self, record):
        self.records.append(record)


def test_evaluate_without_settings_scores_what_a_run_scored():
    """A default run's generation best, replayed by ``evaluate`` and ``rollout`` given only
    the room, the stream (seed, index) and nothing else."""
    config = build_config(
        room="2", generations=2, ga={"population": 12, "elites": 2, "partners": 3},
        test_rooms="2", test_trials=1,
    )  # fmt: skip
    seen = _Records()
    aemrs.train(config, callbacks=[seen])
    assert len(seen.records) == 2
    for r in seen.records:
        assert (r.fitness, r.noise_model, r.steps) == (FITNESS, NOISE, 1000)
        population = np.zeros((r.best_index + 1, aemrs.GENOME_SIZE))
        population[r.best_index] = r.best_genome
        fit = aemrs.evaluate(population, r.room, seed=r.eval_seeds[0])
        assert fit[r.best_index] == r.best
        ep = aemrs.rollout(r.best_genome, r.room, seed=r.eval_seeds[0], index=r.best_index)
        assert ep.fitness == r.best
        other = aemrs.evaluate(population, r.room, seed=r.eval_seeds[0], **OTHER)
        assert other[r.best_index] != r.best
