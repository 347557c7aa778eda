"""The settings schema (evolve/schema.py, evolve/options.py): each run setting declared once,
and every place that names it (option, grid key, config.json key, help, messages) from it."""

import dataclasses
import json
import re
import shlex
from pathlib import Path
from types import SimpleNamespace

import click
import pytest

from aemrs import runs
from aemrs.cli import ceiling_command, cli, reproduce_command, train_command
from aemrs.cli.options import reproduce_fields
from aemrs.evolve.cma import CmaConfig
from aemrs.evolve.config import GAConfig, TrainConfig, preset
from aemrs.evolve.options import (
    CMA_SETTINGS,
    SETTINGS,
    SWEEP_SETTINGS,
    build_config,
    config_from_settings,
    run_config_from_settings,
)
from aemrs.evolve.schema import command_line, field_settings
from aemrs.experiments import (
    ceiling_runs,
    fidelity,
    reproduce,
    results,
    spec,
    study_plan,
    sweep,
)
from aemrs.experiments import readings as rp
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import DEFAULT_ROOM_SET
from clirun import TINY, TINY_GA, fails, invoke, ok, options

SHAPING = {"room", "generations", "room_set"}
"""The settings that shape a config's schedule and rooms and are no config.json key."""
CONFIG_KEY = {"case": "case", "schedule": "schedule", "test_rooms": "test_rooms"}


def _help(command):
    return re.sub(r"\s+", " ", invoke(command, "--help").output)


@pytest.mark.parametrize("s", SETTINGS, ids=lambda s: s.key)
def test_each_setting_is_one_option_one_grid_key_one_config_key_and_its_help(s):
    params = {p.name: p for p in train_command.params}
    assert s.flag == "--" + s.key and s.flag in params[s.name].opts
    assert (s.key in sweep.GRID_KEYS) == s.sweep
    # its grid key names it, and so does its field name (the API's)
    if s.sweep:
        assert spec.check_key(s.key, where="t", grid=True) == s.name
        assert spec.check_key(s.name, where="t", grid=True) == s.name
    doc = preset("case1").to_dict()
    if s.target == "ga":
        assert s.name in doc["ga"] and getattr(GAConfig(), s.name) == s.default
    elif s.name not in SHAPING:
        assert CONFIG_KEY.get(s.name, s.name) in doc
    else:
        assert s.name not in doc and s.target == "build"
    text = _help("train")
    assert s.flag in text and " ".join(s.help.split()[:4]) in text, s.help
    if s.default is not None and s.kind != "bool":
        assert f"{s.flag} " in text and f"[default: {s.default}" in text


def test_a_train_config_has_no_setting_without_a_declaration():
    declared = {s.name for s in SETTINGS}
    fields = {f.name for c in (TrainConfig, GAConfig) for f in dataclasses.fields(c)}
    assert fields - declared == {"ga", "init_range"}  # a nested config; the API's only


CMA_BAD = {
    "episodes": (0, "an integer >= 1"), "popsize": (1, "an integer >= 2"),
    "sigma0": (0, "a positive number"), "init_range": (-1.0, "a positive number"),
    "steps": (0, "an integer >= 1"), "noise": (1, "true or false"),
    "noise_model": ("x", "one of multiplicative, additive, additive-all"),
    "fitness": ("x", "one of footprint, centre"), "test_trials": (0, "an integer >= 1"),
    "trials": (0, "an integer >= 1"), "restarts": (-1, "an integer >= 0"),
    "restart_generations": (-1, "an integer >= 0"),
    "retest_episodes": (-1, "an integer >= 0"),
    "contacts": ("x", "one of stop, slide"), "sensor_range": (0, "a number in (0, 1000]"),
    "start_heading": ("x", "one of fixed, random"), "actuator_noise": (2, "a number in [0, 1]"),
}  # fmt: skip
"""A bad value of each checked CmaConfig setting and what its message expects."""


