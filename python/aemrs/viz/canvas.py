"""The one place figures are made and saved: matplotlib's Agg backend, no pyplot.

matplotlib is an optional extra (``pip install 'aemrs[figures]'``) imported only when a
figure is made (:func:`new_figure`); no pyplot, so no global backend state is touched.
:func:`save` writes a PNG atomically (temporary file in the same folder, then
``os.replace``), without the matplotlib version in its metadata, so equal data give equal
bytes.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from aemrs import _core
from aemrs.runs.files import atomic_write_bytes

__all__ = ["DPI", "new_figure", "save"]

DPI = 100


def new_figure(width: float, height: float) -> Any:
    """A ``width`` x ``height`` inch figure (constrained layout), AemrsError without matplotlib."""
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise _core.AemrsError("figures need matplotlib: pip install 'aemrs[figures]'") from exc
    return Figure(figsize=(width, height), dpi=DPI, layout="constrained")


def save(fig: Any, path: Path) -> Path:
    """Write ``fig`` to the PNG ``path`` (atomically, its folder made); return ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(path, buf.getvalue())
    return path
