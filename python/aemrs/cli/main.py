"""The ``aemrs`` command line (click): train, eval, rooms, reproduce, study, results, etc.

The group and its commands, one module per command group: ``training`` (train, eval),
``rooms``, ``experiments`` (reproduce, sweep, results), ``study`` (study, ceiling), ``viz``
(replay, figures), ``compare``; their shared options are in ``options``, the checks of
what they write in ``targets``, the one error mapping in ``errors``. Bad input of any kind
(options, room files, genome files, run directories) prints one line ``Error: ...`` and
exits with status 2, without a traceback, before any file is written. Ctrl-C exits with
status 130 in every command and phase; files are replaced whole
(``aemrs.runs.atomic_write_text``) but for a run's appended ``history.csv`` (whose partial
last line is never read as a row), so nothing is left half-written.
"""

from __future__ import annotations

import click

from aemrs import _core
from aemrs.cli.compare import compare_command
from aemrs.cli.ensemble import ensemble_command
from aemrs.cli.errors import Group
from aemrs.cli.experiments import reproduce_command, results_command, sweep_command
from aemrs.cli.options import once_only
from aemrs.cli.rooms import rooms_group
from aemrs.cli.study import ceiling_command, study_command
from aemrs.cli.training import eval_command, train_command
from aemrs.cli.viz import figures, replay

__all__ = ["cli", "main"]


@click.group(cls=Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(version=_core.__version__, prog_name="aemrs")
def cli() -> None:
    """Evolve neural Khepera controllers that explore rooms (Navarro et al.)."""


def main() -> None:
    """Entry point of the ``aemrs`` script."""
    cli(prog_name="aemrs")


for _command in (
    train_command,
    eval_command,
    rooms_group,
    reproduce_command,
    sweep_command,
    study_command,
    ceiling_command,
    ensemble_command,
    results_command,
    replay,
    figures,
    compare_command,
):
    once_only(_command)  # a single-valued option given twice is refused, in every command
    cli.add_command(_command)


if __name__ == "__main__":
    main()