def test_a_cma_config_is_its_declared_settings_checked_and_keyed_from_them():
    settings = field_settings(CmaConfig, "cma")
    names = [s.name for s in settings]
    assert names == [f.name for f in dataclasses.fields(CmaConfig)]  # every field declared
    assert all(s.target == "cma" for s in settings)
    # CMA-ES's own settings have options; the rest are the train settings of their names
    assert [s.name for s in settings if s.flag] == [s.name for s in CMA_SETTINGS]
    assert all(s.sweep for s in CMA_SETTINGS)
    text = _help("sweep")  # each a sweep option, its help from the declaration
    for s in (*CMA_SETTINGS, next(s for s in SWEEP_SETTINGS if s.name == "strategy")):
        assert s.key in spec.GRID_KEYS and spec.check_key(s.key, where="t", grid=True) == s.name
        assert s.flag in text and " ".join(s.help.split()[:4]) in text, s.help
        if s.default is not None:
            assert f"[default: {s.default}" in text
    train = {s.name: s for s in SETTINGS}
    for s in settings:
        if s.flag is None and s.name == "x0":  # the API's (and ceiling --warm-start's) only
            assert not s.sweep
        elif s.flag is None:
            assert s.name in train and not s.sweep, s.name
            if s.name != "seed":  # the seed is the sweep's own
                assert train[s.name].default == s.default and train[s.name].kind == s.kind
    config = CmaConfig()
    assert list(config.to_dict()) == names  # config.json's keys, in the declared order
    assert {s.name: s.default for s in settings if s.kind != "text"} == {
        n: getattr(config, n) for n in names if n not in ("rooms", "test_rooms", "x0")
    }
    assert {s.name for s in settings if s.kind not in ("text", "seed")} == set(CMA_BAD)
    for name, (value, expected) in CMA_BAD.items():
        with pytest.raises(ConfigError, match=re.escape(f"cma {name}: expected {expected}")):
            CmaConfig(**{name: value})
    with pytest.raises(ConfigError, match="cma config: unknown field 'population'"):
        CmaConfig.from_dict({**config.to_dict(), "population": 24})
    assert CmaConfig.from_dict(config.to_dict()) == config


GRID_VALUE = {
    "room": "2", "generations": "2", "population": "14", "trials": "2", "test_trials": "2",
    "test_rooms": "3", "room_set": "paper", "steps": "50", "noise": "false",
    "noise_model": "additive", "fitness": "footprint", "crossover": "one-point",
    "scheme": "literal", "select": "best-ever", "elites": "3", "partners": "2",
    "mutation_rate": "0.02", "strategy": "random",
    "contacts": "slide", "sensor_range": "100", "start_heading": "random",
    "actuator_noise": "0.05",
}  # fmt: skip
"""A value of each grid key other than its default ."""


@pytest.mark.parametrize("s", [s for s in SETTINGS if s.sweep], ids=lambda s: s.key)
def test_each_grid_key_works_in_a_one_run_sweep(s, tmp_path):
    base = {**TINY_GA, "generations": 1, "steps": 40, "test_trials": 1, "test_rooms": "1"}
    fixed = options(**{k: v for k, v in base.items() if k != s.name})
    value = GRID_VALUE[s.name]
    ok("sweep", "--grid", f"{s.key}={value}", *fixed, "--quiet", "--out", tmp_path)
    (run,) = [p.parent for p in tmp_path.rglob(runs.CONFIG)]
    got = runs.read_run_config(run)
    given = {k: v for k, v in base.items() if k != s.name}
    given[s.name] = value
    if s.kind == "bool":
        given[s.name] = False
    assert got == config_from_settings(_typed(given)), s.key
    assert (tmp_path / sweep.SUMMARY_CSV).is_file()


def _typed(values):
    out = {}
    for name, v in values.items():
        kind = next(s.kind for s in SWEEP_SETTINGS if s.name == name)
        out[name] = {"int": int, "float": float}.get(kind, lambda x: x)(v)
    return out


CMA_GRID_VALUE = {"strategy": "cma-es", "rooms": "4", "episodes": "32", "popsize": "8",
                  "sigma0": "0.3", "init_range": "0.5", "restarts": "1", "restart_generations": "3",
                  "retest_episodes": "2"}  # fmt: skip
