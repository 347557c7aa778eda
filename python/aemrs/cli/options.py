"""The options and option helpers the commands share."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

from aemrs import _core
from aemrs.cli.errors import INTERRUPTED, UserError
from aemrs.evolve.config import FITNESS_HELP, GAConfig
from aemrs.evolve.options import SETTINGS, setting
from aemrs.evolve.schema import Setting, as_typed
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import MODEL_OPTIONS
from aemrs.sim.rooms import bundled_rooms_text

__all__ = [
    "CONFIG_OPTIONS",
    "EQUAL_BUDGET",
    "FIRST_SEED",
    "MAX_SEED_SPAN",
    "POPULATION",
    "READINGS_HELP",
    "ROOMS",
    "SEED",
    "STEPS",
    "TEST_TRIALS",
    "THREADS",
    "TRIALS",
    "Once",
    "check_ga",
    "check_seed_span",
    "click_type",
    "command_words",
    "executor_from",
    "executor_options",
    "ga_options",
    "given",
    "jobs_option",
    "need_matplotlib",
    "once_only",
    "reproduce_fields",
    "rerun_options",
    "rerun_recorder",
    "resumable_interrupt",
    "setting_option",
    "setting_options",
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


CONFIG_OPTIONS = tuple(s.name for s in SETTINGS)
"""The click parameter names of a run's settings (``train``'s, in its order)."""

READINGS_HELP = "The reading(s) to run; " + FITNESS_HELP.removeprefix("Fitness reading: ")
ROOMS = bundled_rooms_text()
STEPS = click.IntRange(1, _core.MAX_STEPS)
"""Steps per episode: the core's limit, checked before anything runs."""
# Options that are no run setting, bounded as the core or the configuration checks them:
# click checks a range when it parses the line (its message names the option) and shows it
# in --help, so the help and the check say the same.
TRIALS = click.IntRange(1, _core.MAX_TRIALS)
TEST_TRIALS = click.IntRange(1, _core.MAX_TEST_TRIALS)
POPULATION = click.IntRange(2, _core.MAX_POPULATION)
THREADS = click.IntRange(1, _core.MAX_THREADS)
SEED = click.IntRange(0, 2**64 - 1)
"""A run seed: any unsigned 64-bit integer."""
MAX_SEED_SPAN = 2**63 - 1
"""The largest seed of a range of run seeds: a spec file stores seeds as TOML (i64) ints."""
FIRST_SEED = click.IntRange(0, MAX_SEED_SPAN)
"""The first of a range of run seeds (``--first-seed``)."""


def click_type(s: Setting) -> Any:
    """The click type of a setting: its choices, the seed's range, a number's bounds, or text.

    A number's declared bounds (``low``, ``high``) become a click range, which click checks
    when it parses the line and shows in ``--help``: the help and the check agree.
    """
    if s.kind == "choice":
        return click.Choice([str(c) for c in s.choices])
    if s.kind == "seed":
        return SEED
    if s.kind == "int":
        low, high = (None if b is None else int(b) for b in (s.low, s.high))
        return click.IntRange(low, high) if (low, high) != (None, None) else int
    if s.kind == "float":
        if (s.low, s.high) == (None, None):
            return float
        return click.FloatRange(s.low, s.high)
    return {"text": str, "bool": bool}[s.kind]


def setting_option(name: str, *, multiple: bool = False, **override: Any) -> Callable[[F], F]:
    """The click option of run setting ``name`` (``evolve/options.py``), as declared there.

    ``override`` changes what the declaration says (``help``, ``default``) for one command;
    ``multiple`` makes a repeatable option (``sweep --case``), whose parameter is ``name + "s"``.
    """
    s = setting(name)
    flag = s.flag or ""
    decls = [f"{flag}/{s.secondary}" if s.secondary else flag, s.name + ("s" if multiple else "")]
    kwargs: dict[str, Any] = {"type": click_type(s), "help": s.help}
    if s.kind == "bool":
        kwargs.pop("type")
    if multiple:
        kwargs["multiple"] = True
    elif (s.default is not None and s.kind != "choice") or s.name in _SHOWN_CHOICES:
        kwargs |= {"default": s.default, "show_default": True}
    kwargs |= override
    return click.option(*decls, **kwargs)


_SHOWN_CHOICES = {"crossover", "scheme", "strategy", "noise_model", "fitness"} | set(MODEL_OPTIONS)
"""Choices whose default is a value (``--case`` and ``--select`` have none: worked out)."""


def setting_options(*names: str, **overrides: dict[str, Any]) -> Callable[[F], F]:
    """The options of run settings ``names``, in that order (``overrides``: name -> changes)."""

    def add(f: F) -> F:
        for name in reversed(names):
            f = setting_option(name, **overrides.get(name, {}))(f)
        return f

    return add


