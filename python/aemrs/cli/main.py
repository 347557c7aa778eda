"""The ``aemrs`` command line (click): train, eval, rooms, reproduce, study, results, etc.

The group and its commands, one module per command group: ``training`` (train, eval),
``rooms``, ``experiments`` (reproduce, sweep, results), ``study`` (study, ceiling), ``viz``
(replay, figures), ``compare``, ``ensemble``; their shared options are in ``options``, the
checks of what they write in ``targets``, the one error mapping in ``errors``. A command's
module is imported when the command is looked up (:data:`COMMANDS`), so ``aemrs train``
loads what training needs and not, say, the ensemble's statistics; ``aemrs --help`` loads
every command for its one-line help. Bad input of any kind (options, room files, genome
files, run directories) prints one line ``Error: ...`` and exits with status 2, without a
traceback, before any file is written. Ctrl-C exits with status 130 in every command and
phase; files are replaced whole (``aemrs.runs.atomic_write_text``) but for a run's appended
``history.csv`` (whose partial last line is never read as a row), so nothing is left
half-written.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping, MutableMapping

import click

from aemrs import _core
from aemrs.cli.errors import Group
from aemrs.cli.options import once_only

__all__ = ["COMMANDS", "LazyCommands", "cli", "main"]

COMMANDS: Mapping[str, str] = {
    "train": "aemrs.cli.training:train_command",
    "eval": "aemrs.cli.training:eval_command",
    "rooms": "aemrs.cli.rooms:rooms_group",
    "reproduce": "aemrs.cli.experiments:reproduce_command",
    "sweep": "aemrs.cli.experiments:sweep_command",
    "study": "aemrs.cli.study:study_command",
    "ceiling": "aemrs.cli.study:ceiling_command",
    "ensemble": "aemrs.cli.ensemble:ensemble_command",
    "results": "aemrs.cli.experiments:results_command",
    "replay": "aemrs.cli.viz:replay",
    "figures": "aemrs.cli.viz:figures",
    "compare": "aemrs.cli.compare:compare_command",
}
"""Every command of ``aemrs``: its name -> ``module:attribute`` of its click command."""


class LazyCommands(MutableMapping[str, click.Command]):
    """A group's commands by name, each imported from ``module:attribute`` when looked up.

    The names are known without an import (``list_commands``, click's "Did you mean"); a
    command is loaded, and made :func:`~aemrs.cli.options.once_only`, the first time it is
    read: click's own ``get_command`` runs a command or shows its help that way.
    """

    def __init__(self, table: Mapping[str, str]) -> None:
        self._table = dict(table)
        self._loaded: dict[str, click.Command] = {}

    def __getitem__(self, name: str) -> click.Command:
        if name not in self._loaded:
            module, _, attribute = self._table[name].partition(":")
            command = getattr(importlib.import_module(module), attribute)
            once_only(command)  # a single-valued option given twice is refused, in every command
            self._loaded[name] = command
        return self._loaded[name]

    def __setitem__(self, name: str, command: click.Command) -> None:
        self._loaded[name] = command

    def __delitem__(self, name: str) -> None:
        if name not in self._table and name not in self._loaded:
            raise KeyError(name)
        self._table.pop(name, None)
        self._loaded.pop(name, None)

    def __contains__(self, name: object) -> bool:
        return name in self._table or name in self._loaded  # known without an import

    def __iter__(self) -> Iterator[str]:
        return iter(dict.fromkeys([*self._table, *self._loaded]))

    def __len__(self) -> int:
        return len(self._table.keys() | self._loaded.keys())


@click.group(
    cls=Group,
    commands=LazyCommands(COMMANDS),
    context_settings={"help_option_names": ["-h", "--help"]},
)
@click.version_option(version=_core.__version__, prog_name="aemrs")
def cli() -> None:
    """Evolve neural Khepera controllers that explore rooms (Navarro et al.)."""


def main() -> None:
    """Entry point of the ``aemrs`` script."""
    cli(prog_name="aemrs")


if __name__ == "__main__":
    main()
