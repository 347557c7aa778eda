"""Comparing runs: the elite mean in history.csv, `aemrs figures RUN [RUN ...]`, `aemrs compare`."""

import numpy as np

from aemrs import runs
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.training.loop import train


def _small(seed=0, **ga):
    return TrainConfig(
        schedule=(Stage(room="structured:1", generations=3),),
        ga=GAConfig(**({"population": 24, "elites": 2, "partners": 5} | ga)),
        seed=seed, steps=60, test_rooms=("structured:1",), test_trials=2,
    )  # fmt: skip


def test_history_holds_the_elite_mean_between_the_mean_and_the_best(tmp_path):
    result = train(_small(), out_dir=tmp_path / "run")
    rows = runs.read_history(tmp_path / "run" / runs.HISTORY)
    assert rows == result.history and len(rows) == 3
    for row in rows:
        assert row["mean"] <= row["elite_mean"] <= row["best"]
    assert any(row["mean"] < row["elite_mean"] < row["best"] for row in rows)


def test_with_one_elite_the_elite_mean_is_the_best(tmp_path):
    result = train(_small(elites=1, partners=5), out_dir=tmp_path / "run")
    assert [r["elite_mean"] for r in result.history] == [r["best"] for r in result.history]


def test_a_history_from_before_the_column_reads_with_nan_elite_means(tmp_path):
    path = tmp_path / runs.HISTORY
    path.write_text(
        "generation,room,best,mean,worst,best_so_far,seconds\n0,Room 1,0.5,0.2,0.0,0.5,0.1\n"
    )
    (row,) = runs.read_history(path)
    assert np.isnan(row["elite_mean"]) and row["best"] == 0.5
