"""The GA's and Python's share of a real training run, and what its checkpoints cost.

Usage: python bench/bench_ga.py [--runs N] [--case 1] [--threads T] [--markdown docs/speed.md]
(``--markdown`` also writes the figures into that file's ``bench_ga.py`` section.)

It runs ``aemrs.train`` on the paper's case, timing each generation (from the start of its
evaluation to the next one's), and after each run replays every generation's evaluation
through ``aemrs.evaluate`` alone (the same work and nothing else), timing each too; then
the same run into a run directory, for its checkpoints:

* GA and all Python (the issue's budget: 5 % of a generation): per generation the median
  over the runs of its time in training and of its replay; the share is what training
  adds, summed over the generations, over the training time. Train's Python runs while
  the pool's threads evaluate (``train._Ahead``), so it costs only what it does not hide.
  (Whole runs against whole replays differ by +-20 % here: the medians per generation
  leave the machine's drift and spikes out);
* the GA step: its draws (``ga.draw``) and its breeding (``ga.breed``), medians;
* checkpoint I/O (the issue's budget: 1 % of a run): what the run waits for (``save``
  and waiting for the writer thread) plus the writer thread's CPU time (the fsyncs it
  waits for cost the run nothing). Whole runs with and without a run directory cannot
  show it: on this machine paired runs differ by +-50 ms.
"""

import argparse
import importlib
import os
import platform
import shutil
import statistics
import tempfile
import time

import numpy as np
import speedmd  # beside this script

import aemrs
from aemrs.evolve import config as aconfig

train_module = importlib.import_module("aemrs.training.loop")  # its globals are patched below
checkpoint_module = importlib.import_module("aemrs.training.checkpoint")
evaluation_module = importlib.import_module("aemrs.training.evaluation")
ga_module = importlib.import_module("aemrs.evolve.ga")  # the GA strategy calls its globals


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


