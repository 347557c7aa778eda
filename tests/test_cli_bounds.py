"""Every option of every command given a value out of its range: one line, exit 2, nothing written.

The walk goes over the click group itself, so an option added later is checked too: a numeric
option must carry its bounds (a click range, shown in ``--help`` and checked when the line is
parsed), a choice is given a value outside it, and every other option that takes a value has
a bad value in ``FREE_FORM``. Each error is one ``Error:`` line naming the option as typed.
"""

import json
import os
import re
import subprocess
import sys

import click
import pytest

import aemrs
from aemrs.cli import cli
from aemrs.cli import study as cli_study
from aemrs.cli import training as cli_training
from aemrs.cli import viz as cli_viz
from aemrs.cli.options import check_seed_span
from aemrs.evolve.config import GAConfig, Stage, TrainConfig
from aemrs.experiments import ensemble_report
from aemrs.experiments import reproduce as reproduce_module
from aemrs.experiments import study as study_module
from aemrs.experiments.executors import LocalExecutor
from clirun import invoke

GENOME = [0.0] * aemrs.GENOME_SIZE


def commands(group: click.Group = cli, prefix: tuple[str, ...] = ()):
    """('train',) / ('rooms', 'show') ... -> the click command, every leaf of the group."""
    for name, cmd in group.commands.items():
        if isinstance(cmd, click.Group):
            yield from commands(cmd, (*prefix, name))
        else:
            yield (*prefix, name), cmd


def _genome_file(tmp):
    path = tmp / "in" / "best.json"
    path.parent.mkdir(exist_ok=True)
    doc = aemrs.runs.genome_document(GENOME, fitness=0.0, generation=0, seed=0, config={})
    path.write_text(json.dumps(doc))
    return path


def _room_file(tmp):
    path = tmp / "in" / "room.toml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(aemrs.Room.bundled(1).to_toml())
    return path


# The positional arguments (and the options) a command needs before an option can be wrong.
BASE = {
    ("eval",): lambda t: [_genome_file(t)],
    ("replay",): lambda t: [_genome_file(t)],
    ("rooms", "show"): lambda t: ["1"],
    ("rooms", "validate"): lambda t: [_room_file(t)],
}

# (command, option) -> (bad arguments, what the one error line must say), for the options
# whose values are free-form (rooms, schedules, paths, addresses).
FREE_FORM = {
    (("train",), "--schedule"): (["--schedule", "1:0"], "--schedule entry 1 ('1:0')"),
    (("train",), "--room"): (["--room", "9"], "--room: room 9"),
    (("train",), "--test-rooms"): (["--test-rooms", "1,x"], "--test-rooms: room 'x'"),
    (("train",), "--out"): (["--out", "{file}"], "'--out'"),
    (("train",), "--resume"): (["--resume", "{t}/none"], "'--resume'"),
    (("train",), "--start-from"): (["--start-from", "{t}/none"], "'--start-from'"),
    (("eval",), "--rooms"): (["--rooms", "9"], "--rooms: room 9"),
    (("eval",), "--out"): (["--out", "{file}"], "'--out'"),
    (("reproduce",), "--out"): (["--out", "{file}"], "'--out'"),
    (("reproduce",), "--ray-address"): (["--ray-address", "auto"], "--ray-address needs"),
    (("sweep",), "--schedule"): (["--schedule", "1:0"], "--schedule entry 1"),
    (("sweep",), "--grid"): (["--grid", "population=1,2"], "population"),
    (("sweep",), "--room"): (["--room", "9"], "room 9"),
    (("sweep",), "--test-rooms"): (["--test-rooms", "1,x"], "room 'x'"),
    (("sweep",), "--rooms"): (["--strategy", "cma-es", "--rooms", "9"], "--rooms: room 9"),
    (("sweep",), "--out"): (["--out", "{file}"], "'--out'"),
    (("sweep",), "--ray-address"): (["--ray-address", "auto"], "--ray-address needs"),
    (("study",), "--out"): (["--out", "{file}"], "'--out'"),
    (("study",), "--doc"): (["--doc", "{t}"], "'--doc'"),
    (("study",), "--figure"): (["--figure", "{t}"], "'--figure'"),
    (("study",), "--rows"): (["--rows", "trials-3,no-such-row"], "'--rows'"),
    (("ceiling",), "--rooms"): (["--rooms", "9"], "--rooms: room 9"),
    (("ceiling",), "--growth"): (["--growth", "9"], "--growth: room 9"),
    (("ceiling",), "--budgets"): (["--growth", "1", "--budgets", "0"], "--budgets 0"),
    (("ceiling",), "--out"): (["--out", "{file}"], "'--out'"),
    (("ceiling",), "--warm-start"): (["--warm-start", "{t}/none"], "'--warm-start'"),
    (("ceiling",), "--ray-address"): (["--ray-address", "auto"], "--ray-address needs"),
    (("results",), "--doc"): (["--doc", "{t}"], "'--doc'"),
    (("ensemble",), "--out"): (["--out", "{file}"], "'--out'"),
    (("ensemble",), "--doc"): (["--doc", "{t}"], "'--doc'"),
    (("ensemble",), "--figures"): (["--figures", "{file}"], "'--figures'"),
    (("ensemble",), "--preregistration"): (
        ["--preregistration", "{t}/none.md"],
        "--preregistration {t}/none.md: no such file",
    ),
    (("ensemble",), "--departure"): (["--departure", " "], "--departure: expected a sentence"),
    (("ensemble",), "--ray-address"): (["--ray-address", "auto"], "--ray-address needs"),
    (("replay",), "--room"): (["--room", "9"], "--room: room 9"),
    (("figures",), "--gallery"): (["--gallery", "{t}"], "'--gallery'"),
    (("figures",), "--out"): (["--out", "{file}"], "'--out'"),
    (("rooms", "generate"), "--out"): (
        ["--slot", "1", "--seed", "0", "--out", "{file}/x.toml"],
        "--out {t}/file/x.toml",
    ),
    (("train",), "--rerun"): (["--rerun", "{t}/no/x.rrd"], "--rerun {t}/no/x.rrd: folder"),
    (("train",), "--rerun-connect"): (["--rerun-connect", "foo"], "--rerun-connect foo: expected"),
    (("replay",), "--rerun"): (["--rerun", "{t}/no/x.rrd"], "--rerun {t}/no/x.rrd: folder"),
    (("replay",), "--rerun-connect"): (["--rerun-connect", "foo"], "--rerun-connect foo"),
}  # more of the places a command writes: test_cli_targets.py


