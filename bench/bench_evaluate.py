"""Robot-steps per second of ``aemrs.evaluate`` through the Python API.

P = 200 genomes uniform in [-1, 1] (a first generation), 1000 steps, room 6, noise on, with
1 and 2 threads; prints the median of ``--repeat`` timed calls and the 2-thread speed-up.
Run: ``python bench/bench_evaluate.py``; ``--markdown docs/speed.md`` also writes the figures
as a Markdown table into that file's ``bench_evaluate.py`` section (``bench/speedmd.py``).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import aemrs


def median_rate(genomes: np.ndarray, room: aemrs.Room, threads: int, repeat: int) -> float:
    aemrs.evaluate(genomes, room, seed=0, threads=threads)  # warm-up
    times = []
    for r in range(repeat):
        t = time.perf_counter()
        aemrs.evaluate(genomes, room, seed=r, threads=threads)
        times.append(time.perf_counter() - t)
    return genomes.shape[0] * 1000 / statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--room", type=int, default=6)
    parser.add_argument("--population", type=int, default=200)
    parser.add_argument("--markdown", metavar="FILE", help="also write a Markdown table here")
    args = parser.parse_args()
    room = aemrs.Room.bundled(args.room)
    rng = np.random.default_rng(2024)
    genomes = rng.uniform(-1, 1, (args.population, aemrs.GENOME_SIZE))
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    print(
        f"aemrs {aemrs.__version__}, {machine}; room {args.room}, P = {args.population}, "
        "1000 steps, noise on"
    )
    rates = {t: median_rate(genomes, room, t, args.repeat) for t in (1, 2)}
    for t, rate in rates.items():
        print(f"threads={t}: {rate / 1e6:6.2f} M robot-steps/s (median of {args.repeat})")
    print(f"speed-up 2 vs 1 thread: {rates[2] / rates[1]:.2f}x")
    if args.markdown:
        import speedmd

        what = (
            f"`evaluate`, P = {args.population} random genomes, 1000 steps, room {args.room}, "
            f"noise on (median of {args.repeat})"
        )
        rows = [(f"{what}, {t} thread{'s' if t > 1 else ''}",
                 f"{rate / 1e6:.2f} M robot-steps/s") for t, rate in rates.items()]  # fmt: skip
        rows.append(("speed-up, 2 threads vs 1", f"{rates[2] / rates[1]:.2f}x"))
        body = (
            f"### `evaluate` through the Python API\n\n`{speedmd.command()}`: aemrs "
            f"{aemrs.__version__}, {machine}.\n\n" + speedmd.table(rows)
        )
        speedmd.write_section(args.markdown, "bench_evaluate.py", body)
        print(f"wrote {args.markdown}")


if __name__ == "__main__":
    main()
