"""A run started from a finished run that is its exact prefix (``--start-from``, issue 24).

Case 1 (rooms 1, 2, 3) started from a finished room-1 run of its seed and settings must be
the case-1 run trained from scratch, bit for bit: every file (the history's seconds aside),
for every ``select``, for several case-1 runs sharing one prefix, through the API, the CLI
and the executors; and every prefix that is not one is refused with nothing written.
"""

import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from aemrs import _core
from aemrs.evolve.callbacks import TrainCallback
from aemrs.evolve.options import build_config
from aemrs.experiments.executors import LocalExecutor, RayExecutor
from aemrs.experiments.executors.ray import _read_files, train_files
from aemrs.experiments.planned import PlannedRun, run_one
from aemrs.runs import files
from aemrs.runs.run_dir import config_document
from aemrs.sim.errors import ConfigError
from aemrs.training.loop import TrainInterrupted, train
from aemrs.training.prefix import FREE_SETTINGS, train_from_prefix
from clirun import SMALL_GA, fails, ok, options
from stops import StopAt

ROOM1 = Path(__file__).resolve().parents[1] / "rooms" / "paper" / "room1.toml"
SMALL = {"ga": SMALL_GA, "steps": 60, "test_trials": 2, "seed": 4}
"""The shared small settings: 24 individuals, 60-step episodes, 3 generations a room."""


def case1(**kw):
    """Case 1 (paper rooms 1, 2, 3 x 3 generations) with the small settings."""
    return build_config(**({"case": 1, "generations": 3} | SMALL | kw))


def room1(**kw):
    """Its prefix: room 1 x 3 (case 2's room), tested in room 1 only, another select."""
    return build_config(**({"case": 2, "generations": 3, "test_rooms": "1"} | SMALL | kw))


def strip(history):
    return [{k: v for k, v in row.items() if k != "seconds"} for row in history]


def snapshot(folder):
    root = Path(folder)
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def assert_same_run(got, want):
    """The same run: every file bit for bit, the history's seconds aside."""
    names = set(snapshot(want))
    assert set(snapshot(got)) == names
    for name in names - {files.HISTORY, files.CHECKPOINT}:
        assert (got / name).read_bytes() == (want / name).read_bytes(), name
    a, b = (
        files.load_checkpoint(got / files.CHECKPOINT),
        files.load_checkpoint(want / files.CHECKPOINT),
    )
    assert a[0] == b[0] and set(a[1]) == set(b[1])
    for key in a[1]:
        np.testing.assert_array_equal(a[1][key], b[1][key], err_msg=key)
    assert strip(files.read_history(got / files.HISTORY)) == strip(
        files.read_history(want / files.HISTORY)
    )


@pytest.fixture(scope="module")
def prefix(tmp_path_factory):
    out = tmp_path_factory.mktemp("prefix") / "room1"
    train(room1(), out_dir=out)
    return out


@pytest.mark.parametrize("select", ["last", "best-ever", "best-of-run", "retest"])
def test_case1_from_its_room1_prefix_is_case1_from_scratch(prefix, tmp_path, select):
    config = case1(select=select)
    scratch = train(config, out_dir=tmp_path / "scratch")
    before = snapshot(prefix)
    got = train_from_prefix(config, tmp_path / "from", prefix)
    assert got.resumed_from == 3  # started at generation 3, not 0
    assert_same_run(tmp_path / "from", tmp_path / "scratch")
    np.testing.assert_array_equal(got.best_genome, scratch.best_genome)
    assert (got.best_fitness, got.best_generation) == (
        scratch.best_fitness,
        scratch.best_generation,
    )
    # the prefix's rows, its own wall times with them: not trained again
    rows = files.read_history(tmp_path / "from" / files.HISTORY)[:3]
    assert rows == files.read_history(prefix / files.HISTORY)
    assert snapshot(prefix) == before  # the prefix is left as it was


def test_a_random_search_continues_from_its_prefix_exactly(tmp_path):
    config = case1(strategy="random")
    train(room1(strategy="random"), out_dir=tmp_path / "prefix")
    train(config, out_dir=tmp_path / "scratch")
    train_from_prefix(config, tmp_path / "from", tmp_path / "prefix")
    assert (tmp_path / "from" / "generations.csv").is_file()
    assert_same_run(tmp_path / "from", tmp_path / "scratch")


