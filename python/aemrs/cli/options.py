"""The options and option helpers the commands share."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from aemrs import _core
from aemrs.cli.errors import INTERRUPTED, UserError
from aemrs.experiments.executors import LocalExecutor, RayExecutor
from aemrs.sim.rooms import (
    bundled_rooms_text,
)
from aemrs.viz.recording import RerunRecorder

__all__ = [
    "CONFIG_OPTIONS",
    "FITNESS_HELP",
    "NOISE_MODEL_HELP",
    "READINGS_HELP",
    "ROOMS",
    "STEPS",
    "executor_from",
    "executor_options",
    "ga_options",
    "jobs_option",
    "need_matplotlib",
    "reproduce_fields",
    "rerun_options",
    "rerun_recorder",
    "resumable_interrupt",
]

F = TypeVar("F", bound=Callable[..., Any])


def rerun_options(f: F) -> F:
    """Add ``--rerun FILE``, ``--rerun-spawn`` and ``--rerun-connect URL`` to a command."""
    f = click.option(
        "--rerun-connect",
        "rerun_connect",
        metavar="URL",
        default=None,
        help="Stream to a running rerun viewer, e.g. rerun+http://127.0.0.1:9876/proxy.",
    )(f)
    f = click.option(
        "--rerun-spawn",
        "rerun_spawn",
        is_flag=True,
        default=False,
        help="Start a rerun viewer and stream to it (never done unless asked).",
    )(f)
    f = click.option(
        "--rerun",
        "rerun_path",
        type=click.Path(dir_okay=False, writable=True, path_type=Path),
        default=None,
        help="Write a rerun recording (.rrd) while running; see docs/recordings.md.",
    )(f)
    return f


CONFIG_OPTIONS = (
    "case", "schedule", "room", "generations", "population", "seed", "trials", "test_trials",
    "test_rooms", "steps", "noise", "noise_model", "fitness", "crossover", "scheme", "select",
    "elites", "partners", "mutation_rate",
)  # fmt: skip

FITNESS_HELP = (
    "Fitness reading: footprint = zones the swept body covers / zones it can reach; "
    "centre = the centre's zone after each step / min(steps + 1, zones it can reach)."
)
READINGS_HELP = "The reading(s) to run; " + FITNESS_HELP.removeprefix("Fitness reading: ")
NOISE_MODEL_HELP = "Sensor noise: ±5 % of the reading (multiplicative) or of full scale."
ROOMS = bundled_rooms_text()
STEPS = click.IntRange(1, _core.MAX_STEPS)
"""Steps per episode: the core's limit, checked before anything runs."""


def need_matplotlib(what: str) -> None:
    """Refuse ``what`` (an option) up front when matplotlib, an optional extra, is missing."""
    try:
        import matplotlib  # noqa: F401  (an optional dependency: checked before any run)
    except ImportError as exc:
        raise UserError(f"{what} needs matplotlib ({exc}): pip install 'aemrs[figures]'") from None


def rerun_recorder(path: str | Path | None, spawn: bool, connect: str | None) -> Any:
    """The ``RerunRecorder`` of ``--rerun`` / ``--rerun-spawn`` / ``--rerun-connect``."""
    return RerunRecorder(path=path, spawn=spawn, connect=connect)


def ga_options(f: Any) -> Any:
    """The GA and episode options ``reproduce`` and ``study`` share with ``train``."""
    for opt in reversed(
        [
            click.option("--population", type=int, default=200, show_default=True),
            click.option("--elites", type=int, default=10, show_default=True),
            click.option(
                "--partners", type=int, default=10, show_default=True, help="Mates per elite."
            ),
            click.option("--generations", type=int, help="Generations per room [60 and 180]."),
            click.option("--mutation-rate", type=float, default=0.01, show_default=True),
            click.option("--test-trials", type=int, default=10, show_default=True),
            click.option("--steps", type=STEPS, default=1000, show_default=True),
        ]
    ):
        f = opt(f)
    return f


JOBS_HELP = "Runs at once in this process [as many as keep the cores busy]."


def jobs_option(f: Any) -> Any:
    """``--jobs N``: how many runs the local executor trains at once (default: automatic)."""
    return click.option("--jobs", type=click.IntRange(min=1), help=JOBS_HELP)(f)


def executor_options(f: Any) -> Any:
    """``--executor local|ray``, ``--ray-address`` and ``--jobs`` (sweep and reproduce)."""
    f = jobs_option(f)
    f = click.option("--ray-address", metavar="auto|HOST:PORT",
                     help="A running Ray cluster [start a local Ray instance].")(f)  # fmt: skip
    return click.option("--executor", type=click.Choice(["local", "ray"]), default="local",
                        show_default=True,
                        help="In this process, or one Ray task per run.")(f)  # fmt: skip


def executor_from(o: dict[str, Any]) -> Any:
    """The executor of ``--executor`` / ``--ray-address`` / ``--threads`` / ``--jobs``."""
    if o["ray_address"] and o["executor"] != "ray":
        raise click.UsageError("--ray-address needs --executor ray")
    if o["executor"] == "ray":
        if o["jobs"] is not None:
            raise click.UsageError("--jobs is for --executor local (Ray runs a task per CPU)")
        return RayExecutor(address=o["ray_address"], threads=o["threads"])
    return LocalExecutor(threads=o["threads"], jobs=o["jobs"])


def reproduce_fields(o: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(GAConfig changes, other TrainConfig fields) from the shared options."""
    ga = {k: o[k] for k in ("population", "elites", "partners", "mutation_rate")}
    for k in ("crossover", "scheme"):
        if k in o:
            ga[k] = o[k]
    fields = {"test_trials": o["test_trials"], "steps": o["steps"]}
    for k in ("trials", "noise", "noise_model", "select", "room_set"):
        if k in o:
            fields[k] = o[k]
    return ga, fields


def resumable_interrupt(ctx: click.Context) -> None:
    """Ctrl-C in a multi-run command: say how to continue and exit 130."""
    click.echo("\nInterrupted; finished runs are kept. Run the same command to continue.", err=True)
    ctx.exit(INTERRUPTED)