"""A value of each grid key a sweep adds to train's (``--strategy`` and CMA-ES's own)."""
TINY_CMA = {"rooms": "1", "episodes": 16, "popsize": 8, "steps": 40, "test_trials": 1,
            "test_rooms": "2"}  # fmt: skip


@pytest.mark.parametrize("s", SWEEP_SETTINGS[len(SETTINGS) :], ids=lambda s: s.key)
def test_each_cma_grid_key_works_in_a_one_run_sweep(s, tmp_path):
    base = {k: v for k, v in TINY_CMA.items() if k != s.name}
    strategy = [] if s.name == "strategy" else ["--strategy", "cma-es"]
    value = CMA_GRID_VALUE[s.name]
    ok("sweep", *strategy, "--grid", f"{s.key}={value}", *options(**base), "--quiet",
       "--out", tmp_path)  # fmt: skip
    (run,) = [p.parent for p in tmp_path.rglob(runs.CONFIG)]
    assert run.name == "cma-es-s0" and run.parent.name == value
    got = runs.read_config(run)
    want = run_config_from_settings(_typed({**base, "strategy": "cma-es", s.name: value}), seed=0)
    assert isinstance(got, CmaConfig) and got == want, s.key
    if s.name != "strategy":  # the grid's value, not the default
        assert getattr(got, s.name) != getattr(CmaConfig(), s.name)
    assert (tmp_path / sweep.SUMMARY_CSV).is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--episodes", "96"), "--episodes: a CMA-ES setting, and no run of this sweep is a "
         "CMA-ES run (--strategy cma-es)"),
        (("--strategy", "cma-es", "--population", "12"), "--population: a GA setting, and no "
         "run of this sweep is a GA run (--strategy ga or random)"),
        (("--strategy", "cma-es", "--case", "1"), "--case: a GA experiment"),
        (("--strategy", "cma-es", "--episodes", "3"), "--episodes: 3 is less than one CMA "
         "generation"),
        (("--strategy", "cma-es", "--rooms", "9"), "--rooms"),
        (("--grid", "strategy=ga,cmaes"), "'cmaes' is not one of 'ga', 'random', 'cma-es'"),
    ],
)  # fmt: skip
def test_a_sweep_refuses_settings_of_a_strategy_none_of_its_runs_use(args, message, tmp_path):
    fails("sweep", *args, "--out", tmp_path / "s", message=message)
    assert not (tmp_path / "s").exists()


def test_a_mixed_sweep_gives_each_strategy_its_own_settings(tmp_path):
    """--grid strategy=ga,cma-es: the GA cell runs the experiments, the CMA-ES cell one run."""
    tiny = [*options(**TINY_GA, generations=1, steps=40, test_trials=1, test_rooms="2"),
            *options(rooms="1", episodes=16, popsize=8)]  # fmt: skip
    ok("sweep", "--case", "2", "--grid", "strategy=ga,cma-es", *tiny, "--quiet", "--out", tmp_path)
    found = sorted(p.parent.relative_to(tmp_path).as_posix() for p in tmp_path.rglob(runs.CONFIG))
    assert found == ["cma-es/cma-es-s0", "ga/case2-s0"]
    assert runs.read_config(tmp_path / "cma-es/cma-es-s0").popsize == 8
    assert runs.read_run_config(tmp_path / "ga/case2-s0").ga.population == 12


