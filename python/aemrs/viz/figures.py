"""PNG figures with matplotlib's Agg backend: paths in the test rooms, fitness, room gallery.

matplotlib is an optional extra (``pip install 'aemrs[figures]'``) imported only when a
figure is drawn; no pyplot, so no global backend state is touched. Every PNG is written
atomically (temporary file in the same folder, then ``os.replace``).

* :func:`paths_figure` - the chosen individual's test trial 0 in each room (the paper's
  Figures 5-10): visited zones shaded, walls and circles drawn, start marked.
* :func:`fitness_figure` - best / mean / worst per generation, the best so far within each
  schedule stage, stage (room) changes marked (Figures 11-14).
* :func:`rooms_gallery` - the bundled rooms.
* :func:`fidelity_figure` - the fidelity study: six-room averages per row, CIs, the paper.
* :func:`fidelity_rooms_figure` - the fidelity study: Table 1 per room, ours beside the paper.
* :func:`sweep_figure` - a sweep's summary: per grid cell the mean per test room with CIs.
* :func:`write_run_figures` - the first two of a run (read by ``aemrs.scoring.collect``).
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.runs.files import atomic_write_bytes
from aemrs.scoring.table import AVERAGE
from aemrs.scoring.trials import room_labels
from aemrs.sim import seeding
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.sim.rooms import default_test_rooms, load_room, room_label

if TYPE_CHECKING:
    from aemrs._core import Episode, Room
    from aemrs.evolve.config import TrainConfig
    from aemrs.scoring.collect import RunRecord

__all__ = [
    "draw_room",
    "fidelity_figure",
    "fidelity_rooms_figure",
    "fitness_figure",
    "paths_figure",
    "rooms_gallery",
    "sweep_figure",
    "test_panels",
    "write_run_figures",
]

DPI = 100
_UNREACHABLE = (0.55, 0.55, 0.55, 0.75)
_VISITED = (0.35, 0.62, 1.0, 0.45)
_FITNESS_STYLE = (
    ("best", "tab:green", "-", "best"),
    ("elite_mean", "tab:purple", "-", "mean of the elites"),
    ("mean", "tab:blue", "-", "mean of the population (new random ones included)"),
    ("worst", "tab:red", "-", "worst"),
)
_BEST_SO_FAR_STYLE = {"color": "0.35", "linestyle": ":", "linewidth": 1.8}


def _new_figure(width: float, height: float) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise _core.AemrsError("figures need matplotlib: pip install 'aemrs[figures]'") from exc
    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def _save(fig: Any, path: Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, buf.getvalue())
    return path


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

    Returns:
        The PNG's path.

    """
    rows, cols = _grid(len(rooms))
    fig = _new_figure(4.0 * cols, 4.3 * rows + (0.3 if title else 0.0))
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    for i, (ax, (label, room, seed)) in enumerate(zip(axes, rooms, strict=False)):
        ep = _core.rollout(
            genome, room, seed=seed, index=0, steps=steps, noise=noise,
            noise_model=noise_model, fitness=fitness,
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
    return _save(fig, Path(path))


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
    fig = _new_figure(9.0, 4.8)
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
    return _save(fig, Path(path))


def _case_points(
    ax: Any, per_row: Sequence[tuple[float, float]], case: int, color: str, offset: float
) -> None:
    """One case's means ± CI per row, each labelled with its value."""
    x = np.arange(len(per_row), dtype=float) + offset
    means = np.array([m for m, _ in per_row])
    halves = np.nan_to_num(np.array([h for _, h in per_row]), nan=0.0)
    ax.errorbar(x, means, yerr=halves, fmt="o", color=color, capsize=4, markersize=7,
                linewidth=1.6, label=f"case {case}, mean ± 95 % CI")  # fmt: skip
    for xi, m in zip(x, means, strict=True):
        ax.annotate(f"{m:.1f}", (xi, m), xytext=(5 if case == 2 else -5, 0),
                    textcoords="offset points", ha="left" if case == 2 else "right",
                    va="center", fontsize=8, color=color)  # fmt: skip


def _reference_point(ax: Any, reference: tuple[str, tuple[float, float]], xr: float) -> None:
    """The reference controller's mean ± CI as a diamond right of a dotted line."""
    label, (m, h) = reference
    ax.axvline(xr - 0.5, color="0.5", linestyle=":", linewidth=1.0)
    ax.errorbar([xr], [m], yerr=[0.0 if np.isnan(h) else h], fmt="D", color="tab:green",
                capsize=4, markersize=8, linewidth=1.6,
                label=f"{label}, mean ± 95 % CI")  # fmt: skip
    ax.annotate(f"{m:.1f}", (xr, m), xytext=(7, 0), textcoords="offset points", va="center",
                fontsize=8, color="tab:green")  # fmt: skip


def fidelity_figure(
    rows: Sequence[tuple[str, tuple[float, float], tuple[float, float]]],
    path: str | Path,
    *,
    paper: tuple[float, float],
    reference: tuple[str, tuple[float, float]] | None = None,
    base: int | None = None,
    title: str = "",
) -> Path:
    """Plot per row the six-room averages of case 1 and case 2 with their 95 % CIs.

    Args:
        rows: ``(label, (case 1 mean, CI half-width), (case 2 mean, half-width))`` per row;
            a NaN half-width (one seed) draws no error bar.
        path: Output PNG.
        paper: The paper's case 1 and case 2 averages, drawn as dashed lines.
        reference: ``(label, (mean, half-width))`` of a reference controller, drawn last
            as a diamond.
        base: Index of the row the others are compared with: its CIs are shaded across.
        title: Axes title.

    Returns:
        The PNG's path.

    """
    if not rows:
        raise _core.AemrsError(f"{path}: no rows to plot")
    n = len(rows) + (reference is not None)
    fig = _new_figure(max(8.0, 1.25 * n + 2.5), 5.6)
    ax = fig.subplots()
    colors = ("tab:blue", "tab:orange")
    for case, (color, offset) in enumerate(zip(colors, (-0.13, 0.13), strict=True), 1):
        per_row = [(r[1], r[2])[case - 1] for r in rows]
        _case_points(ax, per_row, case, color, offset)
        ax.axhline(paper[case - 1], color=color, linestyle="--", linewidth=1.3,
                   label=f"paper case {case}: {paper[case - 1]:.1f} %")  # fmt: skip
        m, h = per_row[base] if base is not None else (0.0, np.nan)
        if not np.isnan(h):
            ax.axhspan(m - h, m + h, color=color, alpha=0.12, linewidth=0,
                       label=f"base row's case {case} CI")  # fmt: skip
    labels = [r[0] for r in rows]
    if reference is not None:
        _reference_point(ax, reference, float(len(rows)))
        labels.append(reference[0])
    if base is not None:
        labels[base] += "\n(base)"
    ax.set_xticks(np.arange(len(labels)), labels, rotation=25, ha="right", fontsize=9)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.set_ylim(0, 100)
    ax.set_ylabel("six-room average exploration, %")
    ax.grid(axis="y", alpha=0.3)
    fig.legend(loc="outside lower center", ncols=4, fontsize=8, frameon=False)
    ax.set_title(title, fontsize=11)
    return _save(fig, Path(path))


def fidelity_rooms_figure(
    panels: Sequence[
        tuple[
            str,
            Sequence[str],
            Mapping[int, Sequence[tuple[float, float]]],
            Mapping[int, Sequence[float | None]],
        ]
    ],
    path: str | Path,
    *,
    title: str = "",
) -> Path:
    """Plot Table 1 per room, one panel per room set: ours (mean ± 95 % CI) beside the paper.

    Args:
        panels: ``(title, room labels, {case: [(mean, CI half-width) per room]},
            {case: [the paper's value per room, or None]})`` per panel; a NaN half-width
            (one seed) draws no error bar.
        path: Output PNG.
        title: The figure's title.

    Returns:
        The PNG's path.

    """
    if not panels:
        raise _core.AemrsError(f"{path}: no panels to plot")
    fig = _new_figure(6.2 * len(panels), 5.0)
    axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
    colors = ("tab:blue", "tab:orange")
    for ax, (name, labels, ours, paper) in zip(axes, panels, strict=True):
        x = np.arange(len(labels), dtype=float)
        for case, (color, offset) in enumerate(zip(colors, (-0.16, 0.16), strict=True), 1):
            means = np.array([m for m, _ in ours[case]])
            halves = np.nan_to_num(np.array([h for _, h in ours[case]]), nan=0.0)
            label = f"case {case}: ours ± 95 % CI"
            ax.errorbar(x + offset, means, yerr=halves, fmt="o", color=color, capsize=4,
                        markersize=7, linewidth=1.6, label=label)  # fmt: skip
            known = [
                (xi, v) for xi, v in zip(x + offset, paper[case], strict=True) if v is not None
            ]
            if known:
                ax.scatter([k[0] for k in known], [k[1] for k in known], marker="_", s=420,
                           linewidths=2.4, color=color, label=f"case {case}: paper")  # fmt: skip
        ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=9)
        ax.set_xlim(-0.6, len(labels) - 0.4)
        ax.set_ylim(0, 100)
        ax.grid(axis="y", alpha=0.3)
        ax.set_title(name, fontsize=11)
    axes[0].set_ylabel("exploration of the room, %")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="outside lower center", ncols=4, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=11)
    return _save(fig, Path(path))


