"""The numpy yardstick the bench scripts quote their speed against.

``step_numpy.py`` (``bench(N, steps, reps, dtype)``) is a vectorised numpy step of a
Khepera-like robot, not the aemrs model; it lives outside this repository, beside it in
``../shared/peers/``. The scripts run it in their own process, so that both figures meet
the same machine.
"""

from __future__ import annotations

import importlib.util
import statistics
from pathlib import Path

import numpy as np

DEFAULT_PATH = Path(__file__).resolve().parent.parent.parent / "shared" / "peers" / "step_numpy.py"


def numpy_reference(path: Path, n: int, steps: int, repeat: int) -> float | None:
    """Median robot-steps/s of ``bench(n, steps, repeat, float64)``; None without the file."""
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("step_numpy", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    vals, _ = module.bench(n, steps, repeat, np.float64)
    return float(statistics.median(vals))
