"""Robot-steps per second of ``aemrs.evaluate``, beside the numpy reference, in one run.

Populations of P = 200: random genomes uniform in [-1, 1] (a first generation) in rooms
1, 4 and 6 of the ``structured`` set, and the last populations of ``aemrs train --case 1``
and ``--case 2`` evolved under the run defaults (seeds 0 and 1,
``bench/data/centre-additive-all/``; an evolved figure takes the calls of both seeds'
populations) in rooms 1, 4 and 6 of both bundled sets, with the median over both cases,
seeds and the six rooms; 1000 steps, noise on; 1 and 2 threads; the run defaults, the core's
(``aemrs.DEFAULT_FITNESS``, ``DEFAULT_NOISE_MODEL``: the ``centre`` reading, ``additive-all``
noise), named in the table. Each figure is the median of ``--repeat`` timed calls (each
with its own seed), with the spread (min-max). Beside them, labelled, the same populations
under ``multiplicative`` noise (the noise model of the figures before the run defaults
changed). The numpy reference (``bench/yardstick.py``, a vectorised numpy step of a
Khepera-like model, not the aemrs model) runs in the same process, and every figure is also
given as a multiple of it.

``--end-to-end`` also times, as a user runs them (subprocesses, median of ``--runs``),
``aemrs train --case 1`` (and, labelled, with ``--noise-model multiplicative``) and ``aemrs
rooms list``, with Python's bytecode cache on (:func:`user_env`); ``--reproduce`` adds
``aemrs reproduce --seeds 10`` (both readings, the runs at once as the local executor
chooses); ``--sweep`` adds the small
sweep the README's cluster section quotes, with ``--executor local`` and, when Ray is
installed, ``--executor ray``. ``--markdown FILE`` (repeatable) writes the figures as a
Markdown table into FILE's ``bench_evaluate.py`` section (``bench/speedmd.py``), and the
paper run's time into FILE's ``train-case-1`` markers: ``docs/speed.md`` and the README's
Speed table and headline are made this way, by ``make results``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import speedmd  # beside this script
from reference import LABEL, numpy_reference

import aemrs

HERE = Path(__file__).resolve().parent
ROOMS = (1, 4, 6)
STEPS = 1000


SETS = ("structured", "paper")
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


OLD_NOISE = "multiplicative"
"""The noise model of the labelled rows: what the figures before the run defaults ran."""
SWEEP = ["sweep", "--case", "1", "--case", "2", "--seeds", "10", "--grid",
         "fitness=footprint,centre", "--population", "150", "--generations", "20"]  # fmt: skip
"""The README's small sweep: 40 runs."""


def rates(
    genomes: np.ndarray, room: aemrs.Room, threads: int, repeat: int, **settings: str
) -> list[float]:
    """Robot-steps/s of ``repeat`` timed calls (after one warm-up); ``settings`` are
    ``evaluate``'s ``noise_model`` / ``fitness`` (default: the core's)."""
    aemrs.evaluate(genomes, room, seed=0, threads=threads, **settings)
    out = []
    for r in range(repeat):
        t = time.perf_counter()
        aemrs.evaluate(genomes, room, seed=r + 1, threads=threads, **settings)
        out.append(genomes.shape[0] * STEPS / (time.perf_counter() - t))
    return out


def user_env() -> dict[str, str]:
    """This environment as a user's Python runs: with its bytecode cache on (its default).
    A ``PYTHONDONTWRITEBYTECODE`` here (this machine's sandbox sets it) would make every run
    compile the package's modules again, about 0.1 s of ``aemrs train``."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def wall(cmd: list[str], runs: int, *, warm_up: bool = True) -> list[float]:
    """Wall seconds of ``runs`` runs of ``cmd`` (each in a fresh temporary directory, in
    :func:`user_env`), after one untimed run with ``warm_up`` (the first after an install
    reads its files from disk and writes the bytecode cache)."""
    out = []
    env = user_env()
    for k in range(runs + int(warm_up)):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            subprocess.run([*cmd], cwd=tmp, check=True, capture_output=True, env=env)
            if k or not warm_up:
                out.append(time.perf_counter() - t)
    return out


def spread(values: list[float], scale: float, fmt: str) -> str:
    """``median (min-max)`` of ``values / scale``."""
    v = [x / scale for x in values]
    return f"{statistics.median(v):{fmt}} ({min(v):{fmt}}-{max(v):{fmt}})"


def settings_text() -> str:
    """The run defaults as the table's caption names them."""
    fitness, noise = aemrs.DEFAULT_FITNESS, aemrs.DEFAULT_NOISE_MODEL
    return f"`{fitness}` reading, `{noise}` noise (the run defaults)"


