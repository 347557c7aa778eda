"""PNG figures of one run and of rooms: paths in the test rooms, fitness, room gallery.

Made and saved by ``aemrs.viz.canvas`` (matplotlib, imported when a figure is drawn; every
PNG written atomically); many runs' summaries are ``aemrs.viz.summaries``'.

* :func:`paths_figure` - the chosen individual's test trial 0 in each room (the paper's
  Figures 5-10): visited zones shaded, walls and circles drawn, start marked.
* :func:`fitness_figure` - best / mean / worst per generation, the best so far within each
  schedule stage, stage (room) changes marked (Figures 11-14).
* :func:`rooms_gallery` - the bundled rooms.
* :func:`design_gallery` - rooms drawn from a design: a row per slot, a column per seed.
* :func:`write_run_figures` - the first two of a run (read by ``aemrs.scoring.collect``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.scoring.trials import room_labels
from aemrs.sim import seeding
from aemrs.sim.generate import SLOTS, generate_room
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, model_kwargs
from aemrs.sim.rooms import default_test_rooms, load_room, room_label
from aemrs.viz.canvas import new_figure, save

if TYPE_CHECKING:
    from aemrs._core import Episode, Room
    from aemrs.evolve.config import TrainConfig
    from aemrs.scoring.collect import RunRecord

__all__ = [
    "design_gallery",
    "draw_room",
    "fitness_figure",
    "paths_figure",
    "rooms_gallery",
    "test_panels",
    "write_run_figures",
]

_UNREACHABLE = (0.55, 0.55, 0.55, 0.75)
_VISITED = (0.35, 0.62, 1.0, 0.45)
_FITNESS_STYLE = (
    ("best", "tab:green", "-", "best"),
    ("elite_mean", "tab:purple", "-", "mean of the elites"),
    ("mean", "tab:blue", "-", "mean of the population (new random ones included)"),
    ("worst", "tab:red", "-", "worst"),
)
_BEST_SO_FAR_STYLE = {"color": "0.35", "linestyle": ":", "linewidth": 1.8}


def draw_room(ax: Any, room: Room, episode: Episode | None = None, *, title: str = "") -> None:
    """Draw ``room`` on ``ax`` (mm, y up): zones, walls, circles, start, and a path if given.

    Args:
        ax: A matplotlib Axes.
        room: The room.
        episode: An episode in ``room`` whose visited zones and path are drawn.
        title: The axes title.

    """
    from matplotlib.patches import Circle

    size = float(room.size)
    # without an episode, the zones the body can reach (the gallery's Z_max is that count)
    zones = np.asarray(episode.zone_map if episode is not None else room.zone_map("footprint"))
    rgba = np.zeros((*zones.shape, 4))
    rgba[zones < 0] = _UNREACHABLE
    rgba[zones > 0] = _VISITED
    ax.imshow(rgba, origin="lower", extent=(0, size, 0, size), interpolation="nearest", zorder=0)
    for x0, y0, x1, y1 in np.asarray(room.walls).reshape(-1, 4):
        ax.plot([x0, x1], [y0, y1], color="black", linewidth=2.0, solid_capstyle="round")
    for x, y, r in np.asarray(room.obstacles).reshape(-1, 3):
        ax.add_patch(Circle((x, y), r, fill=False, edgecolor="black", linewidth=1.5))
    if episode is not None:
        poses = np.asarray(episode.poses)
        ax.plot(poses[:, 0], poses[:, 1], color="navy", linewidth=0.8, zorder=3)
        end = poses[-1]
        ax.add_patch(Circle((end[0], end[1]), _core.ROBOT_RADIUS, color="darkorange", zorder=4))
    x, y, heading = room.start
    ax.plot([x], [y], marker="o", color="red", markersize=6, zorder=5)
    ax.annotate("start", (x, y), xytext=(6, 6), textcoords="offset points", color="red")
    ax.arrow(x, y, 80 * np.cos(heading), 80 * np.sin(heading), color="red", width=8, zorder=5)
    pad = 0.02 * size
    ax.set_xlim(-pad, size + pad)
    ax.set_ylim(-pad, size + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=11)


def _grid(n: int) -> tuple[int, int]:
    cols = 3 if n > 4 else max(1, min(n, 2))
    return -(-n // cols), cols


def paths_figure(
    genome: npt.ArrayLike,
    rooms: Sequence[tuple[str, Room, int]],
    path: str | Path,
    *,
    steps: int = 1000,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    fitness: str = DEFAULT_FITNESS,
    title: str = "",
    notes: Sequence[str] | None = None,
    model: Mapping[str, Any] | None = None,
) -> Path:
    """Draw the path of ``genome`` in each room: trial 0, ``rollout(..., seed, index=0)``.

    Args:
        genome: The (GENOME_SIZE,) controller.
        rooms: ``(label, room, test_seed)`` per panel.
        path: Output PNG.
        steps: Steps per episode.
        noise: Sensor noise on or off (as in the run).
        noise_model: How the noise enters a reading (as in the run).
        fitness: The fitness reading; the zone layer shows the zones it counted.
        title: Figure title.
        notes: One more title line per panel (e.g. the mean over all test trials).
        model: The model options (``MODEL_OPTIONS``) as in the run (missing: the default).

    Returns:
        The PNG's path.

    """
    rows, cols = _grid(len(rooms))
    fig = new_figure(4.0 * cols, 4.3 * rows + (0.3 if title else 0.0))
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    for i, (ax, (label, room, seed)) in enumerate(zip(axes, rooms, strict=False)):
        ep = _core.rollout(
            genome, room, seed=seed, index=0, steps=steps, noise=noise,
            noise_model=noise_model, fitness=fitness, **(model or {}),
        )  # fmt: skip
        text = f"{label}: trial 0 explored {100 * ep.fitness:.1f} %"
        if notes is not None and notes[i]:
            text += f"\n{notes[i]}"
        draw_room(ax, room, ep, title=text)
    for ax in axes[len(rooms) :]:
        ax.set_axis_off()
    fig.legend(*_paths_key(), loc="outside lower center", ncols=5, fontsize=10, frameon=False)
    if title:
        fig.suptitle(title, fontsize=13)
    return save(fig, Path(path))


def _paths_key() -> tuple[list[Any], list[str]]:
    """The key of a paths figure: what each mark of :func:`draw_room` is."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    return (
        [
            Line2D([], [], color="red", marker="o", linestyle="none"),
            Line2D([], [], color="navy", linewidth=0.8),
            Line2D([], [], color="darkorange", marker="o", markersize=9, linestyle="none"),
            Patch(color=_VISITED),
            Patch(color=_UNREACHABLE),
        ],
        [
            "start and heading",
            "path of the robot's centre",
            "the robot at the end (true size)",
            "zones visited",
            "zones the body cannot reach",
        ],
    )


