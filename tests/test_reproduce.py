"""``reproduce``: the statistics and a tiny end-to-end comparison."""

import csv
import json
import math

import numpy as np
import pytest
from scipy import stats

import aemrs
from aemrs import runs
from aemrs.experiments import reproduce as rp
from aemrs.scoring.trials import test_baseline
from aemrs.sim import seeding
from aemrs.sim.model import DEFAULT_NOISE_MODEL
from aemrs.sim.rooms import load_room, room_id
from clirun import TINY as TINY_RUN
from clirun import TINY_GA, fails, ok, options

TINY = [*TINY_RUN, "--quiet"]
TINY_FIELDS = {"generations": 2, "steps": 60, "test_trials": 2}  # TINY's, for the API


def test_mean_ci_matches_t_tables():
    # half-width = t_{0.975, n-1} * sd / sqrt(n); t_{0.975, 4} = 2.776445105 (tables)
    values = [1.0, 2.0, 3.0, 4.0, 5.5]
    mean, half = rp.mean_ci(values)
    sd = np.std(values, ddof=1)
    assert mean == pytest.approx(3.1)
    assert half == pytest.approx(2.776445105 * sd / math.sqrt(5), rel=1e-9)
    assert half == pytest.approx(stats.t.ppf(0.975, 4) * stats.sem(values), rel=1e-12)
    assert math.isnan(rp.mean_ci([2.0])[1]) and rp.mean_ci([2.0])[0] == 2.0


def test_paired_t_test_known_values():
    # differences 0.5, 0.1, 1.0, -0.2, 0.5: mean 0.38, sd 0.4550..., t = 1.8676, df 4
    t, one, two = rp.paired_t_test([1, 2, 3, 4, 5.5], [0.5, 1.9, 2, 4.2, 5])
    assert t == pytest.approx(1.8676, abs=1e-4)
    assert two == pytest.approx(0.13521, abs=1e-4)  # R: t.test(paired=TRUE)
    assert one == pytest.approx(two / 2)
    t2, one2, two2 = rp.paired_t_test([0.5, 1.9, 2, 4.2, 5], [1, 2, 3, 4, 5.5])
    assert (t2, two2) == pytest.approx((-t, two)) and one2 == pytest.approx(1 - two / 2)


def test_paired_t_test_edge_cases():
    assert all(math.isnan(x) for x in rp.paired_t_test([1.0], [0.0]))
    assert rp.paired_t_test([2, 3], [1, 2]) == (math.inf, 0.0, 0.0)
    assert rp.paired_t_test([1, 2], [2, 3]) == (-math.inf, 1.0, 0.0)
    assert rp.paired_t_test([1, 2], [1, 2]) == (0.0, 0.5, 1.0)


def test_parse_fitness():
    assert rp.parse_fitness("both") == aemrs.FITNESS_RULES
    assert rp.parse_fitness("centre") == ("centre",)
    with pytest.raises(aemrs.ConfigError, match="fitness"):
        rp.parse_fitness("area")
    with pytest.raises(aemrs.ConfigError, match="twice"):
        rp.parse_fitness(["centre", "centre"])


