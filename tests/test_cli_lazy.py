"""The CLI loads a command's module when the command runs: ``aemrs train`` pays for no other.

``aemrs.cli.main.COMMANDS`` names each command's ``module:attribute``; these tests hold that
the table is every command, that ``aemrs --help`` still lists them all, and that running
``train`` (in a fresh process, as a user runs it) imports no other command's module and none
of the heavy dependencies that only other commands, figures or recordings use.
"""

import importlib
import json
import pkgutil
import subprocess
import sys

import click

import aemrs.cli
from aemrs.cli import cli
from aemrs.cli.main import COMMANDS
from clirun import fails, ok

HEAVY = (
    "aemrs.cli.compare",
    "aemrs.cli.ensemble",
    "aemrs.cli.experiments",
    "aemrs.cli.rooms",
    "aemrs.cli.study",
    "aemrs.cli.viz",
    "aemrs.envs",
    "aemrs.experiments",
    "aemrs.viz.recording",
    "cma",
    "gymnasium",
    "http.client",
    "jinja2",
    "matplotlib",
    "pandas",
    "ray",
    "rerun",
    "scipy",
    "statsmodels",
)
"""Modules (and their packages' submodules) ``aemrs train`` without figures or a recording
does not need."""


def _modules_after(code: str, *args: str) -> set[str]:
    """The modules a fresh Python has loaded after ``code`` and, given ARGS, ``aemrs ARGS``."""
    script = ["import json, sys", code]
    if args:
        script += [
            "from aemrs.cli.main import cli",
            f"status = cli.main({list(args)!r}, prog_name='aemrs', standalone_mode=False)",
            "assert status in (None, 0), status",
        ]
    script.append("print(json.dumps(sorted(sys.modules)), file=sys.stderr)")
    run = subprocess.run([sys.executable, "-c", "\n".join(script)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return set(json.loads(run.stderr.splitlines()[-1]))


def _heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if any(m == h or m.startswith(h + ".") for h in HEAVY))


def test_train_help_loads_no_other_command_nor_a_heavy_dependency():
    modules = _modules_after("", "train", "--help")
    assert "aemrs.cli.training" in modules
    assert _heavy(modules) == []


def test_a_train_run_loads_no_other_command_nor_a_heavy_dependency(tmp_path):
    out = tmp_path / "run"
    args = ["train", "--room", "1", "--generations", "2", "--population", "12", "--elites", "2",
            "--partners", "3", "--steps", "30", "--test-rooms", "1", "--test-trials", "1",
            "--out", str(out), "--quiet"]  # fmt: skip
    modules = _modules_after("", *args)
    assert (out / "best.json").is_file()
    assert _heavy(modules) == []


def _cli_modules(modules: set[str]) -> set[str]:
    return {m for m in modules if m.startswith("aemrs.cli.")}


def test_importing_the_cli_or_its_group_loads_no_command():
    group = {"aemrs.cli.errors", "aemrs.cli.main", "aemrs.cli.options"}  # what it needs
    assert _cli_modules(_modules_after("import aemrs.cli")) == group
    assert _cli_modules(_modules_after("", "--version")) == group


def test_the_table_is_every_command_of_the_cli_modules():
    # every click command defined at the top of an aemrs.cli module is the group's or a
    # subcommand of one: a new command missing from the table fails here
    defined = {}
    for info in pkgutil.iter_modules(aemrs.cli.__path__):
        if info.name == "__main__":  # runs the command line when imported
            continue
        module = importlib.import_module(f"aemrs.cli.{info.name}")
        defined |= {id(v): v for v in vars(module).values() if isinstance(v, click.Command)}
    groups = [g for g in defined.values() if isinstance(g, click.Group) and g is not cli]
    subs = {id(s) for g in groups for s in g.commands.values()}
    top = {k: v for k, v in defined.items() if k not in subs and v is not cli}
    loaded = {name: cli.commands[name] for name in COMMANDS}
    assert {id(c) for c in loaded.values()} == set(top)
    assert all(command.name == name for name, command in loaded.items())


def test_the_help_lists_every_command_with_its_short_help():
    out = ok("--help").output
    listed = out.split("Commands:\n", 1)[1].splitlines()
    names = [line.split()[0] for line in listed if line.strip()]
    assert names == sorted(COMMANDS)
    for line in listed:  # a command's short help, cut to the width at a word
        name, shown = line.split(None, 1)
        assert (
            cli.commands[name].get_short_help_str(limit=1000).startswith(shown.removesuffix("..."))
        ), line


def test_a_mistyped_command_still_gets_a_suggestion():
    fails("trian", message="No such command 'trian'. Did you mean 'train'?")


def test_every_command_handed_on_is_the_groups_with_its_options_given_once():
    for name, spec in COMMANDS.items():  # `from aemrs.cli import train_command`, ...
        attribute = spec.split(":")[1]
        assert attribute in aemrs.cli.__all__
        assert getattr(aemrs.cli, attribute) is cli.commands[name], name
    assert aemrs.cli.main is importlib.import_module("aemrs.cli.main").main  # the function
    fails("train", "--seed", "1", "--seed", "2", message="--seed is given 2 times: give it once")
