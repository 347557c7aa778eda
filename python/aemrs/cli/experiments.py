"""``aemrs reproduce``, ``aemrs sweep`` and ``aemrs results``: many runs, one summary."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import Any

import click

from aemrs.cli.errors import UserError
from aemrs.cli.options import (
    EQUAL_BUDGET,
    FIRST_SEED,
    READINGS_HELP,
    THREADS,
    check_ga,
    check_seed_span,
    click_type,
    executor_from,
    executor_options,
    ga_options,
    reproduce_fields,
    resumable_interrupt,
    setting_option,
    setting_options,
)
from aemrs.cli.targets import check_out_dir, check_out_file
from aemrs.cli.training import train_command
from aemrs.evolve.options import CMA_SETTINGS, SETTINGS, SWEEP_SETTINGS, SWEEP_STRATEGY
from aemrs.experiments import reproduce as reproduce_module
from aemrs.experiments import results as results_module
from aemrs.experiments.spec import check_key
from aemrs.experiments.sweep import (
    SUMMARY_CSV,
    SUMMARY_MD,
    SUMMARY_PNG,
    SweepSpec,
    sweep,
)
from aemrs.runs.files import atomic_write_text
from aemrs.sim.buildinfo import warn_if_debug_build
from aemrs.sim.model import (
    FITNESS_RULES,
    MODEL_OPTIONS,
)
from aemrs.sim.rooms import (
    DEFAULT_ROOM_SET,
)
from aemrs.viz.progress import ProgressBar, SweepProgress

__all__ = ["reproduce_command", "results_command", "sweep_command"]


@click.command("reproduce")
@click.option("--seeds", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--first-seed", type=FIRST_SEED, default=0, show_default=True)
@click.option("--fitness", type=click.Choice([*FITNESS_RULES, "both"]), default="both",
              show_default=True, help=READINGS_HELP)  # fmt: skip
@click.option("--out", type=click.Path(file_okay=False), default="runs/reproduce",
              show_default=True, help="Runs in OUT/<reading>/case{1,2}-s{seed}.")  # fmt: skip
@ga_options
@setting_options("strategy", "crossover", "scheme", "select", "trials", "noise", "noise_model",
                 *MODEL_OPTIONS, "room_set",
                 room_set={"help": f"Bundled room set of both cases and the test rooms "
                           f"[{DEFAULT_ROOM_SET}]."})  # fmt: skip
@click.option("--threads", type=THREADS, help="Worker threads [all cores].")
@click.option("--quiet", is_flag=True, help="No progress bars.")
@executor_options
@click.pass_context
def reproduce_command(ctx: click.Context, **o: Any) -> None:
    """Case 1 and case 2 for N seeds per fitness reading: Table 1 with CIs, paired tests.

    A preset of `aemrs sweep` (cases 1 and 2, a grid over the readings) with the paper's
    baselines and paired tests; --executor ray runs each run as a Ray task.
    """
    check_seed_span(o["first_seed"], o["seeds"])
    check_ga(o)
    seeds = range(o["first_seed"], o["first_seed"] + o["seeds"])
    ga, fields = reproduce_fields(o)
    executor = executor_from(o)
    check_out_dir(o["out"])
    warn_if_debug_build()

    def callbacks(fitness: str, case: int, seed: int) -> list[Any]:
        if o["quiet"]:
            return []
        return [ProgressBar(prefix=f"{fitness} case {case} seed {seed}")]

    progress = None
    if o["executor"] == "ray" and not o["quiet"]:  # runs elsewhere: one bar over them
        progress = SweepProgress()
    try:
        result = reproduce_module.reproduce(
            seeds, out_dir=o["out"], fitness=o["fitness"], ga=ga, generations=o["generations"],
            callbacks=callbacks, threads=o["threads"], executor=executor, progress=progress,
            **fields,
        )  # fmt: skip
    except KeyboardInterrupt:
        resumable_interrupt(ctx)
    finally:
        executor.close()
    click.echo(result.table, nl=False)
    click.echo(f"Saved in {o['out']}: reproduce.md, reproduce.csv, reproduce.json", err=True)


# --------------------------------------------------------------------------- sweep

_SWEEP_FIXED = tuple(s.name for s in SWEEP_SETTINGS if s.sweep)
"""The options a sweep takes as fixed settings and grid keys: ``aemrs train``'s (the same
click options), ``--strategy`` and CMA-ES's own (made from their declarations)."""
_TRAIN_PARAMS = {p.name: p for p in train_command.params}


def _with_train_options(f: Any) -> Any:
    """Give a command ``aemrs train``'s setting options (copies of the same click options)."""
    # train's --strategy (ga, random) is the sweep's own (those and cma-es): _with_cma_options
    for name in reversed([s.name for s in SETTINGS if s.sweep and s.name != "strategy"]):
        param = copy.copy(_TRAIN_PARAMS[name])
        if name == "generations" and isinstance(param, click.Option):
            param.help = EQUAL_BUDGET.replace("case 2,", "a --case 2 run,")
        f.__click_params__ = [*getattr(f, "__click_params__", []), param]
    return f