def sweep_figure(path: str | Path, cells: Sequence[Any], *, title: str = "") -> Path:
    """Plot a sweep's summary: per test room and the average, one marker per cell.

    Args:
        path: Output PNG.
        cells: ``experiments.sweep.CellSummary`` entries (``name``, ``scores`` keyed by room key,
            ``label``, ``ci``).
        title: Axes title (default: the number of cells and seeds).

    Returns:
        The PNG's path.

    """
    if not cells:
        raise _core.AemrsError(f"{path}: no cells to plot")
    keys = list(dict.fromkeys(k for c in cells for k in c.scores))
    keys = [k for k in keys if k != AVERAGE] + [k for k in keys if k == AVERAGE]  # last
    names = {k: c.label(k) for c in cells for k in c.scores}
    labels = [names[k] for k in keys]
    fig = _new_figure(max(8.0, 0.9 * len(labels) + 0.25 * len(cells) * len(labels)), 5.0)
    ax = fig.subplots()
    x = np.arange(len(labels), dtype=float)
    width = 0.8 / len(cells)
    for i, c in enumerate(cells):
        got = [c.ci(k) if k in c.scores else (np.nan, np.nan) for k in keys]
        means = np.array([m for m, _ in got])
        halves = np.nan_to_num(np.array([h for _, h in got]), nan=0.0)
        ax.errorbar(
            x - 0.4 + width * (i + 0.5), means, yerr=halves, fmt="o", capsize=3,
            markersize=5, linewidth=1.2, label=c.name,
        )  # fmt: skip
    if keys[-1] == AVERAGE and len(keys) > 1:  # the average over each cell's own rooms
        ax.axvline(len(keys) - 1.5, color="0.5", linestyle=":", linewidth=1.0)
    ax.set_xticks(x, labels)
    ax.set_ylabel("exploration % (mean ± 95 % CI over seeds)")
    seeds = max(len(c.seeds) for c in cells)
    ax.set_title(title or f"Sweep: {len(cells)} cell(s), {seeds} seed(s)")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize="small", ncols=max(1, min(4, len(cells) // 8 + 1)))
    return _save(fig, Path(path))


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
    fig = _new_figure(4.0 * cols, 4.3 * rows)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    for ax, (label, room) in zip(axes, rooms, strict=False):
        plain, _, of_set = label.partition(" (")  # "Room 3 (paper)": room 3 of another set
        name = room.name if room.name.startswith(plain) else f"{label}: {room.name}"
        if of_set and room.name.startswith(plain):
            name = f"{room.name} ({of_set}"
        draw_room(ax, room, title=f"{name}\nZ_max = {room.max_zones} reachable zones")
    for ax in axes[len(rooms) :]:
        ax.set_axis_off()
    return _save(fig, Path(path))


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
