"""The options and option helpers the commands share."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from aemrs import _core
from aemrs.cli.errors import INTERRUPTED, UserError, options_named
from aemrs.evolve.config import GAConfig
from aemrs.experiments.executors import LocalExecutor, RayExecutor
from aemrs.sim.rooms import (
    bundled_rooms_text,
)
from aemrs.viz.recording import RerunRecorder

__all__ = [
    "CONFIG_OPTIONS",
    "ELITES",
    "FIRST_SEED",
    "FITNESS_HELP",
    "GENERATIONS",
    "MAX_SEED_SPAN",
    "MUTATION_RATE",
    "NOISE_MODEL_HELP",
    "PARTNERS",
    "POPULATION",
    "READINGS_HELP",
    "ROOMS",
    "SEED",
    "STEPS",
    "TEST_TRIALS",
    "THREADS",
    "TRIALS",
    "check_ga",
    "check_seed_span",
    "executor_from",
    "executor_options",
    "ga_options",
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
# The bounds of the other numeric settings, as the configuration checks them: click checks
# them when it parses the line (its message names the option) and shows them in --help.
POPULATION = click.IntRange(2, _core.MAX_POPULATION)
ELITES = click.IntRange(min=1)
PARTNERS = click.IntRange(min=0)
GENERATIONS = click.IntRange(min=1)
TRIALS = click.IntRange(1, _core.MAX_TRIALS)
TEST_TRIALS = click.IntRange(1, _core.MAX_TEST_TRIALS)
MUTATION_RATE = click.FloatRange(0.0, 1.0)
THREADS = click.IntRange(1, _core.MAX_THREADS)
SEED = click.IntRange(0, 2**64 - 1)
"""A run seed: any unsigned 64-bit integer."""
MAX_SEED_SPAN = 2**63 - 1
"""The largest seed of a range of run seeds: a spec file stores seeds as TOML (i64) ints."""
FIRST_SEED = click.IntRange(0, MAX_SEED_SPAN)
"""The first of a range of run seeds (``--first-seed``)."""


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
            click.option("--population", type=POPULATION, default=200, show_default=True),
            click.option("--elites", type=ELITES, default=10, show_default=True),
            click.option(
                "--partners", type=PARTNERS, default=10, show_default=True, help="Mates per elite."
            ),
            click.option(
                "--generations", type=GENERATIONS, help="Generations per room [60 and 180]."
            ),
            click.option("--mutation-rate", type=MUTATION_RATE, default=0.01, show_default=True),
            click.option("--test-trials", type=TEST_TRIALS, default=10, show_default=True),
            click.option("--steps", type=STEPS, default=1000, show_default=True),
        ]
    ):
        f = opt(f)
    return f


def executor_options(f: Any) -> Any:
    """``--executor local|ray`` and ``--ray-address`` (sweep and reproduce)."""
    f = click.option("--ray-address", metavar="auto|HOST:PORT",
                     help="A running Ray cluster [start a local Ray instance].")(f)  # fmt: skip
    return click.option("--executor", type=click.Choice(["local", "ray"]), default="local",
                        show_default=True,
                        help="In this process, or one Ray task per run.")(f)  # fmt: skip


def executor_from(o: dict[str, Any]) -> Any:
    """The executor of ``--executor`` / ``--ray-address`` / ``--threads``."""
    if o["ray_address"] and o["executor"] != "ray":
        raise click.UsageError("--ray-address needs --executor ray")
    if o["executor"] == "ray":
        return RayExecutor(address=o["ray_address"], threads=o["threads"])
    return LocalExecutor(threads=o["threads"])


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


def check_seed_span(first_seed: int, seeds: int) -> None:
    """Refuse ``--first-seed`` + ``--seeds`` whose last seed passes 2^63 - 1, naming both."""
    last = first_seed + seeds - 1
    if last > MAX_SEED_SPAN:
        raise UserError(
            f"--first-seed {first_seed} --seeds {seeds}: expected first seed + seeds - 1 <= "
            f"2^63 - 1 ({MAX_SEED_SPAN}), got {last}"
        )


def check_ga(o: dict[str, Any]) -> None:
    """Check the GA options together (elites below the population, ...), naming the options."""
    ga = {k: o[k] for k in ("population", "elites", "partners", "mutation_rate") if k in o}
    with options_named():
        GAConfig(**ga, **{k: o[k] for k in ("crossover", "scheme") if k in o})


def resumable_interrupt(ctx: click.Context) -> None:
    """Ctrl-C in a multi-run command: say how to continue and exit 130."""
    click.echo("\nInterrupted; finished runs are kept. Run the same command to continue.", err=True)
    ctx.exit(INTERRUPTED)
