"""The paper's Table 1 (Navarro et al.): exploration % of the best individual.

Room N of every bundled set stands for the paper's room N.
"""

from __future__ import annotations

from collections.abc import Sequence

from aemrs.sim.rooms import bundled_ref

__all__ = ["PAPER_TABLE", "paper_average", "paper_pct"]

PAPER_TABLE: dict[int, dict[int, float]] = {
    1: {1: 77.0, 2: 82.5, 3: 81.4, 4: 75.0, 5: 74.0, 6: 69.0},
    2: {1: 71.0, 2: 65.0, 3: 66.0, 4: 71.0, 5: 68.0, 6: 29.0},
}
"""The paper's Table 1: exploration % of the best individual, case -> room -> value."""


def paper_pct(case: int | None, spec: str) -> float | None:
    """The paper's Table 1 value (%) of ``case`` in room ``spec``; ``None`` if it has none.

    Room N of every bundled set stands for the paper's room N.
    """
    ref = bundled_ref(spec)
    if case in PAPER_TABLE and ref is not None:
        return PAPER_TABLE[case].get(ref[1])
    return None


def paper_average(case: int | None, specs: Sequence[str]) -> float | None:
    """The mean of the paper's values over ``specs``; ``None`` unless every room has one."""
    values = [paper_pct(case, s) for s in specs]
    if not values or any(v is None for v in values):
        return None
    return sum(v for v in values if v is not None) / len(values)
