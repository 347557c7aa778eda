"""The configuration errors of aemrs and the small checks that raise them.

``ConfigError`` joins the core's error family (``aemrs.AemrsError``, and ``ValueError``):
a training configuration, schedule, room spec, option or run directory is invalid.
"""

from __future__ import annotations

from aemrs import _core

__all__ = ["ConfigError", "check_choice", "check_int", "one_line"]


class ConfigError(_core.AemrsError, ValueError):
    """A training configuration, schedule, option or run directory is invalid."""


def check_int(name: str, value: object, minimum: int, maximum: int | None = None) -> None:
    """Raise ConfigError naming ``name`` unless ``value`` is an int in ``minimum..maximum``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ConfigError(
            f"{name}: expected an integer in {minimum}..{maximum} (the simulator's limit, "
            f"docs/limits.md), got {value!r}"
        )


def check_choice(name: str, value: object, choices: tuple[str, ...]) -> None:
    """Raise ConfigError naming ``name`` unless ``value`` is one of ``choices``."""
    if value not in choices:
        raise ConfigError(f"{name}: expected one of {', '.join(choices)}, got {value!r}")


def one_line(exc: BaseException) -> str:
    """An error as one line: ``FILE: why`` for an OSError with a file, else its lines joined."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    return "; ".join(ln.strip() for ln in str(exc).splitlines() if ln.strip())
