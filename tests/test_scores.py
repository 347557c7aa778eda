"""The score table: GA and CMA-ES run folders read into one run x room table, with seconds."""

import csv

import pytest

from aemrs import runs
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.scoring.scores import read_scores, score_table
from aemrs.sim.errors import ConfigError
from aemrs.sim.rooms import load_room, room_id
from aemrs.training import cmaes
from aemrs.training.loop import TrainInterrupted, train
from stops import StopAt

ROOMS = ("structured:1", "structured:2", "structured:1")
"""Two test rooms, one named twice: one content key, two rows."""


def _config(generations=2):
    return TrainConfig(
        schedule=(Stage(room="structured:1", generations=generations),),
        ga=GAConfig(population=12, elites=2, partners=3),
        seed=0, steps=40, test_rooms=ROOMS, test_trials=2,
    )  # fmt: skip


def _table(run):
    with open(run / runs.TABLE_CSV, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def ga_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("scores") / "ga"
    train(_config(), out_dir=out)
    return out


def test_a_ga_run_reads_as_one_row_per_test_room(ga_run):
    got = read_scores(ga_run)
    table = _table(ga_run)
    assert got.finished and got.settings["seed"] == 0
    assert [(s.spec, s.mean_pct, s.std_pct, s.trials) for s in got.scores] == [
        (r["spec"], float(r["mean_pct"]), float(r["std_pct"]), 2) for r in table
    ]
    assert [s.room for s in got.scores] == [room_id(load_room(s)) for s in ROOMS]
    assert [s.label for s in got.scores] == [r["room"] for r in table]
    assert got.by_spec() == {r["spec"]: float(r["mean_pct"]) for r in table}
    assert list(got.by_key()) == [room_id(load_room(s)) for s in ROOMS[:2]]
    history = runs.read_history(ga_run / runs.HISTORY)
    assert got.seconds == sum(r["seconds"] for r in history) > 0


def test_an_unfinished_run_has_settings_and_seconds_but_no_scores(tmp_path):
    with pytest.raises(TrainInterrupted):
        train(_config(generations=3), out_dir=tmp_path / "r", callbacks=[StopAt(1)])
    got = read_scores(tmp_path / "r")
    assert got.scores is None and not got.finished and got.seconds > 0
    with pytest.raises(ConfigError, match="has not finished"):
        got.by_spec()
    assert score_table([tmp_path / "r"]).rows == ()


def test_a_cma_es_run_reads_in_the_same_table_as_a_ga_run(ga_run, tmp_path):
    config = cmaes.CmaConfig(
        rooms=("structured:1",), episodes=48, popsize=8, steps=40, test_rooms=ROOMS[:2],
        test_trials=1,
    )  # fmt: skip
    run = cmaes.run(config, out_dir=tmp_path / "cma")
    table = score_table([ga_run, tmp_path / "cma"])
    assert [s.run for s in table.rows] == [ga_run] * 3 + [tmp_path / "cma"] * 2
    assert read_scores(tmp_path / "cma").by_spec() == run.scores
    assert table.seconds == pytest.approx(sum(r.seconds for r in table.runs))
    assert table.runs[1].settings["episodes"] == 48


def test_a_table_that_disagrees_with_the_settings_is_refused(ga_run, tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in (runs.CONFIG, runs.BEST, runs.HISTORY):
        (bad / name).write_bytes((ga_run / name).read_bytes())
    lines = (ga_run / runs.TABLE_CSV).read_text().splitlines()
    (bad / runs.TABLE_CSV).write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(ConfigError, match="expected rooms"):
        read_scores(bad)
    with pytest.raises(ConfigError, match="no run folder"):
        read_scores(tmp_path)
