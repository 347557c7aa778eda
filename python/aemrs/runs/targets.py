"""Where a command will write, checked before it runs: an output folder, an output file.

Each check tries what the command will do, in the place it will do it, and undoes it at
once, touching nothing that exists: a folder that does not exist yet is made and removed
again (and so are the missing folders above it), a file that does not exist yet is created
and removed, an existing file is opened for appending (its bytes unchanged), an existing
folder's permissions are asked. So a place the process may not write to (``/proc``, a
read-only mount, another user's folder), a path through a file or a name that is a folder
is refused before any work starts, with a :class:`~aemrs.sim.errors.ConfigError` whose
message begins with ``where`` (the option, e.g. ``--out``) and the path. The commands run
these checks after those of their options.
"""

from __future__ import annotations

import os
from pathlib import Path

from aemrs.sim.errors import ConfigError

__all__ = ["check_writable_dir", "check_writable_file"]


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _missing_parents(path: Path) -> list[Path]:
    """The folders of ``path`` that do not exist yet, outermost first (``path`` included)."""
    missing = []
    p = path
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    return missing[::-1]


def check_writable_dir(path: str | os.PathLike[str], where: str) -> None:
    """Refuse ``path`` unless it is, or can be made, a folder this process can write into.

    An existing folder is left untouched (its permissions are asked, ``os.access``); the
    missing folders of a new one are made and removed again.

    Raises:
        ConfigError: ``"{where} {path}: ..."`` saying why.

    """
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise ConfigError(f"{where} {path}: exists and is not a folder")
        if not os.access(p, os.W_OK | os.X_OK):
            raise ConfigError(f"{where} {path}: cannot write there (permission denied)")
        return
    missing = _missing_parents(p)
    if not missing[0].parent.is_dir():
        raise ConfigError(f"{where} {path}: {missing[0].parent} is not a folder")
    made: list[Path] = []
    try:
        for folder in missing:
            folder.mkdir()
            made.append(folder)
    except OSError as exc:
        raise ConfigError(f"{where} {path}: cannot write there ({_why(exc)})") from None
    finally:
        for folder in reversed(made):
            folder.rmdir()


def check_writable_file(
    path: str | os.PathLike[str], where: str, *, make_parents: bool = False
) -> None:
    """Refuse ``path`` unless this process can create (or append to) the file there.

    The file's folder must exist, unless ``make_parents`` (the command makes the folders).

    Raises:
        ConfigError: ``"{where} {path}: ..."`` saying why.

    """
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{where} {path}: is a folder, expected a file name")
    parent = p.parent
    if make_parents and not parent.exists():
        check_writable_dir(parent, f"{where} {path}: folder")
        return
    if not parent.is_dir():
        what = "is not a folder" if parent.exists() else "does not exist"
        raise ConfigError(f"{where} {path}: folder {parent} {what}")
    try:
        if p.exists():
            with open(p, "ab"):
                pass
        else:
            fd = os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            os.close(fd)
            os.unlink(p)
    except OSError as exc:
        raise ConfigError(f"{where} {path}: cannot write the file ({_why(exc)})") from None