def _stage_rows(
    history: Sequence[Mapping[str, Any]], stage_starts: Sequence[int] | None
) -> list[int]:
    """Row indices of ``history`` where a schedule stage starts (always including 0).

    From ``stage_starts`` (first generations) when given; else inferred: a row starts a
    stage when its room differs from the previous row's or its ``best_so_far`` does not
    continue the previous row's running maximum (a stage that repeats the previous room and
    beats its best at once cannot be told apart; pass ``stage_starts`` then).
    """
    if stage_starts is not None:
        starts = {int(g) for g in stage_starts}
        return [0] + [i for i, r in enumerate(history) if i and int(r["generation"]) in starts]
    rows = [0]
    for i in range(1, len(history)):
        prev, row = history[i - 1], history[i]
        running = max(float(prev["best_so_far"]), float(row["best"]))
        if str(row["room"]) != str(prev["room"]) or float(row["best_so_far"]) != running:
            rows.append(i)
    return rows


def fitness_figure(
    history: Sequence[Mapping[str, Any]],
    path: str | Path,
    *,
    title: str = "",
    stage_starts: Sequence[int] | None = None,
    total: int | None = None,
) -> Path:
    """Plot best / elite mean / mean / worst fitness per generation and the best so far.

    The best so far restarts at each schedule stage (rooms differ in difficulty, so it is
    not compared across them): each stage's is drawn as its own step line between the
    dashed stage boundaries, labelled with the stage's room.

    Args:
        history: Rows with ``generation``, ``room``, ``best``, ``elite_mean`` (the mean of
            the elites; may be missing), ``mean``, ``worst``, ``best_so_far`` (as in
            ``history.csv``).
        path: Output PNG.
        title: Axes title.
        stage_starts: First generation of each schedule stage
            (``config.stage_start(i)``); ``None`` infers them from the history.
        total: The generations the run was to have; more than the history holds (an
            interrupted run) draws the axis to there and marks where the run stopped.

    Returns:
        The PNG's path.

    """
    if not history:
        raise _core.AemrsError(f"{path}: no generations to plot (empty history)")
    fig = new_figure(9.0, 4.8)
    ax = fig.subplots()
    gens = np.array([int(r["generation"]) for r in history])
    for key, color, style, name in _FITNESS_STYLE:
        values = 100.0 * np.array([float(r.get(key, np.nan)) for r in history])
        if np.isfinite(values).any():  # a history from before elite_mean has none
            ax.plot(gens, values, style, color=color, label=name, linewidth=1.6)
    so_far = 100.0 * np.array([float(r["best_so_far"]) for r in history])
    top = float(so_far.max())
    starts = _stage_rows(history, stage_starts)
    for k, (a, b) in enumerate(zip(starts, [*starts[1:], len(history)], strict=True)):
        edges = np.append(gens[a:b] - 0.5, gens[b - 1] + 0.5)
        label = "best so far (per stage)" if k == 0 else None
        ax.stairs(so_far[a:b], edges, baseline=None, label=label, **_BEST_SO_FAR_STYLE)
        if k:
            ax.axvline(gens[a] - 0.5, color="black", linestyle="--", linewidth=1.0)
        ax.annotate(
            str(history[a]["room"]),
            (gens[a] - 0.5, top),
            xytext=(4, 8),
            textcoords="offset points",
            fontsize=10,
        )
    end = gens[-1] + 0.5
    if total is not None and total > len(history):  # an interrupted run: the rest left blank
        ax.axvline(end, color="tab:red", linestyle=":", linewidth=1.5)
        ax.annotate(f"interrupted after generation {gens[-1]}", (end, top), xytext=(4, -14),
                    textcoords="offset points", color="tab:red", fontsize=10)  # fmt: skip
        end = total - 0.5
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness: explored zones, %")
    ax.set_ylim(0, min(100.0, top * 1.15 + 2))
    ax.set_xlim(gens[0] - 0.5, end)
    ax.grid(alpha=0.3)
    fig.legend(loc="outside upper right", ncols=3, frameon=False, fontsize=9)
    ax.set_title(title)
    return save(fig, Path(path))


