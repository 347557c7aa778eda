"""``aemrs train`` and ``aemrs eval``: train a controller, test a saved genome."""

from __future__ import annotations

import shlex
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click

from aemrs import _core, runs
from aemrs.cli.errors import INTERRUPTED, UserError
from aemrs.cli.options import (
    CONFIG_OPTIONS,
    ROOMS,
    SEED,
    STEPS,
    TEST_TRIALS,
    THREADS,
    need_matplotlib,
    rerun_options,
    rerun_recorder,
    setting_options,
)
from aemrs.cli.targets import check_out_dir, check_rerun
from aemrs.evolve.options import config_from_settings
from aemrs.runs.files import write_json
from aemrs.runs.genome import genome_model, genome_settings, load_genome
from aemrs.runs.run_dir import check_resume, check_start
from aemrs.scoring.collect import read_run
from aemrs.scoring.table import format_table, write_tables
from aemrs.scoring.trials import test_genome
from aemrs.sim.buildinfo import warn_if_debug_build
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import (
    FITNESS_RULES,
    NOISE_MODELS,
)
from aemrs.sim.rooms import (
    bundled_ref,
    bundled_sets,
    default_test_rooms,
    parse_rooms,
)
from aemrs.training.loop import TrainInterrupted, train
from aemrs.training.prefix import check_prefix, train_from_prefix
from aemrs.viz.figures import write_run_figures
from aemrs.viz.progress import ProgressBar

__all__ = ["eval_command", "train_command"]


def _default_out(config: Any) -> Path:
    name = f"case{config.case}" if config.case else "run"
    base = Path("runs") / f"{name}-s{config.seed}"
    out, n = base, 1
    while (out / "config.json").exists():
        n += 1
        out = base.with_name(f"{base.name}-{n}")
    return out


