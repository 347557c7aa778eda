"""The fidelity doc's causes table: which part of the gap to the paper each cause carries.

Pure over the study's ``SetResult`` values (``experiments/fidelity.py``). Each value is one
change from a set's base row and how much farther from the paper (``|ours - paper|``, mean
over the six rooms) it puts Table 1, in points (negative: closer). The reading and noise rows
take both cases' mean; the rooms and optimiser rows case 1 alone (the paper set's rooms
were fitted to the case-2 column, and the CMA-ES generalist is trained as case 1 is, on
rooms 1-3). A cause whose row did not run (``aemrs study --rows``) has no value (``—``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from aemrs.experiments.readings import ReadingResult
from aemrs.experiments.stats import paired_difference
from aemrs.experiments.study_plan import PAPER_AVERAGE
from aemrs.experiments.study_results import SetResult
from aemrs.scoring.paper import paper_pct
from aemrs.scoring.table import AVERAGE
from aemrs.sim.rooms import room_label

__all__ = ["OPEN_CHOICES", "candidates", "causes", "distance_to", "span", "specialists"]


def distance_to(values: Mapping[str, float], case: int, specs: Sequence[str]) -> float:
    """Mean over ``specs`` of ``|values[spec] - paper|`` (``values``: room spec -> %)."""
    return float(np.mean([abs(values[s] - (paper_pct(case, s) or 0.0)) for s in specs]))


def span(values: Sequence[float]) -> str:
    """``"a"`` or ``"a to b"`` (one decimal) over ``values``; ``"—"`` when there are none."""
    if not values:
        return "—"
    lo, hi = min(values), max(values)
    return f"{lo:.1f}" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f} to {hi:.1f}"


def specialists(sr: SetResult) -> dict[str, Any] | None:
    """The ceiling's diagonal: each room's specialist in its own room, beside the paper's."""
    c = sr.ceiling
    if c is None:
        return None
    own = {row.trained[0]: float(np.mean(row.scores[room_label(row.trained[0])]))
           for row in c.rows if not row.is_generalist}  # fmt: skip
    below = [(room_label(s), own[s], paper_pct(1, s) or 0.0) for s in c.specs
             if own[s] < (paper_pct(1, s) or 0.0)]  # fmt: skip
    return {
        "mean": float(np.mean(list(own.values()))), "paper": PAPER_AVERAGE[1],
        "below": [{"room": r, "own": o, "paper": p, "short": p - o} for r, o, p in below],
    }  # fmt: skip


def _both(reading: ReadingResult) -> float:
    return (reading.distance[1] + reading.distance[2]) / 2


def _row_distance(sr: SetResult, title: str) -> float | None:
    """A variant row's both-case distance minus the base row's; None: it did not run."""
    got = [r for r in sr.rows if r.row.title == title]
    return _both(got[0].reading) - _both(sr.base_row.reading) if got else None


