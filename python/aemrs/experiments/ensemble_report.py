"""``aemrs ensemble``'s files: the analysis of a run ensemble written out.

:func:`ensemble` runs (or resumes) the ensemble (``experiments/ensemble.py``), analyses it
(``ensemble_stats.analyse``) and writes ``ensemble.json`` in the run folder, the report
(``templates/ensemble.md.j2``), its two figures and its run manifest
(``<doc stem>-manifest.json``: every run with its role, settings, seed, start and end).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from aemrs import _core, runs
from aemrs.experiments.ensemble import EnsembleRun, document, run
from aemrs.experiments.ensemble_plan import EnsembleSpec
from aemrs.experiments.ensemble_screen import SLOTS
from aemrs.experiments.ensemble_stats import (
    EnsembleResult,
    analyse,
    ensemble_context,
    write_figures,
)
from aemrs.experiments.executors import Executor
from aemrs.experiments.manifest import run_entry, union_seconds, utc_now
from aemrs.experiments.report import render

__all__ = ["MONTE_CARLO_SEED", "EnsembleReport", "Preregistration", "ensemble", "manifest"]

MONTE_CARLO_SEED = 0
"""The seed of the single-pair Monte Carlo (docs/preregistration.md)."""
ENSEMBLE_JSON = "ensemble.json"


@dataclass(frozen=True, kw_only=True)
class Preregistration:
    """The commit that last changed the pre-registration, and its time (UTC, ISO 8601)."""

    commit: str
    time: str | None


@dataclass(frozen=True, kw_only=True)
class EnsembleReport:
    """What ``aemrs ensemble`` wrote: the analysis, the report and manifest paths."""

    run: EnsembleRun
    result: EnsembleResult
    doc: Path
    manifest: Path
    summary: str


def _acceptance(ran: EnsembleRun) -> dict[int, tuple[int, int]]:
    """Slot -> (accepted, screened) over the variants; slot 1 the room-1 draws."""
    got = {1: (sum(v.accepted for v in ran.variants), len(ran.variants))}
    for slot in SLOTS:
        cands = [c for v in ran.variants for c in v.candidates if c.slot == slot]
        got[slot] = (sum(c.accepted for c in cands), len(cands))
    return got


def manifest(ran: EnsembleRun, out: Path, command: str, prereg: Preregistration,
             started: str, ended: str) -> dict[str, Any]:  # fmt: skip
    """The run manifest: every run of the ensemble, its role, settings, seed and times."""
    settings: dict[str, tuple[str, Any]] = {}
    entries = [
        {"role": r.experiment, **run_entry(out / r.key, out, settings)} for r in ran.runs
    ]  # fmt: skip
    return {
        "format": "aemrs-ensemble-manifest", "version": 1,
        "aemrs_version": _core.__version__, "model_version": _core.MODEL_VERSION,
        "command": command, "started": started, "ended": ended,
        "preregistration": {"commit": prereg.commit, "time": prereg.time},
        "spec": ran.spec.to_dict(), "sets": [p.to_dict() for p in ran.sets],
        "settings": dict(settings.values()), "runs": entries,
    }  # fmt: skip


def _times(doc: dict[str, Any]) -> tuple[float, str | None]:
    """The union of the runs' spans (s) and the first case-1 start."""
    spans = [(datetime.fromisoformat(r["start"]), datetime.fromisoformat(r["end"]))
             for r in doc["runs"] if r["start"] and r["end"]]  # fmt: skip
    starts = [r["start"] for r in doc["runs"] if r["role"] == "case1" and r["start"]]
    return union_seconds(spans), min(starts) if starts else None


def _link(path: Path, doc: Path) -> str:
    return Path(os.path.relpath(path.resolve(), doc.resolve().parent)).as_posix()


def _span(seeds: Sequence[int]) -> tuple[int, int]:
    return min(seeds), max(seeds)


def ensemble(
    spec: EnsembleSpec,
    *,
    out_dir: str | Path,
    doc: str | Path,
    figures: str | Path,
    preregistration: Preregistration,
    command: str,
    departures: Sequence[str] = (),
    executor: Executor | None = None,
    threads: int | None = None,
    log: Callable[[str], None] = lambda _: None,
) -> EnsembleReport:
    """Run the ensemble of ``spec`` in ``out_dir``, analyse it, write the report and files.

    ``departures`` are what the run did otherwise than the pre-registration says (the
    report quotes them; none: it says so).
    """
    out, doc_path = Path(out_dir), Path(doc)
    started = utc_now()
    ran = run(spec, out_dir=out, executor=executor, threads=threads, log=log)
    result = analyse(ran.scores, seed=MONTE_CARLO_SEED)
    runs.write_json(out / ENSEMBLE_JSON, document(ran))
    paths = write_figures(result, Path(figures))
    man = manifest(ran, out, command, preregistration, started, utc_now())
    man_path = doc_path.with_name(f"{doc_path.stem}-manifest.json")
    runs.write_json(man_path, man)
    busy, first_case1 = _times(man)
    text = render("ensemble.md.j2", ensemble_context(
        result, command=command, version=_core.__version__, design=spec.design,
        preregistration=preregistration.commit, preregistered_at=preregistration.time,
        first_case1=first_case1, manifest=_link(man_path, doc_path),
        forest=_link(paths["forest"], doc_path),
        distributions=_link(paths["distributions"], doc_path),
        screening_seeds=_span(spec.screen_seeds), test_seeds=_span(spec.seeds),
        acceptance=_acceptance(ran), wall_seconds=busy, departures=list(departures),
    ))  # fmt: skip
    doc_path.parent.mkdir(parents=True, exist_ok=True)
    runs.atomic_write_text(doc_path, text)
    s = result.summary
    line = (
        "no random-effects summary (too few sets or seeds)\n"
        if s is None
        else f"case 1 - case 2 over {s.k} sets: {s.mean:+.1f} [{s.lo:+.1f}, {s.hi:+.1f}], "
        f"tau {s.tau:.1f}, prediction interval [{s.pi_lo:+.1f}, {s.pi_hi:+.1f}] "
        f"(the paper: {result.paper_effect:+.1f})\n"
    )
    return EnsembleReport(run=ran, result=result, doc=doc_path, manifest=man_path, summary=line)