def test_two_case1_runs_with_other_rooms_2_and_3_share_one_prefix(prefix, tmp_path):
    """One of them names room 1 by a file of the same content: its labels are its own."""
    shutil.copy(ROOM1, tmp_path / "first.toml")
    other = build_config(schedule=f"{tmp_path / 'first.toml'}:3,structured:4:3,structured:5:3",
                         case=None, **SMALL)  # fmt: skip
    for name, config in (("paper", case1()), ("other", other)):
        train(config, out_dir=tmp_path / f"{name}-scratch")
        train_from_prefix(config, tmp_path / f"{name}-from", prefix)
        assert_same_run(tmp_path / f"{name}-from", tmp_path / f"{name}-scratch")
    labels = [r["room"] for r in files.read_history(tmp_path / "other-from" / files.HISTORY)]
    assert labels[:3] == ["first.toml"] * 3 and labels[3] != labels[6]
    a = files.read_history(tmp_path / "paper-from" / files.HISTORY)
    b = files.read_history(tmp_path / "other-from" / files.HISTORY)
    assert strip(a[:3]) != strip(b[:3])  # the labels differ
    assert [r["best"] for r in a[:3]] == [r["best"] for r in b[:3]]
    assert [r["best"] for r in a[3:]] != [r["best"] for r in b[3:]]


class StopAtStart(TrainCallback):
    """Ctrl-C before the first generation the run trains (the loaded state is saved)."""

    def on_start(self, config, *, resumed_from) -> None:
        raise KeyboardInterrupt


def test_a_started_run_is_the_run_interrupted_there_and_resumes_exactly(prefix, tmp_path):
    config = case1(select="best-of-run")
    whole = tmp_path / "whole"
    train(config, out_dir=whole)
    cut = tmp_path / "cut"  # scratch, Ctrl-C once generation 2 (room 1's last) is saved
    with pytest.raises(TrainInterrupted):
        train(config, out_dir=cut, callbacks=[StopAt(2)])
    out = tmp_path / "from"
    with pytest.raises(TrainInterrupted):
        train_from_prefix(config, out, prefix, callbacks=[StopAtStart()])
    assert_same_run(out, cut)  # written as the interrupted run would look
    with pytest.raises(TrainInterrupted):  # on into room 2, interrupted again
        train(None, out_dir=out, resume=True, callbacks=[StopAt(4)])
    assert train(None, out_dir=out, resume=True).resumed_from == 5
    assert_same_run(out, whole)


@pytest.mark.parametrize("select", ["last", "best-ever"])
def test_case2_from_the_same_prefix_is_case2_from_scratch(prefix, tmp_path, select):
    """Room 1 x 3 is the head of case 2's one stage (room 1 x 9): its best so far runs on."""
    config = room1(generations=9, test_rooms="1,2,3,4,5,6", select=select)
    assert len(config.schedule) == 1 and config.case == 2
    train(config, out_dir=tmp_path / "scratch")
    assert train_from_prefix(config, tmp_path / "from", prefix).resumed_from == 3
    assert_same_run(tmp_path / "from", tmp_path / "scratch")
    rows = files.read_history(tmp_path / "from" / files.HISTORY)
    assert rows[3]["best_so_far"] >= rows[2]["best_so_far"]  # not restarted at generation 3


def test_other_episode_settings_continue_exactly_too(tmp_path):
    """Two trials a generation, the footprint reading, slides and actuator noise."""
    other = {"trials": 2, "fitness": "footprint", "contacts": "slide", "actuator_noise": 0.05,
             "noise_model": "multiplicative", "ga": {**SMALL_GA, "scheme": "literal"}}  # fmt: skip
    train(room1(**other), out_dir=tmp_path / "prefix")
    config = case1(**other, select="retest")
    train(config, out_dir=tmp_path / "scratch")
    train_from_prefix(config, tmp_path / "from", tmp_path / "prefix")
    assert_same_run(tmp_path / "from", tmp_path / "scratch")


def test_a_prefix_may_stop_inside_its_last_stage(tmp_path):
    train(room1(generations=2), out_dir=tmp_path / "prefix")
    config = case1(select="best-ever")
    train(config, out_dir=tmp_path / "scratch")
    assert train_from_prefix(config, tmp_path / "from", tmp_path / "prefix").resumed_from == 2
    assert_same_run(tmp_path / "from", tmp_path / "scratch")


def test_a_prefix_as_long_as_the_run_hands_on_and_tests_only(prefix, tmp_path):
    config = build_config(schedule="1:3", test_rooms="1,2", select="best-of-run", **SMALL)
    assert config.generations == 3 and config.case is None
    train(config, out_dir=tmp_path / "scratch")
    assert train_from_prefix(config, tmp_path / "from", prefix).resumed_from == 3
    assert_same_run(tmp_path / "from", tmp_path / "scratch")


