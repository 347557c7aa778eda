"""Figures that overlay runs, drawn from data (arrays), never from folders.

* :func:`overlay_figure` - best and elite-mean fitness per generation of many runs: each
  run's line faint, each group's mean across its runs bold with its 95 % band, schedule
  stage boundaries marked, an interrupted run drawn to its last generation and marked.
* :func:`rooms_bars_figure` - Table 1 per room, groups side by side: a bar per group (the
  mean over its runs, the 95 % CI as an error bar) and each run's test as a dot.

``aemrs.experiments.compare`` reads the runs and computes the means and intervals; matplotlib
is imported when a figure is drawn (``aemrs.viz.canvas``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.viz.canvas import new_figure, save

__all__ = ["GroupBars", "GroupCurves", "RunCurve", "overlay_figure", "rooms_bars_figure"]

_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
           "tab:pink", "tab:gray", "tab:olive", "tab:cyan")  # fmt: skip
_SERIES = (("best", "best of the generation"), ("elite_mean", "mean of the elites"))


@dataclass(frozen=True)
class RunCurve:
    """One run's fitness per generation (fractions 0..1) and whether it was cut short."""

    label: str
    generation: npt.NDArray[np.int64]
    best: npt.NDArray[np.float64]
    elite_mean: npt.NDArray[np.float64]
    interrupted: bool = False


@dataclass(frozen=True)
class GroupCurves:
    """A group's runs and, per generation, their mean and 95 % CI half-width (NaN: < 2 runs).

    ``mean`` / ``half`` map ``"best"`` and ``"elite_mean"`` to arrays over ``generation``
    (the generations any run of the group reached; a mean is over the runs that reached it).
    """

    name: str
    runs: Sequence[RunCurve]
    generation: npt.NDArray[np.int64]
    mean: dict[str, npt.NDArray[np.float64]]
    half: dict[str, npt.NDArray[np.float64]]


@dataclass(frozen=True)
class GroupBars:
    """A group's tests per room: ``values[run, room]`` in %, NaN where a run has no score."""

    name: str
    values: npt.NDArray[np.float64]
    mean: npt.NDArray[np.float64]
    half: npt.NDArray[np.float64]