class Once(click.Option):
    """A single-valued option: given twice (``--case 1 --case 2``), refused, not overwritten."""

    def add_to_parser(self, parser: Any, ctx: click.Context) -> None:
        """Collect every occurrence (the parser keeps a list), so repeats can be counted."""
        self.multiple = True
        try:
            super().add_to_parser(parser, ctx)
        finally:
            self.multiple = False

    def handle_parse_result(self, ctx: click.Context, opts: Any, args: list[str]) -> Any:
        """Refuse a repeat with one usage error naming the option; else the one value."""
        given = opts.get(self.name) if self.name else None
        if isinstance(given, list):
            if len(given) > 1:
                raise click.UsageError(
                    f"{self.opts[0]} is given {len(given)} times: give it once", ctx
                )
            opts = {**opts, self.name: given[0]}
        return super().handle_parse_result(ctx, opts, args)


def once_only(command: click.Command) -> None:
    """Make every single-valued option of ``command`` (and its subcommands) a :class:`Once`."""
    for param in command.params:
        if type(param) is click.Option and not param.multiple and not param.count:
            param.__class__ = Once
    for sub in getattr(command, "commands", {}).values():
        once_only(sub)


def need_matplotlib(what: str) -> None:
    """Refuse ``what`` (an option) up front when matplotlib, an optional extra, is missing."""
    try:
        import matplotlib  # noqa: F401  (an optional dependency: checked before any run)
    except ImportError as exc:
        raise UserError(f"{what} needs matplotlib ({exc}): pip install 'aemrs[figures]'") from None


def rerun_recorder(path: str | Path | None, spawn: bool, connect: str | None) -> Any:
    """The ``RerunRecorder`` of ``--rerun`` / ``--rerun-spawn`` / ``--rerun-connect``."""
    from aemrs.viz.recording import RerunRecorder  # at start-up only with --rerun

    return RerunRecorder(path=path, spawn=spawn, connect=connect)


EQUAL_BUDGET = (
    "Generations per room of case 1 [60]; case 2, in one room, trains 3 times as many, the "
    "same budget (as the paper's 3 x 60 and 180)."
)


def ga_options(f: Any) -> Any:
    """The GA and episode options ``reproduce`` and ``study`` share with ``train``."""
    return setting_options(
        "population", "elites", "partners", "generations", "mutation_rate", "test_trials",
        "steps", generations={"help": EQUAL_BUDGET},
    )(f)  # fmt: skip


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
    from aemrs.experiments.executors import LocalExecutor, RayExecutor  # train needs none

    if o["ray_address"] and o["executor"] != "ray":
        raise click.UsageError("--ray-address needs --executor ray")
    if o["executor"] == "ray":
        if o["jobs"] is not None:
            raise click.UsageError("--jobs is for --executor local (Ray runs a task per CPU)")
        return RayExecutor(address=o["ray_address"], threads=o["threads"])
    return LocalExecutor(threads=o["threads"], jobs=o["jobs"])


def reproduce_fields(o: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(GAConfig changes, other TrainConfig fields) from the shared options."""
    ga = {s.name: o[s.name] for s in SETTINGS if s.target == "ga" and s.name in o}
    fields = {
        s.name: o[s.name]
        for s in SETTINGS
        if s.name in o and (s.target == "field" or s.name == "room_set")
        and s.name not in ("case", "seed", "fitness")
    }  # fmt: skip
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
    ga = {s.name: o[s.name] for s in SETTINGS if s.target == "ga" and s.name in o}
    try:
        GAConfig(**ga)
    except ConfigError as exc:
        raise as_typed(exc, SETTINGS) from None


def resumable_interrupt(ctx: click.Context) -> None:
    """Ctrl-C in a multi-run command: say how to continue and exit 130."""
    click.echo("\nInterrupted; finished runs are kept. Run the same command to continue.", err=True)
    ctx.exit(INTERRUPTED)


def given(ctx: click.Context, name: str) -> bool:
    """Whether option ``name`` was given (not its default)."""
    return ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT


_NO_RESULT = ("threads", "jobs", "quiet", "executor", "ray_address")
"""Options no result depends on: left out of the command a report quotes."""


def command_words(ctx: click.Context, command: str) -> list[str]:
    """The command line as given, without its defaults and the options of ``_NO_RESULT``."""
    words = [command]
    for param in ctx.command.params:
        name, value = param.name or "", ctx.params.get(param.name or "")
        if name in _NO_RESULT or not given(ctx, name):
            continue
        if isinstance(value, bool):
            if value or param.secondary_opts:
                words.append(param.opts[0] if value else param.secondary_opts[0])
        elif isinstance(value, tuple):
            words += [f"{param.opts[0]} {v}" for v in value]
        else:
            words.append(f"{param.opts[0]} {value}")
    return words
