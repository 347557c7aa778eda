"""``aemrs ensemble``: case 1 against case 2 over many calibrated room sets."""

from __future__ import annotations

import subprocess
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import click

from aemrs.cli.errors import UserError
from aemrs.cli.options import (
    THREADS,
    check_ga,
    check_seed_span,
    command_words,
    executor_from,
    executor_options,
    ga_options,
    need_matplotlib,
    reproduce_fields,
    resumable_interrupt,
)
from aemrs.cli.targets import check_out_dir, check_out_file
from aemrs.experiments import ensemble_report
from aemrs.experiments.ensemble_plan import EnsembleSpec
from aemrs.experiments.ensemble_report import Preregistration
from aemrs.sim.buildinfo import warn_if_debug_build
from aemrs.sim.generate import DEFAULT_DESIGN, DESIGNS

__all__ = ["ensemble_command"]


def _preregistration(path: str) -> Preregistration:
    """The commit that last changed ``path`` and its time in UTC (git), or why there is none."""
    file = Path(path)
    if not file.is_file():
        raise UserError(f"--preregistration {path}: no such file")
    try:
        got = subprocess.run(
            ["git", "log", "-1", "--format=%H %cI", "--", file.name], cwd=file.parent,
            capture_output=True, text=True, check=True, timeout=30,
        ).stdout.split()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        got = []
    if len(got) != 2:
        return Preregistration(commit=f"(not committed: {path})", time=None)
    when = datetime.fromisoformat(got[1]).astimezone(UTC).isoformat(timespec="seconds")
    return Preregistration(commit=got[0], time=when)


@click.command("ensemble")
@click.option("--design", type=click.Choice(sorted(DESIGNS)), default=DEFAULT_DESIGN,
              show_default=True, help="The room generator's design (docs/rooms.md).")  # fmt: skip
@click.option("--variants", type=click.IntRange(min=1), default=5, show_default=True,
              help="Room-1 variants to accept (room-1 draws 1, 2, ... screened).")  # fmt: skip
@click.option("--max-variants", type=click.IntRange(min=1), default=12, show_default=True,
              help="Room-1 draws screened at most.")  # fmt: skip
@click.option("--sets", type=click.IntRange(min=1), default=50, show_default=True,
              help="Room sets in all, split evenly over the variants.")  # fmt: skip
@click.option("--seeds", type=click.IntRange(min=2), default=10, show_default=True,
              help="Fresh test seeds F..F+N-1 (case 1 and case 2 on every set).")  # fmt: skip
@click.option("--first-seed", type=click.IntRange(min=0), default=2000, show_default=True,
              help="F, the first fresh test seed.")  # fmt: skip
@click.option("--screen-seeds", type=click.IntRange(min=2), default=30, show_default=True,
              help="Screening seeds S..S+M-1: case 2 per room-1 draw.")  # fmt: skip
@click.option("--screen-first-seed", type=click.IntRange(min=0), default=1000,
              show_default=True, help="S, the first screening seed.")  # fmt: skip
@click.option("--coverage", type=click.FloatRange(min=0, max=1, min_open=True, max_open=True),
              default=0.9, show_default=True,
              help="A candidate is accepted when the paper's case-2 value lies in this "
              "central share of the screening runs' outcomes.")  # fmt: skip
@click.option("--max-candidates", type=click.IntRange(min=1), default=400, show_default=True,
              help="Candidates drawn at most per variant and slot.")  # fmt: skip
@ga_options
@click.option("--out", type=click.Path(file_okay=False), default="runs/ensemble",
              show_default=True,
              help="Run folders and room files (reused when re-run).")  # fmt: skip
@click.option("--doc", type=click.Path(dir_okay=False), default="docs/ensemble.md",
              show_default=True,
              help="The report (its run manifest beside it: <stem>-manifest.json).")  # fmt: skip
@click.option("--figures", type=click.Path(file_okay=False), default="docs/img/ensemble",
              show_default=True,
              help="The figures' folder: forest.png, distributions.png.")  # fmt: skip
@click.option("--preregistration", type=click.Path(dir_okay=False),
              default="docs/preregistration.md", show_default=True,
              help="The pre-registration the report cites (its last commit).")  # fmt: skip
@click.option("--departure", "departures", multiple=True, metavar="TEXT",
              help="A departure from the pre-registration, quoted in the report "
              "(repeat for several).")  # fmt: skip
@executor_options
@click.option("--threads", type=THREADS, help="Worker threads [all cores].")
@click.option("--quiet", is_flag=True, help="No progress lines.")
@click.pass_context
def ensemble_command(ctx: click.Context, **o: Any) -> None:
    """Case 1 against case 2 over an ensemble of calibrated room sets: docs/ensemble.md.

    Room-1 variants and candidate rooms 2-6 are drawn from the design and accepted when the
    paper's case-2 value lies in the band of the screening seeds' case-2 outcomes; on every
    accepted set case 1 (from its variant's shared generation-G population) and case 2 run
    on fresh seeds. The analysis (random effects over sets, the prediction interval for a
    new set, against the paper's +14.8) is written to --doc. Resumable: run it again.
    """
    if any(not d.strip() for d in o["departures"]):
        raise UserError("--departure: expected a sentence, got an empty one")
    need_matplotlib("ensemble")
    check_ga(o)
    check_seed_span(o["first_seed"], o["seeds"])
    check_seed_span(o["screen_first_seed"], o["screen_seeds"])
    ga, fields = reproduce_fields(o)
    settings = {"ga": ga, **fields} if ga else dict(fields)
    spec = EnsembleSpec(
        design=o["design"], variants=o["variants"], max_variants=o["max_variants"],
        sets=o["sets"], coverage=o["coverage"], max_candidates=o["max_candidates"],
        screen_seeds=tuple(range(o["screen_first_seed"],
                                 o["screen_first_seed"] + o["screen_seeds"])),
        seeds=tuple(range(o["first_seed"], o["first_seed"] + o["seeds"])),
        generations=o["generations"] or 60, settings=settings,
    )  # fmt: skip
    check_out_dir(o["out"])
    check_out_file(o["doc"], "--doc")
    check_out_dir(o["figures"], "--figures")
    executor = executor_from(o)
    log = (lambda _: None) if o["quiet"] else (lambda line: click.echo(line, err=True))
    warn_if_debug_build()
    try:
        report = ensemble_report.ensemble(
            spec, out_dir=o["out"], doc=o["doc"], figures=o["figures"],
            preregistration=_preregistration(o["preregistration"]),
            departures=o["departures"], executor=executor,
            threads=o["threads"],
            log=log, command=" ".join(command_words(ctx, "aemrs ensemble")),
        )  # fmt: skip
    except KeyboardInterrupt:
        resumable_interrupt(ctx)
    finally:
        executor.close()
    click.echo(report.summary, nl=False)
    click.echo(f"Wrote {o['doc']}, its run manifest {report.manifest} and its figures in "
               f"{o['figures']} (runs in {o['out']})", err=True)  # fmt: skip
