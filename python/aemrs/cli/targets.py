"""Every place a command writes, checked before it runs: one ``Error:`` line, nothing written.

``--out`` folders, report and figure files, ``--rerun`` recordings and the viewer of
``--rerun-connect`` (a bad address is an error; an address where no viewer answers within
:data:`~aemrs.viz.recording._rerun.CONNECT_TIMEOUT` seconds is one too). Each check is
:mod:`aemrs.runs.targets`' or the recording's own; here they get the options' names.
"""

from __future__ import annotations

from pathlib import Path

from aemrs.runs.targets import check_writable_dir, check_writable_file

__all__ = ["check_out_dir", "check_out_file", "check_rerun"]


def check_out_dir(path: str | Path | None, where: str = "--out") -> None:
    """Refuse an output folder the command could not make or write into."""
    if path is not None:
        check_writable_dir(path, where)


def check_out_file(path: str | Path | None, where: str, *, make_parents: bool = True) -> None:
    """Refuse an output file the command could not write (its folders made when missing)."""
    if path is not None:
        check_writable_file(path, where, make_parents=make_parents)


def check_rerun(path: str | Path | None, spawn: bool, connect: str | None) -> None:
    """Refuse a ``--rerun`` file that cannot be written or a ``--rerun-connect`` with no viewer."""
    if path is None and connect is None and not spawn:
        return  # no recording: nothing to check
    from aemrs.viz.recording._rerun import check_targets  # at start-up only with --rerun*

    check_targets(path, connect, spawn=spawn, where=("--rerun", "--rerun-connect"))