def test_reproduce_small(tmp_path):
    seen = []

    def callbacks(fitness, case, seed):
        seen.append((fitness, case, seed))
        return ()

    result = rp.reproduce(
        [3, 5],
        out_dir=tmp_path,
        fitness="centre",
        ga=TINY_GA,
        **TINY_FIELDS,
        callbacks=callbacks,
    )
    assert seen == [("centre", 1, 3), ("centre", 2, 3), ("centre", 1, 5), ("centre", 2, 5)]
    assert result.seeds == (3, 5) and result.fitness == ("centre",)
    r = result.readings["centre"]
    assert len(r.rooms) == 6 and r.trained == 4
    assert set(r.scores) == {"case1", "case2", *aemrs.BASELINES}
    for name, per_room in r.scores.items():
        for label, values in per_room.items():
            assert len(values) == 2 and all(0 <= v <= 100 for v in values), (name, label)
    # the case scores are the runs' own tables, and the runs use the reading
    run_dir = tmp_path / "centre" / "case1-s5"
    run = aemrs.train(None, out_dir=run_dir, resume=True)
    assert run.config.fitness == "centre"
    assert r.rooms == tuple(room_id(aemrs.Room.bundled(n)) for n in range(1, 7))
    assert r.names == {room_id(aemrs.Room.bundled(n)): f"Room {n}" for n in range(1, 7)}
    assert r.scores["case1"][r.rooms[3]][1] == run.tests[3].mean_pct
    # baselines follow the seeding contract, under the same reading
    room = aemrs.Room.bundled(2)
    b = aemrs.BASELINES.index("bouncer")
    s = seeding.baseline_seed(3, b, room)
    fits = [
        aemrs.rollout_baseline(
            "bouncer",
            room,
            steps=60,
            seed=s,
            index=j,
            fitness="centre",
            noise_model=DEFAULT_NOISE_MODEL,
        ).fitness
        for j in range(2)
    ]
    assert r.scores["bouncer"][room_id(room)][0] == pytest.approx(100 * np.mean(fits))
    for key in (rp.AVERAGE, rp.UNSEEN):
        _, one, two = r.tests[key]
        assert 0 <= one <= 1 and 0 <= two <= 1
    # the distance to the paper: mean over the rooms of |mean across seeds - paper|
    paper = aemrs.scoring.paper.PAPER_TABLE
    want = np.mean(
        [abs(np.mean(r.scores["case2"][r.rooms[n - 1]]) - paper[2][n]) for n in range(1, 7)]
    )
    assert r.distance[2] == pytest.approx(want)
    assert "± " in result.table and "paper case 1" in result.table and "rooms 4-6" in result.table
    rows = list(csv.DictReader((tmp_path / "reproduce.csv").open()))
    assert len(rows) == (2 + len(aemrs.BASELINES)) * 6 * 2
    assert {row["fitness"] for row in rows} == {"centre"}
    assert (tmp_path / "reproduce.md").read_text() == result.table
    settings = json.loads((tmp_path / "reproduce.json").read_text())
    assert settings["seeds"] == [3, 5] and settings["aemrs_version"] == aemrs.__version__
    assert settings["fitness"] == ["centre"]
    cases = settings["readings"]["centre"]
    assert cases["case1"]["case"] == 1 and cases["case2"]["case"] == 2
    assert cases["case1"]["fitness"] == "centre"
    assert cases["case1"]["ga"]["population"] == cases["case2"]["ga"]["population"] == 12
    # a finished run is reused as it is: no training, no test, no file rewritten
    history = run_dir / runs.HISTORY
    before = {p.name: p.stat().st_mtime_ns for p in run_dir.iterdir()}
    again = rp.reproduce([3, 5], out_dir=tmp_path, fitness="centre", ga=TINY_GA, **TINY_FIELDS)
    assert again.readings["centre"].trained == 0
    assert again.readings["centre"].scores == r.scores
    assert {p.name: p.stat().st_mtime_ns for p in run_dir.iterdir()} == before
    assert history.exists()


def _csv_scores(path):
    """fitness -> controller -> room -> [per-seed values, in seed order]."""
    out = {}
    for row in csv.DictReader(path.open()):
        per = out.setdefault(row["fitness"], {}).setdefault(row["controller"], {})
        per.setdefault(row["room"], []).append((int(row["seed"]), float(row["exploration_pct"])))
    return {
        f: {c: {room: [v for _, v in sorted(vs)] for room, vs in rooms.items()}
            for c, rooms in ctrl.items()}
        for f, ctrl in out.items()
    }  # fmt: skip


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "rep"
    args = ["reproduce", "--seeds", "2", "--fitness", "both", "--out", str(out), *TINY]
    return out, ok(*args)


def test_reproduce_both_readings_through_the_cli(both):
    out, result = both
    assert sorted(p.name for p in out.iterdir()) == [
        "centre", "footprint", "reproduce.csv", "reproduce.json", "reproduce.md",
    ]  # fmt: skip
    for reading in aemrs.FITNESS_RULES:
        assert sorted(p.name for p in (out / reading).iterdir()) == [
            "case1-s0", "case1-s1", "case2-s0", "case2-s1",
        ]  # fmt: skip
        config = json.loads((out / reading / "case2-s1" / runs.CONFIG).read_text())["config"]
        assert config["fitness"] == reading and config["seed"] == 1
    md = (out / "reproduce.md").read_text()
    assert md == result.stdout
    assert "## Fitness reading: footprint" in md and "## Fitness reading: centre" in md
    assert md.count("| rooms 4-6 |") == 2 and md.count("rooms 4-6 (trained on by neither") == 2
    assert md.count("Mean |ours - paper|") == 2
    scores = _csv_scores(out / "reproduce.csv")
    assert set(scores) == {"footprint", "centre"}
    settings = json.loads((out / "reproduce.json").read_text())
    assert set(settings["readings"]) == {"footprint", "centre"}