def rooms_gallery(
    path: str | Path,
    rooms: Sequence[tuple[str, Room]] | None = None,
    *,
    room_set: str | None = None,
) -> Path:
    """Draw rooms side by side (default: a bundled set's six), unreachable zones shaded.

    Args:
        path: Output PNG.
        rooms: ``(label, room)`` pairs; ``None`` for every room of ``room_set``.
        room_set: the bundled set drawn when ``rooms`` is ``None`` (default: the default set).

    Returns:
        The PNG's path.

    """
    if rooms is None:
        rooms = [(room_label(spec), load_room(spec)) for spec in default_test_rooms(room_set)]
    rows, cols = _grid(len(rooms))
    fig = new_figure(4.0 * cols, 4.3 * rows)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax, (label, room) in zip(axes, rooms, strict=False):
        plain, _, of_set = label.partition(" (")  # "Room 3 (paper)": room 3 of another set
        name = room.name if room.name.startswith(plain) else f"{label}: {room.name}"
        if of_set and room.name.startswith(plain):
            name = f"{room.name} ({of_set}"
        draw_room(ax, room, title=f"{name}\nZ_max = {room.max_zones} reachable zones")
    for ax in axes[len(rooms) :]:
        ax.set_axis_off()
    return save(fig, Path(path))


