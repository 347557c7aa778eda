"""``aemrs replay`` and ``aemrs figures``: a step-by-step recording, a run's PNG figures.

rerun and matplotlib are imported only when these run (by ``aemrs.viz``); both turn aemrs'
input errors and unreadable files into the one-line ``Error: ...`` of every other command
(exit status 2), also when a command runs alone.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from aemrs import _core, runs
from aemrs.cli.errors import user_errors
from aemrs.cli.options import SEED, STEPS, need_matplotlib, rerun_options
from aemrs.cli.targets import check_out_dir, check_out_file, check_rerun
from aemrs.experiments.compare import (
    best_of_b_curves,
    write_best_of_b_figure,
    write_compare_figures,
)
from aemrs.runs.genome import genome_config, genome_model, genome_settings, load_genome
from aemrs.scoring import collect
from aemrs.sim import seeding
from aemrs.sim.errors import ConfigError
from aemrs.sim.generate import DESIGNS
from aemrs.sim.rooms import bundled_rooms_text, load_room, parse_rooms, room_id, room_label
from aemrs.viz import figures as fig
from aemrs.viz.recording import record_replay

__all__ = ["figures", "replay"]


def _default_seed(doc: dict[str, Any], room: Any) -> tuple[int, str]:
    """Return the run's test seed for ``room`` (as ``aemrs eval`` scores it), else 0."""
    config = genome_config(doc)
    seed = doc.get("seed", config.get("seed"))
    if isinstance(seed, int) and not isinstance(seed, bool):
        return seeding.test_seed(seed, room), f"the run's test seed for the room (run seed {seed})"
    return 0, "seed 0 (the genome file names no run seed)"


@click.command("replay")
@click.argument("best", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--room",
    "room_spec",
    default="1",
    show_default=True,
    help=f"Bundled room number {bundled_rooms_text()} or a room TOML file.",
)
@click.option(
    "--trial",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Test trial j: the noise stream index.",
)
@click.option(
    "--seed",
    type=SEED,
    default=None,
    help="Simulator seed [default: the run's test seed for this room].",
)
@click.option(
    "--steps",
    type=STEPS,
    default=None,
    help="Steps [default: the run's].",
)
@click.option("--noise/--no-noise", default=None, help="Sensor noise [default: the run's].")
@click.option(
    "--noise-model",
    type=click.Choice(_core.NOISE_MODELS),
    default=None,
    help="Sensor noise model [default: the run's].",
)
@click.option(
    "--fitness",
    type=click.Choice(_core.FITNESS_RULES),
    default=None,
    help="Fitness reading; the zones drawn are the ones it counts [default: the run's].",
)
@rerun_options
def replay(
    best: Path,
    room_spec: str,
    trial: int,
    seed: int | None,
    steps: int | None,
    noise: bool | None,
    noise_model: str | None,
    fitness: str | None,
    rerun_path: Path | None,
    rerun_spawn: bool,
    rerun_connect: str | None,
) -> None:
    """Replay one episode of the genome in BEST.json step by step into a rerun recording.

    Needs a recording target: --rerun FILE.rrd, --rerun-spawn or --rerun-connect URL. By
    default it is test trial 0 in the room, exactly as scored in the run's table.csv.
    Shows the robot, its heading, its eight sensors' rays and readings, the chosen action
    and the zones filling in.
    """
    if rerun_path is None and not rerun_spawn and rerun_connect is None:
        raise click.UsageError(
            "replay needs --rerun FILE.rrd, --rerun-spawn or --rerun-connect URL"
        )
    check_rerun(rerun_path, rerun_spawn, rerun_connect)
    with user_errors(str(best)):
        genome, doc = load_genome(best)
        spec = parse_rooms(room_spec, where="--room")[0]
        room = load_room(spec)
        made = genome_settings(
            doc, steps=steps, noise=noise, noise_model=noise_model, fitness=fitness
        )
        steps, noise = int(made["steps"]), bool(made["noise"])
        noise_model, fitness = str(made["noise_model"]), str(made["fitness"])
        where = "--seed"
        if seed is None:
            seed, where = _default_seed(doc, room)
        episode = _core.rollout(
            genome, room, seed=seed, index=trial, steps=steps, noise=noise,
            noise_model=noise_model, fitness=fitness, **genome_model(doc),
        )  # fmt: skip
        label = room_label(spec)
        key = room_id(room)[:12]  # the room by content: two rooms of one file name differ
        record_replay(
            episode,
            room,
            path=rerun_path,
            spawn=rerun_spawn,
            connect=rerun_connect,
            recording_id=f"replay-{label}-{key}-{seed}-{trial}".replace(" ", "-"),
            title=f"aemrs replay: {best.name} in {label}, trial {trial}",
        )
    click.echo(
        f"{label}, trial {trial}, {where}: {100 * episode.fitness:.1f} % explored "
        f"({episode.visited} of {episode.max_zones} zones in {steps} steps)"
    )
    if rerun_path is not None:
        click.echo(f"wrote {rerun_path} (open it with: rerun {rerun_path})")


