"""The ``aemrs`` command line (click): train, eval, rooms, reproduce, study, results, etc.

The commands: train, eval, rooms, reproduce, sweep, study, ceiling, results (cli.py) and
replay, figures (commands_viz.py). Bad input of any kind (options, room files, genome files, run
directories) prints one line ``Error: ...`` and exits with status 2, without a traceback,
before any file is written. Ctrl-C exits with status 130 in every command and phase; files
are replaced whole (``aemrs.runs.atomic_write_text``) but for a run's appended
``history.csv`` (whose partial last line is never read as a row), so nothing is left
half-written.
"""

from __future__ import annotations

import copy
import os
import tomllib
from pathlib import Path
from typing import Any

import click
import numpy as np

from aemrs import _core, commands_viz
from aemrs.buildinfo import warn_if_debug_build
from aemrs.config import (
    CROSSOVERS,
    DEFAULT_FITNESS,
    DEFAULT_NOISE_MODEL,
    DEFAULT_ROOM_SET,
    FITNESS_RULES,
    LEGACY_FITNESS,
    LEGACY_NOISE_MODEL,
    NOISE_MODELS,
    ROOM_SETS,
    SCHEMES,
    SELECTIONS,
    build_config,
    bundled_rooms_text,
    default_test_rooms,
)
from aemrs.config import load_room as _load_room
from aemrs.progress import ProgressBar

__all__ = ["cli", "main"]


class UserError(click.ClickException):
    """A user error shown as one ``Error: ...`` line, exit status 2."""

    exit_code = 2


def _one_line(text: str) -> str:
    return "; ".join(line.strip() for line in str(text).splitlines() if line.strip())


def user_error(exc: BaseException) -> UserError:
    """Build the one-line user error for an ``AemrsError`` or ``OSError``."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return UserError(f"{exc.filename}: {exc.strerror or exc}")
    return UserError(_one_line(str(exc)) or type(exc).__name__)


INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT), in every command and phase."""


class _Group(click.Group):
    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except BrokenPipeError:  # `aemrs ... | head`: click exits quietly (status 1)
            raise
        except (_core.AemrsError, OSError) as exc:
            raise user_error(exc) from None
        except KeyboardInterrupt:  # a phase without its own message (click would exit 1)
            click.echo("\nInterrupted.", err=True)
            raise click.exceptions.Exit(INTERRUPTED) from None


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(version=_core.__version__, prog_name="aemrs")
def cli() -> None:
    """Evolve neural Khepera controllers that explore rooms (Navarro et al.)."""


def main() -> None:
    """Entry point of the ``aemrs`` script."""
    cli(prog_name="aemrs")


# --------------------------------------------------------------------------- train

_CONFIG_OPTIONS = (
    "case", "schedule", "room", "generations", "population", "seed", "trials", "test_trials",
    "test_rooms", "steps", "noise", "noise_model", "fitness", "crossover", "scheme", "select",
    "elites", "partners", "mutation_rate",
)  # fmt: skip

_FITNESS_HELP = (
    "Fitness reading: footprint = zones the swept body covers / zones it can reach; "
    "centre = the centre's zone after each step / min(steps + 1, zones it can reach)."
)
_READINGS_HELP = "The reading(s) to run; " + _FITNESS_HELP.removeprefix("Fitness reading: ")
_NOISE_MODEL_HELP = "Sensor noise: ±5 % of the reading (multiplicative) or of full scale."
_ROOMS = bundled_rooms_text()
_STEPS = click.IntRange(1, _core.MAX_STEPS)
"""Steps per episode: the core's limit, checked before anything runs."""


def _default_out(config: Any) -> Path:
    name = f"case{config.case}" if config.case else "run"
    base = Path("runs") / f"{name}-s{config.seed}"
    out, n = base, 1
    while (out / "config.json").exists():
        n += 1
        out = base.with_name(f"{base.name}-{n}")
    return out


def _need_matplotlib(what: str) -> None:
    try:
        import matplotlib  # noqa: F401  (an optional dependency: checked before any run)
    except ImportError as exc:
        raise UserError(f"{what} needs matplotlib ({exc}): pip install 'aemrs[figures]'") from None


def _rerun_recorder(path: str | None, spawn: bool, connect: str | None) -> Any:
    try:
        from aemrs.recording import RerunRecorder
    except ImportError as exc:
        raise UserError(
            f"--rerun: the recording module cannot be imported ({exc}); rerun-sdk is a required "
            "dependency of aemrs, so the install is broken: repair it with "
            "pip install 'rerun-sdk>=0.41,<0.42'"
        ) from None
    return RerunRecorder(path=path, spawn=spawn, connect=connect)