def test_only_the_hand_on_and_test_settings_may_differ():
    assert set(FREE_SETTINGS) == {"select", "test_rooms", "test_trials", "case"}


# --------------------------------------------------------------------------- refused


@pytest.fixture(scope="module")
def others(tmp_path_factory):
    """Runs that are not prefixes of ``case1()``, by name."""
    root = tmp_path_factory.mktemp("others")
    made = {
        "seed": room1(seed=5),
        "population": room1(ga={**SMALL_GA, "population": 30}),
        "steps": room1(steps=50),
        "room": room1(room="structured:1"),
        "generations": room1(generations=4),
        "short": build_config(schedule="1:2,2:3", **SMALL),
        "longer": case1(),
        "random": room1(strategy="random"),
    }
    for name, config in made.items():
        train(config, out_dir=root / name)
    with pytest.raises(TrainInterrupted):
        train(room1(), out_dir=root / "unfinished", callbacks=[StopAt(1)])
    shutil.copytree(root / "longer", root / "tampered")
    return root


def _tamper(run):
    """The last history row's mean changed (its best and the checkpoint agree)."""
    rows = files.read_history(run / files.HISTORY)
    rows[-1]["mean"] += 1e-9
    files.write_history(run / files.HISTORY, rows)


REFUSED = [
    ("seed", case1(), "its seed 5 differs from this run's 4"),
    ("population", case1(), "its population 30 differs from this run's 24"),
    ("steps", case1(), "its steps 50 differs from this run's 60"),
    ("room", case1(), "its stage 1 room structured:1 (content key"),
    ("generations", case1(), "its stage 1 trains 4 generations, this run's stage 1 3 (longer"),
    ("short", case1(), "its stage 1 trains 2 generations, this run's stage 1 3 (only its last"),
    ("unfinished", case1(), "not finished"),
    (
        "longer",
        build_config(schedule="1:3,2:3", **SMALL),
        "its schedule has 3 stages, this run's 2",
    ),
    ("random", case1(), "its strategy 'random' differs from this run's 'ga'"),
    ("missing", case1(), "not an aemrs run directory"),
]


@pytest.mark.parametrize(("name", "config", "message"), REFUSED, ids=[r[0] for r in REFUSED])
def test_a_run_that_is_not_a_prefix_is_refused_with_nothing_written(others, tmp_path, name,
                                                                     config, message):  # fmt: skip
    before = snapshot(others)
    with pytest.raises(
        ConfigError, match=rf"^start_from {re.escape(str(others / name))}.*{re.escape(message)}"
    ) as exc:
        train_from_prefix(config, tmp_path / "out", others / name)
    assert "\n" not in str(exc.value)
    assert not (tmp_path / "out").exists()
    assert snapshot(others) == before


def test_a_prefix_whose_last_generation_does_not_evaluate_so_is_refused(others, tmp_path):
    run = others / "tampered"
    config = build_config(schedule="1:3,2:3,3:3,4:3", **SMALL)
    train_from_prefix(config, tmp_path / "good", others / "longer")  # untampered: accepted
    _tamper(run)
    with pytest.raises(ConfigError, match="its last generation \\(8\\) evaluates to mean"):
        train_from_prefix(config, tmp_path / "out", run)
    assert not (tmp_path / "out").exists()


def test_cmaes_runs_are_neither_prefixes_nor_started_from_one(prefix, tmp_path):
    pytest.importorskip("cma")
    from aemrs.evolve.cma import CmaConfig

    cma = CmaConfig(rooms=("paper:1",), test_rooms=("paper:1",), episodes=48, popsize=8,
                    steps=40, test_trials=2, seed=4)  # fmt: skip
    train(cma, out_dir=tmp_path / "cma")
    with pytest.raises(ConfigError, match="a cma-es run; only a GA or random-search run"):
        train_from_prefix(case1(), tmp_path / "out", tmp_path / "cma")
    with pytest.raises(ConfigError, match="a cma-es run cannot start from a prefix"):
        train_from_prefix(cma, tmp_path / "out", prefix)
    assert not (tmp_path / "out").exists()


def test_an_existing_run_folder_is_not_started_again(prefix, tmp_path):
    (tmp_path / "out").mkdir()
    files.write_json(tmp_path / "out" / files.CONFIG, {})
    with pytest.raises(ConfigError, match="already holds a run"):
        train_from_prefix(case1(), tmp_path / "out", prefix)