def _what_to_train(ctx: click.Context, o: dict[str, Any]) -> tuple[Path, Any, str]:
    """``(run dir, config or None to resume, what to say)`` of train's options, all checked."""
    if o["resume"]:
        given = [
            "--" + name.replace("_", "-")
            for name in (*CONFIG_OPTIONS, "out", "start_from")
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
        config = config_from_settings({n: o[n] for n in CONFIG_OPTIONS})
        out = Path(o["out"]) if o["out"] else _default_out(config)
        rooms = check_start(config, out)
        what = f"case {config.case}" if config.case else "custom schedule"
        what += ", random search" if config.strategy == "random" else ""
        if o["start_from"]:
            try:
                prefix = check_prefix(config, Path(o["start_from"]), rooms)
            except ConfigError as exc:  # named as the option is typed
                raise UserError(f"--start-from{str(exc).removeprefix('start_from')}") from None
            what += f", from generation {prefix.state.next_generation} of {o['start_from']}"
        label = f"training {what}, seed {config.seed}, {config.generations} generations -> {out}"
    return out, config, label


@click.command("train")
@setting_options(*CONFIG_OPTIONS)
@click.option("--threads", type=THREADS, help="Worker threads [all cores].")
@click.option("--out", type=click.Path(file_okay=False), help="Run dir [runs/case1-s0...].")
@click.option("--resume", type=click.Path(exists=True, file_okay=False),
              help="Continue the run in this dir from its last checkpoint.")  # fmt: skip
@click.option("--start-from", type=click.Path(exists=True, file_okay=False),
              help="Start from this finished run, the first stages of this one (same seed "
                   "and training settings), instead of generation 0: the same result.")  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress bar.")
@rerun_options
@click.option("--figures", is_flag=True, help="Write PNG figures into the run dir at the end.")
@click.pass_context
def train_command(ctx: click.Context, **o: Any) -> None:
    """Evolve a controller (the paper's case 1 by default) and test it in the bundled rooms.

    Everything is checked (options, rooms, the run directory) before anything is written.
    """
    out, config, label = _what_to_train(ctx, o)
    if o["figures"]:
        need_matplotlib("--figures")
    check_rerun(o["rerun_path"], o["rerun_spawn"], o["rerun_connect"])
    check_out_dir(out, "--resume" if o["resume"] else "--out")
    warn_if_debug_build()
    if not o["quiet"]:
        click.echo(label, err=True)
    bar = None if o["quiet"] else ProgressBar()
    callbacks: list[Any] = [bar] if bar else []
    recorder = None
    if o["rerun_path"] or o["rerun_spawn"] or o["rerun_connect"]:
        recorder = rerun_recorder(o["rerun_path"], o["rerun_spawn"], o["rerun_connect"])
        callbacks.append(recorder)
    try:
        if o["start_from"]:
            result = train_from_prefix(
                config, out, o["start_from"], callbacks=callbacks, threads=o["threads"]
            )
        else:
            result = train(
                config, out_dir=out, callbacks=callbacks, resume=bool(o["resume"]),
                threads=o["threads"],
            )  # fmt: skip
    except TrainInterrupted as exc:
        if bar:
            bar.close()
        click.echo(
            f"Interrupted: {exc.completed} generation(s) saved in {out}. "
            f"Resume with: aemrs train --resume {shlex.quote(str(out))}",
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
        f"{_rooms_of(cfg.test_rooms)}, fitness reading {cfg.fitness}, {noise}. Why these "
        "numbers differ from the paper's Table 1: docs/fidelity.md (and docs/rooms.md for "
        "the room sets).",
        err=True,
    )
    figures = write_run_figures(read_run(out)) if o["figures"] else []
    saved = sorted(p.name + ("/" if p.is_dir() else "") for p in out.iterdir())
    click.echo(f"Saved in {out}: {', '.join(saved)}", err=True)
    for path in figures:
        click.echo(f"Figure: {path}", err=True)
    if o["rerun_path"]:
        click.echo(
            f"Recording: {o['rerun_path']} (look at it with: rerun {o['rerun_path']})", err=True
        )


def _print_tests(tests: Any, *, case: int | None) -> None:

    click.echo(format_table(tests, case=case), nl=False)


# --------------------------------------------------------------------------- eval


@click.command("eval")
@click.argument("genome_file", metavar="BEST.json|RUN")
@click.option("--rooms", multiple=True,
              help=f"Rooms to test in: {ROOMS} or TOML files [the run's test rooms].")  # fmt: skip
@click.option("--trials", type=TEST_TRIALS, help="Trials per room [the run's].")
@click.option("--seed", type=SEED, help="Run seed [the genome's].")
@click.option("--steps", type=STEPS, help="Steps per episode [the genome's].")
@click.option("--noise/--no-noise", default=None, help="Sensor noise [the genome's].")
@click.option("--noise-model", type=click.Choice(NOISE_MODELS),
              help="Sensor noise model [the genome's].")  # fmt: skip
@click.option("--fitness", type=click.Choice(FITNESS_RULES), help="Fitness reading [the genome's].")
@click.option("--threads", type=THREADS, help="Worker threads [all cores].")
@click.option(
    "--out",
    type=click.Path(file_okay=False),
    help="Write table.csv, table.md, eval.json (settings) here.",
)
def eval_command(genome_file: str, **o: Any) -> None:
    """Test a saved genome (a run's best.json, or the run folder) in rooms: exploration % per room.

    With no options it scores the run's own test (its rooms, trials, steps, noise, fitness
    reading and seed) and prints exactly the run's table.md; a subset of rooms gives the
    same rows (each room's test stream depends on the room alone).
    """
    if Path(genome_file).is_dir():  # a run folder: its best.json
        if not (Path(genome_file) / runs.BEST).is_file():
            raise UserError(f"{genome_file}: no {runs.BEST} (not a finished run folder)")
        genome_file = str(Path(genome_file) / runs.BEST)
    genome, doc = load_genome(genome_file)
    saved = runs.genome_config(doc)
    if o["out"] and any((Path(o["out"]) / f).exists() for f in (runs.CONFIG, runs.BEST)):
        raise UserError(
            f"--out {o['out']}: holds a run; eval never overwrites a run's files, "
            "choose another folder"
        )
    check_out_dir(o["out"])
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
    made = genome_settings(doc, **{k: o[k] for k in ("steps", "noise", "noise_model", "fitness")})
    steps, noise, noise_model, fitness = (made[k] for k in made)
    if not isinstance(seed, int) or not isinstance(steps, int) or not isinstance(noise, bool):
        raise UserError(f"{genome_file}: fields 'seed', 'config.steps', 'config.noise' are bad")
    case, model = saved.get("case"), genome_model(doc)
    tests = test_genome(
        genome, specs, trials=trials, seed=seed, steps=steps, noise=noise,
        noise_model=noise_model, fitness=fitness, case=case if case in (1, 2) else None,
        threads=o["threads"], **model,
    )  # fmt: skip
    _print_tests(tests, case=case)
    if o["out"]:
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
                **model,
            },
        )


def _rooms_of(specs: Sequence[str]) -> str:
    """``Rooms of the paper set``: the bundled sets the test rooms are of, and files."""
    sets = bundled_sets(specs)
    where = [f"the {' and '.join(sets)} set{'s' * (len(sets) > 1)}"] if sets else []
    where += ["files"] * any(bundled_ref(s) is None for s in specs)
    return "Rooms of " + " and ".join(where)
