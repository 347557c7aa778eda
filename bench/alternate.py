"""Before/after speed of the core on this noisy machine: two builds, alternated run by run.

Usage: python bench/alternate.py BEFORE AFTER [--runs N] [-- ARGS...]

``BEFORE`` and ``AFTER`` are two builds of the profiling example
(``RUSTFLAGS='-C target-cpu=native' cargo build --release --example evolved``, the flags
``make install`` builds the core with, copied out of ``target/`` after each build:
``crates/aem-core/examples/evolved.rs``); ``ARGS`` go to both (default
``--reps 1 --threads 1``). The machine's speed drifts by +-30 % within minutes, so the
builds run in turn, ``N`` times each (default 10), and what is quoted is each build's
median over its runs of the example's last figure (the median over populations and rooms
of the last thread count), with min-max, and the median of the per-turn ratios
after / before. docs/speed.md's before/after tables were taken this way.
"""

import argparse
import re
import statistics
import subprocess
import sys

FIGURE = re.compile(r"thread\(s\) ([0-9.]+) M robot-steps/s")


def figure(binary: str, args: list[str]) -> float:
    """The example's last M robot-steps/s figure (the last thread count's median)."""
    try:
        out = subprocess.run([binary, *args], check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        sys.exit(f"{binary}: {e}")
    found = FIGURE.findall(out.strip().splitlines()[-1])
    if not found:
        sys.exit(f"{binary}: no 'M robot-steps/s' figure in its last line")
    return float(found[-1])


def main() -> None:
    """Alternates the builds and prints their medians and the ratio."""
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--runs", type=int, default=10)
    a = parser.parse_args(argv[:cut])
    args = argv[cut + 1 :] or ["--reps", "1", "--threads", "1"]
    if a.runs < 1:
        parser.error("--runs must be at least 1")
    before, after = [], []
    for _ in range(a.runs):
        before.append(figure(a.before, args))
        after.append(figure(a.after, args))
        print(f"before {before[-1]:.1f}  after {after[-1]:.1f} M robot-steps/s", flush=True)
    ratio = statistics.median(y / x for x, y in zip(before, after, strict=True))
    for name, v in (("before", before), ("after", after)):
        print(f"{name}: {statistics.median(v):.1f} ({min(v):.1f}-{max(v):.1f}) M robot-steps/s")
    print(f"median of the ratios after / before: {ratio:.2f}x ({a.runs} runs each, alternated)")


if __name__ == "__main__":
    main()
