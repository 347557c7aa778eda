"""``aemrs compare RUN_A RUN_B``: two runs (or two folders of runs) side by side, room by room."""

from __future__ import annotations

from pathlib import Path

import click

from aemrs.cli.errors import user_errors
from aemrs.experiments.compare import compare_table
from aemrs.scoring.collect import read_runs

__all__ = ["compare_command"]


@click.command("compare")
@click.argument("run_a", metavar="RUN_A", type=click.Path(exists=True, file_okay=False,
                                                          path_type=Path))  # fmt: skip
@click.argument("run_b", metavar="RUN_B", type=click.Path(exists=True, file_okay=False,
                                                          path_type=Path))  # fmt: skip
def compare_command(run_a: Path, run_b: Path) -> None:
    """Compare two runs' tests per room: both sides, A - B and, with seeds, a t-test.

    RUN_A and RUN_B are each a run folder or a folder holding runs (its seeds, a sweep
    cell). Per room (matched by content) it prints each side's exploration % (several runs:
    mean ± 95 % CI across them), the difference A - B and, with two or more runs a side, a
    t-test: paired across seeds when both sides ran the same seeds, Welch's otherwise.
    """
    with user_errors(str(run_a)):
        a, b = read_runs([run_a]), read_runs([run_b])
        text = compare_table((str(run_a), a), (str(run_b), b))
    click.echo(text, nl=False)