def test_reproduce_p_values_match_scipy_on_the_csv(both):
    out, _ = both
    scores = _csv_scores(out / "reproduce.csv")
    md = (out / "reproduce.md").read_text()
    for reading, per in scores.items():
        section = md.split(f"## Fitness reading: {reading}")[1].split("## Fitness reading")[0]
        avg = {c: np.mean([per[c][f"Room {n}"] for n in range(1, 7)], axis=0) for c in per}
        unseen = {c: np.mean([per[c][f"Room {n}"] for n in (4, 5, 6)], axis=0) for c in per}
        for label, values in (("the six test rooms", avg), ("rooms 4-6", unseen)):
            one = stats.ttest_rel(values["case1"], values["case2"], alternative="greater")
            two = stats.ttest_rel(values["case1"], values["case2"])
            line = next(ln for ln in section.splitlines() if f"average over {label}" in ln)
            assert f"paired t = {one.statistic:.3g}," in line, line
            assert f"one-sided p = {rp.fmt_p(one.pvalue)}," in line, line
            assert f"two-sided p = {rp.fmt_p(two.pvalue)} " in line, line
        # the per-room p column and the CIs
        for n in range(1, 7):
            row = next(ln for ln in section.splitlines() if ln.startswith(f"| Room {n} |"))
            cells = [c.strip() for c in row.strip("|").split("|")]
            a, b = per["case1"][f"Room {n}"], per["case2"][f"Room {n}"]
            p = stats.ttest_rel(a, b, alternative="greater").pvalue
            if not np.all(np.subtract(a, b) == a[0] - b[0]):
                assert cells[-1] == rp.fmt_p(p)
            mean, half = np.mean(a), stats.t.ppf(0.975, 1) * stats.sem(a)
            assert cells[1] == f"{mean:.1f} ± {half:.1f}"


def test_reproduce_bad_options_exit_2(tmp_path):
    for args, message in (
        (["--fitness", "area"], "area"),
        (["--population", "1"], "population"),
        (["--elites", "20", "--population", "12"], "elites"),
        (["--seeds", "0"], "--seeds"),
    ):
        fails("reproduce", "--out", tmp_path / "r", "--quiet", *args, message=message)


def test_first_seed_gives_the_seeds_from_there(tmp_path):
    out = tmp_path / "rep"
    res = ok("reproduce", "--seeds", "1", "--first-seed", "2", "--fitness", "centre", "--noise",
             *TINY, "--out", out)  # fmt: skip
    assert sorted(p.name for p in (out / "centre").iterdir()) == ["case1-s2", "case2-s2"]
    assert "| Room 6 |" in res.stdout
    train = ok("train", "--case", "2", "--seed", "2", "--fitness", "centre", *TINY,
               "--out", tmp_path / "t")  # fmt: skip
    assert (out / "centre" / "case2-s2" / runs.TABLE_MD).read_text() == train.stdout


def test_reproduce_passes_its_train_options_to_both_cases(tmp_path):
    given = ["--mutation-rate", "0.05", "--no-noise", "--noise-model", "additive",
             "--trials", "2", "--crossover", "one-point", "--scheme", "literal",
             "--select", "best-ever"]  # fmt: skip
    out = tmp_path / "rep"
    ok("reproduce", "--seeds", "1", "--fitness", "footprint", *TINY, *given, "--out", out)
    cases = json.loads((out / "reproduce.json").read_text())["readings"]["footprint"]
    for case in ("case1", "case2"):
        assert cases[case]["ga"]["mutation_rate"] == 0.05
        assert (cases[case]["noise"], cases[case]["noise_model"]) == (False, "additive")
        assert cases[case]["trials"] == 2 and cases[case]["select"] == "best-ever"
        assert (cases[case]["ga"]["crossover"], cases[case]["ga"]["scheme"]) == (
            "one-point", "literal",
        )  # fmt: skip
    again = ok("reproduce", "--seeds", "1", "--fitness", "footprint", *TINY, *given, "--threads",
               "1", "--out", tmp_path / "rep1")  # fmt: skip
    assert again.stdout == (out / "reproduce.md").read_text()  # threads change nothing
    train = ok("train", "--case", "1", "--seed", "0", "--fitness", "footprint", *TINY, *given,
               "--out", tmp_path / "t")  # fmt: skip
    assert (out / "footprint" / "case1-s0" / runs.TABLE_MD).read_text() == train.stdout