@cli.command("train")
@click.option("--case", type=click.Choice(["1", "2"]), help="The paper's experiment [1].")
@click.option("--schedule", help="Rooms and generations, e.g. 4:60,5:60,6:60 or my.toml:100.")
@click.option("--room", help=f"Single training room: {_ROOMS} or a room TOML file.")
@click.option("--generations", type=int, help="Generations per room [case 1: 60, else 180].")
@click.option("--population", type=int, default=200, show_default=True)
@click.option("--seed", type=click.IntRange(0, 2**64 - 1), default=0, show_default=True)
@click.option("--trials", type=int, default=1, show_default=True, help="Episodes/individual.")
@click.option("--test-trials", type=int, default=10, show_default=True)
@click.option("--test-rooms", help=f"Rooms to test in, e.g. 1,2,my.toml [{_ROOMS}].")
@click.option("--set", "room_set", type=click.Choice(ROOM_SETS),
              help="Bundled room set of the case's rooms, of plain room numbers and of the "
              f"default test rooms [{DEFAULT_ROOM_SET}].")  # fmt: skip
@click.option("--steps", type=_STEPS, default=1000, show_default=True)
@click.option("--noise/--no-noise", default=True, show_default=True, help="Sensor noise.")
@click.option("--noise-model", type=click.Choice(NOISE_MODELS), default=DEFAULT_NOISE_MODEL,
              show_default=True, help=_NOISE_MODEL_HELP)  # fmt: skip
@click.option("--fitness", type=click.Choice(FITNESS_RULES), default=DEFAULT_FITNESS,
              show_default=True, help=_FITNESS_HELP)  # fmt: skip
@click.option("--crossover", type=click.Choice(CROSSOVERS), default="uniform", show_default=True)
@click.option("--scheme", type=click.Choice(SCHEMES), default="paper", show_default=True,
              help="paper: 10 elites kept + 100 children + 90 random; "
              "literal: 100 children + 100 random.")  # fmt: skip
@click.option("--select", type=click.Choice(SELECTIONS), default="last", show_default=True,
              help="Hand on the best of the last generation or the best ever seen.")  # fmt: skip
@click.option("--elites", type=int, default=10, show_default=True)
@click.option("--partners", type=int, default=10, show_default=True, help="Mates per elite.")
@click.option("--mutation-rate", type=float, default=0.01, show_default=True)
@click.option("--threads", type=click.IntRange(min=1), help="Worker threads [all cores].")
@click.option("--out", type=click.Path(file_okay=False), help="Run dir [runs/case1-s0...].")
@click.option("--resume", type=click.Path(exists=True, file_okay=False),
              help="Continue the run in this dir from its last checkpoint.")  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.option("--rerun", "rerun_path", type=click.Path(dir_okay=False),
              help="Record the run into this .rrd file.")  # fmt: skip
@click.option("--rerun-spawn", is_flag=True, help="Stream to a newly spawned rerun viewer.")
@click.option("--rerun-connect", metavar="URL", help="Stream to a running rerun viewer.")
@click.option("--figures", is_flag=True, help="Write PNG figures into the run dir at the end.")
@click.pass_context
def train_command(ctx: click.Context, **o: Any) -> None:
    """Evolve a controller (the paper's case 1 by default) and test it in the bundled rooms.

    Everything is checked (options, rooms, the run directory) before anything is written.
    """
    from aemrs.train import TrainInterrupted, check_resume, check_start, train

    if o["resume"]:
        given = [
            "--" + name.replace("_", "-")
            for name in (*_CONFIG_OPTIONS, "out")
            if ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT
        ]
        if given:
            raise click.UsageError(
                f"--resume continues with the run's saved settings; drop {', '.join(given)}"
            )
        out, config = Path(o["resume"]), None
        label = f"resuming {out}"
        check_resume(out)
    else:
        config = build_config(
            case=int(o["case"]) if o["case"] else None,
            schedule=o["schedule"],
            room=o["room"],
            generations=o["generations"],
            test_rooms=o["test_rooms"],
            room_set=o["room_set"],
            ga={k: o[k] for k in ("population", "crossover", "scheme", "elites", "partners")}
            | {"mutation_rate": o["mutation_rate"]},
            seed=o["seed"],
            trials=o["trials"],
            test_trials=o["test_trials"],
            steps=o["steps"],
            noise=o["noise"],
            noise_model=o["noise_model"],
            fitness=o["fitness"],
            select=o["select"],
        )
        out = Path(o["out"]) if o["out"] else _default_out(config)
        check_start(config, out)
        what = f"case {config.case}" if config.case else "custom schedule"
        label = f"training {what}, seed {config.seed}, {config.generations} generations -> {out}"
    if o["figures"]:
        _need_matplotlib("--figures")
    warn_if_debug_build()
    if not o["quiet"]:
        click.echo(label, err=True)
    bar = None if o["quiet"] else ProgressBar()
    callbacks: list[Any] = [bar] if bar else []
    recorder = None
    if o["rerun_path"] or o["rerun_spawn"] or o["rerun_connect"]:
        recorder = _rerun_recorder(o["rerun_path"], o["rerun_spawn"], o["rerun_connect"])
        callbacks.append(recorder)
    try:
        result = train(
            config, out_dir=out, callbacks=callbacks, resume=bool(o["resume"]),
            threads=o["threads"],
        )  # fmt: skip
    except TrainInterrupted as exc:
        if bar:
            bar.close()
        click.echo(
            f"Interrupted: {exc.completed} generation(s) saved in {out}. "
            f"Resume with: aemrs train --resume {out}",
            err=True,
        )
        ctx.exit(INTERRUPTED)
    finally:
        if recorder is not None:
            recorder.close()
    _print_tests(result.tests, case=result.config.case)
    cfg = result.config
    noise = f"{cfg.noise_model} sensor noise" if cfg.noise else "no sensor noise"
    click.echo(
        f"Fitness reading {cfg.fitness}, {noise}. Why these numbers differ from the paper's "
        "Table 1: docs/fidelity.md (and docs/rooms.md for the room sets).",
        err=True,
    )
    click.echo(f"Saved in {out}: best.json, history.csv, table.md", err=True)
    if o["figures"]:
        from aemrs.figures import write_run_figures

        for path in write_run_figures(out):
            click.echo(f"Figure: {path}", err=True)
    if o["rerun_path"]:
        click.echo(
            f"Recording: {o['rerun_path']} (look at it with: rerun {o['rerun_path']})", err=True
        )


