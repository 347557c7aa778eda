"""Robot-steps per second of ``aemrs.evaluate``, beside the numpy reference, in one run.

Populations of P = 200: random genomes uniform in [-1, 1] (a first generation) and the
evolved last populations of ``aemrs train --case 1`` and ``--case 2`` (seed 0, saved in
``bench/data/``); rooms 1, 4 and 6; 1000 steps, noise on; 1 and 2 threads. Each figure is
the median of ``--repeat`` timed calls (each with its own seed), with the spread (min-max).
The numpy reference (``bench/yardstick.py``, a vectorised numpy step of a Khepera-like
model, not the aemrs model) runs in the same process, and every figure is also given as a
multiple of it.

``--end-to-end`` also times, as a user runs them (subprocesses, median of ``--runs``),
``aemrs train --case 1`` and ``aemrs rooms list``; ``--reproduce`` adds one
``aemrs reproduce --seeds 10`` per fitness reading. ``--markdown FILE`` (repeatable) writes
the figures as a Markdown table into FILE's ``bench_evaluate.py`` section (``bench/speedmd.py``):
``docs/speed.md`` and the README's Speed table are made this way.

Run: ``python bench/bench_evaluate.py --end-to-end --markdown docs/speed.md --markdown README.md``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from reference import LABEL, numpy_reference

import aemrs

HERE = Path(__file__).resolve().parent
ROOMS = (1, 4, 6)
STEPS = 1000


def populations(p: int) -> dict[str, np.ndarray]:
    """The benchmark populations: random, and the evolved case 1 and case 2 ones."""
    rng = np.random.default_rng(2024)
    pops = {"random": rng.uniform(-1, 1, (p, aemrs.GENOME_SIZE))}
    for case in (1, 2):
        evolved = np.load(HERE / "data" / f"case{case}_seed0_population.npy")
        pops[f"evolved case {case}"] = evolved[:p]
    return pops


def rates(genomes: np.ndarray, room: aemrs.Room, threads: int, repeat: int) -> list[float]:
    """Robot-steps/s of ``repeat`` timed calls (after one warm-up)."""
    aemrs.evaluate(genomes, room, seed=0, threads=threads)
    out = []
    for r in range(repeat):
        t = time.perf_counter()
        aemrs.evaluate(genomes, room, seed=r + 1, threads=threads)
        out.append(genomes.shape[0] * STEPS / (time.perf_counter() - t))
    return out


def wall(cmd: list[str], runs: int, *, warm_up: bool = True) -> list[float]:
    """Wall seconds of ``runs`` runs of ``cmd`` (each in a fresh temporary directory), after
    one untimed run with ``warm_up`` (the first after an install reads its files from disk)."""
    out = []
    for k in range(runs + int(warm_up)):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            subprocess.run([*cmd], cwd=tmp, check=True, capture_output=True)
            if k or not warm_up:
                out.append(time.perf_counter() - t)
    return out


def spread(values: list[float], scale: float, fmt: str) -> str:
    """``median (min-max)`` of ``values / scale``."""
    v = [x / scale for x in values]
    return f"{statistics.median(v):{fmt}} ({min(v):{fmt}}-{max(v):{fmt}})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=9, help="timed calls per figure")
    parser.add_argument("--population", type=int, default=200)
    parser.add_argument("--end-to-end", action="store_true",
                        help="also time aemrs train --case 1 and aemrs rooms list")  # fmt: skip
    parser.add_argument("--reproduce", action="store_true",
                        help="also time aemrs reproduce --seeds 10 (minutes)")  # fmt: skip
    parser.add_argument("--runs", type=int, default=5, help="runs of each end-to-end command")
    parser.add_argument("--markdown", metavar="FILE", action="append", default=[],
                        help="write the figures into FILE's bench_evaluate.py section")  # fmt: skip
    args = parser.parse_args()
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    print(f"aemrs {aemrs.__version__}, model version {aemrs._core.MODEL_VERSION}, {machine}")
    measured = {}
    for name, genomes in populations(args.population).items():
        for n in ROOMS:
            room = aemrs.Room.bundled(n)
            for threads in (1, 2):
                measured[(name, n, threads)] = rates(genomes, room, threads, args.repeat)
    # the reference last: numpy's BLAS threads may spin for a while after it, on our cores
    ref = numpy_reference(args.population, 200, 3)
    ref_text = f"{ref / 1e3:.0f} k robot-steps/s"
    print(f"numpy reference ({LABEL}, N = {args.population}): {ref_text}")
    rows: list[tuple[str, str]] = []
    medians: dict[tuple[str, int], list[float]] = {}
    for (name, n, threads), r in measured.items():
        medians.setdefault((name, threads), []).append(statistics.median(r))
        times = f", {statistics.median(r) / ref:,.0f}x numpy"
        what = f"{name}, room {n}, {threads} thread{'s' if threads > 1 else ''}"
        figure = f"{spread(r, 1e6, '.1f')} M robot-steps/s{times}"
        print(f"{what:<40} {figure}")
        rows.append((f"`evaluate`, {what}", figure))
    for name in populations(args.population):
        one, two = (statistics.median(medians[(name, t)]) for t in (1, 2))
        line = f"{one / 1e6:.1f} M / {two / 1e6:.1f} M robot-steps/s, {two / one:.2f}x"
        print(f"{name}: median over rooms 1 / 2 threads: {line}")
        rows.append((f"`evaluate`, {name}, median over rooms, 1 / 2 threads", line))
    rows.append((f"numpy reference ({LABEL}, N = {args.population}, float64)", ref_text))
    exe = [sys.executable, "-m", "aemrs.cli"]
    if args.end_to_end:
        for what, cmd in (
            ("`aemrs train --case 1`, wall", [*exe, "train", "--case", "1", "--quiet"]),
            ("`aemrs rooms list`, wall", [*exe, "rooms", "list"]),
        ):
            figure = f"{spread(wall(cmd, args.runs), 1.0, '.2f')} s"
            print(f"{what}: {figure}")
            rows.append((f"{what} (median of {args.runs})", figure))
    if args.reproduce:
        for reading in ("footprint", "centre"):
            cmd = [*exe, "reproduce", "--seeds", "10", "--fitness", reading, "--quiet"]
            figure = f"{wall(cmd, 1, warm_up=False)[0]:.1f} s"
            print(f"`aemrs reproduce --seeds 10 --fitness {reading}`: {figure}")
            rows.append((f"`aemrs reproduce --seeds 10 --fitness {reading}`, wall", figure))
    for path in args.markdown:
        sys.path.insert(0, str(HERE))
        import speedmd

        body = (
            f"`{speedmd.command()}`: aemrs {aemrs.__version__} (model version "
            f"{aemrs._core.MODEL_VERSION}), {machine}; P = {args.population}, {STEPS} steps, noise "
            f"on; median (min-max) of {args.repeat} calls.\n\n" + speedmd.table(rows)
        )
        speedmd.write_section(path, "bench_evaluate.py", body)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
