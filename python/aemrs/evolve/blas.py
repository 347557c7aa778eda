"""The one BLAS thread CMA-ES's linear algebra runs on (``threadpoolctl``, when installed)."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["one_blas_thread"]


class _BlasLimit:
    """The one BLAS limit of the process, held while any CMA-ES run is under way.

    ``threadpoolctl``'s limit is process-wide: two runs at once (a sweep's local executor)
    each setting and restoring it would restore it under the other. Here the first run in
    sets it and the last one out restores it.
    """

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.users = 0
        self.limiter: Any = None

    def enter(self) -> None:
        from threadpoolctl import threadpool_limits

        with self.lock:
            if self.users == 0:
                self.limiter = threadpool_limits(limits=1, user_api="blas")
            self.users += 1

    def exit(self) -> None:
        with self.lock:
            self.users -= 1
            if self.users == 0:
                self.limiter.restore_original_limits()
                self.limiter = None


_BLAS = _BlasLimit()


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run CMA's linear algebra on one BLAS thread (``threadpoolctl``, when installed).

    numpy and scipy each bundle an OpenBLAS; with both loaded, their thread pools fight over
    the cores the simulator has just used, and CMA's GENOME_SIZE x GENOME_SIZE
    eigendecompositions slow down by 30x or more. Results do not depend on it. Runs at once
    in threads share the one limit (set by the first, restored by the last).
    """
    try:
        import threadpoolctl  # noqa: F401  (optional: without it nothing is limited)
    except ImportError:  # pragma: no cover - depends on the environment
        yield
        return
    _BLAS.enter()
    try:
        yield
    finally:
        _BLAS.exit()