def _print_tests(tests: Any, *, case: int | None) -> None:
    from aemrs.evaluation import format_table

    click.echo(format_table(tests, case=case), nl=False)


# --------------------------------------------------------------------------- eval


@cli.command("eval")
@click.argument("genome_file", metavar="BEST.json", type=click.Path(dir_okay=False))
@click.option("--rooms", multiple=True,
              help=f"Rooms to test in: {_ROOMS} or TOML files [the run's test rooms].")  # fmt: skip
@click.option("--trials", type=click.IntRange(min=1), help="Trials per room [the run's].")
@click.option("--seed", type=click.IntRange(0, 2**64 - 1), help="Run seed [the genome's].")
@click.option("--steps", type=_STEPS, help="Steps per episode [the genome's].")
@click.option("--noise/--no-noise", default=None, help="Sensor noise [the genome's].")
@click.option("--noise-model", type=click.Choice(NOISE_MODELS),
              help="Sensor noise model [the genome's].")  # fmt: skip
@click.option("--fitness", type=click.Choice(FITNESS_RULES), help="Fitness reading [the genome's].")
@click.option("--threads", type=click.IntRange(min=1))
@click.option(
    "--out",
    type=click.Path(file_okay=False),
    help="Write table.csv, table.md, eval.json (settings) here.",
)
def eval_command(genome_file: str, **o: Any) -> None:
    """Test a saved genome (a run's best.json) in rooms: exploration % per room.

    With no options it scores the run's own test (its rooms, trials, steps, noise, fitness
    reading and seed) and prints exactly the run's table.md; a subset of rooms gives the
    same rows (each room's test stream depends on the room alone).
    """
    from aemrs import runs
    from aemrs.config import parse_rooms
    from aemrs.evaluation import test_genome, write_tables
    from aemrs.runs import load_genome

    genome, doc = load_genome(genome_file)
    saved = runs.genome_config(doc)
    if o["out"] and any((Path(o["out"]) / f).exists() for f in (runs.CONFIG, runs.BEST)):
        raise UserError(
            f"--out {o['out']}: holds a run; eval never overwrites a run's files, "
            "choose another folder"
        )
    if o["rooms"]:
        specs = parse_rooms(",".join(o["rooms"]), where="--rooms")
    else:
        rooms = saved.get("test_rooms") or list(default_test_rooms())
        if not isinstance(rooms, list) or not all(isinstance(r, str) for r in rooms):
            raise UserError(f"{genome_file}: field 'config.test_rooms': expected room specs")
        specs = parse_rooms(",".join(rooms), where=f"{genome_file}: config.test_rooms")
    trials = o["trials"] or saved.get("test_trials", 10)
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise UserError(f"{genome_file}: field 'config.test_trials': expected an integer >= 1")
    seed = o["seed"] if o["seed"] is not None else doc.get("seed", 0)
    steps = o["steps"] or saved.get("steps", 1000)
    noise = o["noise"] if o["noise"] is not None else saved.get("noise", True)
    noise_model = o["noise_model"] or saved.get("noise_model", LEGACY_NOISE_MODEL)
    fitness = o["fitness"] or saved.get("fitness", LEGACY_FITNESS)
    if not isinstance(seed, int) or not isinstance(steps, int) or not isinstance(noise, bool):
        raise UserError(f"{genome_file}: fields 'seed', 'config.steps', 'config.noise' are bad")
    case = saved.get("case")
    tests = test_genome(
        genome, specs, trials=trials, seed=seed, steps=steps, noise=noise,
        noise_model=noise_model, fitness=fitness, case=case if case in (1, 2) else None,
        threads=o["threads"],
    )  # fmt: skip
    _print_tests(tests, case=case)
    if o["out"]:
        from aemrs.runs import write_json

        Path(o["out"]).mkdir(parents=True, exist_ok=True)
        write_tables(o["out"], tests, case=case)
        write_json(
            Path(o["out"]) / "eval.json",
            {
                "format": "aemrs-eval",
                "version": 1,
                "aemrs_version": _core.__version__,
                "genome_file": str(Path(genome_file).resolve()),
                "genome": genome.tolist(),
                "rooms": list(specs),
                "trials": trials,
                "seed": seed,
                "steps": steps,
                "noise": noise,
                "noise_model": noise_model,
                "fitness": fitness,
            },
        )


