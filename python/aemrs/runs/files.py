"""A run directory's files: atomic writes, JSON, the history, the checkpoint.

A run directory holds ``config.json``, ``history.csv``, ``best.json``, ``table.csv``,
``table.md`` and ``checkpoint.npz``. Every file but ``history.csv`` is written to a temporary
file in the same folder and moved into place with ``os.replace``, so a reader (or a run
killed at any moment) only ever sees a complete old or a complete new file. ``history.csv``
is written so when a run starts or resumes, then appended (``append_history``, fsync'd); a
partial last line left by a hard kill is not read as a row. Nothing is pickled.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import tempfile
import zipfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from aemrs.sim.errors import ConfigError

__all__ = [
    "BEST",
    "CHECKPOINT",
    "CONFIG",
    "HISTORY",
    "HISTORY_FIELDS",
    "TABLE_CSV",
    "TABLE_MD",
    "append_history",
    "atomic_write_bytes",
    "atomic_write_text",
    "history_seconds",
    "load_checkpoint",
    "read_history",
    "read_json",
    "save_checkpoint",
    "write_history",
    "write_json",
]

CONFIG = "config.json"
HISTORY = "history.csv"
BEST = "best.json"
TABLE_CSV = "table.csv"
TABLE_MD = "table.md"
CHECKPOINT = "checkpoint.npz"
HISTORY_FIELDS = (
    "generation", "room", "best", "elite_mean", "mean", "worst", "best_so_far", "seconds",
)  # fmt: skip
"""``elite_mean``: the mean fitness of the generation's elites (the GA's ``elites`` best; CMA-ES:
the better half), the progress a population mean diluted by new random individuals hides."""
CHECKPOINT_VERSION = 2
"""Version of ``checkpoint.npz`` (its history is in ``history.csv``); no other is read."""


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()  # what open() would give: mkstemp's files are 0600


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same folder + os.replace)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, _FILE_MODE)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as indented JSON, atomically (floats round-trip exactly)."""
    atomic_write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a JSON file; a malformed one raises ConfigError naming the file."""
    text = Path(path).read_text(encoding="utf-8")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path}: not valid JSON ({exc})") from None


def write_history(path: str | os.PathLike[str], rows: Iterable[Mapping[str, Any]]) -> None:
    """Write the per-generation rows as CSV with the header ``HISTORY_FIELDS``."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(HISTORY_FIELDS)
    for row in rows:
        writer.writerow([_csv_value(row[k]) for k in HISTORY_FIELDS])
    atomic_write_text(path, buf.getvalue())


def _csv_value(value: Any) -> Any:
    return repr(value) if isinstance(value, float) else value


def append_history(path: str | os.PathLike[str], rows: Iterable[Mapping[str, Any]]) -> None:
    """Append rows to a ``history.csv`` that ``write_history`` started, durably (fsync).

    A hard kill mid-append can leave a partial last line; ``read_history`` ignores it.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    for row in rows:
        writer.writerow([_csv_value(row[k]) for k in HISTORY_FIELDS])
    with open(path, "a", encoding="utf-8", newline="") as fh:
        fh.write(buf.getvalue())
        fh.flush()
        os.fsync(fh.fileno())


def read_history(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """Read ``history.csv`` back (numbers parsed); a partial last line (no newline) is not a row."""
    with open(path, encoding="utf-8", newline="") as fh:
        text = fh.read()
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    rows = list(csv.DictReader(io.StringIO(text)))
    out = []
    for row in rows:
        d: dict[str, Any] = dict(row)
        d["generation"] = int(d["generation"])
        for k in ("best", "mean", "worst", "best_so_far", "seconds"):
            d[k] = float(d[k])
        d["elite_mean"] = float(d.get("elite_mean") or "nan")  # NaN in a file from before it
        out.append(d)
    return out


def history_seconds(run_dirs: Iterable[str | os.PathLike[str]]) -> float:
    """The training time the ``history.csv`` of each of ``run_dirs`` records (0 without one)."""
    total = 0.0
    for d in run_dirs:
        path = Path(d) / HISTORY
        if path.is_file():
            total += sum(row["seconds"] for row in read_history(path))
    return total


def save_checkpoint(
    path: str | os.PathLike[str], state: Mapping[str, Any], arrays: Mapping[str, np.ndarray]
) -> None:
    """Save JSON ``state`` and float64 ``arrays`` in one .npz, atomically (no pickle)."""
    buf = io.BytesIO()
    payload: dict[str, Any] = {k: np.asarray(v, dtype=np.float64) for k, v in arrays.items()}
    doc = {"checkpoint_version": CHECKPOINT_VERSION, **state}
    np.savez(buf, state=np.array(json.dumps(doc, allow_nan=False)), **payload)
    atomic_write_bytes(path, buf.getvalue())


def load_checkpoint(
    path: str | os.PathLike[str],
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Load a checkpoint written by ``save_checkpoint``: (state, arrays)."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            state = json.loads(str(npz["state"]))
            arrays = {k: npz[k] for k in npz.files if k != "state"}
    except (ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
        raise ConfigError(f"{path}: not a valid aemrs checkpoint ({exc})") from None
    if state.get("checkpoint_version") != CHECKPOINT_VERSION:
        raise ConfigError(
            f"{path}: checkpoint_version: expected {CHECKPOINT_VERSION}, "
            f"got {state.get('checkpoint_version')!r}: re-run it"
        )
    return state, arrays
