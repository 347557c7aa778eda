"""``aemrs study`` and ``aemrs ceiling``: the fidelity study and the controller class's reach."""

from __future__ import annotations

from typing import Any

import click

from aemrs.cli.errors import UserError
from aemrs.cli.options import (
    POPULATION,
    ROOMS,
    THREADS,
    check_ga,
    command_words,
    executor_from,
    executor_options,
    ga_options,
    given,
    jobs_option,
    need_matplotlib,
    reproduce_fields,
    resumable_interrupt,
    setting_options,
)
from aemrs.cli.targets import check_out_dir, check_out_file
from aemrs.experiments import study as study_module
from aemrs.experiments.ceiling import DEFAULT_BUDGETS, ceiling, growth
from aemrs.experiments.ceiling_runs import EPISODES, PRESETS
from aemrs.experiments.study_plan import CONFIRM_FIRST_SEED, PARTS
from aemrs.sim.buildinfo import warn_if_debug_build
from aemrs.sim.rooms import (
    DEFAULT_ROOM_SET,
    ROOM_SETS,
    default_test_rooms,
    parse_rooms,
)
from aemrs.viz.progress import ProgressBar

__all__ = ["ceiling_command", "study_command"]


# --------------------------------------------------------------------------- study


def _parts(ctx: click.Context, param: click.Parameter, value: tuple[str, ...]) -> tuple[str, ...]:
    """``--rows``: each a part of the study (``PARTS``), repeated or comma-separated."""
    got = tuple(p.strip() for v in value for p in v.split(",") if p.strip())
    bad = [p for p in got if p not in PARTS]
    if bad:
        raise click.BadParameter(f"{bad[0]!r}: expected one of {', '.join(PARTS)}")
    return got


@click.command("study")
@click.option("--seeds", type=click.IntRange(min=1), default=10, show_default=True,
              help="Seeds 0..N-1 per row.")  # fmt: skip
@click.option("--confirm-seeds", type=click.IntRange(min=1), default=30, show_default=True,
              help="M, the confirmation's seeds (base reading): F..F+M-1.")  # fmt: skip
@click.option("--confirm-first-seed", type=click.IntRange(min=0), default=CONFIRM_FIRST_SEED,
              show_default=True,
              help="F: fresh seeds, none a row's or a design's (0-19).")  # fmt: skip
@click.option("--rows", "parts", multiple=True, callback=_parts, metavar="PART",
              help=f"Run only these besides the two reading rows (repeat or comma-separate) "
              f"[all: {', '.join(PARTS)}].")  # fmt: skip
@click.option("--out", type=click.Path(file_okay=False), default="runs/study",
              show_default=True, help="Run directories (reused when re-run).")  # fmt: skip
@click.option("--doc", type=click.Path(dir_okay=False), default="docs/fidelity.md",
              show_default=True,
              help="The Markdown report to write (its run manifest beside it: "
              "<stem>-manifest.json).")  # fmt: skip
@click.option("--figure", type=click.Path(dir_okay=False), default="docs/img/fidelity.png",
              show_default=True,
              help="The per-room PNG (each set's rows figure: <stem>-<set>.png).")  # fmt: skip
@ga_options
@click.option("--cma-episodes", type=click.IntRange(min=1),
              help="CMA-ES episodes per seed [population x case 1 generations].")  # fmt: skip
@click.option(
    "--set",
    "sets",
    type=click.Choice(ROOM_SETS),
    multiple=True,
    help=f"A bundled room set to study (repeat for several) [all: {', '.join(ROOM_SETS)}].",
)
@click.option("--cma-popsize", type=POPULATION, default=24, show_default=True,
              help="CMA-ES candidates per generation.")  # fmt: skip
@click.option("--ceiling-episodes", type=click.IntRange(min=1), default=72_000,
              show_default=True, help="The ceiling's budget per specialist.")  # fmt: skip
@click.option("--ceiling-seeds", type=click.IntRange(min=1), default=2, show_default=True,
              help="The ceiling's seeds per room [--ceiling-preset bounding: 10].")  # fmt: skip
@click.option("--ceiling-preset", type=click.Choice(sorted(PRESETS)),
              help="The ceiling as `aemrs ceiling --preset`, warm-started from the base "
              "reading's GA runs [one trial, no restart, no re-test].")  # fmt: skip
