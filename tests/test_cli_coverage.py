"""Every option of every ``aemrs`` command is run by some test.

A test covers ``aemrs CMD --opt`` when one test function (or fixture) names both the command
(its name as a string, or the click command object) and the option (a string, a setting of
``clirun.options(...)``, or a module-level list of arguments it uses). Source text is read
through the AST: a comment covers nothing. An option added without a test fails here.
"""

import ast
import importlib
from pathlib import Path

import click

from aemrs.cli import cli

TESTS = Path(__file__).resolve().parent
HERE = Path(__file__).name

# options no test can run here, and why
UNTESTABLE = {
    ("train", "--rerun-spawn"): "spawns a rerun viewer window",
    ("replay", "--rerun-spawn"): "spawns a rerun viewer window",
}


def commands() -> dict[str, click.Command]:
    """'train', 'rooms list', ... -> the click command."""
    out = {}
    for name, cmd in cli.commands.items():
        if isinstance(cmd, click.Group):
            out |= {f"{name} {sub}": c for sub, c in cmd.commands.items()}
        else:
            out[name] = cmd
    return out


def flags(cmd: click.Command) -> set[str]:
    out = set()
    for p in cmd.params:
        if isinstance(p, click.Option):
            out |= {f for f in (*p.opts, *p.secondary_opts) if f.startswith("--")}
    return out - {"--help"}


def _words(value) -> set[str]:
    """The strings a module-level value holds: an argument list or a settings dict."""
    if isinstance(value, str):
        return {value}
    if isinstance(value, list | tuple):
        return {w for v in value if isinstance(v, str | list | tuple) for w in _words(v)}
    if isinstance(value, dict):
        return {"--" + k.replace("_", "-") for k in value if isinstance(k, str)}
    return set()


def mentions() -> list[tuple[str, set[str], set[object]]]:
    """Per test function or fixture: (where, strings it names, objects its names are)."""
    out = []
    for path in sorted(TESTS.glob("*.py")):
        if path.name == HERE:
            continue
        module = importlib.import_module(path.stem)
        tree = ast.parse(path.read_text(), str(path))
        for fn in ast.walk(tree):
            if not isinstance(fn, ast.FunctionDef):
                continue
            words, objects = set(), set()
            for node in ast.walk(fn):
                if isinstance(node, ast.Constant) and isinstance(node.value, str):
                    words.add(node.value)
                elif isinstance(node, ast.Name) and hasattr(module, node.id):
                    value = getattr(module, node.id)
                    if isinstance(value, click.Command):
                        objects.add(value)
                    words |= _words(value)
                elif isinstance(node, ast.Call) and getattr(node.func, "id", "") == "options":
                    words |= {"--" + k.arg.replace("_", "-") for k in node.keywords if k.arg}
            out.append((f"{path.name}::{fn.name}", words, objects))
    return out


def test_every_option_of_every_command_is_run_by_a_test():
    found = mentions()
    missing = []
    for name, cmd in commands().items():
        parts = name.split()
        users = [w for _, words, objects in found if cmd in objects or set(parts) <= words
                 for w in [words]]  # fmt: skip
        for flag in sorted(flags(cmd)):
            if (name, flag) in UNTESTABLE:
                continue
            if not any(flag in words for words in users):
                missing.append(f"aemrs {name} {flag}")
    assert missing == [], "options that no test runs"


def test_the_check_sees_what_it_should():
    # the rule itself: the commands and their options are found, a comment covers nothing
    cmds = commands()
    assert {"train", "eval", "rooms list", "rooms show", "sweep", "replay", "figures"} <= set(cmds)
    assert {"--steps", "--noise", "--no-noise", "--threads", "--rooms"} <= flags(cmds["eval"])
    tree = ast.parse("def test_x():\n    # '--steps'\n    pass\n")
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.Constant)]
    assert all(pair[0] in cmds and pair[1] in flags(cmds[pair[0]]) for pair in UNTESTABLE)