def _best_of_b_runs(
    run_dirs: tuple[Path, ...], records: list[collect.RunRecord] | None
) -> list[collect.RunRecord]:
    """The runs ``--best-of-b`` draws (ConfigError: no finished random search among them)."""
    everything = records or collect.read_runs(run_dirs)
    if not best_of_b_curves(everything)[0]:
        raise ConfigError("--best-of-b: no finished random-search run (aemrs train "
                          "--strategy random) among the runs")  # fmt: skip
    return everything


DEFAULT_DRAWS = 6
"""The seeds per slot of ``figures --gallery FILE --design NAME`` unless ``--draws``."""


def _check_gallery(
    gallery: Path | None, room_set: str | None, design: str | None, draws: int | None
) -> None:
    """Refuse gallery options that do not go together (a usage error)."""
    if (design or draws) and gallery is None:
        raise click.UsageError("--design and --draws draw the --gallery FILE.png")
    if room_set is not None and design is not None:
        raise click.UsageError("--gallery draws a bundled --set or a --design, not both")
    if draws is not None and design is None:
        raise click.UsageError("--draws: the seeds per slot of a --design's gallery")


def _gallery(gallery: Path, room_set: str | None, design: str | None, draws: int | None) -> Path:
    """Draw the --gallery PNG: a design's generated rooms, or a bundled set."""
    if design is not None:
        return fig.design_gallery(gallery, design, draws or DEFAULT_DRAWS)
    return fig.rooms_gallery(gallery, room_set=room_set)


@click.command("figures")
@click.argument(
    "run_dirs",
    metavar="[RUN ...]",
    nargs=-1,
    type=click.Path(exists=True, file_okay=False, path_type=Path),
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Where the PNGs go [one run: RUN/figures; one folder of runs: FOLDER/figures; "
    "several: needed].",
)
@click.option(
    "--gallery",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also draw the bundled rooms into this PNG.",
)
@click.option(
    "--set",
    "room_set",
    type=click.Choice(_core.ROOM_SETS),
    default=None,
    help="The bundled set --gallery draws [the default set].",
)
@click.option(
    "--design",
    type=click.Choice(tuple(DESIGNS)),
    default=None,
    help="--gallery draws rooms generated from this design instead: a row per room slot, "
    "--draws seeds per row.",
)
@click.option(
    "--draws",
    type=click.IntRange(1, 20),
    default=None,
    help="With --design: the seeds 0..N-1 drawn per slot [default: 6].",
)
@click.option(
    "--best-of-b",
    is_flag=True,
    help="Also draw best-of-b.png: the finished random searches' (--strategy random) best of "
    "B random genomes, its expected test score and training fitness, beside the GA runs' "
    "best so far.",
)
def figures(
    run_dirs: tuple[Path, ...],
    out: Path | None,
    gallery: Path | None,
    room_set: str | None,
    design: str | None,
    draws: int | None,
    best_of_b: bool,
) -> None:
    """Write PNG figures of one run, or overlay several runs (folders or a sweep folder).

    One run folder: paths.png (the chosen individual's test trial 0 in each test room) and
    fitness.png (best, elite mean, mean and worst per generation, stages marked; an
    interrupted run up to its last generation, without paths.png). Several runs, or a
    folder holding runs: compare-fitness.png (each run's best and elite mean faint, each
    group's mean across seeds with its 95 % band) and compare-rooms.png (the tests per
    room, the groups side by side). --best-of-b: best-of-b.png too. --gallery FILE draws a
    bundled set (--set) or rooms generated from a design (--design, --draws). Needs
    matplotlib (the figures extra).
    """
    if not run_dirs and gallery is None:
        raise click.UsageError("give a RUN folder (or several, or a folder of runs), --gallery "
                               "FILE.png, or both")  # fmt: skip
    if best_of_b and not run_dirs:
        raise click.UsageError("--best-of-b: give the RUN folders to draw it from")
    _check_gallery(gallery, room_set, design, draws)
    need_matplotlib("figures")
    single = len(run_dirs) == 1 and (run_dirs[0] / runs.CONFIG).is_file()
    with user_errors(str(run_dirs[0] if run_dirs else gallery)):
        records = None if single or not run_dirs else collect.read_runs(run_dirs)
        everything = _best_of_b_runs(run_dirs, records) if best_of_b else []
    target = out
    if run_dirs and target is None:
        if len(run_dirs) > 1:
            raise click.UsageError("--out DIR: where the figures of several runs go")
        target = run_dirs[0] / "figures"
    check_out_file(gallery, "--gallery")
    check_out_dir(target, "--out")
    with user_errors(str(run_dirs[0] if run_dirs else gallery)):
        written = []
        if single:
            written += fig.write_run_figures(collect.read_run(run_dirs[0]), target)
        elif records is not None and target is not None:
            written += write_compare_figures(records, target)
        if best_of_b and target is not None:
            written.append(write_best_of_b_figure(everything, target))
        if gallery is not None:
            written.append(_gallery(gallery, room_set, design, draws))
    for path in written:
        click.echo(f"wrote {path}")