@click.option("--threads", type=THREADS, help="Worker threads [all cores].")
@jobs_option
@click.option("--quiet", is_flag=True, help="No progress bars.")
@click.pass_context
def study_command(ctx: click.Context, **o: Any) -> None:
    """The fidelity study of Table 1: write docs/fidelity.md and its figure."""
    try:
        import cma  # noqa: F401  (an optional dependency: checked before any run starts)
    except ImportError as exc:
        raise UserError(f"study needs cma ({exc}): pip install 'aemrs[cma]'") from None
    need_matplotlib("study")
    check_ga(o)
    check_out_dir(o["out"])
    check_out_file(o["doc"], "--doc")
    check_out_file(o["figure"], "--figure")

    if o["ceiling_preset"] is not None and not given(ctx, "ceiling_seeds"):
        o["ceiling_seeds"] = PRESETS[o["ceiling_preset"]]["seeds"]
    ga, fields = reproduce_fields(o)
    command = " ".join(command_words(ctx, "aemrs study"))

    def callbacks(row: str, fitness: str, case: int, seed: int) -> list[Any]:
        if o["quiet"]:
            return []
        return [ProgressBar(prefix=f"{row}: {fitness} case {case} seed {seed}")]

    def log(line: str) -> None:
        if not o["quiet"]:
            click.echo(line, err=True)

    warn_if_debug_build()
    try:
        result = study_module.study(  # looked up when run: a test patches it
            seeds=o["seeds"], confirm_seeds=o["confirm_seeds"], out_dir=o["out"],
            confirm_first=o["confirm_first_seed"], rows=o["parts"] or None,
            doc=o["doc"], figure=o["figure"], ga=ga, generations=o["generations"],
            cma_episodes=o["cma_episodes"], cma_popsize=o["cma_popsize"],
            ceiling_episodes=o["ceiling_episodes"], ceiling_seeds=o["ceiling_seeds"],
            ceiling_preset=o["ceiling_preset"],
            sets=o["sets"] or None, callbacks=callbacks, log=log, threads=o["threads"],
            jobs=o["jobs"], command=command, **fields,
        )  # fmt: skip
    except KeyboardInterrupt:
        resumable_interrupt(ctx)
    click.echo(result.conclusion, nl=False)
    click.echo(f"Wrote {o['doc']}, its run manifest {result.manifest} and its figures, "
               f"{o['figure']} first (runs in {o['out']})", err=True)  # fmt: skip


# --------------------------------------------------------------------------- ceiling


def _ceiling_budgets(ctx: click.Context, o: dict[str, Any]) -> tuple[int, ...]:
    """The budgets of ``--growth`` (checked), or the default; the options ``--growth`` drops."""
    if o["growth"] is not None:
        names = ("rooms", "episodes", "generalist", "warm_start")
        dropped = [f"--{n.replace('_', '-')}" for n in names if given(ctx, n)]
        if dropped:
            raise UserError(
                f"--growth runs one room at each of --budgets; drop {', '.join(dropped)}"
            )
    elif o["budgets"] is not None:
        raise UserError("--budgets: only with --growth ROOM")
    if o["budgets"] is None:
        return DEFAULT_BUDGETS
    parts = [p.strip() for p in o["budgets"].split(",")]
    if not all(p.isdigit() and int(p) >= 1 for p in parts):
        raise UserError(f"--budgets {o['budgets']}: expected episode counts, e.g. 18000,72000")
    return tuple(int(p) for p in parts)


@click.command("ceiling")
@click.option("--rooms", help=f"Rooms, e.g. structured:1,structured:4,my.toml [every room of "
              f"--set] ({ROOMS}).")  # fmt: skip
@click.option("--set", "room_set", type=click.Choice(ROOM_SETS), default=DEFAULT_ROOM_SET,
              show_default=True, help="Set of the default rooms and plain numbers.")  # fmt: skip
@click.option("--episodes", type=click.IntRange(min=1), default=EPISODES, show_default=True,
              help="CMA-ES episode budget of each run.")  # fmt: skip
