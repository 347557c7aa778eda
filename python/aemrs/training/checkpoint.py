"""A training run's state between generations and its checkpoint (``checkpoint.npz``).

The checkpoint holds the strategy's state (``Strategy.save``: the GA's population, CMA-ES's
told fitness), the best individuals and the count of finished generations; the history rows
are appended to ``history.csv`` before the checkpoint that counts them. :class:`Writer`
writes them on a helper thread, in order.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aemrs import _core
from aemrs.evolve.strategy import Strategy
from aemrs.runs import files
from aemrs.sim.errors import ConfigError
from aemrs.training.plan import RunPlan

if TYPE_CHECKING:
    from concurrent.futures import Future, ThreadPoolExecutor

__all__ = ["RunState", "Writer", "check_stage_best"]


class RunState:
    """What a checkpoint holds: everything needed to continue the run.

    ``best_ever`` is ``(fitness, generation, genome)`` of the best individual seen in the
    current schedule stage (reset when a stage starts); ``last_best`` that of the last
    evaluated generation; ``generation_best`` each generation's best genome, in order (its
    fitness is the history's ``best``); ``last_elites`` the last generation's ``keep`` best,
    ``(fitness, genomes)`` in ranking order (what ``select="retest"`` re-tests).
    ``committed`` is the last finished generation's
    ``(next_generation, search, best_ever, last_best, last_elites)``, set in one assignment, so
    that a Ctrl-C at any moment finds a consistent state to checkpoint; ``saved`` is the
    ``next_generation`` of the checkpoint on disk.

    The history is not in the checkpoint: its rows are appended to ``history.csv`` before
    the checkpoint that counts them is written, and a resume reads the first
    ``next_generation`` rows back (a hard kill may leave more, or a partial line).
    """

    def __init__(self, strategy: Strategy[Any], seed: int, keep: int = 0) -> None:
        self.strategy, self.seed, self.keep = strategy, seed, keep
        self.next_generation = 0
        self.saved = 0
        self.search = strategy.init(seed)
        """The strategy's state: what it asks next."""
        self.history: list[dict[str, Any]] = []
        self.best_ever = (-np.inf, -1, np.zeros(_core.GENOME_SIZE))
        self.last_best = (-np.inf, -1, np.zeros(_core.GENOME_SIZE))
        self.generation_best: list[np.ndarray] = []
        self.last_elites = (np.zeros(0), np.zeros((0, _core.GENOME_SIZE)))
        self.commit()

    def commit(self) -> None:
        """Take the finished generation as the one to checkpoint."""
        self.committed = (
            self.next_generation, self.search, self.best_ever, self.last_best, self.last_elites,
        )  # fmt: skip

    def save(self, out: Path, *, rewrite: bool = False, writer: Writer | None = None) -> None:
        """Append the committed generations' history rows, then write the checkpoint.

        ``rewrite`` (on Ctrl-C, which may have cut a ``save`` short) writes the whole
        history afresh instead, so that it holds exactly the checkpoint's rows. With a
        ``writer``, the files are written on its thread (``saved`` counts them at once).
        """
        nxt, search, best_ever, last_best, last_elites = self.committed
        rows = self.history[:nxt] if rewrite else self.history[self.saved : nxt]
        checkpoint = nxt > self.saved  # else nothing new (none before the first generation)
        state = {
            "next_generation": nxt,
            "best_ever": [best_ever[0], best_ever[1]],
            "last_best": [last_best[0], last_best[1]],
        }
        arrays = {
            **self.strategy.save(search),
            "best_ever_genome": best_ever[2],
            "last_best_genome": last_best[2],
            "generation_best": np.array(self.generation_best[:nxt]).reshape(nxt, _core.GENOME_SIZE),
            "last_elites_fitness": last_elites[0],
            "last_elites": last_elites[1],
        }

        def write() -> None:
            if rewrite:
                files.write_history(out / files.HISTORY, rows)
            elif rows:
                files.append_history(out / files.HISTORY, rows)
            if checkpoint:
                files.save_checkpoint(out / files.CHECKPOINT, state, arrays)

        self.saved = max(self.saved, nxt)
        if writer is None:
            write()
        else:
            writer.submit(write)

    def load(self, out: Path, plan: RunPlan) -> None:
        """Continue from the checkpoint in ``out`` (ConfigError: it is not this run's)."""
        path = out / files.CHECKPOINT
        state, arrays = files.load_checkpoint(path)
        try:
            search = self.strategy.load(self.seed, arrays)
            nxt = int(state["next_generation"])
            history = files.read_history(out / files.HISTORY)[:nxt]
            if not 1 <= nxt <= plan.generations or len(history) != nxt:
                raise ValueError(f"next_generation {nxt} with {len(history)} history rows")
            self.next_generation = nxt
            self.search = search
            self.history = history
            fe, ge = state["best_ever"]
            fl, gl = state["last_best"]
            self.best_ever = (float(fe), int(ge), arrays["best_ever_genome"])
            self.last_best = (float(fl), int(gl), arrays["last_best_genome"])
            self.generation_best = list(arrays["generation_best"])
            self.last_elites = (arrays["last_elites_fitness"], arrays["last_elites"])
            check_stage_best(plan, self.history, self.best_ever)
            self._check_bests()
        except (KeyError, TypeError, ValueError, OSError) as exc:
            raise ConfigError(f"{path}: checkpoint does not match the run ({exc})") from None
        self.saved = nxt
        self.commit()

    def _check_bests(self) -> None:
        """Check the generations' bests and the last elites against the history (ValueError)."""
        n, top = len(self.history), float(self.history[-1]["best"])
        fit, elites = self.last_elites
        if len(self.generation_best) != n or elites.shape != (self.keep, _core.GENOME_SIZE):
            raise ValueError(f"{len(self.generation_best)} generation bests for {n} generations")
        if not np.array_equal(self.generation_best[-1], self.last_best[2]):
            raise ValueError("the last generation's best is not its kept best")
        if len(fit) != len(elites) or (len(fit) and float(fit[0]) != top):
            raise ValueError("the last elites are not the last generation's best")


