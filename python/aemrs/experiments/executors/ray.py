"""One Ray task per run of a sweep (``--executor ray``); the only module that imports ray.

:class:`RayExecutor` submits each run as a Ray task (``num_cpus`` = its threads). The task
trains in a temporary directory on whichever node runs it, starting from the run directory's
files as the driver sent them (a resumed run's checkpoint), and returns every file; the driver
writes them into the run directory atomically, the tables last. No shared file system is
needed: a run with ``start_from`` (a run started from its prefix) is sent its prefix's files
too, checked by the driver first (``training.prefix.check_prefix``). A task whose worker
process dies is retried (``max_retries``) and, being deterministic, gives the same files;
the next task on that node removes the dead worker's temporary directory.
Without an address a local Ray instance is started, bound to 127.0.0.1 with the dashboard and
usage reporting off; ``"auto"`` or ``HOST:PORT`` joins a running cluster (``ray start``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from collections.abc import Callable, Generator, Mapping, Sequence
from pathlib import Path
from typing import Any

from aemrs import _core, runs
from aemrs.evolve.callbacks import TrainCallback
from aemrs.experiments.planned import PlannedRun, prefix_dir, run_one
from aemrs.runs.run_dir import config_document, config_from_document
from aemrs.sim.errors import ConfigError
from aemrs.training.prefix import check_prefix

__all__ = ["RayExecutor", "train_files", "write_files"]

LAST_FILES = (runs.BEST, runs.TABLE_MD, runs.TABLE_CSV)
"""Written last, in this order: a run counts as finished once ``table.csv`` is there."""


def _read_files(run_dir: Path) -> dict[str, bytes]:
    """Every whole file of a run directory (temp files of a killed write left out)."""
    if not run_dir.is_dir():
        return {}
    return {
        p.name: p.read_bytes()
        for p in sorted(run_dir.iterdir())
        if p.is_file() and not p.name.startswith(".")
    }


def train_files(
    config_doc: Mapping[str, Any],
    files: Mapping[str, bytes],
    *,
    threads: int | None,
    model_version: int,
    prefix_files: Mapping[str, bytes] | None = None,
) -> dict[str, bytes]:
    """A Ray task's body: run ``run_one`` in a temporary directory holding ``files``.

    ``prefix_files``: the files of the finished prefix run to start from (``start_from``),
    put in a folder beside it. Returns every file of the run directory afterwards.
    ``model_version`` is the driver's: a worker with another simulator (another aemrs
    installed on a node) refuses the run rather than give other results.
    """
    if model_version != _core.MODEL_VERSION:
        raise ConfigError(
            f"this Ray worker's aemrs {_core.__version__} simulates model version "
            f"{_core.MODEL_VERSION}, the driver's {model_version}: install the same aemrs "
            "on every node"
        )
    config = config_from_document(config_doc)
    _remove_dead_dirs()
    with tempfile.TemporaryDirectory(prefix=f"{_TMP_PREFIX}{os.getpid()}-") as tmp:
        run_dir = _put(Path(tmp) / "run", files)
        start = _put(Path(tmp) / "prefix", prefix_files) if prefix_files is not None else None
        run_one(config, run_dir, start_from=start, threads=threads)
        return _read_files(run_dir)


def _put(folder: Path, files: Mapping[str, bytes]) -> Path:
    """``folder`` made, holding ``files`` (by their names)."""
    folder.mkdir()
    for name, data in files.items():
        (folder / Path(name).name).write_bytes(data)
    return folder


_TMP_PREFIX = "aemrs-run-"
"""A task's folder is ``<tempdir>/aemrs-run-<pid>-<random>``."""


