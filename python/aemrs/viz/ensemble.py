"""The ensemble's figures, from numbers: a forest plot of the sets, the two cases' spreads.

* :func:`forest_figure` - case 1 - case 2 per room set with its 95 % CI, grouped by room-1
  variant, the random-effects mean (a diamond, its CI) and the prediction interval (a band),
  0 and the paper's difference marked.
* :func:`distributions_figure` - each case's six-room averages over the sets' seeds, the
  paper's values marked.

Made and saved by ``aemrs.viz.canvas`` (numbers in, a PNG out; ``experiments/ensemble_stats``
hands a result over).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core
from aemrs.viz.canvas import new_figure, save

__all__ = ["distributions_figure", "forest_figure"]

COLORS = {1: "tab:blue", 2: "tab:orange"}
ROW_HEIGHT = 0.19
"""Inches per set in the forest plot."""


def _variant_bands(ax: Any, variants: Sequence[int]) -> None:
    """Alternate shading behind each variant's rows, its name at the right."""
    start = 0
    for i in range(1, len(variants) + 1):
        if i < len(variants) and variants[i] == variants[start]:
            continue
        if (variants[start] % 2) == 0:
            ax.axhspan(start - 0.5, i - 0.5, color="0.93", linewidth=0, zorder=0)
        ax.annotate(f"variant {variants[start]}", (1.0, (start + i - 1) / 2),
                    xycoords=("axes fraction", "data"), xytext=(4, 0),
                    textcoords="offset points", va="center", fontsize=8,
                    color="0.35")  # fmt: skip
        start = i


def _summary_rows(
    ax: Any, y: float, summary: tuple[float, float, float], prediction: tuple[float, float] | None
) -> None:
    """The random-effects mean as a diamond over its CI, the prediction interval as a band."""
    mean, lo, hi = summary
    if prediction is not None and not math.isnan(prediction[0]):
        ax.axvspan(*prediction, color="tab:green", alpha=0.12, linewidth=0, zorder=0,
                   label="95 % prediction interval, a new set")  # fmt: skip
        ax.plot(prediction, [y, y], color="tab:green", linewidth=1.2)
    ax.fill([lo, mean, hi, mean], [y, y + 0.4, y, y - 0.4], color="tab:green", zorder=3,
            label="random-effects mean, 95 % CI")  # fmt: skip
    ax.axvline(mean, color="tab:green", linewidth=0.8, linestyle=":")


def forest_figure(
    rows: Sequence[tuple[str, int, float, float, float]],
    path: str | Path,
    *,
    paper: float,
    summary: tuple[float, float, float] | None = None,
    prediction: tuple[float, float] | None = None,
    title: str = "",
) -> Path:
    """Plot case 1 - case 2 per set, top to bottom in the order given (group them by variant).

    Args:
        rows: ``(set name, variant, mean, CI low, CI high)`` per set; NaN bounds (one seed)
            draw the point alone.
        path: Output PNG.
        paper: The paper's difference, a dashed line.
        summary: The random-effects ``(mean, CI low, CI high)``, a diamond at the bottom.
        prediction: The 95 % prediction interval, a band across the plot.
        title: Axes title.

    Returns:
        The PNG's path.

    """
    if not rows:
        raise _core.AemrsError(f"{path}: no sets to plot")
    n = len(rows)
    fig = new_figure(8.0, max(3.2, ROW_HEIGHT * (n + 2) + 1.6))
    ax = fig.subplots()
    y = np.arange(n, dtype=float)
    means = np.array([r[2] for r in rows])
    lo = np.array([r[3] for r in rows])
    hi = np.array([r[4] for r in rows])
    err = np.nan_to_num(np.vstack([means - lo, hi - means]), nan=0.0)
    _variant_bands(ax, [r[1] for r in rows])
    ax.errorbar(means, y, xerr=err, fmt="s", color="0.15", markersize=3.5, linewidth=1.0,
                capsize=2, label="a set: mean, 95 % CI (seeds)")  # fmt: skip
    labels = [r[0] for r in rows]
    if summary is not None:
        _summary_rows(ax, float(n + 0.5), summary, prediction)
        labels += ["", "summary"]
        y = np.append(y, [n, n + 0.5])
    ax.axvline(0.0, color="black", linewidth=1.0)
    ax.axvline(paper, color="tab:red", linestyle="--", linewidth=1.3,
               label=f"paper: {paper:+.1f}")  # fmt: skip
    ax.set_yticks(y, labels, fontsize=7 if n > 30 else 8)
    ax.set_ylim(y[-1] + 0.9, -0.9)
    ax.set_xlabel("case 1 - case 2, six-room average, points")
    ax.grid(axis="x", alpha=0.3)
    fig.legend(loc="outside lower center", ncols=2, fontsize=8, frameon=False)
    ax.set_title(title, fontsize=11)
    return save(fig, Path(path))


def distributions_figure(
    values: Mapping[int, Sequence[float]],
    path: str | Path,
    *,
    paper: Mapping[int, float],
    title: str = "",
) -> Path:
    """Plot each case's six-room averages (one per set and seed) as a histogram, the paper's.

    Args:
        values: Case (1, 2) -> its six-room averages.
        path: Output PNG.
        paper: Case -> the paper's six-room average, a dashed line of the case's colour.
        title: Axes title.

    Returns:
        The PNG's path.

    """
    if not values or not all(len(v) for v in values.values()):
        raise _core.AemrsError(f"{path}: no values to plot")
    fig = new_figure(8.0, 4.6)
    ax = fig.subplots()
    every = np.concatenate([np.asarray(v, dtype=float) for v in values.values()])
    edges = np.arange(math.floor(every.min() / 2.5) * 2.5, every.max() + 2.5, 2.5)
    if edges.size < 2:
        edges = np.array([every.min() - 1.25, every.min() + 1.25])
    for case, v in sorted(values.items()):
        color = COLORS.get(case, "0.3")
        arr = np.asarray(v, dtype=float)
        ax.hist(arr, bins=edges, color=color, alpha=0.35, label=f"case {case} ({arr.size} runs)")
        ax.hist(arr, bins=edges, color=color, histtype="step", linewidth=1.4)
        ax.axvline(float(np.median(arr)), color=color, linewidth=1.2,
                   label=f"case {case} median: {np.median(arr):.1f} %")  # fmt: skip
        if case in paper:
            ax.axvline(paper[case], color=color, linestyle="--", linewidth=1.6,
                       label=f"paper case {case}: {paper[case]:.1f} %")  # fmt: skip
    ax.set_xlabel("six-room average exploration of a run (mean over its test trials), %")
    ax.set_ylabel("runs (set x seed)")
    ax.grid(axis="y", alpha=0.3)
    fig.legend(loc="outside lower center", ncols=3, fontsize=8, frameon=False)
    ax.set_title(title, fontsize=11)
    return save(fig, Path(path))