_with_cma_options = setting_options(
    "strategy", *(s.name for s in CMA_SETTINGS),
    strategy={"type": click_type(SWEEP_STRATEGY), "help": SWEEP_STRATEGY.help, "default": "ga",
              "show_default": True},
)  # fmt: skip
"""``--strategy`` and CMA-ES's own options (``--rooms``, ``--episodes``, ...)."""


def _grid_values(text: str, ctx: click.Context) -> tuple[str, tuple[Any, ...]]:
    """``KEY=V1,V2,...`` (or ``;``-separated, for values holding commas) -> (setting, values)."""
    key, sep, values = text.partition("=")
    where = f"--grid {text}"
    if not sep or not key.strip():
        raise UserError(f"{where}: expected KEY=V1,V2,... (e.g. crossover=uniform,one-point)")
    name = check_key(key, where="--grid", grid=True)
    param = next(p for p in ctx.command.params if p.name == name)
    parts = [v.strip() for v in values.split(";" if ";" in values else ",")]
    if not all(parts):
        raise UserError(f"{where}: {name}: empty value (expected V1,V2,...)")
    out = []
    for v in parts:
        try:
            out.append(param.type.convert(v, param, ctx))
        except click.BadParameter as exc:
            raise UserError(f"--grid {key.strip()}: {v!r}: {exc.message}") from None
    return name, tuple(out)


@click.command("sweep")
@click.argument("spec_file", metavar="[SPEC.toml]", required=False,
                type=click.Path(exists=True, dir_okay=False))  # fmt: skip
@setting_option("case", multiple=True, help="A paper experiment (repeatable: --case 1 --case 2).")
@setting_option("schedule", multiple=True, help="A schedule ROOM:GENERATIONS,... (repeatable).")
@click.option("--seeds", type=click.IntRange(min=1), default=1, show_default=True,
              help="Seeds per grid cell and experiment.")  # fmt: skip
@click.option("--first-seed", type=FIRST_SEED, default=0, show_default=True)
@click.option("--grid", "grid", multiple=True, metavar="KEY=V1,V2,...",
              help="Vary a train option by its name (repeatable): crossover=uniform,one-point, "
              "set=structured,paper.")  # fmt: skip
@_with_train_options
@_with_cma_options
@click.option("--out", type=click.Path(file_okay=False),
              help="The sweep folder [the spec's out, else runs/sweep].")  # fmt: skip
@executor_options
@click.option("--threads", type=THREADS,
              help="Threads per run [local: all cores; ray: 1, its CPUs].")  # fmt: skip
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.pass_context
def sweep_command(ctx: click.Context, spec_file: str | None, **o: Any) -> None:
    """Run a grid of training runs (locally or on Ray) and summarise it per grid cell.

    Each run is what `aemrs train` makes of its settings, in OUT/<grid values>/<case>-s<seed>
    (--strategy cma-es: a CMA-ES run, OUT/<grid values>/cma-es-s<seed>); OUT/summary.md,
    summary.csv and summary.png give per cell and test room the mean ± 95 % CI over seeds.
    Running the same sweep again continues it (finished runs are kept).
    """

    def given(name: str) -> bool:
        return ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT

    if spec_file is not None:
        flags = {s.name: str(s.flag) for s in SWEEP_SETTINGS if s.name in _SWEEP_FIXED}
        flags |= {"seeds": "--seeds", "first_seed": "--first-seed"}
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
        check_seed_span(o["first_seed"], o["seeds"])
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
    executor = executor_from(o)
    check_out_dir(out)
    warn_if_debug_build()
    progress = None if o["quiet"] else SweepProgress()
    try:
        result = sweep(spec, out_dir=out, executor=executor, progress=progress)
    except KeyboardInterrupt:
        resumable_interrupt(ctx)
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


# --------------------------------------------------------------------------- results


@click.command("results")
@click.argument("reproduce_dir", metavar="[REPRODUCE_DIR]", default="runs/reproduce",
                type=click.Path(file_okay=False))  # fmt: skip
@click.option("--doc", type=click.Path(dir_okay=False), default="docs/results.md",
              show_default=True, help="The Markdown file to write.")  # fmt: skip
def results_command(reproduce_dir: str, doc: str) -> None:
    """Write the README's Results (docs/results.md) from a finished `aemrs reproduce` folder.

    The tables are computed again from REPRODUCE_DIR's reproduce.csv and reproduce.json
    (default runs/reproduce), as `aemrs reproduce` prints them; nothing is pasted.
    """
    check_out_file(doc, "--doc")
    text = results_module.results_document(
        reproduce_dir, command=f"aemrs results {reproduce_dir} --doc {doc}"
    )
    Path(doc).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(doc, text)
    click.echo(f"Wrote {doc} from {reproduce_dir}", err=True)