# --------------------------------------------------------------------------- the CLI

ARGS = [*options(**SMALL_GA, generations=3, steps=60, test_trials=2, seed=4), "--quiet"]


def test_train_start_from_on_the_command_line(tmp_path):
    ok("train", "--case", "2", *ARGS, "--test-rooms", "1", "--out", tmp_path / "p")
    scratch = ok("train", "--case", "1", *ARGS, "--out", tmp_path / "s")
    got = ok("train", "--case", "1", *ARGS, "--out", tmp_path / "c", "--start-from", tmp_path / "p")
    assert got.stdout == scratch.stdout
    assert_same_run(tmp_path / "c", tmp_path / "s")
    fails("train", "--case", "1", *ARGS, "--trials", "2", "--out", tmp_path / "x",
          "--start-from", tmp_path / "p",
          message=f"--start-from {tmp_path / 'p'}: its trials 1 differs")  # fmt: skip
    fails("train", "--resume", tmp_path / "c", "--start-from", tmp_path / "p",
          message="drop --start-from")  # fmt: skip
    fails("train", "--case", "1", *ARGS, "--out", tmp_path / "x", "--start-from",
          tmp_path / "nothing", message="--start-from")  # fmt: skip
    assert not (tmp_path / "x").exists()


# --------------------------------------------------------------------------- executors


def _planned(key, config, start_from=None):
    return PlannedRun(key=key, cell=(), experiment="case1", seed=config.seed, config=config,
                      start_from=start_from)  # fmt: skip


def test_planned_runs_start_from_their_prefix_on_the_local_executor(tmp_path):
    other = build_config(schedule="1:3,structured:4:3,structured:5:3", **SMALL)
    sweep = tmp_path / "sweep"
    prefix = _planned("room1", room1())
    dependants = [_planned("a", case1(), "room1"), _planned("b", other, "room1")]
    with pytest.raises(ConfigError, match="not an aemrs run directory"):  # prefix not run
        list(LocalExecutor(jobs=1).run(dependants, sweep))
    assert list(LocalExecutor(jobs=1).run([prefix], sweep)) == [prefix]
    done = list(LocalExecutor(jobs=2).run(dependants, sweep))  # as each ends: any order
    assert sorted(done, key=lambda r: r.key) == dependants
    for run in dependants:
        train(run.config, out_dir=tmp_path / "scratch" / run.key)
        assert_same_run(sweep / run.key, tmp_path / "scratch" / run.key)
    before = snapshot(sweep / "a")  # finished: kept as it is
    assert run_one(case1(), sweep / "a", start_from=sweep / "room1") is False
    assert snapshot(sweep / "a") == before


def test_a_ray_task_starts_from_the_prefix_files_it_is_sent(prefix, tmp_path):
    config = case1(select="retest")
    train(config, out_dir=tmp_path / "scratch")
    got = train_files(config_document(config), {}, threads=1, model_version=_core.MODEL_VERSION,
                      prefix_files=_read_files(prefix))  # fmt: skip
    (tmp_path / "from").mkdir()
    for name, data in got.items():
        (tmp_path / "from" / name).write_bytes(data)
    assert_same_run(tmp_path / "from", tmp_path / "scratch")


def test_the_ray_executor_checks_every_prefix_before_it_starts_ray(others, tmp_path, monkeypatch):
    def no_ray(self):
        raise AssertionError("Ray started")

    monkeypatch.setattr(RayExecutor, "_start", no_ray)
    sweep = tmp_path / "sweep"
    shutil.copytree(others / "unfinished", sweep / "room1")
    with pytest.raises(ConfigError, match=r"start_from .*room1: not finished"):
        list(RayExecutor().run([_planned("a", case1(), "room1")], sweep))
    assert not (sweep / "a").exists()


@pytest.fixture(scope="module")
def ray_local():
    ray = pytest.importorskip("ray")
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    if ray.is_initialized():  # pragma: no cover
        ray.shutdown()
    ray.init(address="local", num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1",
             log_to_driver=False, configure_logging=False)  # fmt: skip
    yield ray
    ray.shutdown()


def test_planned_runs_start_from_their_prefix_on_ray(ray_local, prefix, tmp_path):
    sweep = tmp_path / "sweep"
    shutil.copytree(prefix, sweep / "room1")
    run = _planned("a", case1(select="best-of-run"), "room1")
    assert list(RayExecutor().run([run], sweep)) == [run]
    train(run.config, out_dir=tmp_path / "scratch")
    assert_same_run(sweep / "a", tmp_path / "scratch")