@click.option("--seeds", type=click.IntRange(min=1), default=3, show_default=True,
              help="Runs per row, seeds 0..N-1.")  # fmt: skip
@click.option("--generalist", is_flag=True, help="Also optimise one controller on all the rooms.")
@click.option("--growth", metavar="ROOM",
              help="Instead: ROOM's specialist at each of --budgets.")  # fmt: skip
@click.option("--budgets", metavar="E1,E2,...",
              help="Budgets of --growth [18000,72000,288000].")  # fmt: skip
@setting_options(
    "fitness",
    "noise",
    "noise_model",
    "steps",
    "test_trials",
    "trials",
    "restarts",
    "restart_generations",
    "retest_episodes",
    trials={"help": "Training episodes (noise streams) per candidate and room."},
)
@click.option("--warm-start", "warm_start", multiple=True, metavar="RUN_DIR",
              type=click.Path(file_okay=False, exists=True),
              help="A finished GA run whose best.json is a start mean (repeat for several): "
              "each run starts from the robot best in its room(s) by test score, seed s from "
              "the s-th best [the seeded uniform start].")  # fmt: skip
@click.option("--preset", type=click.Choice(sorted(PRESETS)),
              help="Defaults for the options not given; bounding: " + ", ".join(
                  f"--{k.replace('_', '-')} {v}" for k, v in PRESETS["bounding"].items()
              ) + ".")  # fmt: skip
@click.option("--threads", type=THREADS,
              help="Threads per run [local: all cores; ray: 1, its CPUs].")  # fmt: skip
@click.option("--out", type=click.Path(file_okay=False), default="runs/ceiling",
              show_default=True, help="Runs (reused), ceiling.md, ceiling.csv.")  # fmt: skip
@executor_options
@click.option("--quiet", is_flag=True, help="No progress lines.")
@click.pass_context
def ceiling_command(ctx: click.Context, **o: Any) -> None:
    """What the controller class reaches per room: CMA-ES specialists, the transfer matrix.

    A lower bound on the class's ceiling (what one optimiser found with that budget), beside
    the paper's values, the best scripted baseline and an open-loop boustrophedon. The runs
    are a sweep's: --executor ray runs each as a Ray task.
    """
    budgets = _ceiling_budgets(ctx, o)
    try:
        import cma  # noqa: F401  (an optional dependency: checked before any run starts)
    except ImportError as exc:
        raise UserError(f"ceiling needs cma ({exc}): pip install 'aemrs[cma]'") from None
    executor = executor_from(o)
    check_out_dir(o["out"])
    words = command_words(ctx, "aemrs ceiling")
    if o["preset"] is not None:
        o |= {k: v for k, v in PRESETS[o["preset"]].items() if not given(ctx, k)}
    settings = {
        k: o[k]
        for k in ("seeds", "fitness", "noise", "noise_model", "steps", "test_trials", "trials",
                  "restarts", "restart_generations", "retest_episodes")
    }  # fmt: skip
    log = None if o["quiet"] else (lambda line: click.echo(line, err=True))
    try:
        if o["growth"] is not None:
            (room,) = parse_rooms(o["growth"], where="--growth", default_set=o["room_set"])
            result: Any = growth(
                room, budgets=budgets, out_dir=o["out"], threads=o["threads"], log=log,
                command=" ".join(words), executor=executor, **settings,
            )  # fmt: skip
        else:
            if o["rooms"] is not None:
                specs = parse_rooms(o["rooms"], where="--rooms", default_set=o["room_set"])
            else:
                specs = default_test_rooms(o["room_set"])
            result = ceiling(
                specs, episodes=o["episodes"], generalist=o["generalist"], out_dir=o["out"],
                warm_start=o["warm_start"],
                threads=o["threads"], log=log, command=" ".join(words), executor=executor,
                **settings,
            )  # fmt: skip
    except KeyboardInterrupt:
        resumable_interrupt(ctx)
    finally:
        executor.close()
    click.echo(result.table, nl=False)
    what = "at each budget" if o["growth"] is not None else "(one optimiser, one budget)"
    click.echo(
        f"A lower bound on the ceiling {what}; {result.trained} run(s) optimised now; "
        f"saved in {o['out']}",
        err=True,
    )
