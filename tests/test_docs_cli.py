"""docs/cli.md agrees with the command line: a section per command, every option of its --help.

The commands and their options come from walking the click group (what ``--help`` prints),
the sections from the doc's ``## `aemrs CMD ...``` headings; each option must be named, as
``--option``, in its command's section. A command or option added without its doc fails.
"""

import hashlib
import re
from pathlib import Path

import click

import aemrs
from aemrs.cli import cli
from aemrs.experiments import ceiling_runs

DOC = Path(__file__).resolve().parents[1] / "docs" / "cli.md"


def commands(group: click.Group = cli, prefix: str = "") -> dict[str, click.Command]:
    """'train', 'rooms list', ... -> the click command."""
    out = {}
    for name, cmd in group.commands.items():
        if isinstance(cmd, click.Group):
            out |= commands(cmd, f"{prefix}{name} ")
        else:
            out[prefix + name] = cmd
    return out


def help_options(cmd: click.Command) -> set[str]:
    """Every long option ``aemrs CMD --help`` lists, but --help itself."""
    ctx = click.Context(cmd, info_name=cmd.name)
    out = set()
    for param in cmd.get_params(ctx):
        if isinstance(param, click.Option) and param.get_help_record(ctx) is not None:
            out |= {o for o in (*param.opts, *param.secondary_opts) if o.startswith("--")}
    return out - {"--help"}


def sections() -> dict[str, str]:
    """Top command word -> the text of its ``## `aemrs WORD ...``` section."""
    text = DOC.read_text(encoding="utf-8")
    parts = re.split(r"^## ", text, flags=re.M)[1:]
    out = {}
    for part in parts:
        head = re.match(r"`aemrs ([a-z]+)", part)
        if head:
            out[head.group(1)] = part
    return out


def named(option: str, text: str) -> bool:
    return re.search(rf"{re.escape(option)}(?![a-z-])", text) is not None


def test_every_command_has_its_section():
    missing = sorted({name.split()[0] for name in commands()} - set(sections()))
    assert not missing, f"docs/cli.md has no section for: {missing}"


def test_every_option_of_every_help_is_in_its_commands_section():
    """The diff of --help and the doc: (command, option) pairs the doc does not name."""
    doc = sections()
    missing = [
        f"aemrs {name} {opt}"
        for name, cmd in commands().items()
        for opt in sorted(help_options(cmd))
        if not named(opt, doc.get(name.split()[0], ""))
    ]
    assert not missing, "options in --help but not in docs/cli.md:\n" + "\n".join(missing)


def test_the_diff_sees_an_option_the_doc_lacks():
    """The check can fail: a made-up option is reported, a real one is not."""
    doc = sections()["train"]
    assert named("--resume", doc) and named("--no-noise", doc)
    assert not named("--no-such-option", doc) and not named("--rerun-conn", doc)


def test_the_ceiling_folder_carries_the_first_8_hex_digits_of_the_content_key():
    """As docs/cli.md says: what config.json records and ``sha256sum`` prints first."""
    room = aemrs.Room.bundled(1, "structured")
    digest = hashlib.sha256(room.to_toml().encode()).hexdigest()
    assert ceiling_runs.room_dir("structured:1") == f"structured-1-{digest[:8]}"
    assert "8\nhex digits of the room's content key" in DOC.read_text() or re.search(
        r"8\s+hex digits of the room's content key", DOC.read_text()
    )