def causes(sets: Mapping[str, SetResult]) -> dict[str, dict[str, Any]]:
    """Each cause's values per set.

    Keyed by cause (what each changes is said in the template): ``cause``, ``numbers`` (set
    -> points or None), ``values`` (set -> the cell text), ``span`` and ``positive``.
    """

    def reading(sr: SetResult) -> float:
        other = next(r for r in sr.rows if r.row.fitness not in (None, sr.base))
        return _both(other.reading) - _both(sr.base_row.reading)

    def other_set(sr: SetResult) -> float | None:  # case 1 only: the column not fitted
        others = [o for o in sets.values() if o is not sr]
        if not others:
            return None
        return others[0].base_row.reading.distance[1] - sr.base_row.reading.distance[1]

    def cma(sr: SetResult) -> float | None:
        if not sr.cma:
            return None
        cfg = sr.cma[0].config
        per_room = {s: float(np.mean([r.scores[s] for r in sr.cma])) for s in cfg.test_rooms}
        return distance_to(per_room, 1, cfg.test_rooms) - sr.base_row.reading.distance[1]

    def ceiling(sr: SetResult) -> float | None:
        got = specialists(sr)
        return None if got is None else PAPER_AVERAGE[1] - got["mean"]

    rows: list[tuple[str, str, Callable[[SetResult], float | None], bool]] = [
        ("reading", "reading", reading, True),
        ("noise-multiplicative", "noise", lambda sr: _row_distance(sr, "noise multiplicative"),
         True),
        ("noise-additive", "noise", lambda sr: _row_distance(sr, "noise additive"), True),
        ("rooms", "rooms", other_set, True),
        ("optimiser", "optimiser", cma, True),
        ("left", "left", lambda sr: _both(sr.base_row.reading), False),
        ("ceiling", "ceiling", ceiling, True),
    ]  # fmt: skip
    got = {}
    for key, cause, fn, signed in rows:
        numbers = {name: fn(sr) for name, sr in sets.items()}
        values = {
            name: "—" if v is None else (f"{v:+.1f}" if signed else f"{v:.1f}")
            for name, v in numbers.items()
        }
        known = [abs(v) if key == "rooms" else v for v in numbers.values() if v is not None]
        got[key] = {"cause": cause, "numbers": numbers, "values": values, "span": span(known),
                    "positive": bool(known) and all(v > 0 for v in known)}  # fmt: skip
    return got


OPEN_CHOICES = (
    "select-best-of-run", "select-retest", "contacts-slide", "sensor-range-100",
    "start-heading-random", "actuator-noise",
)  # fmt: skip
"""The rows of choices the paper leaves open that could become a default (the rule:
:func:`candidates`)."""


def candidates(sets: Mapping[str, SetResult]) -> list[dict[str, Any]]:
    """Each open choice's change in ``|ours - paper|`` per set and case, and the rule's verdict.

    A choice is a candidate default only if it brings both cases closer to the paper (a
    negative change from the base row) in every set: ``closer`` says so, ``None`` when one
    of its rows did not run. Each entry: ``title``, ``changes`` (set -> case -> points or
    None), ``cells`` (set -> ``"case 1 / case 2"`` text), ``closer`` and ``holds`` (set ->
    whether case 1 > case 2 then holds on the six-room average: its paired difference with
    the 95 % CI and ``holds``, ``reversed`` or ``unsettled``).
    """
    out = []
    for slug in OPEN_CHOICES:
        changes: dict[str, dict[int, float | None]] = {}
        holds: dict[str, str] = {}
        title = slug
        for name, sr in sets.items():
            got = [r for r in sr.rows if r.row.slug == slug]
            if got:
                title = got[0].row.title
            base = sr.base_row.reading.distance
            changes[name] = {
                c: got[0].reading.distance[c] - base[c] if got else None for c in (1, 2)
            }
            holds[name] = _holds(got[0].reading) if got else "—"
        known = [v for per in changes.values() for v in per.values()]
        closer = None if None in known else all(v is not None and v < 0 for v in known)
        cells = {name: " / ".join("—" if v is None else f"{v:+.1f}" for v in per.values())
                 for name, per in changes.items()}  # fmt: skip
        out.append({"title": title, "changes": changes, "cells": cells, "closer": closer,
                    "holds": holds})  # fmt: skip
    return out


def _holds(reading: ReadingResult) -> str:
    """Case 1 - case 2 on the six-room average, ``+d [lo, hi]``, and what its CI says."""
    avg = reading.averages[AVERAGE]
    mean, lo, hi = paired_difference(avg["case1"], avg["case2"])
    if np.isnan(lo):
        return f"{mean:+.1f} (one seed: no interval)"
    says = "holds" if lo > 0 else "reversed" if hi < 0 else "unsettled"
    return f"{mean:+.1f} [{lo:+.1f}, {hi:+.1f}]: {says}"