def check_stage_best(
    plan: RunPlan, history: list[dict[str, Any]], best: tuple[float, int, Any]
) -> None:
    """Check that a loaded checkpoint keeps its best so far per stage, as ``_evolve`` does.

    A history whose best so far compares across stages would not continue the run this
    version makes, so it is refused (ValueError).
    """
    top = -np.inf
    for g, row in enumerate(history):
        if int(row["generation"]) != g:
            raise ValueError(f"history row {g} is generation {row['generation']}")
        stage = plan.stage_of(g)
        if g == plan.stage_start(stage):
            top = -np.inf
        top = max(top, float(row["best"]))
        if float(row["best_so_far"]) != top:
            raise ValueError(
                f"best_so_far of generation {g} is not the best of its stage so far "
                "(across stages? re-run it)"
            )
    start = plan.stage_start(plan.stage_of(len(history) - 1))
    if best[0] != top or not start <= best[1] < len(history):
        raise ValueError(f"best_ever (generation {best[1]}) is not the best of the current stage")


class Writer:
    """Checkpoints written on a helper thread, in order, one at a time.

    Writing one is mostly waiting for the disk (two fsyncs: the history, then the
    checkpoint, ~4 ms here, 1 % of a case-1 run): the run goes on meanwhile. The next
    ``submit`` waits for the write before it; a write's error is raised by the next
    ``submit`` or ``wait``.
    """

    def __init__(self) -> None:
        self._pool: ThreadPoolExecutor | None = None  # started by the first write
        self._pending: Future[None] | None = None

    def submit(self, write: Callable[[], None]) -> None:
        """Start ``write`` once the write before it has ended."""
        self.wait()
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor  # 5 ms: not for `import aemrs`

            self._pool = ThreadPoolExecutor(1, thread_name_prefix="aemrs-checkpoint")
        self._pending = self._pool.submit(write)

    def wait(self) -> None:
        """Wait for the write under way, if any; raise its error."""
        if self._pending is not None:
            self._pending.result()  # a Ctrl-C here leaves it pending, for the next wait
            self._pending = None

    def close(self) -> None:
        """Let the write under way end (its error, if any, is dropped) and stop the thread."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)
