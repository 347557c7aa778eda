"""Robot-steps per second of ``aemrs.evaluate``, beside the numpy reference, in one run.

Populations of P = 200: random genomes uniform in [-1, 1] (a first generation) in rooms 1,
4 and 6 of the ``structured`` set, and the last populations of ``aemrs train --case 1`` and
``--case 2`` evolved under the run defaults (seeds 0 and 1, saved in
``bench/data/centre-additive-all/``) in rooms 1, 4 and 6 of both bundled sets; 1000 steps,
noise on, the ``centre`` reading and ``additive-all`` noise (given explicitly; ``--fitness``
and ``--noise-model`` choose others); 1 and 2 threads. Each figure is the median of
``--repeat`` timed calls (each with its own seed; for an evolved case, the calls of both
seeds' populations), with the spread (min-max); the evolved rows' last line is the median
over both cases, seeds and the six rooms.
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
SETS = ("structured", "paper")
STEPS = 1000
DATA = HERE / "data" / "centre-additive-all"
SEEDS = (0, 1)


def populations(p: int) -> dict[str, list[np.ndarray]]:
    """The benchmark populations: random, and the evolved case 1 and case 2 ones (one per
    seed)."""
    rng = np.random.default_rng(2024)
    pops = {"random": [rng.uniform(-1, 1, (p, aemrs.GENOME_SIZE))]}
    for case in (1, 2):
        pops[f"evolved case {case}"] = [
            np.load(DATA / f"case{case}_seed{s}_population.npy")[:p] for s in SEEDS
        ]
    return pops


def rooms_of(name: str) -> list[tuple[str, int]]:
    """The rooms a population is measured in: the structured ones for random genomes."""
    sets = SETS[:1] if name == "random" else SETS
    return [(s, n) for s in sets for n in ROOMS]


def rates(
    genomes: np.ndarray, room: aemrs.Room, threads: int, repeat: int, settings: dict[str, str]
) -> list[float]:
    """Robot-steps/s of ``repeat`` timed calls (after one warm-up)."""
    aemrs.evaluate(genomes, room, seed=0, threads=threads, **settings)
    out = []
    for r in range(repeat):
        t = time.perf_counter()
        aemrs.evaluate(genomes, room, seed=r + 1, threads=threads, **settings)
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
    parser.add_argument("--fitness", default="centre", help="the reading (default: centre)")
    parser.add_argument("--noise-model", default="additive-all",
                        help="the noise model (default: additive-all)")  # fmt: skip
    parser.add_argument("--markdown", metavar="FILE", action="append", default=[],
                        help="write the figures into FILE's bench_evaluate.py section")  # fmt: skip
    args = parser.parse_args()
    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores"
    print(f"aemrs {aemrs.__version__}, model version {aemrs._core.MODEL_VERSION}, {machine}")
    settings = {"fitness": args.fitness, "noise_model": args.noise_model}
    measured: dict[tuple[str, str, int, int], list[float]] = {}
    pops = populations(args.population)
    for name, genomes in pops.items():
        for set_name, n in rooms_of(name):
            room = aemrs.Room.bundled(n, set=set_name)
            for threads in (1, 2):
                measured[(name, set_name, n, threads)] = [
                    rate for g in genomes for rate in rates(g, room, threads, args.repeat, settings)
                ]
    # the reference last: numpy's BLAS threads may spin for a while after it, on our cores
    ref = numpy_reference(args.population, 200, 3)
    ref_text = f"{ref / 1e3:.0f} k robot-steps/s"
    print(f"numpy reference ({LABEL}, N = {args.population}): {ref_text}")
    rows: list[tuple[str, str]] = []
    medians: dict[tuple[str, int], list[float]] = {}
    for (name, set_name, n, threads), r in measured.items():
        medians.setdefault((name, threads), []).append(statistics.median(r))
        if name != "random":
            medians.setdefault(("evolved", threads), []).append(statistics.median(r))
        times = f", {statistics.median(r) / ref:,.0f}x numpy"
        what = f"{name}, {set_name} room {n}, {threads} thread{'s' if threads > 1 else ''}"
        figure = f"{spread(r, 1e6, '.1f')} M robot-steps/s{times}"
        print(f"{what:<50} {figure}")
        rows.append((f"`evaluate`, {what}", figure))
    for name in [*pops, "evolved"]:
        one, two = (statistics.median(medians[(name, t)]) for t in (1, 2))
        line = f"{one / 1e6:.1f} M / {two / 1e6:.1f} M robot-steps/s, {two / one:.2f}x"
        over = "cases, seeds and rooms" if name == "evolved" else "rooms"
        print(f"{name}: median over {over}, 1 / 2 threads: {line}")
        rows.append((f"`evaluate`, {name}, median over {over}, 1 / 2 threads", line))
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
            f"on, the {args.fitness} reading, {args.noise_model} noise; median (min-max) of "
            f"{args.repeat} calls (evolved: per seed's population).\n\n" + speedmd.table(rows)
        )
        speedmd.write_section(path, "bench_evaluate.py", body)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
