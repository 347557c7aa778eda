"""Time the GA's own work per generation against one ``aemrs.evaluate`` call.

Usage: python bench/bench_ga.py [--repeats N] [--threads T] [--markdown docs/speed.md]
(``--markdown`` also writes the figures into that file's ``bench_ga.py`` section.)
The issue's budget: the GA step must stay under 5% of evaluate's time (paper settings:
population 200, 1000 steps, room 1).
"""

import argparse
import os
import platform
import time

import numpy as np

import aemrs
from aemrs import ga, runs, seeding
from aemrs.config import GAConfig


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument(
        "--checkpoint", help="start from the population in a run's checkpoint.npz (evolved)"
    )
    parser.add_argument("--markdown", metavar="FILE", help="also write a Markdown table here")
    args = parser.parse_args()
    cfg = GAConfig()
    room = aemrs.Room.bundled(1)
    if args.checkpoint:
        pop = runs.load_checkpoint(args.checkpoint)[1]["population"]
    else:
        pop = ga.random_population(seeding.generator(0, seeding.INIT), cfg.population)
    what = "evolved" if args.checkpoint else "random"
    eval_times, ga_times = [], []
    for g in range(args.repeats):
        t0 = time.perf_counter()
        fit = aemrs.evaluate(
            pop, room, seed=seeding.derive(0, seeding.EVAL, g, 0), threads=args.threads
        )
        t1 = time.perf_counter()
        # the whole per-generation overhead of train() besides evaluate: seeds, stats, step
        seeding.derive(0, seeding.EVAL, g, 0)
        b = int(np.argmax(fit))
        _ = (pop[b].copy(), float(np.mean(fit)), float(np.min(fit)))
        pop = ga.next_generation(pop, fit, seeding.generator(0, seeding.GA, g), cfg)
        t2 = time.perf_counter()
        eval_times.append(t1 - t0)
        ga_times.append(t2 - t1)
    ev, st = float(np.median(eval_times)), float(np.median(ga_times))
    machine = (
        f"{platform.machine()} {cpu_name()}, {os.cpu_count()} logical CPUs, "
        f"{platform.python_implementation()} {platform.python_version()}, "
        f"numpy {np.__version__}, aemrs {aemrs.__version__}"
    )
    print(f"machine: {machine}")
    print(
        f"evaluate ({what} population 200 x 1000 steps, threads={args.threads or 'all'}): "
        f"median {ev * 1e3:.1f} ms over {args.repeats} generations"
    )
    print(f"GA step + bookkeeping: median {st * 1e3:.3f} ms")
    print(f"ratio GA / evaluate: {100 * st / ev:.2f}% (budget 5%)")
    if args.markdown:
        import speedmd

        threads = args.threads or "all"
        rows = [
            (f"`evaluate`, {what} population 200 x 1000 steps, room 1, threads = {threads} "
             f"(median of {args.repeats} generations)", f"{ev * 1e3:.1f} ms"),
            ("GA step + bookkeeping per generation (median)", f"{st * 1e3:.3f} ms"),
            ("GA / evaluate (budget 5 %)", f"{100 * st / ev:.2f} %"),
        ]  # fmt: skip
        body = (
            f"### The GA's own work per generation\n\n`{speedmd.command()}`: {machine}.\n\n"
            + speedmd.table(rows)
        )
        speedmd.write_section(args.markdown, "bench_ga.py", body)
        print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