@pytest.mark.parametrize(
    "args",
    [
        ("train", "--case", "1", "--case", "2"),
        ("train", "--test-rooms", "1", "--test-rooms", "2"),
        ("train", "--noise", "--no-noise"),
        ("reproduce", "--seeds", "2", "--seeds", "3"),
        ("sweep", "--population", "12", "--population", "14"),
        ("sweep", "--strategy", "cma-es", "--strategy", "ga"),
        ("sweep", "--episodes", "48", "--episodes", "96"),
    ],
)
def test_a_single_valued_option_given_twice_is_refused(args, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    flag = args[1]
    fails(*args, message=f"{flag} is given 2 times: give it once")
    assert list(tmp_path.iterdir()) == []


def _single_valued():
    for name, command in cli.commands.items():
        subs = command.commands.items() if isinstance(command, click.Group) else [(None, command)]
        for sub, cmd in subs:
            for p in cmd.params:
                if isinstance(p, click.Option) and not p.multiple and p.name != "help":
                    yield ((name, sub) if sub else (name,)), p


def _id(x):
    return x.opts[0] if isinstance(x, click.Option) else " ".join(x)


@pytest.mark.parametrize(("words", "param"), list(_single_valued()), ids=_id)
def test_every_single_valued_option_of_every_command_refuses_a_repeat(words, param, tmp_path):
    flag = param.opts[0]
    twice = [flag, flag] if param.is_flag else [flag, "x", flag, "x"]
    fails(*words, *twice, message=f"{flag} is given 2 times")


def test_sweep_options_repeatable_by_design_stay_repeatable(tmp_path):
    res = ok("sweep", "--case", "1", "--case", "2", *TINY, "--quiet", "--out", tmp_path)
    assert "4 runs" not in res.stderr and "2 runs" in res.stderr


def test_messages_name_the_option_as_typed():
    with pytest.raises(ConfigError, match=r"^--test-trials: expected an integer >= 1, got 0$"):
        build_config(test_trials=0)
    with pytest.raises(ConfigError, match=r"^--mutation-rate: expected a number in \[0, 1\]"):
        build_config(ga={"mutation_rate": 2.0})
    with pytest.raises(ConfigError, match=r"^test_trials: expected"):  # the API: the field
        preset("case1", test_trials=0)
    fails("train", "--test-trials", "0", message="'--test-trials': 0 is not in the range 1<=")


def test_the_reproducing_command_line_is_made_from_the_schema():
    values = {"population": 150, "noise": False, "room_set": "paper", "elites": 10,
              "test_rooms": ("paper:1", "paper:4")}  # fmt: skip
    line = command_line(SETTINGS, values)
    assert line == "--population 150 --test-rooms paper:1,paper:4 --set paper --no-noise"
    words = ["train", *line.split()]
    config = config_from_settings({**values, "test_rooms": "paper:1,paper:4"})
    ctx = train_command.make_context("train", words[1:])
    assert config_from_settings({s.name: ctx.params[s.name] for s in SETTINGS}) == config


# --------------------------------------------------------------------------- command lines


def _params(command, line):
    """The click parameters ``aemrs COMMAND`` makes of ``line`` (its words after the command)."""
    words = shlex.split(line)
    assert words[:2] == ["aemrs", command.name], line
    return command.make_context(command.name, words[2:]).params


NON_DEFAULT = {"population": 30, "elites": 3, "partners": 4, "mutation_rate": 0.02,
               "crossover": "one-point", "scheme": "literal"}  # fmt: skip
NON_DEFAULT_FIELDS = {"trials": 2, "select": "best-ever", "steps": 300, "noise": False,
                      "noise_model": "additive", "test_trials": 3}  # fmt: skip


@pytest.mark.parametrize("room_set", ["structured", "paper"])
def test_results_reproduce_command_re_parses_to_the_same_configs(room_set):
    """``docs/results.md``'s command line, made from the schema, makes the runs it states."""
    fields = {**NON_DEFAULT_FIELDS, "room_set": room_set}
    configs = reproduce.reading_configs("centre", range(3), NON_DEFAULT, 5, fields)
    fake = _reproduce_result(configs, seeds=range(2, 5))
    line = results.reproduce_command(fake)
    assert "--seeds 3 --first-seed 2 --fitness centre --generations 5" in line
    assert ("--set" in line) == (room_set != DEFAULT_ROOM_SET)  # the default is left out
    params = _params(reproduce_command, line)
    ga, got = reproduce_fields(params)
    again = reproduce.reading_configs("centre", range(3), ga, params["generations"], got)
    assert again == configs


def _reproduce_result(configs, seeds):
    first = {c: configs[(c, 0)].replace(seed=seeds[0]) for c in (1, 2)}
    reading = rp.ReadingResult(
        fitness="centre", seeds=(), specs=(), rooms=(), scores={}, averages={}, tests={},
        distance={}, configs=first, table="", run_dirs={}, trained=0,
    )  # fmt: skip
    return rp.ReproduceResult(seeds=tuple(seeds), fitness=("centre",),
                              readings={"centre": reading}, table="", out_dir=None)  # fmt: skip


def test_the_study_rows_reproduce_command_re_parses_to_the_same_configs():
    """``cli_flags`` (the study's rows' commands) from the schema: the same runs again."""
    fields = {**NON_DEFAULT_FIELDS, "room_set": "paper"}
    line = study_plan.reproduce_command(
        Path("out"), 2, "footprint", "", study_plan.cli_flags(NON_DEFAULT, 4, fields)
    )
    params = _params(reproduce_command, line)
    ga, got = reproduce_fields(params)
    assert params["out"] == "out" and params["fitness"] == "footprint"
    want = reproduce.reading_configs("footprint", range(2), NON_DEFAULT, 4, fields)
    assert reproduce.reading_configs("footprint", range(2), ga, params["generations"], got) == want


@pytest.mark.parametrize("episodes", [72_000, 36_000, 500])
def test_the_ceiling_command_of_the_fidelity_doc_re_parses_to_the_same_run(episodes):
    """The study's ``aemrs ceiling`` line, made from the schema, makes the ceiling's runs."""
    config = ceiling_runs.run_config(
        ("paper:1",), 0, episodes=episodes, fitness="footprint", noise=False,
        noise_model="additive", steps=300, test_trials=3,
    )  # fmt: skip
    sr = SimpleNamespace(room_set="paper", base="footprint", out_dir=Path("o"),
                         ceiling=SimpleNamespace(config=config))  # fmt: skip
    plan = SimpleNamespace(ceiling_episodes=episodes, ceiling_seeds=2)
    line = fidelity._ceiling_command(sr, plan, SimpleNamespace(steps=300, test_trials=3))
    params = _params(ceiling_command, line)
    assert params["seeds"] == 2 and params["room_set"] == "paper" and params["out"] == "o/ceiling"
    keys = ("episodes", "fitness", "noise", "noise_model", "steps", "test_trials", "trials")
    again = ceiling_runs.run_config(("paper:1",), 0, **{k: params[k] for k in keys})
    assert again == config


def test_a_cma_es_spec_file_round_trips_and_plans_cma_es_runs(tmp_path):
    """``sweep.toml`` keys CMA-ES's settings by their option names, as the grid does."""
    spec_ = sweep.SweepSpec(
        settings=(("strategy", "cma-es"), ("episodes", 96), ("rooms", "1,4"), ("steps", 40)),
        grid=(("sigma0", (0.3, 0.5)),), seeds=2,
    )  # fmt: skip
    text = spec_.to_toml()
    assert (
        'strategy = "cma-es"' in text and "episodes = 96" in text and "sigma0 = [0.3, 0.5]" in text
    )
    (tmp_path / "s.toml").write_text(text)
    assert sweep.SweepSpec.from_toml(tmp_path / "s.toml") == spec_
    planned = sweep.plan(spec_)
    assert [r.key for r in planned] == [f"{s}/cma-es-s{n}" for s in ("0.3", "0.5") for n in (0, 1)]
    assert {r.config.sigma0 for r in planned} == {0.3, 0.5}
    assert all(r.config.rooms == ("paper:1", "paper:4") for r in planned)  # the default set


def test_one_strategy_option_in_a_sweep_picks_ga_random_search_or_cma_es(tmp_path):
    """train's --strategy (ga, random) and the sweep's (those and cma-es) are one option."""
    ok("sweep", "--case", "2", "--grid", "strategy=ga,random", "--seeds", "1", *TINY,
       "--test-rooms", "1", "--quiet", "--out", tmp_path / "s")  # fmt: skip
    done = {}
    for cfg_file in (tmp_path / "s").rglob(runs.CONFIG):
        doc = json.loads(cfg_file.read_text())
        done[cfg_file.parent.parent.name] = (doc["strategy"], doc["config"]["strategy"])
    assert done == {"ga": ("ga", "ga"), "random": ("random", "random")}  # cell folders
    fails("train", "--strategy", "cma-es", message="--strategy")
