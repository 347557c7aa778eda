"""The numpy yardstick the bench scripts quote their speed against.

``yardstick.py`` beside this file (``bench(n, steps, repeat, dtype)``) is a vectorised
numpy step of a Khepera-like robot, not the aemrs model. The scripts run it in their own
process, so that both figures meet the same machine.
"""

from __future__ import annotations

import statistics

import numpy as np
import yardstick

LABEL = "`bench/yardstick.py`"
"""How the tables name the reference."""


def numpy_reference(n: int, steps: int, repeat: int) -> float:
    """Median robot-steps/s of ``yardstick.bench(n, steps, repeat, float64)``."""
    return float(statistics.median(yardstick.bench(n, steps, repeat, np.float64)))