def evaluate_rows(args: argparse.Namespace) -> list[tuple[str, str]]:
    """The ``evaluate`` rows: each population, room and thread count under the run defaults,
    the medians over rooms, and the labelled medians under ``OLD_NOISE``."""
    measured: dict[tuple[str, str, int, int], list[float]] = {}
    old: dict[tuple[str, str, int, int], list[float]] = {}
    pops = populations(args.population)
    for name, genomes in pops.items():
        for set_name, n in rooms_of(name):
            room = aemrs.Room.bundled(n, set=set_name)
            for threads in (1, 2):
                key = (name, set_name, n, threads)
                measured[key] = [r for g in genomes for r in rates(g, room, threads, args.repeat)]
                old[key] = [
                    r
                    for g in genomes
                    for r in rates(g, room, threads, args.repeat, noise_model=OLD_NOISE)
                ]
    # the reference last: numpy's BLAS threads may spin for a while after it, on our cores
    ref = numpy_reference(args.population, 200, 3)
    rows: list[tuple[str, str]] = []
    for (name, set_name, n, threads), r in measured.items():
        times = f", {statistics.median(r) / ref:,.0f}x numpy"
        what = f"{name}, {set_name} room {n}, {threads} thread{'s' if threads > 1 else ''}"
        figure = f"{spread(r, 1e6, '.1f')} M robot-steps/s{times}"
        print(f"{what:<50} {figure}")
        rows.append((f"`evaluate`, {what}", figure))
    labelled = f", `{OLD_NOISE}` noise (labelled: not a run default)"
    groups = [(name, [name]) for name in pops]
    groups.append(("evolved", [name for name in pops if name != "random"]))
    for label, runs in (("", measured), (labelled, old)):
        for group, names in groups:
            one, two = (
                statistics.median(
                    statistics.median(r) for (name, _, _, t), r in runs.items()
                    if name in names and t == threads
                )
                for threads in (1, 2)
            )  # fmt: skip
            over = "cases, seeds and rooms" if group == "evolved" else "rooms"
            line = f"{one / 1e6:.1f} M / {two / 1e6:.1f} M robot-steps/s, {two / one:.2f}x"
            print(f"{group}{label}: median over {over}, 1 / 2 threads: {line}")
            rows.append((f"`evaluate`, {group}, median over {over}, 1 / 2 threads{label}", line))
    ref_text = f"{ref / 1e3:.0f} k robot-steps/s"
    print(f"numpy reference ({LABEL}, N = {args.population}): {ref_text}")
    rows.append((f"numpy reference ({LABEL}, N = {args.population}, float64)", ref_text))
    return rows


def command_rows(args: argparse.Namespace) -> tuple[list[tuple[str, str]], str | None]:
    """The end-to-end rows (wall times of commands as a user runs them), and the paper
    run's median time as the README's headline quotes it (``None`` without ``--end-to-end``)."""
    exe = [sys.executable, "-m", "aemrs.cli"]
    rows: list[tuple[str, str]] = []
    headline = None
    if args.end_to_end:
        train = [*exe, "train", "--case", "1", "--quiet"]
        for what, cmd in (
            ("`aemrs train --case 1`, wall", train),
            (f"`aemrs train --case 1 --noise-model {OLD_NOISE}` (labelled: not a run default), "
             "wall", [*train, "--noise-model", OLD_NOISE]),
            ("`aemrs rooms list`, wall", [*exe, "rooms", "list"]),
        ):  # fmt: skip
            times = wall(cmd, args.runs)
            figure = f"{spread(times, 1.0, '.2f')} s"
            if headline is None:
                headline = f"{statistics.median(times):.2f}"
            print(f"{what}: {figure}")
            rows.append((f"{what} (median of {args.runs})", figure))
    commands = []
    if args.reproduce:
        reproduce = [*exe, "reproduce", "--seeds", "10"]
        commands.append(("`aemrs reproduce --seeds 10` (both readings), wall", reproduce))
    if args.sweep:
        sweep = " ".join(SWEEP[1:])
        commands.append((f"`aemrs sweep {sweep}`, `--executor local`, wall", [*exe, *SWEEP]))
        if importlib.util.find_spec("ray") is not None:
            commands.append(("the same sweep, `--executor ray` (a private instance, start-up "
                             "included), wall", [*exe, *SWEEP, "--executor", "ray"]))  # fmt: skip
    for what, cmd in commands:
        figure = f"{wall([*cmd, '--quiet'], 1, warm_up=False)[0]:.1f} s"
        print(f"{what}: {figure}")
        rows.append((what, figure))
    return rows, headline


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=9, help="timed calls per figure")
    parser.add_argument("--population", type=int, default=200)
    parser.add_argument("--end-to-end", action="store_true",
                        help="also time aemrs train --case 1 and aemrs rooms list")  # fmt: skip
    parser.add_argument("--reproduce", action="store_true",
                        help="also time aemrs reproduce --seeds 10 (minutes)")  # fmt: skip
    parser.add_argument("--sweep", action="store_true",
                        help="also time the README's 40-run sweep, local and on Ray")  # fmt: skip
    parser.add_argument("--runs", type=int, default=5, help="runs of each end-to-end command")
    parser.add_argument("--markdown", metavar="FILE", action="append", default=[],
                        help="write the figures into FILE's bench_evaluate.py section")  # fmt: skip
    args = parser.parse_args()
    machine = speedmd.machine()
    print(f"aemrs {aemrs.__version__}, model version {aemrs._core.MODEL_VERSION}, {machine}")
    load = [os.getloadavg()[0]]
    rows = evaluate_rows(args)
    more, headline = command_rows(args)
    rows += more
    load.append(os.getloadavg()[0])
    for path in args.markdown:
        body = (
            f"`{speedmd.command()}`: aemrs {aemrs.__version__} (model version "
            f"{aemrs._core.MODEL_VERSION}), {machine}; P = {args.population}, {STEPS} steps, noise "
            f"on, {settings_text()} unless a row names another setting; median (min-max) of "
            f"{args.repeat} calls; commands run with Python's bytecode cache on (its "
            f"default); load average (1 min) {load[0]:.1f} at the start, "
            f"{load[1]:.1f} at the end.\n\n" + speedmd.table(rows)
        )
        speedmd.write_section(path, "bench_evaluate.py", body)
        if headline is not None:
            speedmd.write_inline(path, "train-case-1", headline)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