def test_reproduce_gives_case_2_the_generations_of_case_1_in_total(tmp_path):
    # the paper's equal budgets: case 1 is 3 rooms x N, case 2 one room x 3N
    args = options(**TINY_GA, generations=3, steps=60, test_trials=2)
    out = tmp_path / "rep"
    ok("reproduce", "--seeds", "1", "--fitness", "centre", *args, "--quiet", "--out", out)
    c1, c2 = (runs.read_run_config(out / "centre" / f"case{c}-s0") for c in (1, 2))
    assert [s.generations for s in c1.schedule] == [3, 3, 3] and c1.generations == 9
    assert [s.generations for s in c2.schedule] == [9] and c2.generations == 9
    assert len(runs.read_history(out / "centre" / "case2-s0" / runs.HISTORY)) == 9
    help_text = " ".join(ok("reproduce", "--help").output.split())
    assert "case 2, in one room, trains 3 times as many, the same budget" in help_text


def test_sweep_gives_a_case_2_run_three_times_the_generations(tmp_path):
    settings = options(**TINY_GA, steps=40, test_trials=1, test_rooms="1")
    ok("sweep", "--case", "1", "--case", "2", "--generations", "2", *settings, "--quiet",
       "--out", tmp_path)  # fmt: skip
    assert runs.read_run_config(tmp_path / "case1-s0").generations == 6
    assert runs.read_run_config(tmp_path / "case2-s0").generations == 6
    # a one-room run that is no case keeps its generations (as `aemrs train` does)
    ok("sweep", "--room", "4", "--generations", "2", *settings, "--quiet", "--out", tmp_path / "r")
    assert runs.read_run_config(tmp_path / "r" / "run-s0").generations == 2


def test_reproduce_strategy_random_runs_the_control_in_both_cases(tmp_path):
    out = tmp_path / "rep"
    ok("reproduce", "--seeds", "1", "--fitness", "centre", *TINY, "--strategy", "random",
       "--out", out)  # fmt: skip
    for case in (1, 2):
        cfg = runs.read_run_config(out / "centre" / f"case{case}-s0")
        assert cfg.strategy == "random" and cfg.select == "best-of-run"
    c1, c2 = (runs.read_run_config(out / "centre" / f"case{c}-s0") for c in (1, 2))
    assert c1.generations == c2.generations  # the GA's equal budgets


def test_reproduce_model_options_reach_both_cases_and_the_baselines(tmp_path):
    given = ["--contacts", "slide", "--sensor-range", "80", "--start-heading", "random",
             "--actuator-noise", "0.02"]  # fmt: skip
    ok("reproduce", "--seeds", "1", "--fitness", "centre", *TINY, *given, "--out", tmp_path / "o")
    for case in (1, 2):
        cfg = runs.read_run_config(tmp_path / "o" / "centre" / f"case{case}-s0")
        assert (cfg.contacts, cfg.sensor_range, cfg.start_heading, cfg.actuator_noise) == (
            "slide", 80.0, "random", 0.02,
        )  # fmt: skip
    rows = list(csv.DictReader((tmp_path / "o" / "reproduce.csv").open()))
    got = {(r["controller"], r["room_key"]): float(r["exploration_pct"]) for r in rows}
    template = runs.read_run_config(tmp_path / "o" / "centre" / "case1-s0")
    for name in aemrs.BASELINES:  # scored under the run's model, its options included
        for t in test_baseline(name, template.test_rooms, trials=template.test_trials, seed=0,
                               **template.episode_kwargs):  # fmt: skip
            assert got[(name, room_id(load_room(t.spec)))] == t.mean_pct, (name, t.spec)