class Timers:
    """Wraps ``train``'s evaluate, GA step, loop and checkpoint writing with timers."""

    def __init__(self) -> None:
        self.reset()
        files, ahead = checkpoint_module.files, evaluation_module.EvaluationAhead
        wall, cpu = time.perf_counter, time.thread_time  # cpu: the writer thread's, not disk's
        # the modules train uses, with timed stand-ins for what is measured
        ga_module.draw = self._timed(ga_module.draw, wall, "draws")
        ga_module.breed = self._timed(ga_module.breed, wall, "breeds")
        train_module._evolve = self._timed(train_module._evolve, wall, "evolve")
        for cls, name in (
            (checkpoint_module.RunState, "save"),
            (checkpoint_module.Writer, "wait"),
        ):
            setattr(cls, name, self._timed(getattr(cls, name), wall, "waits"))
        for name in ("append_history", "save_checkpoint"):
            setattr(files, name, self._timed(getattr(files, name), cpu, "writer_cpu"))
        real_rest, real_finish = ahead.rest, train_module._finish

        def rest(this, g, population, room, seeds):  # each generation's whole population
            self.work.append((population, room, seeds))
            self.starts.append(time.perf_counter())
            return real_rest(this, g, population, room, seeds)

        def finish(*args, **kwargs):  # the last generation ends
            self.starts.append(time.perf_counter())
            return real_finish(*args, **kwargs)

        ahead.rest, train_module._finish = rest, finish

    def _timed(self, real, clock, what):
        """``real``, adding the ``clock`` time of each call to ``self.<what>`` (or a list)."""

        def timed(*args, **kwargs):
            t = clock()
            try:
                return real(*args, **kwargs)
            finally:
                spent = clock() - t
                if isinstance(getattr(self, what), list):
                    getattr(self, what).append(spent)
                else:
                    setattr(self, what, getattr(self, what) + spent)

        return timed

    def reset(self) -> None:
        self.evolve = self.waits = self.writer_cpu = 0.0
        self.draws: list[float] = []
        self.breeds: list[float] = []
        self.work: list[tuple] = []
        self.starts: list[float] = []

    def generations(self) -> np.ndarray:
        """Each generation's time in the last run, s."""
        return np.diff(self.starts)

    def replay(self, config: aconfig.TrainConfig, threads: int | None) -> np.ndarray:
        """Each recorded generation's evaluation alone, s."""
        kw, times = config.episode_kwargs, []
        for population, room, seeds in self.work:
            t = time.perf_counter()
            for seed in seeds:
                aemrs.evaluate(population, room, seed=seed, threads=threads, **kw)
            times.append(time.perf_counter() - t)
        return np.array(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="runs (default 7)")
    parser.add_argument("--case", type=int, default=1, choices=(1, 2))
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--markdown", metavar="FILE", help="also write a Markdown table here")
    args = parser.parse_args()
    cfg = aconfig.preset(f"case{args.case}")
    timers = Timers()
    loops, replays, draws, breeds, walls, checkpoints = [], [], [], [], [], []
    scratch = tempfile.mkdtemp(prefix="aemrs-bench-ga-")
    try:
        for r in range(args.runs):
            timers.reset()
            aemrs.train(cfg, threads=args.threads)  # no files: the GA and Python alone
            loops.append(timers.generations())
            replays.append(timers.replay(cfg, args.threads))
            draws.append(float(np.median(timers.draws)))
            breeds.append(float(np.median(timers.breeds)))
            out = os.path.join(scratch, f"run{r}")
            timers.reset()
            t = time.perf_counter()
            aemrs.train(cfg, out_dir=out, threads=args.threads)
            walls.append(time.perf_counter() - t)
            checkpoints.append(timers.waits + timers.writer_cpu)
            shutil.rmtree(out)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    loop, alone = np.median(loops, axis=0), np.median(replays, axis=0)  # per generation
    share = float(1 - alone.sum() / loop.sum())
    draw_us, breed_us = 1e6 * statistics.median(draws), 1e6 * statistics.median(breeds)
    io_ms, run_ms = 1e3 * statistics.median(checkpoints), 1e3 * statistics.median(walls)
    io_share = statistics.median(c / w for c, w in zip(checkpoints, walls, strict=True))
    per_gen = f"{1e3 * loop.mean():.2f} ms a generation, {1e3 * alone.mean():.2f} ms alone"
    machine = (
        f"{platform.machine()} {cpu_name()}, {os.cpu_count()} logical CPUs, "
        f"{platform.python_implementation()} {platform.python_version()}, "
        f"numpy {np.__version__}, aemrs {aemrs.__version__} ({speedmd.core_build()})"
    )
    print(f"machine: {machine}; load before: {os.getloadavg()[0]:.2f}")
    print(f"case {args.case}, {args.runs} runs, threads={args.threads or 'all'}")
    print(f"GA and all Python: {100 * share:.2f} % of a generation ({per_gen}; budget 5 %)")
    print(f"GA step: draws {draw_us:.0f} us (while the pool evaluates), breeding {breed_us:.0f} us")
    print(f"run: median {run_ms:.0f} ms (the evolution and the test)")
    print(f"checkpoint I/O on the run's path: {io_ms:.2f} ms, {100 * io_share:.2f} % of a run")
    if args.markdown:
        rows = [
            (f"GA and all Python: what training adds to each generation's evaluation "
             f"replayed alone (medians per generation over {args.runs} runs of case "
             f"{args.case}; budget 5 %)", f"{100 * share:.2f} % ({per_gen})"),
            ("GA step per generation: draws (`ga.draw`) / breeding (`ga.breed`), medians; "
             "both while the pool evaluates", f"{draw_us:.0f} us / {breed_us:.0f} us"),
            (f"`aemrs.train` case {args.case} with a run directory (median)", f"{run_ms:.0f} ms"),
            ("checkpoint I/O the run waits for, plus the writer thread's CPU time (median; "
             "budget 1 % of a run)", f"{io_ms:.2f} ms, {100 * io_share:.2f} %"),
        ]  # fmt: skip
        body = (
            f"### The GA's and Python's share of a training run\n\n"
            f"`{speedmd.command()}`: {machine}; case {args.case}, `{cfg.fitness}` reading, "
            f"`{cfg.noise_model}` noise (the run defaults).\n\n" + speedmd.table(rows)
        )
        speedmd.write_section(args.markdown, "bench_ga.py", body)
        print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
