"""The study's run manifest: every run a fidelity doc uses, its settings, rooms, seed, times.

``aemrs study`` writes it beside the doc (``docs/fidelity-manifest.json``), atomically;
committed with the doc, it lets a reader check from the repository alone what ran, in
which rooms (their content keys), with which seeds and when (for example that the paper
set's rooms were frozen before its first case-1 run started). A run's start is when its
``config.json`` was written (once, when it started: a resume does not rewrite it), its end
when its ``table.csv`` was (after its test): the files' modification times, in UTC. Runs of
the same settings but the seed share one entry of ``settings``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from aemrs import _core
from aemrs.experiments.readings import CASES
from aemrs.experiments.study_plan import StudyPlan
from aemrs.experiments.study_results import SetResult
from aemrs.runs import files
from aemrs.viz.progress import duration

__all__ = ["FORMAT", "manifest", "manifest_summary", "run_entry", "union_seconds", "utc_now"]

FORMAT = "aemrs-study-manifest"


def utc_now() -> str:
    """The time now in UTC, ISO 8601 to the second."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def _mtime(path: Path) -> str | None:
    """A file's modification time in UTC (ISO 8601, to the second), ``None`` without one."""
    if not path.is_file():
        return None
    return datetime.fromtimestamp(path.stat().st_mtime, UTC).isoformat(timespec="seconds")


def _runs(sr: SetResult) -> Iterator[tuple[str, Path]]:
    """(part, run folder) of every run the set's results use."""
    for r in sr.rows:
        for case in CASES:
            yield from ((r.row.slug, d) for d in r.reading.run_dirs[case])
    if sr.confirmation is not None:
        for case in CASES:
            yield from (("confirmation", d) for d in sr.confirmation.run_dirs[case])
    for run in sr.cma or ():
        if run.out_dir is not None:
            yield "cmaes", run.out_dir
    for row in sr.ceiling.rows if sr.ceiling is not None else ():
        yield from (("ceiling", run.out_dir) for run in row.runs if run.out_dir is not None)


def run_entry(run: Path, out: Path, settings: dict[str, tuple[str, Any]]) -> dict[str, Any]:
    """One run's manifest line; its settings (all but the seed) added to ``settings``."""
    doc = files.read_json(run / files.CONFIG)
    config = dict(doc["config"])
    seed = config.pop("seed", doc.get("seed"))
    group = {"strategy": doc.get("strategy"), "model_version": doc.get("model_version"),
             "aemrs_version": doc.get("aemrs_version"), "config": config,
             "rooms": doc.get("rooms")}  # fmt: skip
    key = json.dumps(group, sort_keys=True)
    name = settings.setdefault(key, (f"s{len(settings)}", group))[0]
    return {
        "run": Path(os.path.relpath(run, out)).as_posix(), "settings": name, "seed": seed,
        "start": _mtime(run / files.CONFIG), "end": _mtime(run / files.TABLE_CSV),
        "training_seconds": files.history_seconds([run]),
    }  # fmt: skip


def manifest(
    results: Sequence[SetResult], plan: StudyPlan, command: str, *, started: str, ended: str
) -> dict[str, Any]:
    """The manifest document of a study call (JSON-ready; ``runs.write_json`` writes it)."""
    settings: dict[str, tuple[str, Any]] = {}
    listed: dict[Path, dict[str, Any]] = {}
    for sr in results:
        for part, run in _runs(sr):
            entry = listed.get(run)
            if entry is None:
                entry = listed[run] = {"set": sr.room_set, "parts": [],
                                       **run_entry(run, plan.out, settings)}  # fmt: skip
            if part not in entry["parts"]:
                entry["parts"].append(part)
    return {
        "format": FORMAT, "version": 1, "aemrs_version": _core.__version__,
        "model_version": _core.MODEL_VERSION, "command": command, "started": started,
        "ended": ended, "out": Path(plan.out).as_posix(), "sets": list(plan.sets),
        "parts": list(plan.parts),
        "seeds": {"rows": list(range(plan.seeds)),
                  "confirmation": plan.confirm_seed_list if "confirmation" in plan.parts else [],
                  "ceiling": list(range(plan.ceiling_seeds)) if "ceiling" in plan.parts else []},
        "settings": dict(settings.values()), "runs": list(listed.values()),
    }  # fmt: skip


def union_seconds(spans: Sequence[tuple[datetime, datetime]]) -> float:
    """The length of the union of the time intervals ``spans``, seconds."""
    total, end = 0.0, None
    for a, b in sorted(spans):
        if end is None or a > end:
            total += (b - a).total_seconds()
            end = b
        elif b > end:
            total += (b - end).total_seconds()
            end = b
    return total


def manifest_summary(doc: dict[str, Any], plan: StudyPlan) -> dict[str, Any]:
    """What the fidelity doc says of its manifest: runs, spans, the first case-1 start."""
    spans = [(datetime.fromisoformat(r["start"]), datetime.fromisoformat(r["end"]))
             for r in doc["runs"] if r["start"] and r["end"]]  # fmt: skip
    first_case1 = {}
    for name in doc["sets"]:
        starts = [r["start"] for r in doc["runs"] if r["set"] == name and r["start"]
                  and doc["settings"][r["settings"]]["config"].get("case") == 1]  # fmt: skip
        first_case1[name] = min(starts) if starts else None
    span = (max(b for _, b in spans) - min(a for a, _ in spans)).total_seconds() if spans else 0.0
    busy, training = union_seconds(spans), sum(r["training_seconds"] for r in doc["runs"])
    return {
        "path": Path(os.path.relpath(plan.manifest_path().resolve(),
                                     plan.doc.resolve().parent)).as_posix(),
        "runs": len(doc["runs"]),
        "first": min((a for a, _ in spans), default=None),
        "last": max((b for _, b in spans), default=None),
        "span": span, "span_text": duration(span), "busy": busy, "busy_text": duration(busy),
        "training": training, "training_text": duration(training),
        "first_case1": first_case1,
    }  # fmt: skip