def design_gallery(path: str | Path, design: str, draws: int) -> Path:
    """Draw rooms of ``design``: slot k's row holds its rooms of seeds 0..draws-1.

    Each panel is titled with the slot, the seed and the first 8 hex digits of the room's
    content key; unreachable zones are shaded as in :func:`rooms_gallery`.

    Returns:
        The PNG's path.

    """
    fig = new_figure(2.6 * draws, 2.9 * SLOTS)
    axes = fig.subplots(SLOTS, draws, squeeze=False)
    for slot in range(1, SLOTS + 1):
        for seed in range(draws):
            g = generate_room(design, slot, seed)
            title = f"slot {slot}, seed {seed}, {g.key[:8]}"
            draw_room(axes[slot - 1][seed], g.room, title=title)
            axes[slot - 1][seed].title.set_fontsize(9)
    fig.suptitle(f"{design}: rooms by slot (rows) and seed (columns)")
    return save(fig, Path(path))


def test_panels(config: TrainConfig) -> list[tuple[str, Room, int]]:
    """Return ``(label, room, test_seed)`` of each test room of a run, as in its table.csv.

    The labels are display names, distinct for distinct rooms (``evaluation.room_labels``).
    """
    labels = room_labels(config.test_rooms)
    rooms = [(labels[spec], load_room(spec)) for spec in config.test_rooms]
    return [(label, room, seeding.test_seed(config.seed, room)) for label, room in rooms]


test_panels.__test__ = False  # type: ignore[attr-defined]  # not a pytest test


def write_run_figures(record: RunRecord, out_dir: str | Path | None = None) -> list[Path]:
    """Write ``figures/paths.png`` and ``figures/fitness.png`` of a run, read by ``collect``.

    The test paths are rebuilt from the run's genome and config: test room ``r`` uses
    ``seeding.test_seed(seed, room)``, trial 0, as in ``aemrs.scoring.trials``; each panel
    notes the room's score over all its test trials. A run that was interrupted (not
    tested yet) has only its fitness figure, up to its last generation, its title saying so.

    Args:
        record: The run (``aemrs.scoring.collect.read_run``).
        out_dir: Where the PNGs go (default: the run folder's ``figures``).

    Returns:
        The written PNG paths.

    """
    config, history = record.config, record.history
    case = f"case {config.case}, " if config.case else ""
    name = f"{case}seed {config.seed}"
    figures = Path(out_dir) if out_dir is not None else record.path / "figures"
    stage_starts = record.stage_starts
    if record.genome is None or record.tested.scores is None:
        done = f"interrupted: {len(history)} of {config.generations} generations"
        title = f"Fitness evolution ({name}; {done})"
        path = figures / "fitness.png"
        return [fitness_figure(history, path, stage_starts=stage_starts, title=title,
                               total=config.generations)]  # fmt: skip
    notes = {s.spec: f"all {s.trials} trials: {s.mean_pct:.1f} ± {s.std_pct:.1f} %"
             for s in record.tested.scores}  # fmt: skip
    return [
        paths_figure(
            record.genome,
            test_panels(config),
            figures / "paths.png",
            steps=config.steps,
            noise=config.noise,
            noise_model=config.noise_model,
            fitness=config.fitness,
            model=model_kwargs(config),
            title=f"Chosen individual in the test rooms ({name})",
            notes=[notes.get(spec, "") for spec in config.test_rooms],
        ),
        fitness_figure(
            history,
            figures / "fitness.png",
            title=f"Fitness evolution ({name})",
            stage_starts=stage_starts,
        ),
    ]
