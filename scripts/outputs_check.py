"""Check that a refactoring leaves the generated documents as they were.

``python scripts/outputs_check.py DIR`` runs a tiny reproduce, results, sweep, study, ceiling
(with a generalist), ceiling ``--growth`` (without noise) and the figures of one run and of a
sweep (tests/clirun.py's TINY settings; the study over every room set) into DIR and prints
one line per generated file: its SHA-256 and its path. Run it with the old code, keep the
lines, run it again with the new code on the same DIR (finished runs are reused, so only the
documents are made again) and diff the listings.
Wall times stated in the documents (``12.3 s``, ``1 min 05 s``) and clock times (ISO 8601,
``2026-12-23T18:53:23+00:00``: the study's manifest) are masked before hashing; nothing else
is.

The old code need not be installed: ``git archive OLD python | tar -x -C /tmp/old``, copy
the built ``python/aemrs/_core.abi3.so`` beside it, and run this script with
``PYTHONPATH=/tmp/old/python`` (a fresh DIR each time compares runs made from scratch too).
"""

from __future__ import annotations

import hashlib
import re
import sys
from pathlib import Path

from click.testing import CliRunner

from aemrs.cli import cli

TINY = ["--population", "12", "--elites", "2", "--partners", "3", "--generations", "2",
        "--steps", "60", "--test-trials", "2"]  # fmt: skip
STUDY = ["study", "--seeds", "1", "--confirm-seeds", "2", "--population", "12", "--elites",
         "2", "--partners", "3", "--generations", "1", "--steps", "40", "--test-trials", "1",
         "--cma-episodes", "96", "--cma-popsize", "8", "--ceiling-episodes", "24",
         "--ceiling-seeds", "1", "--quiet"]  # fmt: skip
CEILING = ["--seeds", "2", "--steps", "40", "--test-trials", "1", "--quiet"]
_TIMES = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d[+-]\d\d:\d\d|\d+ min \d+ s|\d+(\.\d+)? s\b")
_OUTPUTS = ("*.md", "*.csv", "*.json", "*.png")


def _run(*args: object) -> None:
    result = CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)
    if result.exit_code != 0:
        raise SystemExit(f"aemrs {' '.join(map(str, args))}: {result.output}")


def make(out: Path) -> None:
    """Run every generating command into ``out`` (runs already there are reused)."""
    rep, sweep, study = out / "reproduce", out / "sweep", out / "study"
    _run("reproduce", "--seeds", "2", "--fitness", "centre", *TINY, "--out", rep, "--quiet")
    _run("results", rep, "--doc", out / "results.md")
    _run("sweep", "--case", "2", "--seeds", "2", *TINY, "--grid", "set=structured,paper",
         "--out", sweep, "--quiet")  # fmt: skip
    _run(*STUDY, "--out", study / "runs", "--doc", study / "fidelity.md",
         "--figure", study / "fidelity.png")  # fmt: skip
    _run("results", study / "runs" / "paper", "--doc", out / "results-both.md")  # 2 readings
    _run("ceiling", "--rooms", "1,4", "--generalist", "--episodes", "48", *CEILING,
         "--out", out / "ceiling")  # fmt: skip
    _run("ceiling", "--growth", "2", "--budgets", "24,48", "--no-noise", *CEILING,
         "--out", out / "ceiling")  # fmt: skip
    _run("figures", rep / "centre" / "case1-s0", "--out", out / "figures-run")
    _run("figures", sweep, "--out", out / "figures-sweep")


def listing(out: Path) -> list[str]:
    """``sha256  path`` of each generated file below ``out``, wall times masked."""
    lines = []
    for pattern in _OUTPUTS:
        for path in sorted(out.rglob(pattern)):
            if path.name in ("history.csv", "checkpoint.npz"):
                continue
            data = path.read_bytes()
            if path.suffix != ".png":
                data = _TIMES.sub("T", data.decode("utf-8")).encode("utf-8")
            lines.append(f"{hashlib.sha256(data).hexdigest()}  {path.relative_to(out)}")
    return sorted(lines, key=lambda s: s.split("  ", 1)[1])


if __name__ == "__main__":
    where = Path(sys.argv[1])
    make(where)
    print("\n".join(listing(where)))