def _bad_values(param: click.Option) -> list[str]:
    """Values just outside a numeric option's range, or outside a choice."""
    t = param.type
    if isinstance(t, click.IntRange | click.FloatRange):
        step = 1 if isinstance(t, click.IntRange) else 0.5
        below = None if t.min is None else t.min - step
        above = None if t.max is None else t.max + step
        return [str(v) for v in (below, above) if v is not None]
    if isinstance(t, click.Choice):
        return ["no-such-choice"]
    return []


def _never_run(monkeypatch):
    """A value wrongly accepted fails at once instead of starting a run."""

    def ran(*args, **kwargs):
        raise AssertionError("the command started to run")

    for module, name in [
        (cli_training, "train"), (cli_training, "test_genome"), (LocalExecutor, "run"),
        (reproduce_module, "reproduce"), (study_module, "study"), (cli_study, "ceiling"),
        (cli_study, "growth"), (cli_viz, "record_replay"), (ensemble_report, "ensemble"),
    ]:  # fmt: skip
        monkeypatch.setattr(module, name, ran)


def cases():
    for path, cmd in commands():
        for param in cmd.params:
            if not isinstance(param, click.Option) or param.is_flag:
                continue
            opt = param.opts[0]
            for value in _bad_values(param):
                yield pytest.param(
                    path, opt, [opt, value], opt, id=f"{' '.join(path)} {opt} {value}"
                )
            if (path, opt) in FREE_FORM:
                args, message = FREE_FORM[path, opt]
                yield pytest.param(path, opt, args, message, id=f"{' '.join(path)} {opt}")


def test_every_option_that_takes_a_value_has_a_bad_value_here():
    """A numeric option without bounds, or a free-form one without a case, fails here."""
    missing = []
    for path, cmd in commands():
        for param in cmd.params:
            if not isinstance(param, click.Option) or param.is_flag:
                continue
            opt = param.opts[0]
            assert param.type not in (click.INT, click.FLOAT), f"{path} {opt}: no bounds"
            if not _bad_values(param) and (path, opt) not in FREE_FORM:
                missing.append(f"{' '.join(path)} {opt}")
    assert not missing, missing