# --------------------------------------------------------------------------- rooms


@cli.group("rooms", cls=_Group)
def rooms_group() -> None:
    """List, show and validate rooms."""


@rooms_group.command("list")
@click.option("--set", "room_sets", type=click.Choice(ROOM_SETS), multiple=True,
              help="Only this bundled set (repeatable) [default: every set].")  # fmt: skip
def rooms_list(room_sets: tuple[str, ...]) -> None:
    """List the bundled rooms, set by set (SET:N names a room wherever a room is taken)."""
    from concurrent.futures import ThreadPoolExecutor

    specs = [s for rs in room_sets or ROOM_SETS for s in default_test_rooms(rs)]
    with ThreadPoolExecutor(os.cpu_count()) as pool:  # preparing a room releases the GIL
        rooms = list(pool.map(_load_room, specs))
    width = max(len(r.name) for r in rooms)
    key = max(len(s) for s in specs)
    click.echo(f"{'room':<{key}} {'name':<{width}}  walls  obstacles  Z_max  centre zones")
    for n, r in zip(specs, rooms, strict=True):
        walls = len(r.walls) - 4
        click.echo(
            f"{n:<{key}} {r.name:<{width}}  {walls:>5}  {len(r.obstacles):>9}  {r.max_zones:>5}"
            f"  {r.centre_zones:>12}"
        )


@rooms_group.command("show")
@click.argument("room", metavar="N|SET:N|FILE")
@click.option("--toml", "as_toml", is_flag=True, help="Print the room as TOML.")
def rooms_show(room: str, as_toml: bool) -> None:
    """Show a room's summary and its zone map (# unreachable, . reachable)."""
    r = _load_room(room)
    if as_toml:
        click.echo(r.to_toml(), nl=False)
        return
    x, y, heading = r.start
    click.echo(f"{r.name}  ({r.source})")
    click.echo(
        f"size {r.size:g} mm, {r.zones}x{r.zones} zones, Z_max {r.max_zones} (footprint), "
        f"{r.centre_zones} zones a centre can reach (centre: Z_max = min(steps + 1, that))"
    )
    click.echo(f"{len(r.walls) - 4} inner walls, {len(r.obstacles)} obstacles")
    click.echo(f"start x={x:g} y={y:g} heading={np.degrees(heading):g} deg")
    grid = r.zone_map()
    for row in grid[::-1]:
        click.echo("".join("#" if v < 0 else "." for v in row))


@rooms_group.command("validate")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.pass_context
def rooms_validate(ctx: click.Context, files: tuple[str, ...]) -> None:
    """Check room TOML files; exit status 2 if any is invalid."""
    bad = 0
    for f in files:
        try:
            r = _core.Room.load(f)
        except (_core.AemrsError, OSError) as exc:
            bad += 1
            click.echo(f"Error: {user_error(exc).message}", err=True)
        else:
            click.echo(f"ok: {f}: {r.name}, Z_max {r.max_zones}")
    if bad:
        ctx.exit(2)


# --------------------------------------------------------------------------- reproduce


def _ga_options(f: Any) -> Any:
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
            click.option("--steps", type=_STEPS, default=1000, show_default=True),
        ]
    ):
        f = opt(f)
    return f


def _executor_options(f: Any) -> Any:
    """``--executor local|ray`` and ``--ray-address`` (sweep and reproduce)."""
    f = click.option("--ray-address", metavar="auto|HOST:PORT",
                     help="A running Ray cluster [start a local Ray instance].")(f)  # fmt: skip
    return click.option("--executor", type=click.Choice(["local", "ray"]), default="local",
                        show_default=True,
                        help="In this process, or one Ray task per run.")(f)  # fmt: skip


def _executor(o: dict[str, Any]) -> Any:
    """The executor of ``--executor`` / ``--ray-address`` / ``--threads``."""
    from aemrs.executors import LocalExecutor, RayExecutor

    if o["ray_address"] and o["executor"] != "ray":
        raise click.UsageError("--ray-address needs --executor ray")
    if o["executor"] == "ray":
        return RayExecutor(address=o["ray_address"], threads=o["threads"])
    return LocalExecutor(threads=o["threads"])


