"""Every ``aemrs`` command through click's runner, error paths included."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

import aemrs
from aemrs import runs
from aemrs.cli import cli
from aemrs.config import bundled_spec
from clirun import fails

SMALL = [
    "--population", "24", "--elites", "2", "--partners", "5", "--steps", "120",
    "--test-rooms", "1,2", "--test-trials", "2", "--quiet",
]  # fmt: skip


def run(*args, ok=True):
    result = CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)
    if ok:
        assert result.exit_code == 0, result.output
    return result


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    result = run("train", "--case", "2", "--generations", "3", "--seed", "4", "--out", out, *SMALL)
    return out, result


def test_version_and_help():
    assert aemrs.__version__ in run("--version").output
    for cmd in ("train", "eval", "rooms", "reproduce", "study", "rooms list", "rooms show",
                "rooms validate"):  # fmt: skip
        assert "Usage:" in run(*cmd.split(), "--help").output
    out = run("train", "--help").output
    for opt in ("--rerun", "--rerun-spawn", "--rerun-connect", "--figures", "--resume",
                "--schedule", "--crossover", "--scheme", "--select", "--threads"):  # fmt: skip
        assert opt in out


def test_train_writes_the_run(trained):
    out, result = trained
    assert "| Room 1 |" in result.stdout and "paper case 2" in result.stdout
    assert {p.name for p in out.iterdir()} >= {runs.CONFIG, runs.HISTORY, runs.BEST}
    assert len(runs.read_history(out / runs.HISTORY)) == 3
    cfg = json.loads((out / runs.CONFIG).read_text())["config"]
    assert cfg["ga"]["population"] == 24 and cfg["case"] == 2 and cfg["seed"] == 4


def test_resume_cli_matches_and_rejects_options(trained, tmp_path):
    out, first = trained
    again = run("train", "--resume", out, "--quiet")
    assert again.stdout == first.stdout
    fails("train", "--resume", out, "--population", "30", message="drop --population")
    fails("train", "--case", "2", "--out", out, *SMALL, message="already holds a run")


def test_default_out_dir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    args = ["train", "--room", "3", "--generations", "1", *SMALL]
    run(*args)
    run(*args)
    assert (tmp_path / "runs" / "run-s0" / runs.BEST).exists()
    assert (tmp_path / "runs" / "run-s0-2" / runs.BEST).exists()


def test_eval_reproduces_the_table(trained, tmp_path):
    out, _ = trained
    table = (out / runs.TABLE_MD).read_text()
    res = run("eval", out / runs.BEST, "--rooms", "1,2", "--trials", "2", "--out", tmp_path)
    assert res.stdout == table == (tmp_path / runs.TABLE_MD).read_text()
    settings = json.loads((tmp_path / "eval.json").read_text())
    genome, doc = runs.load_genome(out / runs.BEST)
    assert settings["genome"] == genome.tolist() and settings["seed"] == doc["seed"] == 4
    assert settings["rooms"] == [bundled_spec(1), bundled_spec(2)] and settings["trials"] == 2
    res = run("eval", out / runs.BEST, "--rooms", "6", "--trials", "3", "--seed", "1")
    assert "| Room 6 |" in res.stdout and "3 trials" in res.stdout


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
    fails("train", "--schedule", "1:5,2", *o, message="schedule entry 2")
    fails("train", "--schedule", "9:5", *o, message="bundled rooms are 1..6")
    fails("train", "--room", "missing.toml", *o, message="missing.toml")
    fails("train", "--case", "3", *o, message="--case")
    fails("train", "--case", "1", "--room", "2", *o, message="--schedule instead")
    fails("train", *o, "--population", "1", message="population")
    fails("train", *o, "--mutation-rate", "2", message="mutation_rate")
    fails("train", *o, "--seed", "-1", message="--seed")
    fails("train", *o, "--threads", "0", message="--threads")
    fails("train", "--resume", tmp_path / "none", message="--resume")
    fails("train", "--resume", tmp_path, message="not an aemrs run directory")
    fails("train", "--bogus", message="No such option")
    assert not (tmp_path / "x").exists()


def test_rooms_commands(tmp_path):
    listed = run("rooms", "list").stdout
    # every set's six rooms, named SET:N
    assert len(listed.splitlines()) == 1 + 6 * len(aemrs.ROOM_SETS)
    for room_set in aemrs.ROOM_SETS:
        for n in range(1, 7):
            assert f"{room_set}:{n} " in listed
    only = run("rooms", "list", "--set", "paper").stdout.splitlines()
    assert len(only) == 7 and all(line.startswith("paper:") for line in only[1:])
    assert aemrs.Room.bundled(3, "paper").name in only[3]
    fails("rooms", "list", "--set", "nope", message="--set")
    shown = run("rooms", "show", "paper:2").stdout.splitlines()
    assert shown[0].startswith(aemrs.Room.bundled(2, "paper").name) and "(paper:2)" in shown[0]
    # regression: long room names pushed the number columns out of line
    assert len({len(line) for line in listed.splitlines()}) == 1, listed
    assert str(aemrs.Room.bundled(4).max_zones) in listed
    shown = run("rooms", "show", "2").stdout.splitlines()
    assert aemrs.Room.bundled(2).name in shown[0]
    grid = shown[-50:]
    assert all(len(line) == 50 for line in grid)
    assert sum(line.count(".") for line in grid) >= aemrs.Room.bundled(2).max_zones
    toml = run("rooms", "show", "3", "--toml").stdout
    good = tmp_path / "good.toml"
    good.write_text(toml)
    assert aemrs.Room.load(good).max_zones == aemrs.Room.bundled(3).max_zones
    assert aemrs.Room.bundled(3).name in run("rooms", "show", good).stdout
    assert f"ok: {good}" in run("rooms", "validate", good).stdout
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    res = run("rooms", "validate", good, bad, ok=False)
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
    res = run(*args)
    assert "| Room 6 |" in res.stdout and "wall-follower" in res.stdout
    assert "paired t" in res.stdout
    assert sorted(p.name for p in out.iterdir()) == [
        "centre", "footprint", "reproduce.csv", "reproduce.json", "reproduce.md",
    ]  # fmt: skip
    assert sorted(p.name for p in (out / "centre").iterdir()) == [
        "case1-s0", "case1-s1", "case2-s0", "case2-s1",
    ]  # fmt: skip
    assert run(*args).stdout == res.stdout  # finished runs are reused, same table
    args[args.index("--population") + 1] = "30"
    fails(*args, message="other settings")


def test_genome_round_trip_through_best_json(trained):
    out, _ = trained
    genome, doc = runs.load_genome(out / runs.BEST)
    assert genome.shape == (57,) and np.isfinite(genome).all() and doc["seed"] == 4


def test_train_eval_replay_under_the_centre_reading(tmp_path):
    out = tmp_path / "centre"
    res = run("train", "--case", "2", "--generations", "2", "--fitness", "centre",
              "--noise-model", "additive", "--out", out, *SMALL)  # fmt: skip
    cfg = json.loads((out / runs.CONFIG).read_text())["config"]
    assert cfg["fitness"] == "centre" and cfg["noise_model"] == "additive"
    table = (out / runs.TABLE_MD).read_text()
    assert res.stdout == table
    # eval takes the reading and noise model from the genome's run: the same table
    again = run("eval", out / runs.BEST, "--rooms", "1,2", "--trials", "2", "--out", tmp_path)
    assert again.stdout == table
    settings = json.loads((tmp_path / "eval.json").read_text())
    assert settings["fitness"] == "centre" and settings["noise_model"] == "additive"
    # ...and scoring it under the other reading gives other numbers
    other = run("eval", out / runs.BEST, "--rooms", "1,2", "--trials", "2", "--fitness",
                "footprint")  # fmt: skip
    assert other.stdout != table
    fails("train", "--fitness", "area", "--out", tmp_path / "x", message="'area'")


def test_eval_with_no_options_reproduces_the_runs_table(trained, tmp_path):
    out, _ = trained
    table_md = (out / runs.TABLE_MD).read_text()
    table_csv = (out / runs.TABLE_CSV).read_text()
    res = run("eval", out / runs.BEST, "--out", tmp_path / "e")
    assert res.stdout == table_md  # the run's test rooms (1, 2), 2 trials, its seed and steps
    assert (tmp_path / "e" / runs.TABLE_CSV).read_text() == table_csv
    # one room of the run: the same row as in the run's table, not room 1's stream
    rows = {r.split(",")[0]: r for r in table_csv.splitlines()[1:]}
    run("eval", out / runs.BEST, "--rooms", "2", "--out", tmp_path / "two")
    (row,) = (tmp_path / "two" / runs.TABLE_CSV).read_text().splitlines()[1:]
    assert row == rows["Room 2"]
    # eval never overwrites a run's own files
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    fails("eval", out / runs.BEST, "--out", out, message="never overwrites")
    assert before == {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
