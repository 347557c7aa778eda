"""The settings schema (evolve/schema.py, evolve/options.py): each run setting declared once,
and every place that names it (option, grid key, config.json key, help, messages) from it."""

import dataclasses
import re

import click
import pytest

from aemrs import runs
from aemrs.cli import cli, train_command
from aemrs.evolve.cma import CmaConfig
from aemrs.evolve.config import GAConfig, TrainConfig, preset
from aemrs.evolve.options import SETTINGS, build_config, config_from_settings
from aemrs.evolve.schema import command_line, field_settings
from aemrs.experiments import spec, sweep
from aemrs.sim.errors import ConfigError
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
    "trials": (0, "an integer >= 1"),
    "contacts": ("x", "one of stop, slide"), "sensor_range": (0, "a number in (0, 1000]"),
    "start_heading": ("x", "one of fixed, random"), "actuator_noise": (2, "a number in [0, 1]"),
}  # fmt: skip
"""A bad value of each checked CmaConfig setting and what its message expects."""


def test_a_cma_config_is_its_declared_settings_checked_and_keyed_from_them():
    settings = field_settings(CmaConfig, "cma")
    names = [s.name for s in settings]
    assert names == [f.name for f in dataclasses.fields(CmaConfig)]  # every field declared
    assert all(s.flag is None and not s.sweep and s.target == "cma" for s in settings)
    config = CmaConfig()
    assert list(config.to_dict()) == names  # config.json's keys, in the declared order
    assert {s.name: s.default for s in settings if s.kind != "text"} == {
        n: getattr(config, n) for n in names if n not in ("rooms", "test_rooms")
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
    "mutation_rate": "0.02",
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
        kind = next(s.kind for s in SETTINGS if s.name == name)
        out[name] = {"int": int, "float": float}.get(kind, lambda x: x)(v)
    return out


@pytest.mark.parametrize(
    "args",
    [
        ("train", "--case", "1", "--case", "2"),
        ("train", "--test-rooms", "1", "--test-rooms", "2"),
        ("train", "--noise", "--no-noise"),
        ("reproduce", "--seeds", "2", "--seeds", "3"),
        ("sweep", "--population", "12", "--population", "14"),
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
