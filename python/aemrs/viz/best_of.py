"""The random-search control's best-of-B curve beside the GA's progress, drawn from data.

:func:`best_of_b_figure` takes each random-search run's :class:`BestOfCurve`
(``aemrs.scoring.best_of``: per budget B, the expected test score of the best of B random
genomes and the training fitness it shows) and each GA run's :class:`ProgressCurve` (its
best so far per genomes evaluated, and the test of the genome it handed on), and draws them
on one axis of genomes evaluated (log scale): each run faint, the mean over runs bold.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.scoring.best_of import BestOfCurve
from aemrs.viz.canvas import new_figure, save

__all__ = ["ProgressCurve", "best_of_b_figure"]

_RANDOM, _GA = "tab:blue", "tab:orange"


@dataclass(frozen=True)
class ProgressCurve:
    """A GA run's progress: after each generation, the genomes evaluated and the best so far."""

    evaluations: npt.NDArray[np.int64]
    best_so_far: npt.NDArray[np.float64]
    """The history's ``best_so_far`` (a fraction; it restarts at each schedule stage)."""
    test: float | None
    """The test score of the genome the run handed on (mean over its test rooms), if tested."""


def _faint_and_mean(
    ax: Any, xs: Sequence[npt.NDArray[Any]], ys: Sequence[npt.NDArray[Any]], **style: Any
) -> None:
    """Each run's line faint; the mean over the runs bold where every run has a value."""
    label = style.pop("label")
    for x, y in zip(xs, ys, strict=True):
        ax.plot(x, 100.0 * y, alpha=0.25, linewidth=0.8, **style)
    n = min(len(x) for x in xs)
    if all(np.array_equal(x[:n], xs[0][:n]) for x in xs):
        mean = 100.0 * np.mean([y[:n] for y in ys], axis=0)
        runs = f" (mean of {len(xs)} runs)" if len(xs) > 1 else ""
        ax.plot(xs[0][:n], mean, linewidth=2.0, label=label + runs, **style)


def best_of_b_figure(
    random: Sequence[BestOfCurve],
    ga: Sequence[ProgressCurve],
    path: str | Path,
    *,
    title: str = "",
) -> Path:
    """Draw the best of B random genomes (expected test, training fitness) beside the GA.

    Args:
        random: The random-search runs' curves (at least one).
        ga: The GA runs' progress (may be empty).
        path: Output PNG.
        title: The figure's title.

    Returns:
        The PNG's path.

    """
    if not random:
        raise _core.AemrsError(f"{path}: no finished random-search run to draw")
    fig = new_figure(9.0, 5.6)
    ax = fig.subplots()
    budgets = [c.budgets for c in random]
    _faint_and_mean(ax, budgets, [c.train for c in random], color=_RANDOM, linestyle="--",
                    label="random search, best of B: its training fitness")  # fmt: skip
    _faint_and_mean(ax, budgets, [c.test for c in random], color=_RANDOM,
                    label="random search, best of B: expected test score")  # fmt: skip
    if ga:
        _faint_and_mean(ax, [c.evaluations for c in ga], [c.best_so_far for c in ga],
                        color=_GA, label="GA: best so far, training fitness")  # fmt: skip
        tested = [(c.evaluations[-1], 100.0 * c.test) for c in ga if c.test is not None]
        if tested:
            ax.plot(*zip(*tested, strict=True), "*", color=_GA, markersize=11,
                    markeredgecolor="black", markeredgewidth=0.5,
                    label="GA: test score of the genome it handed on")  # fmt: skip
    from matplotlib.ticker import FuncFormatter

    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}"))
    ax.set_xlabel("genomes evaluated (B), log scale")
    ax.set_ylabel("explored zones, %  (test: mean over the test rooms)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(title or "The best of B random genomes beside the GA", fontsize=11)
    return save(fig, Path(path))