@pytest.mark.parametrize(("path", "opt", "args", "message"), list(cases()))
def test_an_out_of_range_value_is_one_error_line_naming_the_option(
    tmp_path, monkeypatch, path, opt, args, message
):
    _never_run(monkeypatch)
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    (tmp_path / "file").write_text("")
    base = [str(a) for a in BASE.get(path, lambda t: [])(tmp_path)]
    if path == ("replay",) and opt not in ("--rerun", "--rerun-connect"):  # replay needs one
        base += ["--rerun", str(tmp_path / "x.rrd")]
    given = [a.format(t=tmp_path, file=tmp_path / "file") for a in args]
    before = sorted(os.listdir(tmp_path))
    result = invoke(*path, *base, *given)
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.stderr
    assert message.format(t=tmp_path) in lines[0], lines[0]
    assert lines[0].count("--help") <= 1
    assert sorted(os.listdir(tmp_path)) == before and not os.listdir(work)
    bound = re.search(r"in the range (\S+)\.", lines[0])
    if bound and f"'{opt}'" in lines[0]:  # the bound refused is the one --help shows
        cmd = dict(commands())[path]
        param = next(p for p in cmd.params if p.opts[0] == opt)
        _, help_text = param.get_help_record(click.Context(cmd))
        assert bound.group(1) in help_text, (help_text, lines[0])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["train", "--generation", "5"], "No such option '--generation'"),
        (["reproduce", "--seeds", "0"], "'--seeds': 0 is not in the range x>=1"),
        (["train", "--test-trials", "0"], "'--test-trials'"),
        (["train", "--elites", "300"], "--elites: expected fewer than the population"),
        (["rooms", "nope"], "No such command 'nope'"),
        (["--nope"], "No such option '--nope'"),
    ],
)
def test_usage_errors_are_one_line_as_a_user_runs_them(tmp_path, args, message):
    """In a subprocess: exit 2, one stderr line, no Usage / Try block, nothing written."""
    run = subprocess.run(
        [sys.executable, "-m", "aemrs.cli", *args], cwd=tmp_path, capture_output=True, text=True
    )
    assert run.returncode == 2
    assert run.stderr.splitlines() == [run.stderr.rstrip("\n")], run.stderr
    assert run.stderr.startswith("Error: ") and message in run.stderr, run.stderr
    assert run.stderr.count("--help") == 1 or "--help" not in run.stderr
    assert "Usage:" not in run.stderr and "Try " not in run.stderr
    assert run.stdout == "" and os.listdir(tmp_path) == []


def test_bare_aemrs_still_shows_the_help():
    result = invoke()
    assert "Usage:" in result.output and "Commands:" in result.output


@pytest.mark.parametrize("command", ["reproduce", "sweep"])
def test_first_seed_plus_seeds_names_both_options_and_the_real_limit(tmp_path, command):
    result = invoke(command, "--first-seed", 2**63 - 1, "--seeds", 2, "--out", tmp_path / "r")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line == (
        f"Error: --first-seed {2**63 - 1} --seeds 2: expected first seed + seeds - 1 <= "
        f"2^63 - 1 ({2**63 - 1}), got {2**63}"
    )
    assert not (tmp_path / "r").exists()
    check_seed_span(2**63 - 1, 1)  # the edge itself: one seed, the largest
    check_seed_span(0, 2**63)


def _range(cmd: str, opt: str):
    return next(p for p in dict(commands())[(cmd,)].params if p.opts[0] == opt).type


@pytest.mark.parametrize(
    ("opt", "build"),
    [
        ("--population", lambda n: GAConfig(population=n, elites=1, partners=0)),
        ("--trials", lambda n: _config(trials=n)),
        ("--test-trials", lambda n: _config(test_trials=n)),
        ("--steps", lambda n: _config(steps=n)),
        ("--elites", lambda n: GAConfig(population=max(n + 1, 2), elites=n, partners=0)),
        ("--partners", lambda n: GAConfig(population=max(n + 2, 2), elites=1, partners=n)),
        ("--generations", lambda n: Stage(room="structured:1", generations=n)),
    ],
)
def test_the_configuration_accepts_the_edges_click_accepts(opt, build):
    """What --help shows as the range is what the configuration takes: both edges built."""
    t = _range("train", opt)
    build(t.min)
    if t.max is not None:
        build(t.max)
        with pytest.raises(aemrs.ConfigError):
            build(t.max + 1)
    with pytest.raises(aemrs.ConfigError):
        build(t.min - 1)


def _config(**fields):
    return TrainConfig(schedule=(Stage(room="structured:1", generations=1),), **fields)