def overlay_figure(
    groups: Sequence[GroupCurves],
    path: str | Path,
    *,
    stages: Sequence[tuple[int, str]] = (),
    title: str = "",
) -> Path:
    """Draw the runs' best and elite-mean fitness per generation, one panel each.

    Args:
        groups: The groups to draw, each in its own colour.
        path: Output PNG.
        stages: ``(first generation, room label)`` of each schedule stage; a dashed line
            marks each boundary, labelled with the stage's room.
        title: The figure's title.

    Returns:
        The PNG's path.

    """
    if not groups or not any(g.runs for g in groups):
        raise _core.AemrsError(f"{path}: no runs to draw")
    fig = new_figure(13.0, 5.2)
    axes = fig.subplots(1, 2, sharey=True)
    top = 0.0
    for ax, (key, what) in zip(axes, _SERIES, strict=True):
        for i, g in enumerate(groups):
            top = max(top, _draw_group(ax, g, key, _COLORS[i % len(_COLORS)]))
        last = max(int(g.generation[-1]) for g in groups if g.generation.size)
        for start, room in stages:
            if start > last:
                continue
            if start:
                ax.axvline(start - 0.5, color="black", linestyle="--", linewidth=1.0)
            if room:
                ax.annotate(room, (start - 0.5, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(4, -14), textcoords="offset points", fontsize=9)  # fmt: skip
        ax.set_xlim(-0.5, last + 0.5)
        ax.set_title(what, fontsize=11)
        ax.set_xlabel("generation")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("fitness: explored zones, %")
    axes[0].set_ylim(0, min(100.0, top * 1.12 + 2))
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, names = axes[0].get_legend_handles_labels()
    handles += [Line2D([], [], color="0.3", alpha=0.4, linewidth=0.8),
                Patch(color="0.3", alpha=0.18, linewidth=0)]  # fmt: skip
    names += ["each run", "95 % CI of the mean across runs"]
    if any(r.interrupted for g in groups for r in g.runs):
        handles.append(Line2D([], [], marker="X", color="0.6", markeredgecolor="black",
                              markeredgewidth=0.6, markersize=9, linestyle="none"))  # fmt: skip
        names.append("interrupted run: drawn to its last generation")
    fig.legend(handles, names, loc="outside lower center", ncols=min(4, len(names)),
               fontsize=9, frameon=False)  # fmt: skip
    if title:
        fig.suptitle(title, fontsize=12)
    return save(fig, Path(path))


def _draw_group(ax: Any, g: GroupCurves, key: str, color: str) -> float:
    """One group's runs (faint), their mean and band; returns the highest value drawn."""
    top = 0.0
    for run in g.runs:
        ys = 100.0 * getattr(run, key)
        ax.plot(run.generation, ys, color=color, alpha=0.25, linewidth=0.8)
        if run.interrupted:
            ax.plot(run.generation[-1:], ys[-1:], "X", color=color, markersize=9,
                    markeredgecolor="black", markeredgewidth=0.6, zorder=5)  # fmt: skip
        if np.isfinite(ys).any():
            top = max(top, float(np.nanmax(ys)))
    mean, half = 100.0 * g.mean[key], 100.0 * g.half[key]
    n = len(g.runs)
    ax.plot(g.generation, mean, color=color, linewidth=2.0,
            label=f"{g.name}: mean of {n} run{'s' * (n != 1)}")  # fmt: skip
    if np.isfinite(half).any():
        ax.fill_between(g.generation, mean - half, mean + half, color=color, alpha=0.18,
                        linewidth=0)  # fmt: skip
    return top


def rooms_bars_figure(
    rooms: Sequence[str], groups: Sequence[GroupBars], path: str | Path, *, title: str = ""
) -> Path:
    """Draw Table 1 per room with the groups side by side: bars, CIs and each run's test.

    Args:
        rooms: The room labels, one per column of each group's ``values`` (an ``average``
            column, if any, comes last and is set apart by a dotted line).
        groups: The groups, each in its own colour.
        path: Output PNG.
        title: The figure's title.

    Returns:
        The PNG's path.

    """
    if not rooms or not groups:
        raise _core.AemrsError(f"{path}: nothing to draw")
    width = 0.8 / len(groups)
    fig = new_figure(max(8.0, 1.1 * len(rooms) + 0.35 * len(groups) * len(rooms)), 5.2)
    ax = fig.subplots()
    x = np.arange(len(rooms), dtype=float)
    rng = np.random.default_rng(0)  # the dots' jitter only: the same picture every time
    for i, g in enumerate(groups):
        color = _COLORS[i % len(_COLORS)]
        at = x - 0.4 + width * (i + 0.5)
        n = g.values.shape[0]
        ax.bar(at, g.mean, width * 0.9, color=color, alpha=0.55,
               label=f"{g.name} ({n} run{'s' * (n != 1)})")  # fmt: skip
        halves = np.where(np.isfinite(g.half), g.half, 0.0)
        ax.errorbar(at, g.mean, yerr=halves, fmt="none", ecolor="black", capsize=3,
                    linewidth=1.0)  # fmt: skip
        for row in g.values:
            jitter = rng.uniform(-0.25, 0.25, len(at)) * width
            ax.plot(at + jitter, row, "o", color=color, markersize=3.5, markeredgecolor="black",
                    markeredgewidth=0.4)  # fmt: skip
        for xi, m in zip(at, g.mean, strict=True):
            if np.isfinite(m):
                ax.annotate(f"{m:.1f}", (xi, m), xytext=(0, 3), textcoords="offset points",
                            ha="center", fontsize=7)  # fmt: skip
    if rooms[-1] == "average" and len(rooms) > 1:
        ax.axvline(len(rooms) - 1.5, color="0.5", linestyle=":", linewidth=1.0)
    ax.set_xticks(x, list(rooms))
    ax.set_xlim(-0.6, len(rooms) - 0.4)
    ax.set_ylim(0, 100)
    ax.set_ylabel("exploration of the room, %")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title or "Test per room: bars the mean over runs (95 % CI), dots each run",
                 fontsize=11)  # fmt: skip
    return save(fig, Path(path))
