"""Every ``aemrs`` command through click's runner, error paths included."""

import json

import numpy as np
import pytest

import aemrs
from aemrs import runs
from aemrs.evolve.options import build_config
from aemrs.scoring.table import format_table
from aemrs.scoring.trials import test_genome
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.sim.rooms import bundled_spec
from clirun import SMALL_GA, fails, invoke, ok, options
from test_cli_coverage import commands, flags

SMALL = [*options(**SMALL_GA, steps=120, test_rooms="1,2", test_trials=2), "--quiet"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    # 10 generations of 1000 steps: a controller whose test depends on the sensor noise (in
    # the paper set's open rooms 1 and 2, 300 steps were too few for a noise-free run to differ)
    settings = options(**SMALL_GA, steps=1000, test_rooms="1,2", test_trials=2)
    result = ok("train", "--case", "2", "--generations", "10", "--seed", "4", "--out", out,
                *settings, "--quiet")  # fmt: skip
    return out, result


def test_version_and_help():
    assert aemrs.__version__ in ok("--version").output
    for cmd in ("train", "eval", "rooms", "reproduce", "study", "rooms list", "rooms show",
                "rooms validate"):  # fmt: skip
        assert "Usage:" in ok(*cmd.split(), "--help").output
    # every option is listed in its command's help (test_cli_coverage: and run by a test)
    for name, cmd in commands().items():
        shown = ok(*name.split(), "--help").output
        assert all(flag in shown for flag in flags(cmd)), name


def test_train_writes_the_run(trained):
    out, result = trained
    assert "| Room 1 |" in result.stdout and "paper case 2" in result.stdout
    # the table says which rooms, reading and noise it used (the defaults here)
    assert "Rooms of the paper set, fitness reading centre, additive-all sensor noise." in (
        result.stderr
    )
    assert {p.name for p in out.iterdir()} >= {runs.CONFIG, runs.HISTORY, runs.BEST}
    assert len(runs.read_history(out / runs.HISTORY)) == 10
    cfg = json.loads((out / runs.CONFIG).read_text())["config"]
    assert cfg["ga"]["population"] == 24 and cfg["case"] == 2 and cfg["seed"] == 4


def test_resume_cli_matches_and_rejects_options(trained, tmp_path):
    out, first = trained
    again = ok("train", "--resume", out, "--quiet")
    assert again.stdout == first.stdout
    fails("train", "--resume", out, "--population", "30", message="drop --population")
    fails("train", "--case", "2", "--out", out, *SMALL, message="already holds a run")


def test_default_out_dir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = ["train", "--room", "3", "--generations", "1", *SMALL]
    ok(*args)
    ok(*args)
    assert (tmp_path / "runs" / "run-s0" / runs.BEST).exists()
    assert (tmp_path / "runs" / "run-s0-2" / runs.BEST).exists()


def test_eval_reproduces_the_table(trained, tmp_path):
    out, _ = trained
    table = (out / runs.TABLE_MD).read_text()
    res = ok("eval", out / runs.BEST, "--rooms", "1,2", "--trials", "2", "--out", tmp_path)
    assert res.stdout == table == (tmp_path / runs.TABLE_MD).read_text()
    settings = json.loads((tmp_path / "eval.json").read_text())
    genome, doc = runs.load_genome(out / runs.BEST)
    assert settings["genome"] == genome.tolist() and settings["seed"] == doc["seed"] == 4
    assert settings["rooms"] == [bundled_spec(1), bundled_spec(2)] and settings["trials"] == 2
    res = ok("eval", out / runs.BEST, "--rooms", "6", "--trials", "3", "--seed", "1")
    assert "| Room 6 |" in res.stdout and "3 trials" in res.stdout


# the run of `trained`: case 2, seed 4, test rooms 1 and 2, 2 trials, 1000 steps, the defaults
RUN_TEST = {"trials": 2, "seed": 4, "steps": 1000, "noise": True,
            "noise_model": DEFAULT_NOISE_MODEL, "fitness": DEFAULT_FITNESS, "case": 2}  # fmt: skip


@pytest.mark.parametrize(
    ("given", "changed"),
    [
        (["--steps", "60"], {"steps": 60}),
        (["--no-noise"], {"noise": False}),
        (["--noise-model", "additive"], {"noise_model": "additive"}),
        (["--noise-model", "multiplicative"], {"noise_model": "multiplicative"}),
        (["--fitness", "footprint"], {"fitness": "footprint"}),
        (["--seed", "5"], {"seed": 5}),
        (["--trials", "3"], {"trials": 3}),
    ],
)
def test_an_eval_option_scores_as_the_api_does_with_that_setting(trained, tmp_path, given, changed):
    out, _ = trained
    genome, _ = runs.load_genome(out / runs.BEST)
    res = ok("eval", out / runs.BEST, *given, "--out", tmp_path)
    tests = test_genome(genome, [bundled_spec(1), bundled_spec(2)], **(RUN_TEST | changed))
    assert res.stdout == format_table(tests, case=2)
    csv_of = runs.TABLE_CSV
    assert (tmp_path / csv_of).read_text() != (out / csv_of).read_text()  # the option mattered
    settings = json.loads((tmp_path / "eval.json").read_text())
    for key, value in changed.items():
        assert settings[key] == value, key


def test_eval_noise_threads_and_repeated_rooms_keep_the_runs_table(trained):
    out, _ = trained
    table = (out / runs.TABLE_MD).read_text()
    same = [
        ["--noise"],
        ["--threads", "1"],
        ["--threads", "3"],
        ["--rooms", "1", "--rooms", "2"],
        ["--noise-model", DEFAULT_NOISE_MODEL, "--fitness", DEFAULT_FITNESS, "--steps", "1000"],
    ]
    for given in same:
        assert ok("eval", out / runs.BEST, *given).stdout == table, given
    # repeated --rooms are the rooms in the order given, like one comma list
    swapped = ok("eval", out / runs.BEST, "--rooms", "2", "--rooms", "1").stdout
    assert swapped == ok("eval", out / runs.BEST, "--rooms", "2,1").stdout != table
    rows = [ln.split("|")[1].strip() for ln in swapped.splitlines()[2:]]
    assert rows == ["Room 2", "Room 1", "average"]


def test_eval_errors(trained, tmp_path):
    out, _ = trained
    fails("eval", tmp_path / "nope.json", message="nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    fails("eval", bad, message="bad.json: not valid JSON")
    doc = json.loads((out / runs.BEST).read_text())
    bad.write_text(json.dumps(doc | {"genome": doc["genome"][:5]}))
    fails("eval", bad, message="field 'genome': expected a list of 57 numbers, got 5 items")
    bad.write_text(json.dumps(doc | {"format": "pickle"}))
    fails("eval", bad, message="field 'format'")
    fails("eval", out / runs.BEST, "--rooms", "8", message="bundled rooms are 1..6")
    fails("eval", out / runs.BEST, "--trials", "0", message="--trials")


def test_train_errors(tmp_path):
    o = ["--out", tmp_path / "x", *SMALL]
    fails("train", "--schedule", "1:5,2", *o, message="--schedule entry 2")
    fails("train", "--schedule", "9:5", *o, message="bundled rooms are 1..6")
    fails("train", "--room", "missing.toml", *o, message="missing.toml")
    fails("train", "--case", "3", *o, message="--case")
    fails("train", "--case", "1", "--room", "2", *o, message="--schedule instead")
    fails("train", *o, "--population", "1", message="population")
    fails("train", *o, "--mutation-rate", "2", message="'--mutation-rate'")
    fails("train", *o, "--seed", "-1", message="--seed")
    fails("train", *o, "--threads", "0", message="--threads")
    fails("train", "--resume", tmp_path / "none", message="--resume")
    fails("train", "--resume", tmp_path, message="not an aemrs run directory")
    fails("train", "--bogus", message="No such option")
    assert not (tmp_path / "x").exists()


def test_rooms_commands(tmp_path):
    listed = ok("rooms", "list").stdout
    # every set's six rooms, named SET:N
    assert len(listed.splitlines()) == 1 + 6 * len(aemrs.ROOM_SETS)
    for room_set in aemrs.ROOM_SETS:
        for n in range(1, 7):
            assert f"{room_set}:{n} " in listed
    only = ok("rooms", "list", "--set", "paper").stdout.splitlines()
    assert len(only) == 7 and all(line.startswith("paper:") for line in only[1:])
    assert aemrs.Room.bundled(3, "paper").name in only[3]
    fails("rooms", "list", "--set", "nope", message="--set")
    shown = ok("rooms", "show", "paper:2").stdout.splitlines()
    assert shown[0].startswith(aemrs.Room.bundled(2, "paper").name) and "(paper:2)" in shown[0]
    # regression: long room names pushed the number columns out of line
    assert len({len(line) for line in listed.splitlines()}) == 1, listed
    # Z_max under the default reading (1000 steps) first, the other reading's beside it
    header, row4 = listed.splitlines()[0].split(), listed.splitlines()[4].split()
    four = aemrs.Room.bundled(4)
    assert header[-6:] == ["Z_max", "centre", "Z_max", "footprint", "centre", "zones"]
    assert aemrs.DEFAULT_FITNESS == "centre"  # the column order above
    assert row4[-3:] == [str(n) for n in (four.max_zones_for(), four.max_zones, four.centre_zones)]
    shown = ok("rooms", "show", "2").stdout.splitlines()
    two = aemrs.Room.bundled(2)
    assert two.name in shown[0]
    assert shown[2].startswith(f"Z_max {two.max_zones_for()} under centre (1000 steps")
    assert f"; {two.max_zones} under footprint" in shown[2]
    grid = shown[-50:]
    assert all(len(line) == 50 for line in grid)
    assert sum(line.count(".") for line in grid) == two.centre_zones  # the centre reading's map
    toml = ok("rooms", "show", "3", "--toml").stdout
    good = tmp_path / "good.toml"
    good.write_text(toml)
    assert aemrs.Room.load(good).max_zones == aemrs.Room.bundled(3).max_zones
    assert aemrs.Room.bundled(3).name in ok("rooms", "show", good).stdout
    assert f"ok: {good}" in ok("rooms", "validate", good).stdout
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    res = invoke("rooms", "validate", good, bad)
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert f"ok: {good}" in res.stdout and "bad.toml" in res.stderr
    fails("rooms", "show", "7", message="bundled rooms are numbered 1..6")
    fails("rooms", "show", bad, message="bad.toml")
    fails("rooms", "validate", tmp_path / "missing.toml", message="missing.toml")


def test_reproduce_command(tmp_path):
    out = tmp_path / "rep"
    args = ["reproduce", "--seeds", "2", "--generations", "1", "--population", "24",
            "--elites", "2", "--partners", "5", "--steps", "80", "--test-trials", "2",
            "--out", out, "--quiet"]  # fmt: skip
    res = ok(*args)
    assert "| Room 6 |" in res.stdout and "wall-follower" in res.stdout
    assert "paired t" in res.stdout
    assert sorted(p.name for p in out.iterdir()) == [
        "centre", "footprint", "reproduce.csv", "reproduce.json", "reproduce.md",
    ]  # fmt: skip
    assert sorted(p.name for p in (out / "centre").iterdir()) == [
        "case1-s0", "case1-s1", "case2-s0", "case2-s1",
    ]  # fmt: skip
    assert ok(*args).stdout == res.stdout  # finished runs are reused, same table
    args[args.index("--population") + 1] = "30"
    fails(*args, message="other settings")


def test_genome_round_trip_through_best_json(trained):
    # best.json holds exactly the genome training handed on, bit for bit, with its fitness
    out, _ = trained
    genome, doc = runs.load_genome(out / runs.BEST)
    config = build_config(case=2, generations=10, seed=4, ga=SMALL_GA, steps=1000,
                          test_rooms="1,2", test_trials=2)  # fmt: skip
    result = aemrs.train(config)  # the same run in memory
    assert genome.dtype == np.float64 and genome.tobytes() == result.best_genome.tobytes()
    assert doc["fitness"] == result.best_fitness and doc["generation"] == result.best_generation
    assert doc["seed"] == 4 and doc["config"] == config.to_dict()


def test_any_genome_round_trips_through_a_genome_file_bit_for_bit(tmp_path):
    rng = np.random.default_rng(2024)
    edge = np.array([0.0, -0.0, 5e-324, -5e-324, 1e-310, 1.7976931348623157e308, 1 / 3, -0.1])
    for i in range(50):
        genome = rng.uniform(-1, 1, aemrs.GENOME_SIZE) * 10.0 ** rng.integers(-300, 300)
        genome[: edge.size] = np.roll(edge, i)
        path = tmp_path / f"g{i}.json"
        doc = runs.genome_document(genome, fitness=0.5, generation=3, seed=2**64 - 1, config={})
        runs.write_json(path, doc)
        back, read = runs.load_genome(path)
        assert back.tobytes() == genome.tobytes() and read["seed"] == 2**64 - 1


def test_train_eval_replay_under_the_centre_reading(tmp_path):
    out = tmp_path / "centre"
    res = ok("train", "--case", "2", "--generations", "2", "--fitness", "centre",
              "--noise-model", "additive", "--out", out, *SMALL)  # fmt: skip
    cfg = json.loads((out / runs.CONFIG).read_text())["config"]
    assert cfg["fitness"] == "centre" and cfg["noise_model"] == "additive"
    table = (out / runs.TABLE_MD).read_text()
    assert res.stdout == table
    # eval takes the reading and noise model from the genome's run: the same table
    again = ok("eval", out / runs.BEST, "--rooms", "1,2", "--trials", "2", "--out", tmp_path)
    assert again.stdout == table
    settings = json.loads((tmp_path / "eval.json").read_text())
    assert settings["fitness"] == "centre" and settings["noise_model"] == "additive"
    # ...and scoring it under the other reading gives other numbers
    other = ok("eval", out / runs.BEST, "--rooms", "1,2", "--trials", "2", "--fitness",
                "footprint")  # fmt: skip
    assert other.stdout != table
    fails("train", "--fitness", "area", "--out", tmp_path / "x", message="'area'")


def test_eval_with_no_options_reproduces_the_runs_table(trained, tmp_path):
    out, _ = trained
    table_md = (out / runs.TABLE_MD).read_text()
    table_csv = (out / runs.TABLE_CSV).read_text()
    res = ok("eval", out / runs.BEST, "--out", tmp_path / "e")
    assert res.stdout == table_md  # the run's test rooms (1, 2), 2 trials, its seed and steps
    assert (tmp_path / "e" / runs.TABLE_CSV).read_text() == table_csv
    # one room of the run: the same row as in the run's table, not room 1's stream
    rows = {r.split(",")[0]: r for r in table_csv.splitlines()[1:]}
    ok("eval", out / runs.BEST, "--rooms", "2", "--out", tmp_path / "two")
    (row,) = (tmp_path / "two" / runs.TABLE_CSV).read_text().splitlines()[1:]
    assert row == rows["Room 2"]
    # eval never overwrites a run's own files
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    fails("eval", out / runs.BEST, "--out", out, message="never overwrites")
    assert before == {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}


def test_train_and_sweep_set_run_the_case_in_that_room_set(tmp_path):
    # the set other than the default (paper), so that --set is what chose it
    small = options(**SMALL_GA, steps=60, test_trials=1)
    ok("train", "--case", "2", "--set", "structured", "--generations", "1", *small, "--quiet",
       "--out", tmp_path / "t")  # fmt: skip
    cfg = json.loads((tmp_path / "t" / runs.CONFIG).read_text())["config"]
    assert cfg["schedule"] == [{"room": "structured:1", "generations": 1}] and cfg["case"] == 2
    assert cfg["test_rooms"] == [f"structured:{n}" for n in range(1, 7)]
    table = (tmp_path / "t" / runs.TABLE_MD).read_text()
    assert "| Room 6 (structured) |" in table and "| 29.0 |" in table  # the paper's room-6 value
    # a sweep with --set makes the same run (its --generations N gives case 2 3N)
    cfg["schedule"] = [{"room": "structured:1", "generations": 3}]
    ok("sweep", "--case", "2", "--set", "structured", "--seeds", "1", "--generations", "1", *small,
       "--quiet", "--out", tmp_path / "s")  # fmt: skip
    (run,) = [p.parent for p in (tmp_path / "s").rglob(runs.BEST)]
    assert json.loads((run / runs.CONFIG).read_text())["config"] == cfg
    fails("train", "--set", "nope", message="--set")
    # reproduce --set: both cases in that set, tested in its six rooms
    ok("reproduce", "--set", "structured", "--seeds", "1", "--fitness", "centre",
       "--generations", "1", *small, "--quiet", "--out", tmp_path / "r")  # fmt: skip
    for case, first in (("case1", "structured:1"), ("case2", "structured:1")):
        run = json.loads((tmp_path / "r" / "centre" / f"{case}-s0" / runs.CONFIG).read_text())
        assert run["config"]["schedule"][0]["room"] == first
        assert run["config"]["test_rooms"] == [f"structured:{n}" for n in range(1, 7)]
    assert "| Room 6 (structured) |" in (tmp_path / "r" / "reproduce.md").read_text()


def test_the_train_footer_names_the_sets_and_files_of_the_test_rooms():
    from aemrs.cli.training import _rooms_of

    assert _rooms_of(["paper:1", "paper:2"]) == "Rooms of the paper set"
    assert _rooms_of(["structured:1", "paper:2"]) == "Rooms of the paper and structured sets"
    assert _rooms_of(["3", "rooms/x.toml"]) == "Rooms of the paper set and files"
    assert _rooms_of(["rooms/x.toml"]) == "Rooms of files"