def _reproduce_fields(o: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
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


@cli.command("reproduce")
@click.option("--seeds", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--first-seed", type=click.IntRange(0, 2**63), default=0, show_default=True)
@click.option("--fitness", type=click.Choice([*FITNESS_RULES, "both"]), default="both",
              show_default=True, help=_READINGS_HELP)  # fmt: skip
@click.option("--out", type=click.Path(file_okay=False), default="runs/reproduce",
              show_default=True, help="Runs in OUT/<reading>/case{1,2}-s{seed}.")  # fmt: skip
@_ga_options
@click.option("--crossover", type=click.Choice(CROSSOVERS), default="uniform", show_default=True)
@click.option("--scheme", type=click.Choice(SCHEMES), default="paper", show_default=True)
@click.option("--select", type=click.Choice(SELECTIONS), default="last", show_default=True)
@click.option("--trials", type=int, default=1, show_default=True, help="Episodes/individual.")
@click.option("--noise/--no-noise", default=True, show_default=True, help="Sensor noise.")
@click.option("--noise-model", type=click.Choice(NOISE_MODELS), default=DEFAULT_NOISE_MODEL,
              show_default=True, help=_NOISE_MODEL_HELP)  # fmt: skip
@click.option(
    "--set",
    "room_set",
    type=click.Choice(ROOM_SETS),
    help=f"Bundled room set of both cases and the test rooms [{DEFAULT_ROOM_SET}].",
)
@click.option("--threads", type=click.IntRange(min=1), help="Worker threads [all cores].")
@click.option("--quiet", is_flag=True, help="No progress bars.")
@_executor_options
@click.pass_context
def reproduce_command(ctx: click.Context, **o: Any) -> None:
    """Case 1 and case 2 for N seeds per fitness reading: Table 1 with CIs, paired tests.

    A preset of `aemrs sweep` (cases 1 and 2, a grid over the readings) with the paper's
    baselines and paired tests; --executor ray runs each run as a Ray task.
    """
    from aemrs.reproduce import reproduce

    seeds = range(o["first_seed"], o["first_seed"] + o["seeds"])
    ga, fields = _reproduce_fields(o)
    executor = _executor(o)
    warn_if_debug_build()

    def callbacks(fitness: str, case: int, seed: int) -> list[Any]:
        if o["quiet"]:
            return []
        return [ProgressBar(prefix=f"{fitness} case {case} seed {seed}")]

    progress = None
    if o["executor"] == "ray" and not o["quiet"]:  # runs elsewhere: one bar over them
        from aemrs.progress import SweepProgress

        progress = SweepProgress()
    try:
        result = reproduce(
            seeds, out_dir=o["out"], fitness=o["fitness"], ga=ga, generations=o["generations"],
            callbacks=callbacks, threads=o["threads"], executor=executor, progress=progress,
            **fields,
        )  # fmt: skip
    except KeyboardInterrupt:
        _resumable_interrupt(ctx)
    finally:
        executor.close()
    click.echo(result.table, nl=False)
    click.echo(f"Saved in {o['out']}: reproduce.md, reproduce.csv, reproduce.json", err=True)


def _resumable_interrupt(ctx: click.Context) -> None:
    """Ctrl-C in a multi-run command: say how to continue and exit 130."""
    click.echo("\nInterrupted; finished runs are kept. Run the same command to continue.", err=True)
    ctx.exit(INTERRUPTED)


# --------------------------------------------------------------------------- sweep

_SWEEP_FIXED = (
    "room", "generations", "population", "trials", "test_trials", "test_rooms", "room_set", "steps",
    "noise", "noise_model", "fitness", "crossover", "scheme", "select", "elites", "partners",
    "mutation_rate",
)  # fmt: skip
"""``aemrs train`` options a sweep takes as fixed settings (the same click options)."""
_TRAIN_PARAMS = {p.name: p for p in train_command.params}


def _with_train_options(f: Any) -> Any:
    """Give a command ``aemrs train``'s setting options (copies of the same click options)."""
    for name in reversed(_SWEEP_FIXED):  # click lists decorated options bottom-up
        f.__click_params__ = [*getattr(f, "__click_params__", []), copy.copy(_TRAIN_PARAMS[name])]
    return f


def _grid_values(text: str, ctx: click.Context) -> tuple[str, tuple[Any, ...]]:
    """``KEY=V1,V2,...`` (or ``;``-separated, for values holding commas) -> (setting, values)."""
    from aemrs.sweep import check_key

    key, sep, values = text.partition("=")
    where = f"--grid {text}"
    if not sep or not key.strip():
        raise UserError(f"{where}: expected KEY=V1,V2,... (e.g. crossover=uniform,one-point)")
    name = check_key(key, where="--grid", grid=True)
    param = _TRAIN_PARAMS[name]
    parts = [v.strip() for v in values.split(";" if ";" in values else ",")]
    if not all(parts):
        raise UserError(f"{where}: {name}: empty value (expected V1,V2,...)")
    out = []
    for v in parts:
        try:
            out.append(param.type.convert(v, param, ctx))
        except click.BadParameter as exc:
            raise UserError(f"--grid {name}: {v!r}: {exc.message}") from None
    return name, tuple(out)


@cli.command("sweep")
@click.argument("spec_file", metavar="[SPEC.toml]", required=False,
                type=click.Path(exists=True, dir_okay=False))  # fmt: skip
@click.option("--case", "cases", type=click.Choice(["1", "2"]), multiple=True,
              help="A paper experiment (repeatable: --case 1 --case 2).")  # fmt: skip
@click.option("--schedule", "schedules", multiple=True,
              help="A schedule ROOM:GENERATIONS,... (repeatable).")  # fmt: skip
@click.option("--seeds", type=click.IntRange(min=1), default=1, show_default=True,
              help="Seeds per grid cell and experiment.")  # fmt: skip
@click.option("--first-seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True)
@click.option("--grid", "grid", multiple=True, metavar="KEY=V1,V2,...",
              help="Vary a train option (repeatable): crossover=uniform,one-point.")  # fmt: skip
@_with_train_options
@click.option("--out", type=click.Path(file_okay=False),
              help="The sweep folder [the spec's out, else runs/sweep].")  # fmt: skip
@_executor_options
@click.option("--threads", type=click.IntRange(min=1),
              help="Threads per run [local: all cores; ray: 1, its CPUs].")  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.pass_context
def sweep_command(ctx: click.Context, spec_file: str | None, **o: Any) -> None:
    """Run a grid of training runs (locally or on Ray) and summarise it per grid cell.

    Each run is what `aemrs train` makes of its settings, in OUT/<grid values>/<case>-s<seed>;
    OUT/summary.md, summary.csv and summary.png give per cell and test room the mean ± 95 %
    CI over seeds. Running the same sweep again continues it (finished runs are kept).
    """
    from aemrs.progress import SweepProgress
    from aemrs.sweep import SUMMARY_CSV, SUMMARY_MD, SUMMARY_PNG, SweepSpec, sweep

    def given(name: str) -> bool:
        return ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT

    if spec_file is not None:
        flags = {n: "--" + n.replace("_", "-") for n in (*_SWEEP_FIXED, "seeds", "first_seed")}
        flags |= {"cases": "--case", "schedules": "--schedule", "grid": "--grid"}
        dropped = [flag for n, flag in flags.items() if given(n)]
        if dropped:
            raise click.UsageError(
                f"{spec_file} holds the sweep's settings; drop {', '.join(dropped)}"
            )
        spec = SweepSpec.from_toml(spec_file)
        doc_out = tomllib.loads(Path(spec_file).read_text(encoding="utf-8")).get("out")
        if doc_out is not None and not isinstance(doc_out, str):
            raise UserError(f"{spec_file}: field 'out': expected a folder name (a string)")
        out = Path(o["out"] or doc_out or "runs/sweep")
    else:
        grid = [_grid_values(g, ctx) for g in o["grid"]]
        fixed = [(n, o[n]) for n in _SWEEP_FIXED if given(n)]
        spec = SweepSpec(
            settings=tuple(fixed),
            cases=tuple(int(c) for c in o["cases"]),
            schedules=tuple(o["schedules"]),
            grid=tuple(grid),
            seeds=o["seeds"],
            first_seed=o["first_seed"],
        )
        out = Path(o["out"] or "runs/sweep")
    executor = _executor(o)
    warn_if_debug_build()
    progress = None if o["quiet"] else SweepProgress()
    try:
        result = sweep(spec, out_dir=out, executor=executor, progress=progress)
    except KeyboardInterrupt:
        _resumable_interrupt(ctx)
    finally:
        executor.close()
    click.echo(result.table, nl=False)
    written = [n for n in (SUMMARY_MD, SUMMARY_CSV, SUMMARY_PNG) if (out / n).is_file()]
    ran = sum(result.trained.values())
    click.echo(
        f"{len(result.runs)} runs ({ran} run now, {len(result.runs) - ran} already done); "
        f"saved in {out}: sweep.toml, {', '.join(written)}",
        err=True,
    )
    if SUMMARY_PNG not in written:
        click.echo("No summary.png: it needs matplotlib (pip install 'aemrs[figures]')", err=True)
    if getattr(executor, "startup_seconds", None) is not None:
        click.echo(f"Ray start-up: {executor.startup_seconds:.1f} s", err=True)


# --------------------------------------------------------------------------- study


@cli.command("study")
@click.option("--seeds", type=click.IntRange(min=1), default=10, show_default=True,
              help="Seeds 0..N-1 per row.")  # fmt: skip
@click.option("--confirm-seeds", type=click.IntRange(min=1), default=30, show_default=True,
              help="Seeds 0..M-1 of the confirmation, closer reading (M >= N).")  # fmt: skip
@click.option("--out", type=click.Path(file_okay=False), default="runs/study",
              show_default=True, help="Run directories (reused when re-run).")  # fmt: skip
@click.option("--doc", type=click.Path(dir_okay=False), default="docs/fidelity.md",
              show_default=True, help="The Markdown report to write.")  # fmt: skip
@click.option("--figure", type=click.Path(dir_okay=False), default="docs/img/fidelity.png",
              show_default=True, help="The PNG figure to write.")  # fmt: skip
@_ga_options
@click.option("--cma-episodes", type=click.IntRange(min=1),
              help="CMA-ES episodes per seed [population x case 1 generations].")  # fmt: skip
@click.option(
    "--set",
    "sets",
    type=click.Choice(ROOM_SETS),
    multiple=True,
    help=f"A bundled room set to study (repeat for several) [all: {', '.join(ROOM_SETS)}].",
)
@click.option("--cma-popsize", type=click.IntRange(min=2), default=24, show_default=True,
              help="CMA-ES candidates per generation.")  # fmt: skip
@click.option("--ceiling-episodes", type=click.IntRange(min=1), default=72_000,
              show_default=True, help="The ceiling's budget per specialist.")  # fmt: skip
@click.option("--ceiling-seeds", type=click.IntRange(min=1), default=2, show_default=True,
              help="The ceiling's seeds per room.")  # fmt: skip
@click.option("--threads", type=click.IntRange(min=1), help="Worker threads [all cores].")
@click.option("--quiet", is_flag=True, help="No progress bars.")
@click.pass_context
def study_command(ctx: click.Context, **o: Any) -> None:
    """The fidelity study of Table 1: write docs/fidelity.md and its figure."""
    try:
        import cma  # noqa: F401  (an optional dependency: checked before any run starts)
    except ImportError as exc:
        raise UserError(f"study needs cma ({exc}): pip install 'aemrs[cma]'") from None
    _need_matplotlib("study")
    from aemrs.study import study

    ga, fields = _reproduce_fields(o)
    given = [
        name
        for name in ctx.params
        if name not in ("threads", "quiet")
        and ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT
    ]
    flag = {p.name: p.opts[0] for p in ctx.command.params}  # sets is --set
    command = " ".join(
        ["aemrs study"]
        + [
            " ".join(f"{flag[name]} {v}" for v in value) if isinstance(value, tuple)
            else f"{flag[name]} {value}"
            for name in given
            for value in [ctx.params[name]]
        ]
    )  # fmt: skip

    def callbacks(row: str, fitness: str, case: int, seed: int) -> list[Any]:
        if o["quiet"]:
            return []
        return [ProgressBar(prefix=f"{row}: {fitness} case {case} seed {seed}")]

    def log(line: str) -> None:
        if not o["quiet"]:
            click.echo(line, err=True)

    warn_if_debug_build()
    try:
        result = study(
            seeds=o["seeds"], confirm_seeds=o["confirm_seeds"], out_dir=o["out"],
            doc=o["doc"], figure=o["figure"], ga=ga, generations=o["generations"],
            cma_episodes=o["cma_episodes"], cma_popsize=o["cma_popsize"],
            ceiling_episodes=o["ceiling_episodes"], ceiling_seeds=o["ceiling_seeds"],
            sets=o["sets"] or None, callbacks=callbacks, log=log, threads=o["threads"],
            command=command, **fields,
        )  # fmt: skip
    except KeyboardInterrupt:
        _resumable_interrupt(ctx)
    click.echo(result.conclusion, nl=False)
    click.echo(f"Wrote {o['doc']} and its figures, {o['figure']} first (runs in {o['out']})",
               err=True)  # fmt: skip


# --------------------------------------------------------------------------- ceiling


@cli.command("ceiling")
@click.option("--rooms", help=f"Rooms, e.g. structured:1,structured:4,my.toml [every room of "
              f"--set] ({_ROOMS}).")  # fmt: skip
@click.option("--set", "room_set", type=click.Choice(ROOM_SETS), default=DEFAULT_ROOM_SET,
              show_default=True, help="Set of the default rooms and plain numbers.")  # fmt: skip
@click.option("--episodes", type=click.IntRange(min=1), default=72_000, show_default=True,
              help="CMA-ES episode budget of each run.")  # fmt: skip
@click.option("--seeds", type=click.IntRange(min=1), default=3, show_default=True,
              help="Runs per row, seeds 0..N-1.")  # fmt: skip
@click.option("--generalist", is_flag=True, help="Also optimise one controller on all the rooms.")
@click.option("--growth", metavar="ROOM",
              help="Instead: ROOM's specialist at each of --budgets.")  # fmt: skip
@click.option("--budgets", metavar="E1,E2,...",
              help="Budgets of --growth [18000,72000,288000].")  # fmt: skip
@click.option("--fitness", type=click.Choice(FITNESS_RULES), default=DEFAULT_FITNESS,
              show_default=True, help=_FITNESS_HELP)  # fmt: skip
@click.option("--noise/--no-noise", default=True, show_default=True, help="Sensor noise.")
@click.option("--noise-model", type=click.Choice(NOISE_MODELS), default=DEFAULT_NOISE_MODEL,
              show_default=True, help=_NOISE_MODEL_HELP)  # fmt: skip
@click.option("--steps", type=_STEPS, default=1000, show_default=True)
@click.option("--test-trials", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--trials", type=click.IntRange(min=1), default=1, show_default=True,
              help="Training episodes (noise streams) per candidate and room.")  # fmt: skip
@click.option("--threads", type=click.IntRange(min=1), help="Worker threads [all cores].")
@click.option("--out", type=click.Path(file_okay=False), default="runs/ceiling",
              show_default=True, help="Runs (reused), ceiling.md, ceiling.csv.")  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress lines.")
@click.pass_context
def ceiling_command(ctx: click.Context, **o: Any) -> None:
    """What the controller class reaches per room: CMA-ES specialists, the transfer matrix.

    A lower bound on the class's ceiling (what one optimiser found with that budget), beside
    the paper's values, the best scripted baseline and an open-loop boustrophedon.
    """
    from aemrs.ceiling import DEFAULT_BUDGETS, ceiling, growth
    from aemrs.config import parse_rooms

    def given(name: str) -> bool:
        return ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT

    if o["growth"] is not None:
        dropped = [f"--{n}" for n in ("rooms", "episodes", "generalist") if given(n)]
        if dropped:
            raise UserError(
                f"--growth runs one room at each of --budgets; drop {', '.join(dropped)}"
            )
    elif o["budgets"] is not None:
        raise UserError("--budgets: only with --growth ROOM")
    budgets = DEFAULT_BUDGETS
    if o["budgets"] is not None:
        parts = [p.strip() for p in o["budgets"].split(",")]
        if not all(p.isdigit() and int(p) >= 1 for p in parts):
            raise UserError(f"--budgets {o['budgets']}: expected episode counts, e.g. 18000,72000")
        budgets = tuple(int(p) for p in parts)
    try:
        import cma  # noqa: F401  (an optional dependency: checked before any run starts)
    except ImportError as exc:
        raise UserError(f"ceiling needs cma ({exc}): pip install 'aemrs[cma]'") from None
    words = ["aemrs ceiling"]
    for name in ctx.params:
        if name in ("threads", "quiet") or not given(name):
            continue
        value = ctx.params[name]
        flag = "--" + ("set" if name == "room_set" else name.replace("_", "-"))
        if isinstance(value, bool):
            words.append(flag if value else f"--no-{name}")
        else:
            words.append(f"{flag} {value}")
    settings = {
        k: o[k]
        for k in ("seeds", "fitness", "noise", "noise_model", "steps", "test_trials", "trials")
    }
    log = None if o["quiet"] else (lambda line: click.echo(line, err=True))
    try:
        if o["growth"] is not None:
            (room,) = parse_rooms(o["growth"], where="--growth", default_set=o["room_set"])
            result: Any = growth(
                room, budgets=budgets, out_dir=o["out"], threads=o["threads"], log=log,
                command=" ".join(words), **settings,
            )  # fmt: skip
        else:
            if o["rooms"] is not None:
                specs = parse_rooms(o["rooms"], where="--rooms", default_set=o["room_set"])
            else:
                specs = default_test_rooms(o["room_set"])
            result = ceiling(
                specs, episodes=o["episodes"], generalist=o["generalist"], out_dir=o["out"],
                threads=o["threads"], log=log, command=" ".join(words), **settings,
            )  # fmt: skip
    except KeyboardInterrupt:
        _resumable_interrupt(ctx)
    click.echo(result.table, nl=False)
    what = "at each budget" if o["growth"] is not None else "(one optimiser, one budget)"
    click.echo(
        f"A lower bound on the ceiling {what}; {result.trained} run(s) optimised now; "
        f"saved in {o['out']}",
        err=True,
    )


# --------------------------------------------------------------------------- results


@cli.command("results")
@click.argument("reproduce_dir", metavar="[REPRODUCE_DIR]", default="runs/reproduce",
                type=click.Path(file_okay=False))  # fmt: skip
@click.option("--doc", type=click.Path(dir_okay=False), default="docs/results.md",
              show_default=True, help="The Markdown file to write.")  # fmt: skip
def results_command(reproduce_dir: str, doc: str) -> None:
    """Write the README's Results (docs/results.md) from a finished `aemrs reproduce` folder.

    The tables are computed again from REPRODUCE_DIR's reproduce.csv and reproduce.json
    (default runs/reproduce), as `aemrs reproduce` prints them; nothing is pasted.
    """
    from aemrs.reproduce import results_document
    from aemrs.runs import atomic_write_text

    if Path(doc).is_dir():
        raise UserError(f"--doc {doc}: is a directory, expected a file name")
    text = results_document(reproduce_dir, command=f"aemrs results {reproduce_dir} --doc {doc}")
    Path(doc).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(doc, text)
    click.echo(f"Wrote {doc} from {reproduce_dir}", err=True)


# --------------------------------------------------------------------------- viz

cli.add_command(commands_viz.replay)
cli.add_command(commands_viz.figures)


if __name__ == "__main__":
    main()
