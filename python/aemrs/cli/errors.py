"""The one mapping of errors to what the user sees: ``Error: ...`` (exit 2), Ctrl-C (130)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import Any

import click

from aemrs import _core
from aemrs.sim.errors import one_line

__all__ = ["INTERRUPTED", "Group", "UserError", "user_error", "user_errors"]


class UserError(click.ClickException):
    """A user error shown as one ``Error: ...`` line, exit status 2."""

    exit_code = 2


def user_error(exc: BaseException) -> UserError:
    """Build the one-line user error for an ``AemrsError`` or ``OSError``."""
    return UserError(one_line(exc) or type(exc).__name__)


INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT), in every command and phase."""


class Group(click.Group):
    """A click group whose commands show aemrs errors as ``Error: ...`` (exit 2), Ctrl-C as 130."""

    def invoke(self, ctx: click.Context) -> Any:
        """Invoke the command, mapping its errors (see the class)."""
        try:
            return super().invoke(ctx)
        except BrokenPipeError:  # `aemrs ... | head`: click exits quietly (status 1)
            raise
        except (_core.AemrsError, OSError) as exc:
            raise user_error(exc) from None
        except KeyboardInterrupt:  # a phase without its own message (click would exit 1)
            click.echo("\nInterrupted.", err=True)
            raise click.exceptions.Exit(INTERRUPTED) from None


@contextlib.contextmanager
def user_errors(what: str) -> Iterator[None]:
    """Turn aemrs' input errors and unreadable files into the one-line ``Error:`` (exit 2).

    The mapping of every other command (:func:`user_error`), also when a command runs alone.
    """
    try:
        yield
    except _core.AemrsError as exc:
        raise user_error(exc) from None
    except OSError as exc:
        if exc.filename is None:
            exc.filename = what
        raise user_error(exc) from None
