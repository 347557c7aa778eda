"""The saved genome, ``best.json``: plain numbers with their layout and the run's config."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from aemrs import _core
from aemrs.sim.model import DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, MODEL_DEFAULTS

__all__ = [
    "GENOME_FORMAT",
    "GENOME_LAYOUT",
    "genome_config",
    "genome_document",
    "genome_model",
    "genome_settings",
    "load_genome",
]

GENOME_FORMAT = "aemrs-genome"
GENOME_LAYOUT = (
    "W1 (5x8, row-major: hidden, input), b1 (5), W2 (2x5, row-major: output, hidden), b2 (2)"
)


def genome_document(
    genome: npt.ArrayLike,
    *,
    fitness: float,
    generation: int,
    seed: int,
    config: Mapping[str, Any],
) -> dict[str, Any]:
    """Build the ``best.json`` document for a genome (plain numbers, layout and config)."""
    g = np.asarray(genome, dtype=np.float64)
    return {
        "format": GENOME_FORMAT,
        "version": 1,
        "aemrs_version": _core.__version__,
        "genome_size": int(g.size),
        "layout": GENOME_LAYOUT,
        "genome": [float(x) for x in g],
        "fitness": float(fitness),
        "generation": int(generation),
        "seed": int(seed),
        "config": dict(config),
    }


def genome_config(doc: Mapping[str, Any]) -> dict[str, Any]:
    """The run config a genome document (``load_genome``) carries, or ``{}`` if none."""
    config = doc.get("config")
    return config if isinstance(config, dict) else {}


def genome_settings(doc: Mapping[str, Any], **given: Any) -> dict[str, Any]:
    """The episode settings to run a saved genome with: steps, noise, noise model, fitness.

    Each of ``steps``, ``noise``, ``noise_model`` and ``fitness`` is the one ``given`` (not
    ``None``), else the run's (``genome_config``: aemrs records every one), else a run's
    default (1000 steps, noise on, ``DEFAULT_NOISE_MODEL``, ``DEFAULT_FITNESS``: a genome
    file written by hand may record none). The values are not checked here.
    """
    config = genome_config(doc)
    defaults = {
        "steps": 1000,
        "noise": True,
        "noise_model": DEFAULT_NOISE_MODEL,
        "fitness": DEFAULT_FITNESS,
    }
    return {
        k: given[k] if given.get(k) is not None else config.get(k, default)
        for k, default in defaults.items()
    }


def genome_model(doc: Mapping[str, Any]) -> dict[str, Any]:
    """The model options (``MODEL_OPTIONS``) to run a saved genome with.

    Each is the run's (``genome_config``), else its default (a run made before the option
    existed, or a genome file written by hand, records none). The values are not checked here.
    """
    config = genome_config(doc)
    return {k: config.get(k, default) for k, default in MODEL_DEFAULTS.items()}


def load_genome(path: str | os.PathLike[str]) -> tuple[np.ndarray, dict[str, Any]]:
    """Read a saved genome (``best.json``): the (GENOME_SIZE,) float64 genome and the JSON.

    Raises:
        GenomeError: the file cannot be read or is not an aemrs genome; the message names
            the file (and the field).

    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise _core.GenomeError(f"{path}: cannot read the file: {why}") from exc
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _core.GenomeError(f"{path}: not valid JSON ({exc})") from None
    if not isinstance(doc, dict):
        raise _core.GenomeError(f"{path}: expected a JSON object (an aemrs genome file)")
    if doc.get("format") != GENOME_FORMAT:
        raise _core.GenomeError(
            f"{path}: field 'format': expected {GENOME_FORMAT!r}, got {doc.get('format')!r}"
        )
    if doc.get("version") != 1:
        raise _core.GenomeError(f"{path}: field 'version': expected 1, got {doc.get('version')!r}")
    genes = doc.get("genome")
    size = _core.GENOME_SIZE
    if not isinstance(genes, list) or len(genes) != size:
        got = f"{len(genes)} items" if isinstance(genes, list) else type(genes).__name__
        raise _core.GenomeError(
            f"{path}: field 'genome': expected a list of {size} numbers, got {got}"
        )
    for i, x in enumerate(genes):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise _core.GenomeError(
                f"{path}: field 'genome', item {i}: expected a finite number, got {x!r}"
            )
    return np.array(genes, dtype=np.float64), doc