def _remove_dead_dirs() -> None:
    """Remove the task folders of worker processes that died (killed mid-run)."""
    for d in Path(tempfile.gettempdir()).glob(f"{_TMP_PREFIX}*-*"):
        pid = d.name.removeprefix(_TMP_PREFIX).split("-", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:  # no such process: its folder is left over
            shutil.rmtree(d, ignore_errors=True)
        except OSError:  # another user's process: alive, keep its folder
            continue


def write_files(run_dir: Path, files: Mapping[str, bytes]) -> None:
    """Put a run's returned files in place, each atomically: the history first, the tables last."""
    run_dir.mkdir(parents=True, exist_ok=True)
    # history.csv before the checkpoint that counts its rows (a resume reads them back)
    first = [runs.HISTORY] if runs.HISTORY in files else []
    rest = [n for n in files if n not in LAST_FILES and n not in first]
    order = first + rest + [n for n in LAST_FILES if n in files]
    for name in order:
        runs.atomic_write_bytes(run_dir / name, files[name])
    for stray in run_dir.glob(".*.tmp"):  # left by a hard kill of an earlier local run
        stray.unlink(missing_ok=True)


_REMOTE: Any = None


def _remote(ray: Any) -> Any:
    global _REMOTE
    if _REMOTE is None:
        _REMOTE = ray.remote(max_retries=RayExecutor.max_retries, retry_exceptions=False)(aemrs_run)
    return _REMOTE


def aemrs_run(
    config_doc: dict[str, Any],
    files: dict[str, bytes],
    threads: int,
    model_version: int,
    prefix_files: dict[str, bytes] | None = None,
) -> dict[str, bytes]:
    """The Ray task (a worker's process title is ``ray::aemrs_run`` while it runs one)."""
    return train_files(
        config_doc, files, threads=threads, model_version=model_version,
        prefix_files=prefix_files,
    )  # fmt: skip


def _prefix_files(run: PlannedRun, out_dir: Path) -> dict[str, bytes] | None:
    """The files of ``run``'s prefix, checked here, when the run starts from it (else None)."""
    start = prefix_dir(run, out_dir)
    if start is None or (out_dir / run.key / runs.CONFIG).exists():
        return None  # no prefix, or the run has started: it resumes
    check_prefix(run.config, start)
    return _read_files(start)


class RayExecutor:
    """One Ray task per run; the driver (this process) writes every file.

    Args:
        address: ``None`` to start a local Ray instance (127.0.0.1, no dashboard), else
            ``"auto"`` or ``HOST:PORT`` of a running cluster.
        threads: worker threads per run and the task's ``num_cpus`` (1).

    """

    max_retries = 3
    """How often a task whose worker died is run again."""

    def __init__(self, *, address: str | None = None, threads: int | None = None) -> None:
        self.address = address
        self.threads = threads or 1
        self.startup_seconds: float | None = None
        """How long connecting to (or starting) Ray took, once started."""
        self._ray: Any = None
        self._started = False

    def check(self) -> None:
        """Raise ConfigError if Ray is not installed."""
        try:
            import ray  # noqa: F401
        except ImportError as exc:
            raise ConfigError(
                f"--executor ray needs Ray ({exc}): pip install 'aemrs[ray]'"
            ) from None

    def _start(self) -> Any:
        """Connect to Ray (or start it) once; later runs reuse the connection."""
        import ray

        if self._ray is not None or ray.is_initialized():
            self._ray = ray
            return ray
        t0 = time.perf_counter()
        if self.address is None:
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
            ray.init(
                address="local",
                include_dashboard=False,
                _node_ip_address="127.0.0.1",
                log_to_driver=False,
                configure_logging=False,
            )
        else:
            try:
                ray.init(address=self.address, log_to_driver=False, configure_logging=False)
            except ConnectionError as exc:
                raise ConfigError(f"--ray-address {self.address}: {exc}") from None
        self.startup_seconds = time.perf_counter() - t0
        self._ray, self._started = ray, True
        return ray

    def close(self) -> None:
        """Shut down the Ray instance or connection this executor made (not one it found)."""
        if self._started:
            self._ray.shutdown()
        self._ray, self._started = None, False

    def run(
        self,
        planned: Sequence[PlannedRun],
        out_dir: Path,
        *,
        callbacks: Callable[[PlannedRun], Sequence[TrainCallback]] | None = None,
    ) -> Generator[PlannedRun, None, None]:
        """Submit every run, write each one's files as its task returns, yield it.

        Every prefix a run starts from is checked before any task is submitted; it must be
        finished (run the prefixes in an earlier call).
        """
        if not planned:
            return
        prefixes = [_prefix_files(run, out_dir) for run in planned]
        ray = self._start()
        remote = _remote(ray).options(num_cpus=self.threads)
        pending: dict[Any, PlannedRun] = {}
        try:
            for run, prefix in zip(planned, prefixes, strict=True):
                ref = remote.remote(
                    config_document(run.config),
                    _read_files(out_dir / run.key),
                    self.threads,
                    _core.MODEL_VERSION,
                    prefix,
                )
                pending[ref] = run
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                run = pending.pop(done[0])
                try:
                    files = ray.get(done[0])
                except ray.exceptions.RayTaskError as exc:  # the run itself raised
                    cause = exc.cause if exc.cause is not None else exc
                    raise cause from None
                except ray.exceptions.RayError as exc:  # e.g. its worker died too often
                    first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                    raise _core.AemrsError(
                        f"{out_dir / run.key}: its Ray task failed ({type(exc).__name__}"
                        f"{': ' + first if first else ''}); finished runs are kept, run the "
                        "same command to continue"
                    ) from None
                write_files(out_dir / run.key, files)
                yield run
        finally:
            for ref in pending:  # Ctrl-C or an error: stop the runs not yet returned
                ray.cancel(ref, force=True)
