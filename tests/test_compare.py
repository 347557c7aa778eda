"""Comparing runs: the elite mean in history.csv, `aemrs figures RUN [RUN ...]`, `aemrs compare`."""

import csv

import numpy as np
import pytest
from scipy import stats as scipy_stats

from aemrs import runs
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.experiments import compare
from aemrs.scoring import collect
from aemrs.training.loop import TrainInterrupted, train
from clirun import TINY, fails, ok
from stops import StopAt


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


# --------------------------------------------------------------------------- several runs


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A sweep of 2 cells x 3 seeds (seed 3 of one cell interrupted), and a run of seed 5."""
    root = tmp_path_factory.mktemp("compare")
    ok("sweep", "--case", "1", "--seeds", "3", "--grid", "crossover=uniform,one-point",
       *TINY, "--out", root / "sweep", "--quiet")  # fmt: skip
    config = _small(seed=3).replace(
        schedule=tuple(Stage(room=f"structured:{n}", generations=2) for n in (1, 2, 3))
    )
    with pytest.raises(TrainInterrupted):
        train(config, out_dir=root / "sweep" / "uniform" / "case1-s3", callbacks=[StopAt(2)])
    ok("train", "--case", "1", *TINY, "--crossover", "one-point", "--seed", "5", "--quiet",
       "--out", root / "other" / "case1-s5")  # fmt: skip
    return root


def _table(run):
    with open(run / runs.TABLE_CSV, newline="") as fh:
        return {r["spec"]: float(r["mean_pct"]) for r in csv.DictReader(fh)}


def test_read_runs_finds_every_run_below_a_folder_and_groups_seeds(made):
    records = collect.read_runs([made / "sweep"])
    assert [r.path.relative_to(made / "sweep").as_posix() for r in records] == [
        "one-point/case1-s0", "one-point/case1-s1", "one-point/case1-s2",
        "uniform/case1-s0", "uniform/case1-s1", "uniform/case1-s2", "uniform/case1-s3",
    ]  # fmt: skip
    groups = compare.group(records)
    assert [len(v) for v in groups.values()] == [3, 4]
    cut = records[-1]
    assert not cut.finished and len(cut.history) == 3 and cut.status.startswith("interrupted")
    assert all(r.finished for r in records[:-1])


def test_the_overlay_mean_and_band_are_the_runs_mean_and_t_interval(made):
    records = collect.read_runs([made / "sweep" / "one-point"])
    (g,) = compare.fitness_groups(records)
    elite = np.array([[row["elite_mean"] for row in r.history] for r in records])
    np.testing.assert_allclose(g.mean["elite_mean"], elite.mean(axis=0), rtol=1e-12)
    half = scipy_stats.t.ppf(0.975, 2) * elite.std(axis=0, ddof=1) / np.sqrt(3)
    np.testing.assert_allclose(g.half["elite_mean"], half, rtol=1e-9)
    assert compare.stages(records) == [(0, "Room 1"), (2, "Room 2"), (4, "Room 3")]


def test_an_interrupted_run_counts_to_its_last_generation_only(made):
    records = collect.read_runs([made / "sweep" / "uniform"])
    (g,) = compare.fitness_groups(records)
    cut = [r for r in g.runs if r.interrupted]
    assert len(cut) == 1 and cut[0].generation.tolist() == [0, 1, 2]
    best = np.array([[row["best"] for row in r.history] for r in records if r.finished])
    at3 = np.mean([*best[:, 2], records[-1].history[2]["best"]])
    np.testing.assert_allclose(g.mean["best"][2], at3, rtol=1e-12)  # 4 runs at generation 2
    np.testing.assert_allclose(g.mean["best"][3], best[:, 3].mean(), rtol=1e-12)  # 3 after it
    rooms, (bars,) = compare.room_bars(records)
    assert bars.values.shape == (3, 7) and rooms[-1] == "average"  # the finished three


def test_figures_of_a_sweep_folder_as_a_user_runs_it(made, tmp_path):
    res = ok("figures", made / "sweep", "--out", tmp_path / "f")
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == [
        compare.COMPARE_FITNESS, compare.COMPARE_ROOMS]  # fmt: skip
    for name in (compare.COMPARE_FITNESS, compare.COMPARE_ROOMS):
        assert (tmp_path / "f" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"wrote {tmp_path / 'f' / name}" in res.output
    two = ok("figures", made / "sweep" / "uniform", made / "other", "--out", tmp_path / "g")
    assert two.output.count("wrote ") == 2


def test_figures_of_several_runs_need_an_out_folder(made, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = fails("figures", made / "sweep" / "uniform", made / "other",
                message="--out DIR: where the figures of several runs go")  # fmt: skip
    assert res.stdout == "" and list(tmp_path.iterdir()) == []


def test_figures_of_an_interrupted_run_draw_its_fitness_and_say_so(made, tmp_path):
    res = ok("figures", made / "sweep" / "uniform" / "case1-s3", "--out", tmp_path / "f")
    assert [p.name for p in (tmp_path / "f").iterdir()] == ["fitness.png"]
    assert res.output.strip() == f"wrote {tmp_path / 'f' / 'fitness.png'}"


def test_compare_pairs_the_seeds_and_matches_scipy(made):
    a, b = made / "sweep" / "uniform", made / "sweep" / "one-point"
    out = ok("compare", a, b).output
    assert f"A: {a}: 3 finished runs (seeds 0, 1, 2)" in out
    assert f"{a}: 1 interrupted run(s) left out" in out
    xa = [_table(a / f"case1-s{s}") for s in range(3)]
    xb = [_table(b / f"case1-s{s}") for s in range(3)]
    va, vb = [t["paper:4"] for t in xa], [t["paper:4"] for t in xb]
    t, p = scipy_stats.ttest_rel(va, vb)
    row = next(ln for ln in out.splitlines() if ln.startswith("| Room 4 |"))
    assert f"{np.mean(va) - np.mean(vb):+.1f}" in row
    assert f"paired t = {t:.3g} (n = 3 seeds)" in row and row.endswith(f"| {p:.2g} |")


def test_compare_uses_welch_when_the_seeds_differ(made):
    a, b = made / "sweep" / "uniform", made / "sweep" / "one-point"
    out = ok("compare", a, made / "other").output
    assert "No test: a t-test needs at least 2 seeds per side, got 3 and 1." in out
    side_b = collect.read_runs([b / "case1-s1", b / "case1-s2"])  # seeds 1, 2 against 0, 1, 2
    text = compare.compare_table(("A", collect.read_runs([a])), ("B", side_b))
    va = [_table(a / f"case1-s{s}")["paper:1"] for s in range(3)]
    vb = [_table(b / f"case1-s{s}")["paper:1"] for s in (1, 2)]
    t, p = scipy_stats.ttest_ind(va, vb, equal_var=False)
    row = next(ln for ln in text.splitlines() if ln.startswith("| Room 1 |"))
    assert f"Welch t = {t:.3g} (3 and 2 runs)" in row and row.endswith(f"| {p:.2g} |")


def test_compare_refuses_a_side_without_a_finished_run(made):
    fails("compare", made / "sweep" / "uniform" / "case1-s3", made / "other",
          message="no finished run to compare")  # fmt: skip
    fails("compare", made / "sweep", made / "nowhere", message="'RUN_B'")


def test_eval_takes_a_run_folder(made):
    run = made / "other" / "case1-s5"
    assert ok("eval", run).output == ok("eval", run / runs.BEST).output
    assert ok("eval", run).output == (run / runs.TABLE_MD).read_text()
    fails("eval", made / "sweep" / "uniform" / "case1-s3", message="no best.json")


def test_saved_in_lists_every_file_of_the_run(tmp_path):
    res = ok("train", "--case", "2", *TINY, "--quiet", "--out", tmp_path / "r")
    line = next(ln for ln in res.stderr.splitlines() if ln.startswith("Saved in"))
    listed = line.split(": ", 1)[1].split(", ")
    assert listed == sorted(p.name for p in (tmp_path / "r").iterdir())
    assert {"config.json", "history.csv", "best.json", "table.csv", "table.md"} <= set(listed)
