"""The GA's and Python's share of a real training run, and what its checkpoints cost.

Usage: python bench/bench_ga.py [--runs N] [--case 1] [--threads T] [--markdown docs/speed.md]
(``--markdown`` also writes the figures into that file's ``bench_ga.py`` section.)

It runs ``aemrs.train`` on the paper's case into a run directory and times, inside each
run, every ``evaluate`` call, every GA step (``ga.breed``) and the checkpoints:

* Python's share: the evolution loop's wall time less its ``evaluate`` calls, over the
  loop's time (the issue's budget: 5 %);
* the GA step: its median per generation, right after the simulator ran;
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

import aemrs
from aemrs import config as aconfig

train_module = importlib.import_module("aemrs.train")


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
        core, ga, runs = train_module._core, train_module.ga, train_module.runs
        wall, cpu = time.perf_counter, time.thread_time  # cpu: the writer thread's, not disk's
        # the modules train uses, with timed stand-ins for what is measured
        train_module._core = _Proxy(core, evaluate=self._timed(core.evaluate, wall, "evaluate"))
        train_module.ga = _Proxy(ga, breed=self._timed(ga.breed, wall, "steps"))
        train_module._evolve = self._timed(train_module._evolve, wall, "evolve")
        for cls, name in ((train_module._State, "save"), (train_module._Writer, "wait")):
            setattr(cls, name, self._timed(getattr(cls, name), wall, "waits"))
        for name in ("append_history", "save_checkpoint"):
            setattr(runs, name, self._timed(getattr(runs, name), cpu, "writer_cpu"))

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
        self.evaluate = self.evolve = self.waits = self.writer_cpu = 0.0
        self.steps: list[float] = []


class _Proxy:
    """A module with some of its attributes replaced."""

    def __init__(self, module, **replaced) -> None:
        self._module = module
        self.__dict__.update(replaced)

    def __getattr__(self, name):
        return getattr(self._module, name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="runs (default 7)")
    parser.add_argument("--case", type=int, default=1, choices=(1, 2))
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--markdown", metavar="FILE", help="also write a Markdown table here")
    args = parser.parse_args()
    cfg = aconfig.preset(f"case{args.case}")
    timers = Timers()
    shares, steps, walls, checkpoints = [], [], [], []
    scratch = tempfile.mkdtemp(prefix="aemrs-bench-ga-")
    try:
        for r in range(args.runs):
            out = os.path.join(scratch, f"run{r}")
            timers.reset()
            t = time.perf_counter()
            aemrs.train(cfg, out_dir=out, threads=args.threads)
            walls.append(time.perf_counter() - t)
            shares.append(1 - timers.evaluate / timers.evolve)
            steps.append(float(np.median(timers.steps)))
            checkpoints.append(timers.waits + timers.writer_cpu)
            shutil.rmtree(out)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    share, step = statistics.median(shares), statistics.median(steps)
    io_ms, run_ms = 1e3 * statistics.median(checkpoints), 1e3 * statistics.median(walls)
    io_share = statistics.median(c / w for c, w in zip(checkpoints, walls, strict=True))
    machine = (
        f"{platform.machine()} {cpu_name()}, {os.cpu_count()} logical CPUs, "
        f"{platform.python_implementation()} {platform.python_version()}, "
        f"numpy {np.__version__}, aemrs {aemrs.__version__}"
    )
    spread = f"{100 * min(shares):.1f}-{100 * max(shares):.1f}"
    print(f"machine: {machine}; load before: {os.getloadavg()[0]:.2f}")
    print(f"case {args.case}, {args.runs} runs, threads={args.threads or 'all'}")
    print(f"GA and all Python: {100 * share:.2f} % of the evolution loop ({spread}; budget 5 %)")
    print(f"GA step (ga.breed) right after the simulator: median {1e6 * step:.0f} us")
    print(f"run: median {run_ms:.0f} ms (the evolution and the test)")
    print(f"checkpoint I/O on the run's path: {io_ms:.2f} ms, {100 * io_share:.2f} % of a run")
    if args.markdown:
        import speedmd

        rows = [
            (f"GA and all Python, share of case {args.case}'s evolution loop (median of "
             f"{args.runs} runs; budget 5 %)", f"{100 * share:.2f} % ({spread} %)"),
            ("GA step (`ga.breed`) per generation, right after the simulator (median)",
             f"{1e6 * step:.0f} us"),
            (f"`aemrs.train` case {args.case} with a run directory (median)", f"{run_ms:.0f} ms"),
            ("checkpoint I/O the run waits for, plus the writer thread's CPU time (median; "
             "budget 1 % of a run)", f"{io_ms:.2f} ms, {100 * io_share:.2f} %"),
        ]  # fmt: skip
        body = (
            f"### The GA's and Python's share of a training run\n\n"
            f"`{speedmd.command()}`: {machine}.\n\n" + speedmd.table(rows)
        )
        speedmd.write_section(args.markdown, "bench_ga.py", body)
        print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
