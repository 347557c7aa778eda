"""PNG figures of many runs' statistics: the fidelity study's and a sweep's summaries.

Each takes numbers (means and 95 % CI half-widths, computed by ``aemrs.experiments``), never
a folder; made and saved by ``aemrs.viz.canvas``.

* :func:`fidelity_figure` - the fidelity study: six-room averages per row, CIs, the paper.
* :func:`fidelity_rooms_figure` - the fidelity study: Table 1 per room, ours beside the paper.
* :func:`sweep_figure` - a sweep's summary: per grid cell the mean per test room with CIs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core
from aemrs.scoring.table import AVERAGE
from aemrs.viz.canvas import new_figure, save

__all__ = ["fidelity_figure", "fidelity_rooms_figure", "sweep_figure"]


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
    fig = new_figure(max(8.0, 1.25 * n + 2.5), 5.6)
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
    return save(fig, Path(path))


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
    fig = new_figure(6.2 * len(panels), 5.0)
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
    return save(fig, Path(path))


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
    fig = new_figure(max(8.0, 0.9 * len(labels) + 0.25 * len(cells) * len(labels)), 5.0)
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
    return save(fig, Path(path))
