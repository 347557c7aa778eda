"""``aemrs ceiling --growth``: how a specialist's own-room score grows with the budget."""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aemrs import _core, runs
from aemrs.experiments.ceiling_runs import Counter, check_rooms, check_seeds, room_dir, run_config
from aemrs.experiments.executors import Executor
from aemrs.experiments.report import render
from aemrs.experiments.transfer import fmt_spread
from aemrs.scoring.table import Column, TableRow, render_table1
from aemrs.sim.errors import ConfigError
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL
from aemrs.training import cmaes

__all__ = ["DEFAULT_BUDGETS", "Growth", "growth"]

DEFAULT_BUDGETS: tuple[int, ...] = (18_000, 72_000, 288_000)
"""The budgets of ``aemrs ceiling --growth`` unless told otherwise."""


@dataclass(frozen=True, kw_only=True)
class Growth:
    """A specialist's own-room score per budget (what :func:`growth` returns)."""

    spec: str
    budgets: tuple[int, ...]
    scores: dict[int, list[float]]
    """Budget -> own-room exploration % per seed."""
    configs: dict[int, cmaes.CmaConfig]
    trained: int
    seconds: float
    table: str
    out_dir: Path | None


def growth(
    room: str,
    *,
    budgets: Sequence[int] = DEFAULT_BUDGETS,
    seeds: int = 3,
    fitness: str = DEFAULT_FITNESS,
    noise: bool = True,
    noise_model: str = DEFAULT_NOISE_MODEL,
    steps: int = 1000,
    test_trials: int = 10,
    trials: int = 1,
    restarts: int = 0,
    restart_generations: int = 0,
    retest_episodes: int = 0,
    out_dir: str | Path | None = "runs/ceiling",
    threads: int | None = None,
    log: Callable[[str], None] | None = None,
    command: str = "",
    executor: Executor | None = None,
) -> Growth:
    """How the specialist of ``room`` grows with the budget: its own-room score per budget.

    The runs are :func:`ceiling`'s (the same folders: a matrix's specialists are reused),
    run by ``executor`` (as the ceiling's); ``OUT/growth-<room>.md`` and ``.csv`` are
    written atomically. ``restarts``, ``restart_generations``, ``retest_episodes``: as
    :func:`ceiling`'s.
    """
    t0 = time.perf_counter()
    (spec,), (label,) = check_rooms([room])
    seed_list = check_seeds(seeds)
    budgets = tuple(dict.fromkeys(budgets))
    if not budgets:
        raise ConfigError("ceiling budgets: expected at least one budget")
    kw: dict[str, Any] = {
        "fitness": fitness, "noise": noise, "noise_model": noise_model, "steps": steps,
        "test_trials": test_trials, "trials": trials, "restarts": restarts,
        "restart_generations": restart_generations,
        "retest_episodes": retest_episodes,
    }  # fmt: skip
    configs = {b: run_config((spec,), 0, episodes=b, **kw) for b in budgets}  # checks each budget
    out = Path(out_dir) if out_dir is not None else None
    counter = Counter(total=len(budgets) * len(seed_list), log=log)
    planned = [run_config((spec,), seed, episodes=b, **kw) for b in budgets for seed in seed_list]
    done = iter(counter.run_all(planned, out, threads, executor))
    scores: dict[int, list[float]] = {}
    for b in budgets:
        # CmaRun.scores: test room spec -> %
        scores[b] = [next(done).scores[spec] for _ in seed_list]
    columns = [
        Column(header="generations", cell=lambda r: str(configs[int(r.label)].generations)),
        Column(header=f"{label}, own room (median [max] over the seeds)",
               cell=lambda r: fmt_spread(scores[int(r.label)])),
        Column(header="per seed",
               cell=lambda r: ", ".join(f"{v:.1f}" for v in scores[int(r.label)])),
    ]  # fmt: skip
    rows = [TableRow(label=str(b), specs=(spec,), index=i) for i, b in enumerate(budgets)]
    table = render_table1(rows, columns, first="budget (episodes)")
    result = Growth(
        spec=spec, budgets=budgets, scores=scores, configs=configs, trained=counter.trained,
        seconds=time.perf_counter() - t0, table=table, out_dir=out,
    )  # fmt: skip
    if out is not None:
        _write_growth(result, out, label, len(seed_list), counter.total, command)
    return result


def _write_growth(
    result: Growth, out: Path, label: str, seeds: int, total: int, command: str
) -> None:
    """``OUT/growth-<room>.md`` (templates/growth.md.j2) and ``.csv``, atomically."""
    name = f"growth-{room_dir(result.spec)}"
    out.mkdir(parents=True, exist_ok=True)
    doc = render("growth.md.j2", {
        "label": label, "config": result.configs[result.budgets[0]], "seeds": seeds,
        "table": result.table, "total": total,
        "trained": result.trained, "seconds": result.seconds, "version": _core.__version__,
        "model_version": _core.MODEL_VERSION, "command": command,
    })  # fmt: skip
    runs.atomic_write_text(out / f"{name}.md", doc)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(("room", "spec", "budget", "generations", "median_pct", "max_pct", "mean_pct",
                "values"))  # fmt: skip
    for b in result.budgets:
        v = result.scores[b]
        w.writerow([label, result.spec, b, result.configs[b].generations,
                    repr(float(np.median(v))), repr(float(max(v))), repr(float(np.mean(v))),
                    ";".join(repr(x) for x in v)])  # fmt: skip
    runs.atomic_write_text(out / f"{name}.csv", buf.getvalue())
