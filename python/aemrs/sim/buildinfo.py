"""The compiled core's build (its profile and CPU target); the one warning of a debug build.

``maturin develop`` and ``pip install -e .`` build the core at release speed (pyproject's
``[tool.maturin] profile``). A core built in debug on purpose (``maturin develop --profile
dev``) runs the simulator far slower; every long run (train, reproduce, sweep, study) then
says so once per process, on stderr, with the command that fixes it.

``make install`` builds the core for the machine's own CPU (``-C target-cpu=native``); a plain
``pip install .``, the sdist and the wheel build it portable. The results are the same bit for
bit; :func:`cpu_target` names the build in benchmark captions.
"""

from __future__ import annotations

import sys
from typing import TextIO

from aemrs import _core

__all__ = ["DEBUG_SLOWDOWN", "REBUILD", "cpu_target", "debug_build_warning", "warn_if_debug_build"]

DEBUG_SLOWDOWN = 100
"""A debug build trains over this many times slower: ``aemrs train --case 1`` took 444 s
against 3.1 s for a release build on the same loaded machine (2 min 33 s against 1.24 s,
125 times, on a quiet one)."""

REBUILD = "maturin develop --release"
"""The command that rebuilds the core at release speed (``pip install -e .`` does too)."""

_warned = False


def cpu_target() -> str:
    """The CPU features the core was compiled for beyond the baseline, or ``"portable"``.

    For example ``"sse4.2, avx, avx2, fma, bmi2"`` for a core built for this machine's CPU.
    """
    return ", ".join(_core.CPU_FEATURES) or "portable"


def debug_build_warning() -> str | None:
    """The warning for a debug build of the core, or None for an optimised one."""
    if not _core.DEBUG_BUILD:
        return None
    return (
        f"Warning: aemrs's simulator core is a debug build, over {DEBUG_SLOWDOWN} times slower "
        f"than a release build; rebuild it with: {REBUILD}"
    )


def warn_if_debug_build(stream: TextIO | None = None) -> bool:
    """Write the debug-build warning to ``stream`` (stderr) once per process.

    Args:
        stream: where to write; ``sys.stderr`` when None.

    Returns:
        True if the warning was written by this call.
    """
    global _warned
    message = debug_build_warning()
    if message is None or _warned:
        return False
    _warned = True
    print(message, file=sys.stderr if stream is None else stream, flush=True)
    return True
