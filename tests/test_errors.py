"""One error tree: every error a user can cause is an ``aemrs.AemrsError`` naming its cause.

The walk calls every public entry point (what ``aemrs`` re-exports, the gym environments, a
sweep spec, the CLI commands) with one bad value of one argument at a time and checks the
exception's type (an ``AemrsError`` subclass, also a ``ValueError``) and that its message
names the argument (or the file). The CLI's user errors are one ``Error:`` line, exit 2.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import aemrs
import aemrs.envs.explore
from aemrs.experiments import sweep
from aemrs.scoring.trials import test_baseline
from aemrs.sim import seeding
from clirun import fails, invoke

ROOM = aemrs.Room.bundled(1)
GENOME = np.zeros(aemrs.GENOME_SIZE)
SMALL = aemrs.preset("case2").replace(
    schedule=(aemrs.Stage(room="1", generations=1),),
    ga=aemrs.GAConfig(population=12, elites=2, partners=3),
    steps=20,
    test_rooms=("1",),
    test_trials=1,
)


def _test(**bad: Any) -> Any:
    """``aemrs.test_genome`` with good arguments but ``bad``."""
    kw: dict[str, Any] = {"genome": GENOME, "rooms": ["1"], "trials": 1, "seed": 0} | bad
    return aemrs.test_genome(kw.pop("genome"), kw.pop("rooms"), **kw)


def _bad_genome_file(tmp: Path) -> Path:
    path = tmp / "bad.json"
    path.write_text(json.dumps({"format": "aemrs-genome", "version": 1, "genome": [1.0]}))
    return path


# (what is called, the argument it names in its message)
CALLS: list[tuple[str, Callable[[Path], Any], str]] = [
    # the core's functions and classes, re-exported from aemrs
    ("Room.bundled", lambda t: aemrs.Room.bundled(7), "bundled"),
    ("Room.load", lambda t: aemrs.Room.load(t / "missing.toml"), "missing.toml"),
    ("Room.from_toml", lambda t: aemrs.Room.from_toml("walls = 3", source="mine"), "mine"),
    ("Room.max_zones_for fitness", lambda t: ROOM.max_zones_for("x"), "fitness"),
    ("Room.zone_map fitness", lambda t: ROOM.zone_map("x"), "fitness"),
    ("sense pose", lambda t: aemrs.sense(ROOM, (0, 0)), "pose"),
    ("sense seed", lambda t: aemrs.sense(ROOM, ROOM.start, seed=-1), "seed"),
    ("sense noise_model", lambda t: aemrs.sense(ROOM, ROOM.start, noise_model="x"), "noise_model"),
    ("rollout genome", lambda t: aemrs.rollout(GENOME[:5], ROOM), "genome"),
    ("rollout steps", lambda t: aemrs.rollout(GENOME, ROOM, steps=0), "steps"),
    ("rollout seed", lambda t: aemrs.rollout(GENOME, ROOM, seed=-1), "seed"),
    ("rollout index", lambda t: aemrs.rollout(GENOME, ROOM, index=-1), "index"),
    ("rollout noise_model", lambda t: aemrs.rollout(GENOME, ROOM, noise_model="x"), "noise_model"),
    ("rollout fitness", lambda t: aemrs.rollout(GENOME, ROOM, fitness="x"), "fitness"),
    ("rollout_actions actions", lambda t: aemrs.rollout_actions([4], ROOM), "actions"),
    ("rollout_actions start", lambda t: aemrs.rollout_actions([0], ROOM, start=(0, 0, 0)), "start"),
    ("rollout_actions fitness", lambda t: aemrs.rollout_actions([0], ROOM, fitness="x"), "fitness"),
    ("rollout_baseline name", lambda t: aemrs.rollout_baseline("x", ROOM), "baseline"),
    ("rollout_baseline seed", lambda t: aemrs.rollout_baseline("random", ROOM, seed=-1), "seed"),
    ("evaluate genomes", lambda t: aemrs.evaluate(np.zeros((2, 5)), ROOM), "genomes"),
    ("evaluate steps", lambda t: aemrs.evaluate(np.zeros((2, 57)), ROOM, steps=0), "steps"),
    ("evaluate seed", lambda t: aemrs.evaluate(np.zeros((2, 57)), ROOM, seed=-1), "seed"),
    ("evaluate threads", lambda t: aemrs.evaluate(np.zeros((2, 57)), ROOM, threads=0), "threads"),
    ("evaluate fitness", lambda t: aemrs.evaluate(np.zeros((2, 57)), ROOM, fitness="x"), "fitness"),
    ("Batch room_index", lambda t: aemrs.Batch([ROOM], [1]), "room_index"),
    ("Batch steps", lambda t: aemrs.Batch([ROOM], [0], steps=0), "steps"),
    ("Batch threads", lambda t: aemrs.Batch([ROOM], [0], threads=0), "threads"),
    ("Batch fitness", lambda t: aemrs.Batch([ROOM], [0], fitness="x"), "fitness"),
    ("Batch noise_model", lambda t: aemrs.Batch([ROOM], [0], noise_model="x"), "noise_model"),
    ("Batch.reset env", lambda t: aemrs.Batch([ROOM], [0]).reset([(5, 0, 0)]), "environment 5"),
    ("Batch.reset seed", lambda t: aemrs.Batch([ROOM], [0]).reset([(0, -1, 0)]), "seed"),
    ("Batch.zone_map env", lambda t: aemrs.Batch([ROOM], [0]).zone_map(3), "env"),
    # the Python API re-exported from aemrs
    ("load_genome file", lambda t: aemrs.load_genome(t / "missing.json"), "missing.json"),
    ("load_genome genome", lambda t: aemrs.load_genome(_bad_genome_file(t)), "genome"),
    ("parse_schedule", lambda t: aemrs.parse_schedule("1"), "schedule"),
    ("parse_schedule room", lambda t: aemrs.parse_schedule("9:1"), "room 9"),
    ("preset name", lambda t: aemrs.preset("case3"), "preset"),
    ("preset override", lambda t: aemrs.preset("case1", bogus=1), "bogus"),
    ("preset seed", lambda t: aemrs.preset("case1", seed=-1), "seed"),
    ("Stage room", lambda t: aemrs.Stage(room="", generations=1), "room"),
    ("Stage generations", lambda t: aemrs.Stage(room="1", generations=0), "generations"),
    *[
        (f"GAConfig {k}", lambda t, k=k, v=v: aemrs.GAConfig(**{k: v}), k)
        for k, v in {
            "population": 1,
            "elites": 0,
            "partners": -1,
            "crossover": "x",
            "scheme": "x",
            "mutation_rate": 2.0,
            "init_range": 0.0,
        }.items()
    ],
    *[
        (f"TrainConfig {k}", lambda t, k=k, v=v: SMALL.replace(**{k: v}), k)
        for k, v in {
            "schedule": (),
            "ga": 1,
            "seed": -1,
            "trials": 0,
            "select": "x",
            "steps": 0,
            "noise": "x",
            "noise_model": "x",
            "fitness": "x",
            "test_rooms": (),
            "test_trials": 0,
            "case": 3,
        }.items()
    ],
    ("TrainConfig.from_dict", lambda t: aemrs.TrainConfig.from_dict({"schedule": 1}), "schedule"),
    ("train config", lambda t: aemrs.train("case1"), "config"),
    ("train None without resume", lambda t: aemrs.train(None, out_dir=t / "run"), "config"),
    ("train resume", lambda t: aemrs.train(None, resume=True), "resume"),
    ("train out_dir", lambda t: aemrs.train(None, out_dir=t, resume=True), "config.json"),
    ("train threads", lambda t: aemrs.train(SMALL, out_dir=t / "r", threads=0), "threads"),
    ("train callbacks", lambda t: aemrs.train(SMALL, out_dir=t / "r", callbacks=[1]), "callbacks"),
    (
        "train checkpoint_seconds",
        lambda t: aemrs.train(SMALL, out_dir=t / "r", checkpoint_seconds="x"),
        "checkpoint_seconds",
    ),
    ("test_genome genome", lambda t: _test(genome=GENOME[:3]), "genome"),
    ("test_genome rooms", lambda t: _test(rooms=["9"]), "room 9"),
    ("test_genome trials", lambda t: _test(trials=0), "trials"),
    ("test_genome trials<0", lambda t: _test(trials=-1), "trials"),
    ("test_genome seed", lambda t: _test(seed=-1), "seed"),
    ("test_genome steps", lambda t: _test(steps=0), "steps"),
    ("test_genome case", lambda t: _test(case=7), "case"),
    ("test_baseline name", lambda t: test_baseline("x", ["1"], trials=1, seed=0), "baseline"),
    # seeding, the gym environments, a sweep spec
    ("check_seed", lambda t: seeding.check_seed(-1), "seed"),
    ("derive", lambda t: seeding.derive(0, -3), "stream key"),
    ("ExploreEnv room", lambda t: aemrs.envs.explore.ExploreEnv(room=7), "bundled"),
    ("ExploreEnv fitness", lambda t: aemrs.envs.explore.ExploreEnv(fitness="x"), "fitness"),
    ("ExploreEnv max_steps", lambda t: aemrs.envs.explore.ExploreEnv(max_steps=0), "max_steps"),
    (
        "ExploreEnv noise_model",
        lambda t: aemrs.envs.explore.ExploreEnv(noise_model="x"),
        "noise_model",
    ),
    (
        "ExploreEnv render_mode",
        lambda t: aemrs.envs.explore.ExploreEnv(render_mode="human"),
        "render_mode",
    ),
    ("ExploreEnv.reset seed", lambda t: aemrs.envs.explore.ExploreEnv().reset(seed=-1), "seed"),
    (
        "ExploreEnv.reset sim_seed",
        lambda t: aemrs.envs.explore.ExploreEnv().reset(options={"sim_seed": -1}),
        "sim_seed",
    ),
    ("ExploreEnv.step action", lambda t: _reset(aemrs.envs.explore.ExploreEnv()).step(7), "action"),
    (
        "ExploreVectorEnv num_envs",
        lambda t: aemrs.envs.explore.ExploreVectorEnv(num_envs=0),
        "num_envs",
    ),
    (
        "ExploreVectorEnv max_steps",
        lambda t: aemrs.envs.explore.ExploreVectorEnv(max_steps=0),
        "max_steps",
    ),
    (
        "ExploreVectorEnv threads",
        lambda t: aemrs.envs.explore.ExploreVectorEnv(threads=0),
        "threads",
    ),
    (
        "ExploreVectorEnv.reset seed",
        lambda t: aemrs.envs.explore.ExploreVectorEnv().reset(seed=-1),
        "seed",
    ),
    ("SweepSpec seeds", lambda t: sweep.SweepSpec(seeds=0), "seeds"),
    ("SweepSpec setting", lambda t: sweep.SweepSpec(settings=(("bogus", 1),)), "bogus"),
    ("SweepSpec grid", lambda t: sweep.SweepSpec(grid=(("population", ()),)), "population"),
    ("SweepSpec case", lambda t: sweep.SweepSpec(cases=(3,)), "case"),
    (
        "sweep value",
        lambda t: sweep.plan(sweep.SweepSpec(settings=(("mutation_rate", 2.0),))),
        "--mutation-rate: expected",
    ),
]


def _reset(env):
    env.reset(seed=0)
    return env


@pytest.mark.parametrize(
    ("call", "name"), [(c, n) for _, c, n in CALLS], ids=[i for i, _, _ in CALLS]
)
def test_every_public_entry_point_raises_an_aemrs_error_naming_the_argument(tmp_path, call, name):
    with pytest.raises(aemrs.AemrsError) as info:
        call(tmp_path)
    assert isinstance(info.value, ValueError)  # the tree's errors are ValueErrors too
    message = str(info.value)
    assert name in message, message
    assert "\n" not in message.strip(), message  # one line
    assert not (tmp_path / "r").exists() and not (tmp_path / "run").exists()  # nothing written


def test_check_seed_raises_an_aemrs_error_that_is_a_value_error():
    with pytest.raises(aemrs.ArgumentError, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        seeding.check_seed(2**64)
    with pytest.raises(aemrs.ArgumentError, match="options\\['index'\\]"):
        seeding.check_seed(-1, name="options['index']")


def test_explore_env_reset_with_a_negative_seed_raises_an_aemrs_error():
    with pytest.raises(aemrs.AemrsError, match="seed"):
        aemrs.envs.explore.ExploreEnv().reset(seed=-1)


def test_train_none_without_resume_is_a_clear_config_error(tmp_path):
    with pytest.raises(aemrs.ConfigError, match=r"config: expected a TrainConfig.*resume"):
        aemrs.train(None, out_dir=tmp_path / "run")
    assert not (tmp_path / "run").exists()


# --------------------------------------------------------------------------- the CLI


def _genome(tmp: Path) -> Path:
    path = tmp / "best.json"
    doc = aemrs.runs.genome_document(GENOME, fitness=0.0, generation=0, seed=0, config={})
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (lambda t: ["replay", _bad_genome_file(t), "--rerun", t / "x.rrd"], "field 'genome'"),
        (lambda t: ["replay", _genome(t), "--room", "9", "--rerun", t / "x.rrd"], "room 9"),
        (
            lambda t: ["replay", _genome(t), "--room", t / "no.toml", "--rerun", t / "x.rrd"],
            "no.toml",
        ),
        (lambda t: ["figures", t], "config.json"),
    ],
    ids=["replay genome", "replay room", "replay room file", "figures run dir"],
)
def test_replay_and_figures_give_the_one_line_error_of_the_other_commands(tmp_path, args, message):
    """Exit 2 and exactly one line ``Error: ...`` (no usage text, no traceback)."""
    result = fails(*args(tmp_path), message=message)
    assert result.stderr.splitlines() == [result.stderr.strip()], result.stderr
    assert not result.stderr.startswith("Usage:")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["train", "--population", "1", "--out", "{t}/r"], "population"),
        (["train", "--test-rooms", "9", "--out", "{t}/r"], "room 9"),
        (["train", "--schedule", "1", "--out", "{t}/r"], "schedule"),
        (["train", "--resume", "{t}"], "config.json"),
        (["eval", "{t}/missing.json"], "missing.json"),
        (["eval", "{t}/bad.json"], "genome"),
        (["rooms", "show", "9"], "room 9"),
        (["reproduce", "--seeds", "1", "--population", "1", "--out", "{t}/r"], "population"),
        (["sweep", "--grid", "bogus=1", "--out", "{t}/r"], "bogus"),
        (["sweep", "--mutation-rate", "2", "--out", "{t}/r"], "'--mutation-rate'"),
        (["results", "{t}"], "reproduce.json"),
        (["study", "--population", "1", "--out", "{t}/r", "--doc", "{t}/d.md"], "population"),
    ],
    ids=lambda v: v if isinstance(v, str) else " ".join(v[:2]),
)
def test_every_command_gives_one_line_naming_the_bad_value(tmp_path, args, message):
    _bad_genome_file(tmp_path)
    result = fails(*(a.format(t=tmp_path) for a in args), message=message)
    assert result.stderr.splitlines() == [result.stderr.strip()], result.stderr
    assert not (tmp_path / "r").exists()


def test_a_click_option_of_the_wrong_type_is_a_usage_error_exit_2():
    result = invoke("replay", "--trial", "-1", "x.json")
    assert result.exit_code == 2 and "Traceback" not in result.output
